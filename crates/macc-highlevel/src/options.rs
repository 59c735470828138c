//! The options of a high-level search: which estimate guides it ([`HeuristicKind`]), how it
//! orders its frontier ([`SearchMode`]), its limits ([`Budget`]), and the passes of its
//! portfolio ([`Pass`], [`Focus`]). The defaults are the portfolio's (see `crate::portfolio`).

use std::time::Duration;

/// Which estimate guides the search. Each is one file of `crate::heuristics`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HeuristicKind {
    /// `0`: plain uniform-cost search.
    Zero,
    /// The paper's: `n_g + n_p + N(N+1)` with `N` the number of distinct levels holding an unplaced
    /// goal block whose ADD is not executable now (its access locations are unreachable).
    Paper,
    /// The default: `n_g + n_p + 2·S`, where `S` is a column staircase estimate of the
    /// scaffolding still to build (see [`crate::heuristics::staircase_scaffolds`]); every
    /// scaffold costs an ADD and a REMOVE.
    Staircase,
    /// As `Staircase`, with the climb over robot poses that respects driving axes, turning
    /// squares and carried blocks ([`crate::heuristics::pose_staircase_scaffolds`]): about ten
    /// times dearer per state; the default portfolio runs some of its passes with it.
    PoseStaircase,
}

impl HeuristicKind {
    /// Every heuristic, the default first (the order the command line lists them in).
    pub const ALL: [HeuristicKind; 4] = [
        HeuristicKind::Staircase,
        HeuristicKind::PoseStaircase,
        HeuristicKind::Paper,
        HeuristicKind::Zero,
    ];

    /// The name in reports and on the command line (`zero`, `paper`, `staircase`,
    /// `pose-staircase`).
    pub const fn name(self) -> &'static str {
        match self {
            HeuristicKind::Zero => "zero",
            HeuristicKind::Paper => "paper",
            HeuristicKind::Staircase => "staircase",
            HeuristicKind::PoseStaircase => "pose-staircase",
        }
    }

    /// One line saying what the estimate counts (the command line's help).
    pub const fn description(self) -> &'static str {
        match self {
            HeuristicKind::Zero => "None (uniform-cost search).",
            HeuristicKind::Paper => {
                "The paper's: goal blocks and scaffolds left plus N(N+1) for N levels out of reach."
            }
            HeuristicKind::Staircase => {
                "Goal blocks and scaffolds left plus twice a column staircase estimate of the scaffolding."
            }
            HeuristicKind::PoseStaircase => {
                "As staircase, with the climb over robot poses (driving axes, turns, carried blocks)."
            }
        }
    }
}

impl std::fmt::Display for HeuristicKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// How the search orders its frontier.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SearchMode {
    /// `f = g + h`.
    AStar,
    /// `f = g + w·h` (bounded-suboptimal for an admissible `h`).
    Weighted(f64),
    /// `f = h`.
    Greedy,
}

/// Limits of one search. Every search ends with an explicit [`crate::Outcome`].
#[derive(Clone, Debug, PartialEq)]
pub struct Budget {
    /// Most states generated.
    pub max_nodes: usize,
    /// Wall-clock limit.
    pub time_limit: Duration,
    /// Limit on the memory the search's own tables take (estimated from their sizes).
    pub max_memory_bytes: usize,
}

impl Default for Budget {
    fn default() -> Self {
        Budget {
            max_nodes: 20_000_000,
            time_limit: Duration::from_secs(60),
            max_memory_bytes: 2 << 30,
        }
    }
}

/// The options of a high-level search.
#[derive(Clone, Debug, PartialEq)]
pub struct SearchOptions {
    /// The estimate of the passes that name none.
    pub heuristic: HeuristicKind,
    /// Which passes run.
    pub strategy: Strategy,
    /// The node, time and memory limits of the whole search (all passes together).
    pub budget: Budget,
    /// How many states' reachability forests to keep for incremental updates.
    pub forest_cache: usize,
    /// Expansions of the improvement pass after a portfolio solution with scaffolding (0: none).
    pub improvement_expansions: usize,
    /// How long after its start the search of a large goal (40 blocks or more) may look for a
    /// sequence shorter than its first one (the block-by-block plan, see `crate::staged`);
    /// `None`: half the time limit. A caller whose later stages need the rest of a shared
    /// budget sets it lower.
    pub large_goal_improvement: Option<Duration>,
}

/// Which passes a search runs (see [`crate::search`]).
#[derive(Clone, Debug, PartialEq)]
pub enum Strategy {
    /// These passes in order until one solves the problem, with the staged plan after the
    /// first round and the improvement step after a solution (the default:
    /// [`crate::default_passes`]).
    Portfolio(Vec<Pass>),
    /// One pass in this mode over every scaffold candidate, its solution only shortened by
    /// dropping the scaffold pairs it does not need.
    SinglePass(SearchMode),
}

/// Where a pass offers scaffold ADDs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Focus {
    /// On the staircases the estimate counts, and next to them.
    Staircase,
    /// In the cones below the unplaced goal blocks.
    UnplacedCones,
    /// Anywhere in the cone below the goal ([`crate::Problem::scaffold_cells`]).
    Everywhere,
    /// On the neediest block's climb of the pose estimate ([`HeuristicKind::PoseStaircase`]),
    /// and next to it.
    PoseStaircase,
}

/// One pass of the portfolio [`crate::search`] runs.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Pass {
    /// Where the pass offers scaffold ADDs.
    pub focus: Focus,
    /// The estimate this pass uses; `None` takes [`SearchOptions::heuristic`].
    pub heuristic: Option<HeuristicKind>,
    /// How the pass orders its frontier.
    pub mode: SearchMode,
    /// Expansions this pass may make (a count, not a time, so results do not depend on the
    /// machine's speed or load).
    pub max_expansions: usize,
}
