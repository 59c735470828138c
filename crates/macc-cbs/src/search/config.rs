//! The typed configuration of a search and the description of how it ended.

use std::time::Duration;

use crate::domain::Cost;
use crate::{Objective, Solution, Stats};

/// The factor `w ≥ 1` of a bounded-suboptimal search: the sum of costs returned is at most
/// `w` times the proven lower bound.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd, serde::Serialize)]
pub struct Suboptimality(f64);

impl Suboptimality {
    /// `w = 1`: optimal.
    pub const OPTIMAL: Suboptimality = Suboptimality(1.0);

    /// The factor `w`; `None` unless `w` is finite and at least 1.
    pub fn new(w: f64) -> Option<Self> {
        (w.is_finite() && w >= 1.0).then_some(Suboptimality(w))
    }

    /// The factor `w`.
    pub fn factor(self) -> f64 {
        self.0
    }

    /// The largest integer cost within `w × lower_bound`.
    pub fn bound(self, lower_bound: Cost) -> Cost {
        ((lower_bound as f64) * self.0 + 1e-9).floor() as Cost
    }
}

impl Default for Suboptimality {
    fn default() -> Self {
        Suboptimality::OPTIMAL
    }
}

/// Whether a child of the same cost and fewer conflicts replaces its parent's paths instead of
/// branching (bypassing, Boyarski et al. 2015).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Bypass {
    /// Always branch.
    Off,
    /// Bypass when possible.
    #[default]
    On,
}

/// Which conflict of a node is split.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ConflictSelection {
    /// The first conflict in the domain's order.
    First,
    /// The best conflict by class (cardinal, then semi-cardinal, then non-cardinal, classified
    /// with MDDs), then by the domain's [`conflict_rank`](crate::Domain::conflict_rank), then
    /// the first (optimal search under the sum of costs only).
    #[default]
    CardinalFirst,
}

/// The admissible high-level heuristic `h` of a node (f = g + h); optimal search under the sum
/// of costs only.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum HighLevelHeuristic {
    /// h = 0 (plain CBS).
    Zero,
    /// CG: the minimum vertex cover of the graph of cardinal conflicts (MDDs).
    Cardinal,
    /// DG: the minimum vertex cover of the graph of pairwise dependencies (a pair is dependent
    /// when its two-agent sub-problem costs more than its two paths); needs
    /// [`Domain::pair_conflicts`](crate::Domain::pair_conflicts), else CG.
    Dependency,
    /// WDG: the minimum edge-weighted vertex cover of the dependency graph weighted by the
    /// extra cost of each pair's sub-problem; needs
    /// [`Domain::pair_conflicts`](crate::Domain::pair_conflicts), else CG.
    #[default]
    WeightedDependency,
}

/// Rectangle reasoning: a vertex conflict of two agents crossing an open area on shortest
/// paths is split by barrier constraints (one per agent, on the far border of the rectangle
/// both must traverse), so that one split resolves every symmetric crossing at once.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RectangleReasoning {
    /// Vertex conflicts only.
    Off,
    /// Rectangle conflicts where the domain finds them (the default).
    #[default]
    On,
}

/// Corridor reasoning: a conflict of two agents meeting head-on in a corridor (a chain of cells
/// with no way out but its two ends) is split by range constraints on the corridor's ends (one
/// agent does not reach its exit before the other could have passed), instead of one split per
/// time step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CorridorReasoning {
    /// Vertex and edge conflicts only.
    Off,
    /// Corridor conflicts where the domain finds them (the default).
    #[default]
    On,
}

/// The symmetry reasoning the engine asks the domain for through
/// [`Domain::symmetry_conflict`](crate::Domain::symmetry_conflict).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize)]
pub struct SymmetryReasoning {
    /// Rectangle conflicts.
    pub rectangle: RectangleReasoning,
    /// Corridor conflicts.
    pub corridor: CorridorReasoning,
}

impl SymmetryReasoning {
    /// Neither rectangle nor corridor reasoning.
    pub const OFF: SymmetryReasoning = SymmetryReasoning {
        rectangle: RectangleReasoning::Off,
        corridor: CorridorReasoning::Off,
    };

    /// Whether any reasoning is on.
    pub fn any(self) -> bool {
        self != SymmetryReasoning::OFF
    }
}

