//! # macc-lowlevel — from an action dependency graph to a validated multi-robot plan
//!
//! The low level of the hierarchical cuboid-MACC planner (paper §4.3 under RULES.md).
//!
//! **Takes** the start world (normally empty), the [`ActionGraph`] of the high level's abstract
//! action sequence, and [`LowLevelOptions`]: the fleet ([`Fleet::Auto`]: every task may have its
//! own robot, as the published planner; [`Fleet::Limited`]: at most `N` robots), the search
//! limits ([`LowLevelLimits`]: wall-clock time, CBS nodes, expansions) and the
//! post-optimisation ([`PostOptimisation`], or `None` for the round-by-round plan as it is).
//!
//! **Returns** a [`LowLevelPlan`] — the primitive [`Plan`](macc_world::Plan) (one action list per robot, all
//! starting at the depot at `t = 0`), one [`RoundReport`] per (sub-)round, robots used,
//! makespan, sum of costs and [`LowLevelStats`] — or a [`LowLevelError`]: the graph does not
//! belong to the start world, the time limit came before a plan was complete, or (a bug) no
//! valid plan was made.
//!
//! **Guarantees.**
//! - A returned plan has passed the independent [`macc_world::validate()`] from `start` to the
//!   graph's final world (checked inside [`plan`] before the post-optimisation, and after each
//!   change it keeps; a plan that fails it is never returned).
//! - Every round gets solved: optimal CBS first; if it hits a limit, bounded-suboptimal CBS
//!   ([`BoundedTier`], EECBS with `w = 1.1` by default: the round's weighted cost is at most
//!   `w` times the lower bound it proves); if that hits a limit too, prioritized planning (one
//!   agent at a time against the ones already planned); if one agent still fails, it runs its
//!   ADG trip once everything planned so far is finished ("sequential"), which is valid because
//!   the ADG trip of an action is valid in any world reached by a topological prefix. Each
//!   [`RoundReport`] names the method (with the factor, the weighted cost and the lower bound
//!   of a CBS tier), and [`LowLevelPlan::round_methods`] sums them up for the returned plan.
//! - The time limit holds (up to one validation, and one single-agent search step): from 80 %
//!   of it on no search starts — the first plan's remaining tasks are sequentialised (cheap:
//!   one order, no snapshots, the committed timeline is rebuilt only from the new change on),
//!   no alternative plan is started and an unfinished one is dropped; at the limit itself an
//!   unfinished first plan is abandoned with [`LowLevelError::OutOfTime`]. The
//!   post-optimisation stops early enough for the final validation (it starts no validation
//!   that would end after the limit, estimated by the first one), and returns the best valid
//!   plan so far. [`LowLevelStats::time_limit_reached`] says when the limit cut anything short.
//! - Deterministic: the same input gives the same plan (fixed tie-breaking, no hash order),
//!   with one thread or two.
//!
//! ## Design
//!
//! Rounds are the ADG's source layers. For each round, tasks get robots by
//! [`macc_alloc::min_max_assignment`] on the estimated completion time (robot available time,
//! then the ADG trip to the access location, no earlier than the parents allow, plus the way
//! back). Robots go back to the depot after every task and are available there from their return
//! time. With a limited fleet a round larger than the fleet is split into sub-rounds (earliest
//! estimated tasks first).
//!
//! A round is solved by [`macc_cbs::search`] on a construction domain (`domain/`): states are
//! (depot | pose, action done), the world changes over time by the committed rounds' block
//! actions (a timeline of worlds, `timeline.rs`), the other round agents' actions are pending
//! ("maybe valid" edges, Defs. 16–20), the committed robots' swept cells are Cell-Set
//! constraints (Def. 15), and a block action may not change a cell a committed robot still
//! uses later. Conflicts are, in this order, Action-World, Robot-World, Edge-World
//! (Defs. 21–23), vertex (occupied cells) and edge (swept cells). A world conflict names the
//! victim's item (a cell it occupies or stands on at a time, a cell its turn sweeps, or its
//! block action) and the culprit's block action, done too early or too late: one branch moves
//! the culprit's action to the other side of the threshold step, the other bans the victim's
//! item from that time on (too early) or up to it (too late) — unlike the paper's Defs. 21–23,
//! the pair admits every valid joint plan. Vertex and edge branches ban the conflicting *cell*
//! at that time (so an agent cannot dodge by turning in place). Ties in the single-agent
//! searches prefer fewer conflicts with the other agents' current paths and with the cells of
//! their pending blocks.
//!
//! Each agent's path cost is lexicographic: the step of its block action first (the next
//! rounds' tasks wait for it, not for the robot's return), then its return time (the robot
//! blocks cells and, with a limited fleet, is reused), then a small charge per step on a cell
//! of a later round's block (which could not be placed while the robot uses it), then its
//! number of actions; CBS minimises the sum over the round. This gives shorter overall
//! makespans than minimising each round's own (makespan, sum of costs), at some cost in sum
//! of costs.
//!
//! ## The reasoning of a round's CBS ([`RoundSearch`])
//!
//! Of the CBS engine's reasoning, the construction domain gets what stays sound when the
//! world changes over time:
//!
//! - **Bypassing** (on): a child of the same cost with fewer conflicts replaces its parent's
//!   paths; sound in any domain.
//! - **Conflict classification** with MDDs, cardinal conflicts split first (on,
//!   [`RoundReasoning::Classified`]): an agent's MDD depends only on its own constraints and
//!   cost, which holds here because the other round agents enter an agent's search only as
//!   *pending* actions, never through their paths.
//! - **The CG heuristic** (on, the minimum vertex cover of the cardinal conflicts): admissible
//!   because every split's branches together admit every valid joint plan (the world
//!   conflicts' branches are built so) and costs are integers.
//! - **Bounded-suboptimal search** (EECBS, the middle tier, [`BoundedTier::Eecbs`]): its bound
//!   holds for any domain.
//!
//! And not what is unsound here:
//!
//! - **DG and WDG** (pairwise sub-problems): whether a block action is supported depends on
//!   the action steps of every round agent whose block is below it, so whether two agents'
//!   paths conflict can depend on a third agent's path; a two-agent sub-problem can then see a
//!   conflict that no joint plan has and overestimate the pair's cost. The domain gives no
//!   pairwise conflicts, so the engine does without them.
//! - **Rectangle and corridor reasoning**: their barrier constraints assume that symmetric
//!   paths through a region cost the same and stay open; here passability follows the world
//!   timeline and the pending actions, robots carrying a block occupy several cells, turns
//!   sweep squares, and the weighted costs price the step of the block action first, so the
//!   barriers could cut off valid joint plans.
//! - **Target reasoning**: agents end at the depot, outside the world, where nothing
//!   conflicts; there is nothing to reason about.
//!
//! ## Four first plans (`first_plan/`)
//!
//! Besides the round-by-round plan, two more plans are made task by task (prioritized, one
//! single-agent search each) in topological orders that take first the task with the longest
//! chain of dependent tasks ([`Alternative::CriticalOrder`]), or the longest estimated time
//! from its block action to the end ([`Alternative::TimedOrder`]), and one more round by round
//! with plain CBS and prioritized planning ([`Alternative::PlainRoundByRound`],
//! [`RoundSearch::plain`]; not when the round search is plain anyway). The one with the lowest
//! (makespan, sum of costs) (or the best [`PostOptimisation::plans`]) is post-optimised, and so
//! is the one that would be chosen from the plain round-by-round plan and the two task-by-task
//! ones; the last steps run on the best result of each choice, and the better is returned. So the round search's reasoning never makes a plan worse
//! unless the time limit cuts something short, and a round-by-round plan is returned whenever
//! its tiers made it better.
//!
//! ## Post-optimisation (`post_optimise/`, `trip_replanning/`; [`LowLevelOptions::post`])
//!
//! One pass moves block actions as early as the rest allows (so later ones can follow), then
//! come plain passes of *trip re-planning*: one robot trip (depot to depot) at a time is taken
//! out and re-planned optimally by a time-expanded A* against everything else fixed (every
//! other robot's swept cells at every step, the world timeline), for the plan's (makespan, sum
//! of costs); its block action may move within a window in which no other block action
//! touches its cells or those above or below (the validator then checks the other robots), or
//! else stays at its step (then nothing else can be affected). Last come *trip merges*: a
//! robot that has placed a block walks on to pick one up, or carries a block it picked up on
//! to where a block of that length is placed, with every block action at its old step (one
//! trip instead of two). Every change is kept only if the (makespan, sum of costs) strictly
//! improves, and the plan is validated again. A trip whose re-planning gave nothing is not
//! re-planned again until the plan has changed. When the plan is post-optimised alone and
//! there is a second core, a helper thread re-plans the next trips of the order
//! speculatively against the same plan (most re-plannings give nothing); results made against
//! a plan that has changed since are dropped, so the outcome is the same as with one thread.
//! [`PostOptimisation::rounds`] repeats the whole sequence. [`PostOptimisation::thorough`]
//! sets everything to its most thorough (`macc solve --thorough`).
//!
//! **Two threads** (`job_board.rs`) share this work: the first plans are made first (one
//! thread makes the round-by-round plan, the other the two alternatives, then whichever is
//! free the plain round-by-round plan), then the chosen plans are post-optimised (two at once
//! when two or more are wanted). A thread with nothing left to make post-optimises the best
//! plan known so far *speculatively*: if the choice, once all are known, takes it, its result
//! is used as
//! it is (the passes give the same result whenever they run), otherwise it is cancelled. A
//! thread with nothing to do leaves its core to the other's trip re-planning helper. The work
//! done is the same as on one thread, so is the plan; only the order changes.
//!
//! Then come *trip boosts* ([`PostOptimisation::boosts`]): a trip that other robots' paths
//! keep from acting earlier (every trip, block actions earliest first; by default only for
//! plans of makespan at least [`TripBoosts::early_from_makespan`]) or from ending earlier or
//! cheaper (the trips that end last; [`TripBoosts::late_from_makespan`], by default every
//! plan) is re-planned as if the robots in its way were not there, and those robots' trips
//! after it around it, their block actions at their steps. Only if a boost helped, one more
//! round of the sequence above follows; the result is kept only if its (makespan, sum of
//! costs) is lower, so boosts never make a plan worse. [`chain_estimate`] gives the critical
//! chain of a graph's block actions with the ADG trips' times (not a strict bound: the plans
//! are far above it, mostly from robots and changing worlds in each other's way, not from the
//! dependencies).
//!
//! Last, on the plan to be returned only (and on the best one of the plain choice, see above;
//! [`PostOptimisation::last_steps`]), *groups of trips*
//! are re-planned together ([`LastSteps::trip_groups`]): a trip longer than any trip to its
//! block can be, and the trips of up to two robots that come near it in the same steps,
//! re-planned one after another in every order (each around everything but the group's trips
//! not yet re-planned; block actions at their steps), with a bound that passes over most groups
//! after one search per trip. This finds what re-planning one trip at a time cannot: two trips
//! in each other's way, neither shorter unless the other moves. A change is kept only if it
//! validates with a lower (makespan, sum of costs).
//!
//! Very last, *merges with moved block actions* ([`LastSteps::moved_merges`]): the trip merges
//! again, but each block action of the two trips may move within the steps in which no other
//! block action touches its cells or those above or below (the search's worlds follow the
//! robot's own actions), so that, for one, the scaffold under a robot that has just placed the
//! last block on it can be taken away by that robot at once instead of by another robot that
//! comes in later. Each merged trip is searched for only below the two trips' cost; the
//! validator checks the other robots against the moved actions. Then one plain pass.
//!
//! Measurements of these steps are in `docs/benchmarks.md`.

