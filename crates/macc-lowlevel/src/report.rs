//! What [`crate::plan`] returns: the validated plan with its reports and counters, or why
//! there is none.

use macc_cbs::Exhausted;
use macc_world::{Plan, Violation};
use serde::{Deserialize, Serialize, Serializer};
use std::fmt;
use std::time::Duration;

/// Why the low level returned no plan.
#[derive(Clone, Debug, thiserror::Error)]
pub enum LowLevelError {
    /// The action graph was built from another start world.
    #[error("the start world differs from the world the action graph was built from")]
    StartWorldMismatch,
    /// The time limit passed before a plan was complete.
    #[error(
        "the low level's time limit ({:.3} s) passed before {unfinished} was complete",
        limit.as_secs_f64()
    )]
    OutOfTime {
        /// The low level's time limit ([`crate::LowLevelLimits::time`]).
        limit: Duration,
        /// The plan that was not complete.
        unfinished: Unfinished,
    },
    /// The first plan failed the validator, and so did its sequential re-plan (a bug).
    #[error(
        "internal error: the planned multi-robot plan is invalid ({first}) and so is the \
         sequential one ({sequential})"
    )]
    InvalidPlans {
        /// The first plan's violation.
        first: Box<Violation>,
        /// The sequential re-plan's violation.
        sequential: Box<Violation>,
    },
}

/// The plan that was not complete at the time limit ([`LowLevelError::OutOfTime`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unfinished {
    /// The round-by-round plan.
    FirstPlan,
    /// The sequential re-plan of a first plan that failed the validator.
    SequentialReplan,
}

impl fmt::Display for Unfinished {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Unfinished::FirstPlan => "the first plan",
            Unfinished::SequentialReplan => "the sequential re-plan of an invalid plan",
        })
    }
}

/// A validated multi-robot plan and how it was found.
#[derive(Clone, Debug)]
pub struct LowLevelPlan {
    /// The primitive plan, validated.
    pub plan: Plan,
    /// How the plan was first built (the post-optimisation may since have changed robots'
    /// paths, steps and, after trip merges, which robot does a task).
    pub rounds: Vec<RoundReport>,
    /// Robots that enter the world at least once.
    pub robots_used: usize,
    /// Steps until the last robot is back at the depot.
    pub makespan: usize,
    /// Non-wait actions over all robots.
    pub sum_of_costs: u64,
    /// Counters of the run.
    pub stats: LowLevelStats,
}

impl LowLevelPlan {
    /// The objective: (makespan, sum of costs).
    pub fn key(&self) -> PlanKey {
        PlanKey {
            makespan: self.makespan,
            sum_of_costs: self.sum_of_costs,
        }
    }
}

/// A plan's objective, compared lexicographically: makespan first, then sum of costs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
pub struct PlanKey {
    /// Steps until the last robot is back at the depot.
    pub makespan: usize,
    /// Non-wait actions over all robots.
    pub sum_of_costs: u64,
}

impl PlanKey {
    /// The key of `plan`.
    pub fn of(plan: &Plan) -> Self {
        PlanKey {
            makespan: plan.makespan(),
            sum_of_costs: plan.sum_of_costs(),
        }
    }
}

/// How a (sub-)round was solved.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RoundMethod {
    /// Optimal CBS over the round's agents (optimal for the agents' weighted costs within the
    /// domain).
    OptimalCbs,
    /// Bounded-suboptimal CBS (EECBS) over the round's agents, after optimal CBS hit a limit:
    /// the round's weighted cost is at most [`RoundReport::suboptimality`] times
    /// [`RoundReport::lower_bound`].
    BoundedCbs,
    /// CBS hit its limits (or was not run); agents planned one at a time.
    Prioritized,
    /// Some agent ran its ADG trip after everything before it had finished.
    Sequential,
}

/// One (sub-)round: which tasks, which robots, when, and how it was solved.
#[derive(Clone, Debug, Serialize)]
pub struct RoundReport {
    /// Task (ADG node) indices.
    pub tasks: Vec<usize>,
    /// The robot (plan index) of each task.
    pub robots: Vec<usize>,
    /// The earliest step at which a robot of the round leaves the depot.
    pub start_time: u64,
    /// The time by which every robot of the round is back at the depot.
    pub end_time: u64,
    /// CBS constraint-tree nodes generated (both CBS tiers).
    pub cbs_nodes: usize,
    /// Wall-clock seconds spent on the round (allocation and search).
    pub seconds: f64,
    /// How the round was planned.
    pub method: RoundMethod,
    /// The factor `w` of [`RoundMethod::BoundedCbs`] (`None` for the other methods).
    pub suboptimality: Option<f64>,
    /// The sum of the round agents' weighted path costs (the domain's objective, not the
    /// plan's sum of costs) when a CBS tier solved the round.
    pub cost: Option<u64>,
    /// The largest lower bound on the round's optimal weighted cost that its CBS searches
    /// proved (equal to [`RoundReport::cost`] under [`RoundMethod::OptimalCbs`]); `None` when
    /// no CBS ran.
    pub lower_bound: Option<u64>,
    /// Why CBS did not solve the round, if it did not.
    pub fallback_reason: Option<CbsFallback>,
}