/// Optimal or bounded-suboptimal search.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Bound {
    /// The minimal sum of costs (or makespan, then sum of costs).
    #[default]
    Optimal,
    /// ECBS (Barer et al. 2014): focal search at both levels, the high level preferring nodes
    /// with fewer conflicts among those within `w` of the least lower bound.
    Ecbs(Suboptimality),
    /// EECBS (Li, Ruml and Koenig 2021): explicit estimation at the high level, with the cost
    /// still to pay per conflict learnt online; focal search at the low level.
    Eecbs(Suboptimality),
}

impl Bound {
    /// The factor `w` (1 for optimal search).
    pub fn suboptimality(self) -> Suboptimality {
        match self {
            Bound::Optimal => Suboptimality::OPTIMAL,
            Bound::Ecbs(w) | Bound::Eecbs(w) => w,
        }
    }
}

/// Resource limits of a search; `None` means unlimited.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SearchLimits {
    /// The maximum number of high-level (constraint tree) nodes generated.
    pub max_nodes: Option<u64>,
    /// The maximum wall-clock time.
    pub time: Option<Duration>,
    /// The maximum memory of the search's own data (constraint tree, paths, MDDs, caches), in
    /// bytes, as accounted by [`Stats::peak_memory_bytes`].
    pub memory_bytes: Option<u64>,
    /// The maximum number of expansions of any single low-level search.
    pub low_level_expansions: Option<u64>,
}

/// How a search runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchConfig {
    /// What to minimise. The heuristic, conflict classification and bounded search apply to
    /// [`Objective::SumOfCosts`]; under [`Objective::MakespanThenSumOfCosts`] the search is
    /// optimal plain CBS with bypassing.
    pub objective: Objective,
    /// Optimal or bounded-suboptimal.
    pub bound: Bound,
    /// Resource limits.
    pub limits: SearchLimits,
    /// Bypassing.
    pub bypass: Bypass,
    /// Which conflict is split.
    pub conflict_selection: ConflictSelection,
    /// The high-level heuristic.
    pub heuristic: HighLevelHeuristic,
    /// Rectangle and corridor reasoning (sum of costs only).
    pub symmetry: SymmetryReasoning,
}

impl Default for SearchConfig {
    /// Optimal sum of costs with every reasoning on and no limits.
    fn default() -> Self {
        SearchConfig {
            objective: Objective::SumOfCosts,
            bound: Bound::Optimal,
            limits: SearchLimits::default(),
            bypass: Bypass::On,
            conflict_selection: ConflictSelection::CardinalFirst,
            heuristic: HighLevelHeuristic::WeightedDependency,
            symmetry: SymmetryReasoning::default(),
        }
    }
}

/// The budget that stopped a search.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Exhausted {
    /// [`SearchLimits::max_nodes`] high-level nodes were generated.
    HighLevelNodes,
    /// [`SearchLimits::time`] elapsed.
    Time,
    /// The search's data reached [`SearchLimits::memory_bytes`].
    Memory,
    /// One low-level search hit [`SearchLimits::low_level_expansions`].
    LowLevelExpansions,
}

impl From<crate::Limit> for Exhausted {
    fn from(l: crate::Limit) -> Self {
        match l {
            crate::Limit::HighLevelNodes => Exhausted::HighLevelNodes,
            crate::Limit::Time => Exhausted::Time,
            crate::Limit::LowLevelExpansions => Exhausted::LowLevelExpansions,
        }
    }
}

/// How a search ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SearchOutcome<S> {
    /// A conflict-free joint plan: optimal, or within the bound's factor of
    /// [`SearchResult::lower_bound`].
    Solved(Solution<S>),
    /// No conflict-free joint plan exists (within the domain's horizons).
    Infeasible,
    /// A budget stopped the search before it could decide.
    LimitReached {
        /// The budget that ran out.
        which: Exhausted,
    },
}

/// The outcome of a search, its proven lower bound and its statistics.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SearchResult<S> {
    /// How the search ended.
    pub outcome: SearchOutcome<S>,
    /// A proven lower bound on the optimal cost key's first component (the sum of costs, or the
    /// makespan under [`Objective::MakespanThenSumOfCosts`]): equal to the solution's when the
    /// search is optimal and solved; the least lower bound of the open nodes otherwise.
    pub lower_bound: Cost,
    /// What it cost.
    pub stats: Stats,
}
