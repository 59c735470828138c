//! The options of [`crate::plan`]: the fleet, the search limits, how a round's agents are
//! searched jointly, and the post-optimisation (off, or what it does).

use macc_cbs::Suboptimality;
use std::num::NonZeroUsize;
use std::time::Duration;

/// How many robots the low level may use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Fleet {
    /// Every task may have its own fresh robot (robots that are back at the depot are reused
    /// when that is no worse), as the published planner does (`--robots auto`).
    #[default]
    Auto,
    /// At most this many robots (`--robots N`).
    Limited(NonZeroUsize),
}

/// Options of [`crate::plan`].
#[derive(Clone, Debug, PartialEq)]
pub struct LowLevelOptions {
    /// How many robots may be used.
    pub fleet: Fleet,
    /// The limits of the searches (and of the whole low level's time).
    pub limits: LowLevelLimits,
    /// How the agents of a round are searched together before they are planned one at a time.
    pub round_search: RoundSearch,
    /// What is done to the first plans (see the crate documentation); `None`: the
    /// round-by-round plan is returned as it is.
    pub post: Option<PostOptimisation>,
}

/// The limits of the searches that make the first plans.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LowLevelLimits {
    /// Wall-clock limit for the whole low level.
    pub time: Duration,
    /// Constraint-tree nodes of a round's optimal CBS before the bounded tier
    /// ([`RoundSearch::bounded`]) or prioritized planning takes over.
    pub cbs_nodes_per_round: usize,
    /// Expansions of one single-agent search before it gives up.
    pub expansions_per_search: usize,
    /// Expansions of one single-agent search inside a round's CBS, per cell of the world,
    /// before the round gives up on CBS and is planned agent by agent (at most
    /// [`LowLevelLimits::expansions_per_search`]). A search that needs many more than its
    /// neighbours is mostly one under constraints that leave no good path, in a CBS that then
    /// runs out of nodes anyway.
    pub round_expansions_per_cell: usize,
    /// Bytes of its own data (constraint tree, paths, MDDs) one CBS search of a round may hold
    /// before it gives up.
    pub cbs_memory_bytes: u64,
}

/// How the agents of a (sub-)round are planned together: optimal CBS with the reasoning that
/// is sound in the construction domain, then, if that hits a limit, bounded-suboptimal CBS,
/// and only then prioritized planning.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoundSearch {
    /// The reasoning of the optimal CBS.
    pub reasoning: RoundReasoning,
    /// The tier between optimal CBS and prioritized planning.
    pub bounded: BoundedTier,
}

/// The reasoning of a round's optimal CBS (bypassing is always on).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RoundReasoning {
    /// Plain CBS: the first conflict is split, no high-level heuristic.
    Plain,
    /// Conflicts classified with MDDs (cardinal first) and the CG heuristic (the minimum vertex
    /// cover of the cardinal conflicts). Both are sound with a mutating world: they only need
    /// each agent's cost to depend on its own constraints, and every split to admit every valid
    /// joint plan (see the crate documentation).
    Classified,
}

/// The bounded-suboptimal tier of a round, tried when its optimal CBS hits a limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BoundedTier {
    /// Straight to prioritized planning.
    Off,
    /// EECBS with the factor `suboptimality`: the round's sum of weighted path costs is at
    /// most that times its proven lower bound.
    Eecbs {
        /// The factor `w ≥ 1`.
        suboptimality: Suboptimality,
        /// Constraint-tree nodes before it gives up (its single-agent searches have the same
        /// expansion cap as the optimal tier's).
        max_nodes: usize,
    },
}

impl Default for RoundSearch {
    fn default() -> Self {
        RoundSearch {
            reasoning: RoundReasoning::Classified,
            bounded: BoundedTier::Eecbs {
                suboptimality: Suboptimality::new(1.1).expect("1.1 >= 1"),
                max_nodes: 32,
            },
        }
    }
}

impl RoundSearch {
    /// Plain optimal CBS (no classification, no heuristic), then prioritized planning.
    pub fn plain() -> Self {
        RoundSearch {
            reasoning: RoundReasoning::Plain,
            bounded: BoundedTier::Off,
        }
    }
}