/// Why a round was not solved by CBS ([`RoundReport::fallback_reason`]); serialised as its
/// text.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CbsFallback {
    /// The whole graph is re-planned sequentially (the first plan failed the validator).
    SequentialReplan,
    /// CBS proved that the round has no joint plan in the domain.
    NoJointPlan,
    /// CBS hit one of its limits (the last tier tried).
    Limit(Exhausted),
    /// The search share of the time limit had passed before the round.
    TimeLimit,
}

impl fmt::Display for CbsFallback {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CbsFallback::SequentialReplan => {
                f.write_str("sequential re-plan after an invalid plan")
            }
            CbsFallback::NoJointPlan => f.write_str("CBS found no joint plan"),
            CbsFallback::Limit(limit) => write!(f, "CBS limit: {}", limit_name(*limit)),
            CbsFallback::TimeLimit => f.write_str("time limit reached"),
        }
    }
}

impl Serialize for CbsFallback {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(self)
    }
}

fn limit_name(l: Exhausted) -> &'static str {
    match l {
        Exhausted::HighLevelNodes => "constraint-tree nodes",
        Exhausted::Time => "time",
        Exhausted::Memory => "memory",
        Exhausted::LowLevelExpansions => "single-agent expansions",
    }
}

/// The alternative plans [`crate::plan`] also makes (each followed by the post-optimisation);
/// the one with the lowest (makespan, sum of costs) is returned.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Alternative {
    /// Task by task (prioritized), the longest chain of dependent tasks first.
    CriticalOrder,
    /// Task by task, the longest estimated time from the task's block action to the end first.
    TimedOrder,
    /// Round by round with plain optimal CBS, then prioritized planning
    /// ([`crate::RoundSearch::plain`]).
    PlainRoundByRound,
}

/// Which of the three first plans a returned plan was made from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum KeptPlan {
    /// The round-by-round plan (CBS per round).
    RoundByRound,
    /// The task-by-task plan of [`Alternative::CriticalOrder`].
    CriticalOrder,
    /// The task-by-task plan of [`Alternative::TimedOrder`].
    TimedOrder,
    /// The round-by-round plan of [`Alternative::PlainRoundByRound`].
    PlainRoundByRound,
}

/// How the (sub-)rounds of a returned plan were solved ([`LowLevelPlan::round_methods`]): the
/// plan it was made from, one entry per (sub-)round of that plan (a task-by-task plan has one
/// per task), and the count of each method over them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RoundMethods {
    /// The first plan the returned plan was made from.
    pub kept_plan: KeptPlan,
    /// (Sub-)rounds solved by optimal CBS ...
    pub optimal_cbs: usize,
    /// ... by bounded-suboptimal CBS ...
    pub bounded_cbs: usize,
    /// ... planned one agent at a time ...
    pub prioritized: usize,
    /// ... with some agent sequentialised.
    pub sequential: usize,
    /// Each (sub-)round in the order it was planned.
    pub per_round: Vec<RoundMethodEntry>,
}

/// One (sub-)round in [`RoundMethods`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RoundMethodEntry {
    /// Its number of tasks.
    pub tasks: usize,
    /// How it was solved.
    pub method: RoundMethod,
    /// See [`RoundReport::suboptimality`].
    pub suboptimality: Option<f64>,
    /// See [`RoundReport::cost`].
    pub cost: Option<u64>,
    /// See [`RoundReport::lower_bound`].
    pub lower_bound: Option<u64>,
}

