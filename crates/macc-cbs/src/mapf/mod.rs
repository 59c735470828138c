//! Classic multi-agent path finding on a 4-connected grid.
//!
//! Rules: at each time step every agent waits or moves to a 4-neighbour free cell; two agents may
//! not be in the same cell at the same time (vertex conflict) nor swap cells in one step (edge
//! conflict), while rotations along a cycle are allowed; after its last arrival an agent stays at
//! its goal forever and still conflicts with agents passing later. An agent's cost is the time of
//! its last arrival at its goal; the sum of costs is their sum.

mod io;
mod solve;

use std::collections::VecDeque;
use std::fmt;

use crate::domain::{AgentId, Cost, Domain, Path, Time};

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

/// A grid cell: `x` is the column, `y` the row, `(0, 0)` the top left.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
pub struct Cell {
    /// Column.
    pub x: u32,
    /// Row.
    pub y: u32,
}

impl Cell {
    /// The cell at column `x`, row `y`.
    pub const fn new(x: u32, y: u32) -> Self {
        Cell { x, y }
    }
}

impl fmt::Display for Cell {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({}, {})", self.x, self.y)
    }
}

/// A rectangular grid of free and blocked cells.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Grid {
    width: u32,
    height: u32,
    free: Vec<bool>,
}

impl Grid {
    /// A grid from its size and the free flag of every cell, row by row.
    pub fn new(width: u32, height: u32, free: Vec<bool>) -> Result<Self, InstanceError> {
        if free.len() as u64 != u64::from(width) * u64::from(height) {
            return Err(InstanceError::GridSize {
                width,
                height,
                cells: free.len(),
            });
        }
        Ok(Grid {
            width,
            height,
            free,
        })
    }

    /// A grid from text rows: `.` is free, anything else blocked. Rows shorter than the longest
    /// are padded with blocked cells.
    pub fn from_rows(rows: &[&str]) -> Self {
        let width = rows.iter().map(|r| r.chars().count()).max().unwrap_or(0);
        let mut free = Vec::with_capacity(width * rows.len());
        for row in rows {
            let mut n = 0;
            for c in row.chars() {
                free.push(c == '.');
                n += 1;
            }
            free.extend(std::iter::repeat_n(false, width - n));
        }
        Grid {
            width: width as u32,
            height: rows.len() as u32,
            free,
        }
    }

    /// The width (number of columns).
    pub fn width(&self) -> u32 {
        self.width
    }

    /// The height (number of rows).
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Whether `cell` is inside the grid.
    pub fn contains(&self, cell: Cell) -> bool {
        cell.x < self.width && cell.y < self.height
    }

    /// Whether `cell` is inside the grid and free.
    pub fn is_free(&self, cell: Cell) -> bool {
        self.contains(cell) && self.free[self.index(cell)]
    }

    /// The number of free cells.
    pub fn free_cells(&self) -> usize {
        self.free.iter().filter(|&&f| f).count()
    }

    fn index(&self, cell: Cell) -> usize {
        cell.y as usize * self.width as usize + cell.x as usize
    }

    fn cell(&self, index: usize) -> Cell {
        Cell::new(
            (index % self.width as usize) as u32,
            (index / self.width as usize) as u32,
        )
    }

    /// The free 4-neighbours of `cell`, in the order up, left, right, down.
    pub fn neighbours(&self, cell: Cell) -> impl Iterator<Item = Cell> + '_ {
        let Cell { x, y } = cell;
        [
            (y > 0).then(|| Cell::new(x, y - 1)),
            (x > 0).then(|| Cell::new(x - 1, y)),
            Some(Cell::new(x + 1, y)),
            Some(Cell::new(x, y + 1)),
        ]
        .into_iter()
        .flatten()
        .filter(|&c| self.is_free(c))
    }

    /// Breadth-first distances from `from` to every cell (`u32::MAX` where unreachable).
    pub fn distances_from(&self, from: Cell) -> Vec<u32> {
        let mut dist = vec![u32::MAX; self.free.len()];
        if !self.is_free(from) {
            return dist;
        }
        let mut queue = VecDeque::new();
        dist[self.index(from)] = 0;
        queue.push_back(from);
        while let Some(c) = queue.pop_front() {
            let d = dist[self.index(c)];
            for n in self.neighbours(c) {
                let i = self.index(n);
                if dist[i] == u32::MAX {
                    dist[i] = d + 1;
                    queue.push_back(n);
                }
            }
        }
        dist
    }
}