#![warn(missing_docs)]

mod chain;
mod domain;
mod first_plan;
mod job_board;
mod options;
mod post_optimise;
mod report;
mod timeline;
mod trip_replanning;

pub use chain::chain_estimate;
pub use options::{
    BoundedTier, Fleet, LastSteps, LowLevelLimits, LowLevelOptions, MovedMerges, PostOptimisation,
    RoundReasoning, RoundSearch, TripBoosts,
};
pub use report::{
    Alternative, CbsFallback, ConflictCounts, KeptPlan, LowLevelError, LowLevelPlan, LowLevelStats,
    PlanKey, PostOptimisationStats, RoundMethod, RoundMethodEntry, RoundMethods, RoundReport,
    RoundStats, Unfinished,
};

use first_plan::{Deadlines, FirstPlanMode, Run, SEARCH_SHARE};
use macc_adg::ActionGraph;
use macc_world::{Block, Violation, World};
use post_optimise::{last_steps, post_optimise_rounds};
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};
use trip_replanning::{Budget, SpareCore};

/// A small deterministic random source for the unit tests (xorshift): `next(n)` in `0..n`.
#[cfg(test)]
fn test_rng(seed: u64) -> impl FnMut(u64) -> u64 {
    let mut x = seed;
    move |n| {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        x % n
    }
}

