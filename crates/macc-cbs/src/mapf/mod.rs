//! Classic multi-agent path finding on a 4-connected grid.
//!
//! Rules: at each time step every agent waits or moves to a 4-neighbour free cell; two agents may
//! not be in the same cell at the same time (vertex conflict) nor swap cells in one step (edge
//! conflict), while rotations along a cycle are allowed; after its last arrival an agent stays at
//! its goal forever and still conflicts with agents passing later. An agent's cost is the time of
//! its last arrival at its goal; the sum of costs is their sum.

mod conflict;
mod domain;
mod grid;
mod instance;
mod io;
mod solve;
mod symmetry;

use std::fmt;

use crate::domain::AgentId;

pub use conflict::{Barrier, MapfConflict, MapfConstraint};
pub use domain::{MapfDomain, OccupancyTable, TargetReasoning};
pub use grid::{Cell, Grid};
pub use instance::MapfInstance;
pub use io::{ScenEntry, load_instance, read_map, read_scen};
pub use solve::{MapfReport, MapfStatus, solve_mapf, solve_mapf_files};

/// Errors of the MAPF domain and its file loader.
#[derive(Debug, thiserror::Error)]
pub enum MapfError {
    /// A file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A file is malformed.
    #[error("{}:{line}: {problem}", path.display())]
    Parse {
        /// The file.
        path: std::path::PathBuf,
        /// The 1-based line number.
        line: usize,
        /// What is wrong.
        problem: String,
    },
    /// More agents were requested than the scenario has.
    #[error("{}: {requested} agents requested but the scenario has only {available}", path.display())]
    NotEnoughAgents {
        /// The scenario file.
        path: std::path::PathBuf,
        /// The number requested.
        requested: usize,
        /// The number of agent lines in the file.
        available: usize,
    },
    /// An agent of a scenario file does not fit the map.
    #[error("{}:{line}: {source}", path.display())]
    BadAgent {
        /// The scenario file.
        path: std::path::PathBuf,
        /// The 1-based line number of the agent.
        line: usize,
        /// What is wrong.
        source: InstanceError,
    },
    /// An instance built in code is invalid.
    #[error(transparent)]
    Instance(#[from] InstanceError),
}

/// Why a MAPF instance is invalid.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum InstanceError {
    /// The grid's cell count does not match its size.
    #[error("grid is {width}x{height} but has {cells} cells")]
    GridSize {
        /// Declared width.
        width: u32,
        /// Declared height.
        height: u32,
        /// Cells given.
        cells: usize,
    },
    /// A start or goal lies outside the grid.
    #[error("agent {agent}: {endpoint} {cell} is outside the {width}x{height} grid")]
    OutOfGrid {
        /// The agent.
        agent: AgentId,
        /// Start or goal.
        endpoint: Endpoint,
        /// The cell.
        cell: Cell,
        /// Grid width.
        width: u32,
        /// Grid height.
        height: u32,
    },
    /// A start or goal lies on an obstacle.
    #[error("agent {agent}: {endpoint} {cell} is on an obstacle")]
    OnObstacle {
        /// The agent.
        agent: AgentId,
        /// Start or goal.
        endpoint: Endpoint,
        /// The cell.
        cell: Cell,
    },
    /// More agents than the solver's tables hold.
    #[error("{agents} agents; at most {MAX_AGENTS} are supported")]
    TooManyAgents {
        /// The number of agents given.
        agents: usize,
    },
    /// Two agents start in the same cell.
    #[error("agents {first} and {second} both start at {cell}")]
    SharedStart {
        /// The first agent.
        first: AgentId,
        /// The second agent.
        second: AgentId,
        /// The cell.
        cell: Cell,
    },
}

/// The largest number of agents of an instance.
pub const MAX_AGENTS: usize = u16::MAX as usize - 1;

/// Start or goal of an agent.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Endpoint {
    /// The start cell.
    Start,
    /// The goal cell.
    Goal,
}

impl fmt::Display for Endpoint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Endpoint::Start => "start",
            Endpoint::Goal => "goal",
        })
    }
}