/// A MAPF instance: a grid and each agent's start and goal.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MapfInstance {
    grid: Grid,
    starts: Vec<Cell>,
    goals: Vec<Cell>,
}

impl MapfInstance {
    /// An instance; `agents[a]` is `(start, goal)` of agent `a`. Fails if a start or goal is
    /// outside the grid or blocked, or two agents share a start.
    pub fn new(grid: Grid, agents: &[(Cell, Cell)]) -> Result<Self, InstanceError> {
        if agents.len() > MAX_AGENTS {
            return Err(InstanceError::TooManyAgents {
                agents: agents.len(),
            });
        }
        for (agent, &(start, goal)) in agents.iter().enumerate() {
            for (endpoint, cell) in [(Endpoint::Start, start), (Endpoint::Goal, goal)] {
                if !grid.contains(cell) {
                    return Err(InstanceError::OutOfGrid {
                        agent,
                        endpoint,
                        cell,
                        width: grid.width,
                        height: grid.height,
                    });
                }
                if !grid.is_free(cell) {
                    return Err(InstanceError::OnObstacle {
                        agent,
                        endpoint,
                        cell,
                    });
                }
            }
            if let Some(first) = agents[..agent].iter().position(|&(s, _)| s == start) {
                return Err(InstanceError::SharedStart {
                    first,
                    second: agent,
                    cell: start,
                });
            }
        }
        Ok(MapfInstance {
            grid,
            starts: agents.iter().map(|a| a.0).collect(),
            goals: agents.iter().map(|a| a.1).collect(),
        })
    }

    /// The grid.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The number of agents.
    pub fn num_agents(&self) -> usize {
        self.starts.len()
    }

    /// The start cells, by agent.
    pub fn starts(&self) -> &[Cell] {
        &self.starts
    }

    /// The goal cells, by agent.
    pub fn goals(&self) -> &[Cell] {
        &self.goals
    }
}

/// A conflict of two agents `a < b` in a joint plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum MapfConflict {
    /// `a` and `b` are both in `cell` at `time`.
    Vertex {
        /// The first agent.
        a: AgentId,
        /// The second agent.
        b: AgentId,
        /// The shared cell.
        cell: Cell,
        /// The time step.
        time: Time,
    },
    /// `a` moves `from` → `to` while `b` moves `to` → `from`, between `time` and `time + 1`.
    Edge {
        /// The first agent.
        a: AgentId,
        /// The second agent.
        b: AgentId,
        /// `a`'s cell at `time`.
        from: Cell,
        /// `a`'s cell at `time + 1`.
        to: Cell,
        /// The departure time.
        time: Time,
    },
    /// `passer` is in `cell` at `time`, the goal where `finished` already stays (target conflict,
    /// Li et al. 2020): either `finished` ends its plan after `time`, or it ends it by `time` and
    /// `passer` keeps out of `cell` from `time` on (disjoint branches).
    Target {
        /// The agent passing through the other's goal.
        passer: AgentId,
        /// The agent staying at its goal.
        finished: AgentId,
        /// The goal of `finished`.
        cell: Cell,
        /// The time step.
        time: Time,
    },
}

/// A constraint on one agent.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum MapfConstraint {
    /// The agent may not be in `cell` at `time`.
    Vertex {
        /// The cell.
        cell: Cell,
        /// The time step.
        time: Time,
    },
    /// The agent may not move `from` → `to` between `time` and `time + 1`.
    Edge {
        /// The cell at `time`.
        from: Cell,
        /// The cell at `time + 1`.
        to: Cell,
        /// The departure time.
        time: Time,
    },
    /// The agent may not be in `cell` at any time from `time` on (an interval constraint).
    AvoidFrom {
        /// The cell.
        cell: Cell,
        /// The first forbidden time step.
        time: Time,
    },
    /// The agent must have arrived at its goal for the last time by `time` (a positive
    /// constraint: its plan has no state later than `time`).
    FinishBy {
        /// The latest accepted arrival time.
        time: Time,
    },
    /// The agent's plan must end (its last arrival at its goal) after `time`.
    FinishAfter {
        /// The latest time at which the plan may not yet end.
        time: Time,
    },
}

impl MapfConstraint {
    /// The time from which this constraint no longer depends on time (it restricts nothing
    /// later, or restricts every later time alike).
    fn settled_time(&self) -> Time {
        match *self {
            MapfConstraint::Vertex { time, .. } => time + 1,
            MapfConstraint::Edge { time, .. } => time + 2,
            MapfConstraint::AvoidFrom { time, .. }
            | MapfConstraint::FinishBy { time }
            | MapfConstraint::FinishAfter { time } => time + 1,
        }
    }

