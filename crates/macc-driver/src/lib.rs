//! # macc-driver — the cuboid-MACC pipeline and the batch machinery
//!
//! The library behind `macc solve` and `macc batch`: it runs the stages of the planner in order
//! and reports what happened in the object of RULES.md §7.
//!
//! **What it takes.** A loaded [`Scenario`](macc_world::Scenario) and [`SolveOptions`]: the fleet
//! ([`Robots`]: one robot, a limited fleet or `auto`), one total time budget, a memory budget for
//! the high level, and which high level to run ([`HighLevel`]: the A* of `macc-highlevel` with a
//! heuristic and a mode, or the tree-based planner of `macc-tree` for heightmap goals), and
//! optionally more A* heuristics whose plans compete with the first one's
//! ([`SolveOptions::also_heuristics`]: the best validated plan is reported, with every
//! [`Candidate`]), a refinement budget ([`SolveOptions::refine`]: hill climbs over same-length
//! variations of the sequence, by makespan first and by sum of costs first in turns, each
//! screened by the low level's quick plan and judged by its validated full plan;
//! [`Refinement`]), the interface's climb budget ([`SolveOptions::climb`]: with a fleet, a hill
//! climb over the same moves judged by the action dependency graph alone, [`interface_graph`])
//! and the low level's thoroughness ([`SolveOptions::low_level_effort`]).
//!
//! **What it returns.** [`solve`] gives a [`SolveReport`]: status (`solved`, `infeasible`,
//! `timeout`, `out_of_memory`, `error`), the failing stage, the reason, the figures of RULES.md
//! §7 (robots used, abstract actions, scaffold blocks, sum of costs, makespan, the
//! [`soc_lower_bound`], the ADG's rounds and critical path), the time of every stage, and the
//! plan itself (kept in memory for `--plan-out`, not serialised).
//!
//! **What it guarantees.**
//! - A report says `solved` only when [`macc_world::validate()`] accepted the emitted plan from the
//!   empty world to the goal; `valid` is that verdict, and the sum of costs, makespan and robots
//!   used are the validator's figures.
//! - A panic inside a stage is caught and reported as status `error` at that stage.
//! - Every stage runs inside a `tracing` span (`solve` → `high_level`, `interface`, `low_level`,
//!   `validation`) and the JSON times are the durations measured around those spans.
//! - Results do not depend on the number of threads: [`batch`] solves every structure on its
//!   own, with the same options.
//!
//! Besides [`solve`]: [`budget`] (how the time limit is split between the stages), [`batch`] (many structures in parallel, JSON lines, CSV, resume, shards,
//! the Table 1 summary), [`generate`] (random test structures like the paper's),
//! [`timeline`] (a validated plan replayed into a `macc_view::Timeline`), [`tree`] (a
//! tree-based plan turned into abstract block actions).

#![warn(missing_docs)]

pub mod batch;
pub mod bound;
pub mod budget;
mod cube;
mod fleet;
pub mod generate;
mod lowlevel;
mod pipeline;
mod refine;
pub mod region;
mod report;
pub mod runs;
pub mod timeline;
pub mod tree;

pub use bound::soc_lower_bound;
pub use pipeline::{
    HighLevel, HighLevelResult, LowLevelEffort, Robots, SolveOptions, abstract_plan, action_graph,
    interface_graph, solve,
};
pub use report::{Candidate, Refinement, RefinementStop, SolveReport, Stage, StageTimes, Status};