/// Plans the robots for `graph` from `start`. See the crate documentation.
pub fn plan(
    start: &World,
    graph: &ActionGraph,
    options: &LowLevelOptions,
) -> Result<LowLevelPlan, LowLevelError> {
    if start != graph.start_world() {
        return Err(LowLevelError::StartWorldMismatch);
    }
    let goal: Vec<Block> = graph.final_world().blocks().copied().collect();
    let started = Instant::now();
    let limit = options.limits.time;
    let deadlines = Deadlines {
        search: started + limit.mul_f64(SEARCH_SHARE),
        hard: started + limit,
    };
    let out_of_time = |unfinished| LowLevelError::OutOfTime { limit, unfinished };
    let first_plan = || {
        let _span = tracing::info_span!("first_plan").entered();
        Run::new(start, graph, options, deadlines, FirstPlanMode::Search).solve()
    };
    let validate = |p: &LowLevelPlan| {
        let began = Instant::now();
        let checked = macc_world::validate(start, &goal, &p.plan);
        (checked.err(), began.elapsed())
    };
    // Never hand out an invalid plan: redo everything sequentially, which is valid by the
    // ADG's guarantee.
    let safety_net = |first: Violation| {
        let Some(mut safe) =
            Run::new(start, graph, options, deadlines, FirstPlanMode::Sequential).solve()
        else {
            return Err(out_of_time(Unfinished::SequentialReplan));
        };
        match macc_world::validate(start, &goal, &safe.plan) {
            Ok(_) => {
                safe.stats.invalid_first_plan = Some(first);
                Ok(safe)
            }
            Err(sequential) => Err(LowLevelError::InvalidPlans {
                first: Box::new(first),
                sequential: Box::new(sequential),
            }),
        }
    };
    let Some(post) = &options.post else {
        let Some(first) = first_plan() else {
            return Err(out_of_time(Unfinished::FirstPlan));
        };
        return match validate(&first) {
            (None, _) => Ok(first),
            (Some(violation), _) => safety_net(violation),
        };
    };
    // Plan 0 is the round-by-round plan; plans 1 and 2 are made task by task in critical
    // orders; plan 3 is the round-by-round plan with plain CBS. Past the search deadline an
    // alternative would only be sequentialised, so it is not started.
    let plain_options = LowLevelOptions {
        round_search: RoundSearch::plain(),
        ..options.clone()
    };
    let plain = if options.round_search == RoundSearch::plain() {
        job_board::PlainPlan::NotMade
    } else {
        job_board::PlainPlan::Made
    };
    let make = |i: usize| -> Option<LowLevelPlan> {
        if i == 0 {
            return first_plan();
        }
        if Instant::now() >= deadlines.search {
            return None;
        }
        if i == job_board::PLAIN {
            let _span = tracing::info_span!("plain_first_plan").entered();
            let run = Run::new(
                start,
                graph,
                &plain_options,
                deadlines,
                FirstPlanMode::Search,
            );
            let mut plain = run.solve()?;
            plain.stats.alternative = Some(Alternative::PlainRoundByRound);
            return Some(plain);
        }
        let kind = [Alternative::CriticalOrder, Alternative::TimedOrder][i - 1];
        let _span = tracing::info_span!("alternative", kind = ?kind).entered();
        let run = Run::new(start, graph, options, deadlines, FirstPlanMode::Search);
        let mut alt = run.solve_ordered(kind)?;
        alt.stats.alternative = Some(kind);
        Some(alt)
    };
    // The post-optimisation must leave room for the final validation (one more like the
    // plan's first).
    let post_optimise =
        |plan: LowLevelPlan, validation: Duration, cancel: &AtomicBool, spare: SpareCore<'_>| {
            let budget = Budget {
                deadline: deadlines
                    .hard
                    .checked_sub(validation)
                    .unwrap_or(deadlines.hard),
                validation,
                cancel: Some(cancel),
            };
            post_optimise_rounds(start, &goal, plan, budget, post, spare)
        };
    let work = job_board::Work {
        make: &make,
        validate: &validate,
        post: &post_optimise,
    };
    let threads = if std::thread::available_parallelism().is_ok_and(|n| n.get() > 1) {
        job_board::Threads::Two
    } else {
        job_board::Threads::One
    };
    match job_board::run(&work, post, plain, threads) {
        job_board::Ended::Solved {
            mut best,
            plain_best,
            cut,
        } => {
            best.stats.time_limit_reached |= cut;
            let ends = post_optimise::LastStepsRun {
                start,
                goal: &goal,
                steps: &post.last_steps,
                hard: deadlines.hard,
                threads,
            };
            let mut returned = last_steps(*best, &ends);
            // The last steps on the plain choice's best too: without the round search's
            // reasoning it would have been returned.
            if let Some(mut other) = plain_best {
                other.stats.time_limit_reached |= cut;
                let other = last_steps(*other, &ends);
                if other.key() < returned.key() {
                    returned = other;
                }
            }
            Ok(returned)
        }
        job_board::Ended::NoFirstPlan => Err(out_of_time(Unfinished::FirstPlan)),
        job_board::Ended::InvalidFirstPlan(violation) => safety_net(violation),
    }
}
