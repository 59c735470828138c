//! The MAPF entry points and their report.

use std::path::Path;
use std::time::Instant;

use super::{Cell, MapfDomain, MapfError, MapfInstance, load_instance};
use crate::{Bound, Cost, Exhausted, Objective, SearchConfig, SearchOutcome, Stats, Time, search};

/// Joint configuration spaces up to this size are searched exhaustively for feasibility before
/// CBS runs.
const JOINT_FEASIBILITY_LIMIT: u64 = 100_000;

/// How a MAPF run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MapfStatus {
    /// Optimal paths were found.
    Solved,
    /// No conflict-free plan exists.
    Infeasible,
    /// A limit stopped the search; see [`MapfReport::limit`].
    LimitReached,
}

/// The result of a MAPF run, ready to print as JSON.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MapfReport {
    /// How the run ended.
    pub status: MapfStatus,
    /// The budget that stopped the run, if any.
    pub limit: Option<Exhausted>,
    /// The objective minimised.
    pub objective: Objective,
    /// Optimal or bounded-suboptimal (with its factor).
    pub bound: Bound,
    /// The number of agents.
    pub agents: usize,
    /// The sum over agents of their last arrival times (when solved).
    pub sum_of_costs: Option<Cost>,
    /// A proven lower bound on the optimal sum of costs (on the makespan under
    /// [`Objective::MakespanThenSumOfCosts`]): the sum of costs itself when solved optimally;
    /// `sum_of_costs ≤ w × lower_bound` when solved with a bound `w`.
    pub lower_bound: Cost,
    /// The latest arrival time (when solved).
    pub makespan: Option<Time>,
    /// High-level (constraint tree) nodes generated.
    pub high_level_generated: u64,
    /// High-level nodes expanded.
    pub high_level_expanded: u64,
    /// Low-level searches run.
    pub low_level_calls: u64,
    /// Low-level nodes expanded.
    pub low_level_expansions: u64,
    /// Conflicts replaced by a rectangle or corridor conflict when considered for a split.
    pub symmetry_conflicts: u64,
    /// The peak of the bytes held by the search's data (constraint tree, paths, MDDs, caches).
    pub peak_memory_bytes: u64,
    /// Wall-clock time of the whole run (feasibility check and CBS), in milliseconds.
    pub time_ms: f64,
    /// `paths[a][t]` is agent `a`'s cell at time `t`, up to its last arrival (empty unless solved).
    pub paths: Vec<Vec<Cell>>,
}

/// Solves a MAPF instance with CBS under `config` (optimally, or within its bound).
///
/// A cheap feasibility check runs first (shared goals, unreachable goals, and exhaustive
/// joint-configuration reachability for tiny instances); an instance it proves infeasible is
/// reported [`MapfStatus::Infeasible`] without running CBS. The time limit of `config` covers
/// the whole run, set-up and check included.
pub fn solve_mapf(instance: &MapfInstance, config: impl Into<SearchConfig>) -> MapfReport {
    let config: SearchConfig = config.into();
    let started = Instant::now();
    let domain = MapfDomain::new(instance.clone());
    let mut report = MapfReport {
        status: MapfStatus::Infeasible,
        limit: None,
        objective: config.objective,
        bound: config.bound,
        agents: instance.num_agents(),
        sum_of_costs: None,
        lower_bound: 0,
        makespan: None,
        high_level_generated: 0,
        high_level_expanded: 0,
        low_level_calls: 0,
        low_level_expansions: 0,
        symmetry_conflicts: 0,
        peak_memory_bytes: 0,
        time_ms: 0.0,
        paths: Vec::new(),
    };
    if !domain.is_infeasible(JOINT_FEASIBILITY_LIMIT) {
        // The time limit covers the whole run: the search gets what the set-up left.
        let mut config = config;
        config.limits.time = config
            .limits
            .time
            .map(|t| t.saturating_sub(started.elapsed()));
        let result = search(&domain, &config);
        let Stats {
            high_level_generated,
            high_level_expanded,
            low_level_calls,
            low_level_expansions,
            symmetry_conflicts,
            peak_memory_bytes,
            ..
        } = result.stats;
        report.symmetry_conflicts = symmetry_conflicts;
        report.peak_memory_bytes = peak_memory_bytes;
        report.lower_bound = result.lower_bound;
        report.high_level_generated = high_level_generated;
        report.high_level_expanded = high_level_expanded;
        report.low_level_calls = low_level_calls;
        report.low_level_expansions = low_level_expansions;
        match result.outcome {
            SearchOutcome::Solved(solution) => {
                report.status = MapfStatus::Solved;
                report.sum_of_costs = Some(solution.sum_of_costs);
                report.makespan = Some(solution.makespan);
                report.paths = solution.paths.into_iter().map(|p| p.states).collect();
            }
            SearchOutcome::Infeasible => report.status = MapfStatus::Infeasible,
            SearchOutcome::LimitReached { which } => {
                report.status = MapfStatus::LimitReached;
                report.limit = Some(which);
            }
        }
    }
    report.time_ms = started.elapsed().as_secs_f64() * 1e3;
    report
}

/// Loads the first `agents` agents of the MovingAI scenario `scen` on the map `map` and solves
/// them under `config`.
///
/// Errors are those of [`load_instance`]: unreadable or malformed files (naming file and line),
/// more agents than the scenario has, starts or goals off the map or on obstacles.
pub fn solve_mapf_files(
    map: &Path,
    scen: &Path,
    agents: usize,
    config: &SearchConfig,
) -> Result<MapfReport, MapfError> {
    let instance = load_instance(map, scen, agents)?;
    Ok(solve_mapf(&instance, *config))
}