    /// Whether the constraint forbids being in `cell` at `time`.
    fn forbids_vertex(&self, cell: Cell, time: Time) -> bool {
        match *self {
            MapfConstraint::Vertex { cell: c, time: t } => c == cell && t == time,
            MapfConstraint::Edge { .. } | MapfConstraint::FinishAfter { .. } => false,
            MapfConstraint::AvoidFrom { cell: c, time: t } => c == cell && time >= t,
            MapfConstraint::FinishBy { time: t } => time > t,
        }
    }
}

/// Which agent (plus one; 0 for none) occupies each cell at each time, over the other agents'
/// plans; after the last arrival, everyone stays put.
#[derive(Debug, Clone, Default)]
pub struct OccupancyTable {
    cells: usize,
    last: Time,
    width: usize,
    occupant: Vec<u16>,
}

impl OccupancyTable {
    fn at(&self, c: &Cell, t: Time) -> u16 {
        let t = t.min(self.last) as usize;
        self.occupant[t * self.cells + c.y as usize * self.width + c.x as usize]
    }
}

/// The classic MAPF [`Domain`] of a [`MapfInstance`]: unit-cost moves and waits, vertex and edge
/// conflicts, agents staying at their goals.
#[derive(Debug, Clone)]
pub struct MapfDomain {
    instance: MapfInstance,
    /// `goal_dist[a][cell index]`: distance from the cell to agent `a`'s goal.
    goal_dist: Vec<Vec<u32>>,
    free_cells: Time,
    target_reasoning: bool,
}

impl MapfDomain {
    /// The domain of `instance` (computes one distance table per agent).
    pub fn new(instance: MapfInstance) -> Self {
        let goal_dist = instance
            .goals
            .iter()
            .map(|&g| instance.grid.distances_from(g))
            .collect();
        let free_cells = instance.grid.free_cells() as Time;
        MapfDomain {
            instance,
            goal_dist,
            free_cells,
            target_reasoning: true,
        }
    }

    /// Turns target reasoning on (the default) or off. With it, a conflict with an agent that
    /// already stays at its goal is a [`MapfConflict::Target`], split into "that agent arrives
    /// later" and "the other keeps out of the goal from then on" ([`MapfConstraint::AvoidFrom`]);
    /// without it, it is an ordinary vertex conflict.
    pub fn with_target_reasoning(mut self, on: bool) -> Self {
        self.target_reasoning = on;
        self
    }

    /// The instance.
    pub fn instance(&self) -> &MapfInstance {
        &self.instance
    }

    /// Whether the instance is certainly infeasible, by necessary conditions (two agents share a
    /// goal; a goal is unreachable from its start) and, when the joint configuration space has at
    /// most `joint_limit` configurations, by exhaustive reachability of the goal configuration.
    ///
    /// `false` means "not shown infeasible": CBS on an infeasible instance that this check does not
    /// catch runs until its limits.
    pub fn is_infeasible(&self, joint_limit: u64) -> bool {
        let inst = &self.instance;
        let grid = &inst.grid;
        for (a, &g) in inst.goals.iter().enumerate() {
            if inst.goals[..a].contains(&g) {
                return true;
            }
            if self.goal_dist[a][grid.index(inst.starts[a])] == u32::MAX {
                return true;
            }
        }
        let k = inst.num_agents() as u32;
        if k >= 2
            && self
                .free_cells
                .checked_pow(k)
                .is_some_and(|n| n <= joint_limit)
        {
            return !joint_reachable(inst);
        }
        false
    }