/// The post-optimisation: which of the three first plans get it, how many rounds of it, the
/// trip boosts after them, and the last steps on the plan to be returned.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PostOptimisation {
    /// How many of the three plans (the best first) are post-optimised; the best result is
    /// returned. At most two are (one per thread): a larger number means two.
    pub plans: NonZeroUsize,
    /// When the best plan before the post-optimisation has at least this makespan, the best
    /// two get it (as [`PostOptimisation::plans`] = 2): long plans are the slow structures
    /// anyway (mostly in the high level), so the median time hardly changes.
    pub two_plans_from_makespan: usize,
    /// Rounds of trip re-planning (stopping after a round that gains nothing).
    pub rounds: NonZeroUsize,
    /// After the rounds: trip boosts, and if one helped, one more round. `None`: no boosts.
    pub boosts: Option<TripBoosts>,
    /// On the plan to be returned: groups of trips and merges with moved block actions.
    pub last_steps: LastSteps,
}

/// From which makespan (after the post-optimisation rounds) a plan gets each kind of trip
/// boost (a trip re-planned as if the trips in its way were not there, then those around it);
/// 0: every plan.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TripBoosts {
    /// Boosts of every trip, for an earlier block action (earliest first). They cost about
    /// ten times as much time per improvement as the last trips' boosts, so by default they
    /// run only on long plans.
    pub early_from_makespan: usize,
    /// Boosts of the trips that end last, for a lower (makespan, sum of costs).
    pub late_from_makespan: usize,
}

/// The last steps, on the plan to be returned only, sharing one budget.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LastSteps {
    /// At most this many groups of trips re-planned together (a trip that others keep from
    /// being short, and the trips of up to two robots near it). 0: none.
    pub trip_groups: usize,
    /// Trip merges whose block actions may move (a robot that has placed a block walks on to
    /// pick one up, or carries the block it picked up on to where one of that length is
    /// placed), each within the steps in which no other block action touches its cells or
    /// those above or below, then one plain pass of trip re-planning; kept only if the plan
    /// validates with a lower (makespan, sum of costs). The post-optimisation's own merges
    /// keep every block action at its step: done there, the moved merges gave lower sums of
    /// costs but higher makespans (the plain passes and boosts after them found less).
    pub moved_merges: MovedMerges,
}

/// Whether the last steps end with trip merges whose block actions may move
/// ([`LastSteps::moved_merges`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MovedMerges {
    /// The last steps end after the groups of trips.
    Off,
    /// Merges with moved block actions, then one plain pass, end the last steps.
    On,
}

impl Default for LowLevelLimits {
    fn default() -> Self {
        LowLevelLimits {
            time: Duration::from_secs(30),
            cbs_nodes_per_round: 8,
            expansions_per_search: 200_000,
            round_expansions_per_cell: 10,
            cbs_memory_bytes: 256 << 20,
        }
    }
}

impl Default for PostOptimisation {
    fn default() -> Self {
        PostOptimisation {
            plans: NonZeroUsize::MIN,
            two_plans_from_makespan: 50,
            rounds: NonZeroUsize::MIN,
            boosts: Some(TripBoosts {
                early_from_makespan: 50,
                late_from_makespan: 0,
            }),
            last_steps: LastSteps {
                trip_groups: 20,
                moved_merges: MovedMerges::On,
            },
        }
    }
}

impl PostOptimisation {
    /// The post-optimisation at its most thorough (`macc solve --thorough`): trip boosts of both
    /// kinds on every plan, up to five rounds, the best two plans post-optimised, up to 200
    /// groups of trips.
    pub fn thorough() -> Self {
        PostOptimisation {
            plans: NonZeroUsize::new(2).expect("2 > 0"),
            rounds: NonZeroUsize::new(5).expect("5 > 0"),
            boosts: Some(TripBoosts {
                early_from_makespan: 0,
                late_from_makespan: 0,
            }),
            last_steps: LastSteps {
                trip_groups: 200,
                moved_merges: MovedMerges::On,
            },
            ..PostOptimisation::default()
        }
    }
}

impl Default for LowLevelOptions {
    fn default() -> Self {
        LowLevelOptions {
            fleet: Fleet::Auto,
            limits: LowLevelLimits::default(),
            round_search: RoundSearch::default(),
            post: Some(PostOptimisation::default()),
        }
    }
}

impl LowLevelOptions {
    /// The defaults with [`PostOptimisation::thorough`].
    pub fn thorough() -> Self {
        LowLevelOptions {
            post: Some(PostOptimisation::thorough()),
            ..LowLevelOptions::default()
        }
    }
}
