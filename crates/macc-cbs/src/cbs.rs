//! The plain CBS entry point [`cbs`] with its configuration ([`CbsConfig`], [`Limits`]) and
//! outcome types, and the objective, solution and statistics shared with
//! [`search`](crate::search). `cbs` runs the search engine without a high-level heuristic,
//! without a memory budget and optimally.

use std::time::Duration;

use crate::domain::{Cost, Domain, Path, Time};
use crate::search::config::{
    Bound, Bypass, ConflictSelection, Exhausted, HighLevelHeuristic, SearchConfig, SearchLimits,
    SearchOutcome, SymmetryReasoning,
};

/// What CBS minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Objective {
    /// The sum over agents of their path costs.
    #[default]
    SumOfCosts,
    /// The makespan (latest arrival time) first, then the sum of costs.
    MakespanThenSumOfCosts,
}

/// Which limit stopped a search.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Limit {
    /// [`Limits::max_nodes`] high-level nodes were generated.
    HighLevelNodes,
    /// [`Limits::time`] elapsed.
    Time,
    /// One low-level search hit [`Limits::low_level_expansions`].
    LowLevelExpansions,
}

/// Resource limits; `None` means unlimited.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Limits {
    /// The maximum number of high-level (constraint tree) nodes generated.
    pub max_nodes: Option<u64>,
    /// The maximum wall-clock time.
    pub time: Option<Duration>,
    /// The maximum number of expansions of any single low-level search.
    pub low_level_expansions: Option<u64>,
}

/// How CBS runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CbsConfig {
    /// What to minimise.
    pub objective: Objective,
    /// Resource limits.
    pub limits: Limits,
    /// Bypassing (Boyarski et al. 2015): when a child has the cost of its parent and fewer
    /// conflicts, adopt its path in the parent instead of branching.
    pub bypass: bool,
    /// Resolve cardinal conflicts first, then semi-cardinal ones (classified with MDDs; only under
    /// [`Objective::SumOfCosts`]).
    pub prioritize_conflicts: bool,
}

impl Default for CbsConfig {
    fn default() -> Self {
        CbsConfig {
            objective: Objective::SumOfCosts,
            limits: Limits::default(),
            bypass: true,
            prioritize_conflicts: true,
        }
    }
}

/// Counters of one CBS run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct Stats {
    /// High-level nodes generated (the root included).
    pub high_level_generated: u64,
    /// High-level nodes expanded (taken from the open list).
    pub high_level_expanded: u64,
    /// Low-level searches run.
    pub low_level_calls: u64,
    /// Low-level nodes expanded, over all searches.
    pub low_level_expansions: u64,
    /// Children adopted by bypassing.
    pub bypasses: u64,
    /// Conflicts the domain replaced by a symmetry conflict (rectangle, corridor) when the
    /// engine considered splitting them.
    pub symmetry_conflicts: u64,
    /// The peak of the bytes held by the search's own data (constraint tree, paths, MDDs,
    /// caches), as accounted by the engine.
    pub peak_memory_bytes: u64,
    /// Wall-clock time of the run.
    pub elapsed: Duration,
}

/// A conflict-free joint plan.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct Solution<S> {
    /// `paths[a]` is agent `a`'s plan.
    pub paths: Vec<Path<S>>,
    /// The sum of the path costs.
    pub sum_of_costs: Cost,
    /// The latest arrival time.
    pub makespan: Time,
}

/// How a CBS run ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Outcome<S> {
    /// An optimal conflict-free joint plan for the objective.
    Solved(Solution<S>),
    /// No conflict-free joint plan exists (within the domain's horizons).
    Infeasible,
    /// A limit stopped the search before it could decide.
    LimitReached {
        /// The limit that was hit.
        which: Limit,
    },
}

/// The outcome of a CBS run and its statistics.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CbsResult<S> {
    /// How the run ended.
    pub outcome: Outcome<S>,
    /// What it cost.
    pub stats: Stats,
}

impl From<&CbsConfig> for SearchConfig {
    fn from(c: &CbsConfig) -> Self {
        SearchConfig {
            objective: c.objective,
            bound: Bound::Optimal,
            limits: SearchLimits {
                max_nodes: c.limits.max_nodes,
                time: c.limits.time,
                memory_bytes: None,
                low_level_expansions: c.limits.low_level_expansions,
            },
            bypass: if c.bypass { Bypass::On } else { Bypass::Off },
            conflict_selection: if c.prioritize_conflicts {
                ConflictSelection::CardinalFirst
            } else {
                ConflictSelection::First
            },
            heuristic: HighLevelHeuristic::Zero,
            symmetry: SymmetryReasoning::OFF,
        }
    }
}

/// Runs plain Conflict-Based Search on `domain` (bypassing and cardinal-conflict selection per
/// `config`, no high-level heuristic, no memory budget).
///
/// Returns [`Outcome::Solved`] with a joint plan that is conflict-free (per
/// [`Domain::conflicts`]) and optimal for `config.objective` under the domain's contract,
/// [`Outcome::Infeasible`] if some agent has no path at the root or the constraint tree is
/// exhausted, or [`Outcome::LimitReached`] naming the limit that stopped it. The result is
/// deterministic: it depends only on the domain's answers, never on hash or timing order (except
/// for which limit, if any, is hit). [`search`](crate::search) is the full engine.
pub fn cbs<D: Domain>(domain: &D, config: &CbsConfig) -> CbsResult<D::State> {
    let result = crate::search::search(domain, &SearchConfig::from(config));
    let outcome = match result.outcome {
        SearchOutcome::Solved(s) => Outcome::Solved(s),
        SearchOutcome::Infeasible => Outcome::Infeasible,
        SearchOutcome::LimitReached { which } => Outcome::LimitReached {
            which: match which {
                Exhausted::HighLevelNodes => Limit::HighLevelNodes,
                Exhausted::Time => Limit::Time,
                Exhausted::LowLevelExpansions => Limit::LowLevelExpansions,
                // `CbsConfig` sets no memory budget, so the engine never reports it; the
                // nearest limit of this interface is the node count.
                Exhausted::Memory => Limit::HighLevelNodes,
            },
        },
    };
    CbsResult {
        outcome,
        stats: result.stats,
    }
}