    /// Appends the conflicts at time `t` (vertex conflicts at `t`, edge conflicts between `t` and
    /// `t + 1`), using `occupant` (all zero, one entry per cell) as scratch space.
    fn conflicts_at(
        &self,
        paths: &[&Path<Cell>],
        t: Time,
        occupant: &mut [u16],
        out: &mut Vec<MapfConflict>,
    ) {
        let grid = &self.instance.grid;
        let goals = &self.instance.goals;
        let at = |p: &Path<Cell>, t: Time| *p.state_at(t).unwrap_or(&p.states[0]);
        for (b, pb) in paths.iter().enumerate() {
            let cell = at(pb, t);
            let slot = &mut occupant[grid.index(cell)];
            if *slot == 0 {
                *slot = b as u16 + 1;
                continue;
            }
            let a = usize::from(*slot - 1);
            let pa = paths[a];
            let finished = if t >= pb.end_time() && cell == goals[b] {
                Some((a, b))
            } else if t >= pa.end_time() && cell == goals[a] {
                Some((b, a))
            } else {
                None
            };
            out.push(match finished {
                Some((passer, finished)) if self.target_reasoning => MapfConflict::Target {
                    passer,
                    finished,
                    cell,
                    time: t,
                },
                _ => MapfConflict::Vertex {
                    a,
                    b,
                    cell,
                    time: t,
                },
            });
        }
        // Edge conflicts: `b` moves into the cell `a` occupied at `t` while `a` moves into `b`'s.
        for (b, pb) in paths.iter().enumerate() {
            let (from, to) = (at(pb, t), at(pb, t + 1));
            if from == to {
                continue;
            }
            let occ = occupant[grid.index(to)];
            if occ == 0 {
                continue;
            }
            let a = usize::from(occ - 1);
            if a < b && at(paths[a], t + 1) == from {
                out.push(MapfConflict::Edge {
                    a,
                    b,
                    from: to,
                    to: from,
                    time: t,
                });
            }
        }
        for p in paths {
            occupant[grid.index(at(p, t))] = 0;
        }
    }
}

/// Whether the goal configuration is reachable from the start configuration (breadth-first search
/// over joint configurations, ignoring time and cost).
fn joint_reachable(inst: &MapfInstance) -> bool {
    let grid = &inst.grid;
    let nbrs: Vec<Vec<u32>> = (0..grid.free.len())
        .map(|i| {
            let c = grid.cell(i);
            std::iter::once(c)
                .chain(grid.neighbours(c))
                .map(|n| grid.index(n) as u32)
                .collect()
        })
        .collect();
    let start: Vec<u32> = inst.starts.iter().map(|&c| grid.index(c) as u32).collect();
    let goal: Vec<u32> = inst.goals.iter().map(|&c| grid.index(c) as u32).collect();
    let mut seen = hashbrown::HashSet::new();
    let mut queue = VecDeque::new();
    seen.insert(start.clone());
    queue.push_back(start);
    let mut next = Vec::with_capacity(goal.len());
    while let Some(cur) = queue.pop_front() {
        if cur == goal {
            return true;
        }
        expand_joint(&cur, &nbrs, &mut next, &mut |n: &[u32]| {
            if !seen.contains(n) {
                seen.insert(n.to_vec());
                queue.push_back(n.to_vec());
            }
        });
    }
    false
}

/// Calls `visit` with every joint successor of `cur` without vertex or swap conflicts.
fn expand_joint(
    cur: &[u32],
    nbrs: &[Vec<u32>],
    next: &mut Vec<u32>,
    visit: &mut dyn FnMut(&[u32]),
) {
    let i = next.len();
    if i == cur.len() {
        visit(next);
        return;
    }
    for &n in &nbrs[cur[i] as usize] {
        let clash =
            (0..i).any(|j| next[j] == n || (n == cur[j] && next[j] == cur[i] && n != cur[i]));
        if !clash {
            next.push(n);
            expand_joint(cur, nbrs, next, visit);
            next.pop();
        }
    }
}

impl Domain for MapfDomain {
    type State = Cell;
    type Conflict = MapfConflict;
    type Constraint = MapfConstraint;
    type ConflictTable = OccupancyTable;

    fn num_agents(&self) -> usize {
        self.instance.num_agents()
    }

    fn start(&self, agent: AgentId) -> (Cell, Time) {
        (self.instance.starts[agent], 0)
    }

    fn successors(&self, _agent: AgentId, state: &Cell, _time: Time, out: &mut Vec<(Cell, Cost)>) {
        out.push((*state, 1));
        out.extend(self.instance.grid.neighbours(*state).map(|c| (c, 1)));
    }

    fn transition_allowed(
        &self,
        _agent: AgentId,
        from: &Cell,
        to: &Cell,
        time: Time,
        constraints: &[MapfConstraint],
    ) -> bool {
        constraints.iter().all(|c| match *c {
            MapfConstraint::Edge {
                from: cf,
                to: ctt,
                time: ct,
            } => !(cf == *from && ctt == *to && ct == time),
            _ => !c.forbids_vertex(*to, time + 1),
        })
    }