impl LowLevelPlan {
    /// How the rounds of the plan were solved, and which first plan it was made from.
    pub fn round_methods(&self) -> RoundMethods {
        let count = |m: RoundMethod| self.rounds.iter().filter(|r| r.method == m).count();
        RoundMethods {
            kept_plan: match self.stats.alternative {
                None => KeptPlan::RoundByRound,
                Some(Alternative::CriticalOrder) => KeptPlan::CriticalOrder,
                Some(Alternative::TimedOrder) => KeptPlan::TimedOrder,
                Some(Alternative::PlainRoundByRound) => KeptPlan::PlainRoundByRound,
            },
            optimal_cbs: count(RoundMethod::OptimalCbs),
            bounded_cbs: count(RoundMethod::BoundedCbs),
            prioritized: count(RoundMethod::Prioritized),
            sequential: count(RoundMethod::Sequential),
            per_round: self
                .rounds
                .iter()
                .map(|r| RoundMethodEntry {
                    tasks: r.tasks.len(),
                    method: r.method,
                    suboptimality: r.suboptimality,
                    cost: r.cost,
                    lower_bound: r.lower_bound,
                })
                .collect(),
        }
    }
}

/// Counters of the whole low level.
#[derive(Clone, Debug, Default, Serialize)]
pub struct LowLevelStats {
    /// CBS constraint-tree nodes generated over all rounds.
    pub cbs_nodes: u64,
    /// Single-agent search expansions of the first plan's searches.
    pub low_level_expansions: u64,
    /// Seconds spent allocating tasks to robots.
    pub allocation_seconds: f64,
    /// Seconds spent in the rounds' searches (CBS, prioritized planning).
    pub cbs_seconds: f64,
    /// (Sub-)rounds solved by a CBS tier (optimal or bounded) ...
    pub rounds_cbs: usize,
    /// ... of them by the bounded tier ([`RoundMethod::BoundedCbs`]) ...
    pub rounds_bounded_cbs: usize,
    /// ... and those planned one agent at a time ...
    pub rounds_prioritized: usize,
    /// ... and with some agent sequentialised.
    pub rounds_sequential: usize,
    /// Conflicts CBS asked the branches of (to split on them, or to classify them with MDDs
    /// before it chose one), by kind.
    pub conflicts: ConflictCounts,
    /// Per (sub-)round: CBS nodes, low-level expansions, allocation and search seconds.
    pub per_round: Vec<RoundStats>,
    /// What the post-optimisation did.
    pub post: PostOptimisationStats,
    /// Which alternative plan was returned, if not the first (round by round with the round
    /// search's tiers).
    pub alternative: Option<Alternative>,
    /// The time limit cut a search short: some tasks were sequentialised, an alternative plan
    /// was not made, or the post-optimisation stopped early.
    pub time_limit_reached: bool,
    /// Set when the first plan failed the validator and the whole graph was re-planned
    /// sequentially (the safety net); holds the violation. Should never happen.
    pub invalid_first_plan: Option<Violation>,
}

/// Counters of the post-optimisation.
#[derive(Clone, Debug, Default, Serialize)]
pub struct PostOptimisationStats {
    /// Trips re-planned ...
    pub trips_replanned: u64,
    /// ... changes kept ...
    pub changes: u64,
    /// ... and the searches' expansions.
    pub expansions: u64,
    /// The (makespan, sum of costs) before it, if it changed the plan.
    pub before: Option<PlanKey>,
    /// The last step but one, groups of trips re-planned together: groups looked at ...
    pub trip_groups: u64,
    /// ... orders of them re-planned ...
    pub trip_group_orders: u64,
    /// ... groups kept ...
    pub trip_groups_kept: u64,
    /// ... and its seconds.
    pub trip_group_seconds: f64,
    /// The last step ([`crate::LastSteps::moved_merges`]): trip merges kept ...
    pub moved_merges: u64,
    /// ... and its seconds.
    pub moved_merge_seconds: f64,
}

/// Conflicts CBS asked the branches of (split on or classified), by kind (paper Defs. 21–23,
/// then robot-robot).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct ConflictCounts {
    /// A block action against the world (Def. 21).
    pub action_world: u64,
    /// A robot's cells against the world (Def. 22).
    pub robot_world: u64,
    /// A turn's swept square against the world (Def. 23).
    pub edge_world: u64,
    /// Two robots' occupied cells.
    pub vertex: u64,
    /// Two robots' swept cells.
    pub edge: u64,
}

impl ConflictCounts {
    pub(crate) fn add(&mut self, s: [u64; 5]) {
        self.action_world += s[0];
        self.robot_world += s[1];
        self.edge_world += s[2];
        self.vertex += s[3];
        self.edge += s[4];
    }
}

/// Counters of one (sub-)round.
#[derive(Clone, Debug, Default, Serialize)]
pub struct RoundStats {
    /// CBS constraint-tree nodes generated (both tiers).
    pub cbs_nodes: u64,
    /// Single-agent search expansions.
    pub low_level_expansions: u64,
    /// Seconds of the allocation.
    pub allocation_seconds: f64,
    /// Seconds of the searches.
    pub cbs_seconds: f64,
}