    fn is_goal(
        &self,
        agent: AgentId,
        state: &Cell,
        time: Time,
        constraints: &[MapfConstraint],
    ) -> bool {
        let goal = self.instance.goals[agent];
        *state == goal
            && constraints.iter().all(|c| match *c {
                MapfConstraint::Vertex { cell, time: ct } => !(cell == goal && ct > time),
                MapfConstraint::Edge { from, to, time: ct } => {
                    !(from == goal && to == goal && ct >= time)
                }
                // Staying at the goal forever would violate it sooner or later.
                MapfConstraint::AvoidFrom { cell, .. } => cell != goal,
                MapfConstraint::FinishBy { time: t } => time <= t,
                MapfConstraint::FinishAfter { time: t } => time > t,
            })
    }

    fn heuristic(&self, agent: AgentId, state: &Cell, _time: Time) -> Option<Cost> {
        let d = self.goal_dist[agent][self.instance.grid.index(*state)];
        (d != u32::MAX).then_some(Cost::from(d))
    }

    fn time_heuristic(&self, agent: AgentId, state: &Cell, time: Time) -> Time {
        self.heuristic(agent, state, time).unwrap_or(0)
    }

    /// From the time `T` at which all constraints are settled, the agent reaches its goal within
    /// `free cells - 1` steps if at all (a shortest path among the cells still allowed), and no
    /// optimal path is longer than that, so `T + free cells` never cuts an optimal path.
    fn horizon(&self, _agent: AgentId, constraints: &[MapfConstraint]) -> Time {
        let settled = constraints
            .iter()
            .map(MapfConstraint::settled_time)
            .max()
            .unwrap_or(0);
        settled + self.free_cells
    }

    fn time_independent_after(
        &self,
        _agent: AgentId,
        constraints: &[MapfConstraint],
    ) -> Option<Time> {
        Some(
            constraints
                .iter()
                .map(MapfConstraint::settled_time)
                .max()
                .unwrap_or(0),
        )
    }

    fn conflicts(&self, paths: &[&Path<Cell>], out: &mut Vec<MapfConflict>) {
        let end = paths.iter().map(|p| p.end_time()).max().unwrap_or(0);
        let mut occupant = vec![0u16; self.instance.grid.free.len()];
        for t in 0..=end {
            self.conflicts_at(paths, t, &mut occupant, out);
        }
    }

    fn branches(&self, conflict: &MapfConflict) -> Vec<Vec<(AgentId, MapfConstraint)>> {
        match *conflict {
            MapfConflict::Vertex { a, b, cell, time } => {
                let c = MapfConstraint::Vertex { cell, time };
                vec![vec![(a, c)], vec![(b, c)]]
            }
            MapfConflict::Edge {
                a,
                b,
                from,
                to,
                time,
            } => vec![
                vec![(a, MapfConstraint::Edge { from, to, time })],
                vec![(
                    b,
                    MapfConstraint::Edge {
                        from: to,
                        to: from,
                        time,
                    },
                )],
            ],
            MapfConflict::Target {
                passer,
                finished,
                cell,
                time,
            } => vec![
                vec![(finished, MapfConstraint::FinishAfter { time })],
                vec![
                    (passer, MapfConstraint::AvoidFrom { cell, time }),
                    (finished, MapfConstraint::FinishBy { time }),
                ],
            ],
        }
    }

    fn conflict_table(&self, agent: AgentId, paths: &[&Path<Cell>]) -> OccupancyTable {
        let cells = self.instance.grid.free.len();
        let last = paths
            .iter()
            .enumerate()
            .filter(|&(b, _)| b != agent)
            .map(|(_, p)| p.end_time())
            .max()
            .unwrap_or(0);
        let mut occupant = vec![0u16; (last as usize + 1) * cells];
        for (b, p) in paths.iter().enumerate() {
            if b == agent {
                continue;
            }
            for t in 0..=last {
                if let Some(&c) = p.state_at(t) {
                    occupant[t as usize * cells + self.instance.grid.index(c)] = b as u16 + 1;
                }
            }
        }
        OccupancyTable {
            cells,
            last,
            width: self.instance.grid.width as usize,
            occupant,
        }
    }

    fn transition_conflicts(
        &self,
        table: &OccupancyTable,
        from: &Cell,
        to: &Cell,
        time: Time,
    ) -> u32 {
        if table.occupant.is_empty() {
            return 0;
        }
        let at = |c: &Cell, t: Time| table.at(c, t);
        let mut n = u32::from(at(to, time + 1) != 0);
        if from != to {
            let b = at(to, time);
            if b != 0 && at(from, time + 1) == b {
                n += 1;
            }
        }
        n
    }
}
