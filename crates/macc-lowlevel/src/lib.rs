//! # macc-lowlevel — from an action dependency graph to a validated multi-robot plan
//!
//! The low level of the hierarchical cuboid-MACC planner (paper §4.3 under RULES.md).
//!
//! **Takes** the start world (normally empty), the [`ActionGraph`] of the high level's abstract
//! action sequence, and [`LowLevelOptions`]: the fleet ([`Fleet::Auto`]: every task may have its
//! own robot, as the published planner; [`Fleet::Limited`]: at most `N` robots), a wall-clock
//! limit and CBS limits.
//!
//! **Returns** a [`LowLevelOutcome`]: [`LowLevelOutcome::Solved`] with a [`LowLevelPlan`] — the
//! primitive [`Plan`] (one action list per robot, all starting at the depot at `t = 0`), one
//! [`RoundReport`] per (sub-)round, robots used, makespan, sum of costs and [`LowLevelStats`] —
//! or [`LowLevelOutcome::Infeasible`] / [`LowLevelOutcome::OutOfBudget`] with a reason.
//!
//! **Guarantees.**
//! - A returned plan has passed the independent [`macc_world::validate()`] from `start` to the
//!   graph's final world (checked inside [`plan`] before returning, again after the
//!   post-optimisation; a plan that fails it is never returned).
//! - Every round gets solved: CBS first; if CBS hits a limit, prioritized planning (one agent at
//!   a time against the ones already planned); if one agent still fails, it runs its ADG trip
//!   once everything planned so far is finished ("sequential"), which is valid because the ADG
//!   trip of an action is valid in any world reached by a topological prefix. Each
//!   [`RoundReport`] names the method.
//! - The time limit holds (up to one validation, and one single-agent search step): from 80 %
//!   of it on no search starts — the first plan's remaining tasks are sequentialised (cheap:
//!   one order, no snapshots, the committed timeline is rebuilt only from the new change on),
//!   no alternative plan is started and an unfinished one is dropped; at the limit itself an
//!   unfinished first plan is abandoned with [`LowLevelOutcome::OutOfBudget`]. The
//!   post-optimisation stops early enough for the final validation (it starts no validation
//!   that would end after the limit, estimated by the first one), and returns the best valid
//!   plan so far. [`LowLevelStats::time_limit_reached`] says when the limit cut anything short.
//!   (On `blocks_30x30x8` with `--time-limit 60` the low level took 56.39 s of its 56.3 s.)
//! - Deterministic: the same input gives the same plan (fixed tie-breaking, no hash order).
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
//! A round is solved by [`macc_cbs::cbs`] on a construction domain (see `domain.rs`): states are
//! (depot | pose, action done), the world changes over time by the committed rounds' block
//! actions (a timeline of worlds), the other round agents' actions are pending ("maybe valid"
//! edges, Defs. 16–20), the committed robots' swept cells are Cell-Set constraints (Def. 15),
//! and a block action may not change a cell a committed robot still uses later. Conflicts are,
//! in this order, Action-World, Robot-World, Edge-World (Defs. 21–23), vertex (occupied cells)
//! and edge (swept cells). A world conflict names the victim's item (a cell it occupies or
//! stands on at a time, a cell its turn sweeps, or its block action) and the culprit's block
//! action, done too early or too late: one branch moves the culprit's action to the other side
//! of the threshold step, the other bans the victim's item from that time on (too early) or up
//! to it (too late) — unlike the paper's Defs. 21–23, the pair admits every valid joint plan.
//! Vertex and edge branches ban the conflicting *cell* at that time (so an agent cannot dodge
//! by turning in place). Ties in the single-agent searches prefer fewer conflicts with the
//! other agents' current paths and with the cells of their pending blocks.
//!
//! Each agent's path cost is lexicographic: the step of its block action first (the next
//! rounds' tasks wait for it, not for the robot's return), then its return time (the robot
//! blocks cells and, with a limited fleet, is reused), then a small charge per step on a cell
//! of a later round's block (which could not be placed while the robot uses it), then its
//! number of actions; CBS minimises the sum over the round. This gave shorter overall
//! makespans than minimising each round's own (makespan, sum of costs), at some cost in sum
//! of costs.
//!
//! ## Post-optimisation (`improve.rs`, [`LowLevelOptions::post_optimise`], on by default)
//!
//! Two more plans are made task by task (prioritized, one single-agent search each) in
//! topological orders that take first the task with the longest chain of dependent tasks,
//! or the longest estimated time from its block action to the end. The one of
//! the three plans with the lowest (makespan, sum of costs) (or the best
//! [`LowLevelOptions::post_optimised_plans`]) then gets one pass that
//! moves block actions as
//! early as the rest allows (so later ones can follow), and *trip re-planning*: one robot
//! trip (depot to depot) at a time is taken out and
//! re-planned optimally by a time-expanded A* against everything else fixed (every other
//! robot's swept cells at every step, the world timeline), for the plan's (makespan, sum of
//! costs); its block action may move within a window in which no other block action touches
//! its cells or those above or below (the validator then checks the other robots), or else
//! stays at its step (then nothing else can be affected). Last come *trip merges*: a robot
//! that has placed a block walks on to pick one up,
//! or carries a block it picked up on to where a block of that length is placed, with every
//! block action at its old step (one trip instead of two). Every change is kept only if the
//! (makespan, sum of costs) strictly improves, and the final plan is validated again. A trip
//! whose re-planning gave nothing is not re-planned again until the plan has changed. When the
//! plan is post-optimised alone and there is a second core, a helper thread re-plans the next
//! trips of the order speculatively against the same plan (most re-plannings give nothing);
//! results made against a plan that has changed since are dropped, so the outcome is the same
//! as with one thread.
//! [`LowLevelOptions::post_optimise_rounds`] repeats the whole sequence.
//! [`LowLevelOptions::thorough`] sets everything to its most thorough (`macc solve --thorough`).
//!
//! **Two threads** (`two_threads.rs`) share this work: the three plans are made first (one
//! thread makes the round-by-round plan, the other the two alternatives, which usually take
//! about as long together), then the chosen plans are post-optimised (two at once when two
//! are wanted). A thread with nothing left to make post-optimises the best plan known so far
//! *speculatively*: if the choice, once all three are known, takes it, its result is used as
//! it is (the passes give the same result whenever they run), otherwise it is cancelled. A
//! thread with nothing to do leaves its core to the other's trip re-planning helper. The work
//! done is the same as on one thread, so is the plan; only the order changes. Session 6's
//! version of this (speculation only by the second thread, one plan at a time) took the low
//! level's median from about 0.12 to 0.08–0.10 s on the 200 random structures.
//!
//! Then come *trip boosts* ([`LowLevelOptions::trip_boosts`], on by default): a trip that
//! other robots' paths keep from acting earlier (every trip, block actions earliest first; by
//! default only for plans of makespan at least [`LowLevelOptions::early_boost_makespan`]) or
//! from ending earlier or cheaper (the trips that end last; by default on every plan,
//! [`LowLevelOptions::late_boost_makespan`]) is re-planned as if the robots in
//! its way were not there, and those robots' trips after it around it, their block actions at
//! their steps. Only if a boost helped, one more round of the sequence above follows; the
//! result is kept only if its (makespan, sum of costs) is lower, so boosts never make a plan
//! worse. [`chain_estimate`] gives the critical chain of a graph's block actions with the ADG
//! trips' times (not a strict bound: the plans are far above it, mostly from robots and
//! changing worlds in each other's way, not from the dependencies).
//!
//! Last, on the plan to be returned only, *groups of trips* are re-planned together
//! ([`LowLevelOptions::trip_groups`]): a trip longer than any trip to its block can be, and the
//! trips of up to two robots that come near it in the same steps, re-planned one after another
//! in every order (each around everything but the group's trips not yet re-planned; block
//! actions at their steps), with a bound that passes over most groups after one search per
//! trip. This finds what re-planning one trip at a time cannot: two trips in each other's way,
//! neither shorter unless the other moves. A change is kept only if it validates with a lower
//! (makespan, sum of costs).
//!
//! Very last, *merges with moved block actions* ([`LowLevelOptions::moved_merges`]): the trip
//! merges again, but each block action of the two trips may move within the steps in which no
//! other block action touches its cells or those above or below (the search's worlds follow
//! the robot's own actions), so that, for one, the scaffold under a robot that has just placed
//! the last block on it can be taken away by that robot at once instead of by another robot
//! that comes in later. Each merged trip is searched for only below the two trips' cost; the
//! validator checks the other robots against the moved actions. Then one plain pass.
//!
//! ## Figures (session 16: the last trips' boosts on every plan, merges with moved actions)
//!
//! Over the 200 random structures against session 15's code: (makespan, sum of costs) lower on
//! 158, the same on 42, higher on none; sums of makespans 7 397 -> 7 300, of sums of costs
//! 35 622 -> 33 770. All 36 anchored structures no
//! worse than the published planner on both (34 before). Time: see `docs/benchmarks.md`,
//! "Merges with moved block actions; the last trips' boosts on every plan (session 16)".
//!
//! ## Figures (session 13: cubes handled with either rotation)
//!
//! A trip that places a cube no robot picks up again is also re-planned with the cube turned;
//! together with the high level's and the interface's choice of rotations (same session), over
//! the 200 random structures (`--jobs 1`) against session 12: (makespan, sum of costs) lower on
//! 144, higher on 47; sums of costs 42 282 -> 36 167, makespans 8 510 -> 7 747; with session
//! 12's build in the same hour, low-level median 0.059 -> 0.049 s (shorter sequences), total
//! median 0.092 -> 0.065 s. The low level's part
//! alone, on session 12's sequences with the interface's choice: lower on 64, higher on 29,
//! sums of costs 40 290 -> 39 992. On the 36 published-anchored structures 30 no worse than the
//! published planner on both (28 before). Details in `docs/benchmarks.md`.
//!
//! ## Figures (session 12: groups of trips)
//!
//! `macc batch` over the 200 random structures (`--jobs 1`), session 11's build right after
//! this one: (makespan, sum of costs) lower on 94, the same on 106; the sums of costs 42 605 ->
//! 42 282, the makespans unchanged; low-level median 0.036 -> 0.052 s, total median 0.062 ->
//! 0.079 s. On the 36 published-anchored structures 28 no worse than the published planner on
//! both (27 before; random n31 (38, 242) -> (38, 241)). Details in `docs/benchmarks.md`.
//!
//! ## Figures (session 8: plain-loop legality tests, larger per-thread caches)
//!
//! The same plans as session 7 on all 200 (`auto` and `--robots 4`). Session 7's final build
//! and this one after each other in the same hour: low level median 0.056 → 0.044 s, total
//! median 0.090 → 0.078 s (110 of the 200 within 0.1 s); under callgrind on four median
//! structures −13.5 % instructions. `--robots 4`: low level median 0.028 s.
//!
//! ## Figures (session 7: the job board, the round CBS cap, faster trip re-planning, LTO)
//!
//! `macc batch ../shared/suites/dars24-random-200 --world 10x10x5 --jobs 1`, session 6's final
//! build and session 7's one after the other in the same hour: low level median 0.071 → 0.049 s,
//! total median 0.124 → 0.083 s (109 of the 200 within 0.1 s); `--robots 4`: low level median
//! 0.029 s. Plans: 3 of the 200 changed (the round CBS cap,
//! [`LowLevelOptions::round_expansions_per_cell`]), the same with `--jobs 1`, `--jobs 2` and
//! on one core. Details in `docs/benchmarks.md`.
//!
//! ## Figures (session 4: trip boosts, two post-optimised plans for long plans)
//!
//! `macc batch ../shared/suites/dars24-random-200 --world 10x10x5 --robots auto --jobs 1`, each
//! run alone on the 2 shared, loaded cores (other agents building and testing; load average
//! 1–5, so absolute times drift between runs by ±25 %), this crate against the session-3 one
//! (commit d7067b2) with the same high level (commit cc98c53):
//!
//! | | session 3 | boosts from makespan 50 (default) | boosts on every plan |
//! |---|---|---|---|
//! | anchored 36: no worse than the published planner on both | 22 | 23 | 26 |
//! | anchored 36: makespan lower / equal / higher | 23/1/12 | 24/1/11 | 27/1/8 |
//! | random 199: lower (makespan, SoC) than session 3 / higher | — | 26 / 0 | 73 / 0 |
//! | median total / low level (s), load ≈ 1 | 0.090 / 0.061 | 0.087 / 0.056 | 0.099 / 0.075 |
//! | the same, load ≈ 3–5 | 0.104 / 0.070 | — | 0.134 / 0.097 |
//! | structures with total ≤ 0.1 s (load ≈ 1) | 106 | 103 | 100 |
//!
//! (The session-3 crate measured 0.082 s median total on a quieter machine, so the load of
//! these runs is not nominal; boosts on every plan cost 10–29 % more median total time
//! depending on the load, about 22–39 % more low-level time.)
//!
//! All 199 the high level solves are solved with valid plans, none above 30 s (slowest 7.7 s,
//! high level), also with `--robots 4`; the plans are the same with `--jobs 1` and `--jobs 2`
//! (all 199, both settings) and with one CPU or two (the 36 anchored). Boosts never make a
//! plan worse (they come after the usual post-optimisation and are kept only if better).
//!
//! **Not met**: "no worse than the published planner on both" holds on 23 of the 36 by
//! default with session 3's ADG (26 with boosts on every plan, which fix random n18 and n30
//! and struct n0; 27 of 36 by default with session 4's trip choice and reordering in
//! `macc-adg`, whose list is in `docs/benchmarks.md`). Still
//! worse by default: makespan by 1–9 steps on random n4, n9, n11, n16, n18, n29, n30 and
//! struct n0, n1, n11, n13; sum of costs on random n24 (175 vs 153) and struct n5 (214 vs
//! 192), whose makespans are lower than the published planner's (and by 4–8 on random n9,
//! n16 and struct n1). Several of our ADGs have more layers than the published planner's
//! rounds (struct n13: 4 vs 3), and [`chain_estimate`] is far below our makespans (n16: 26 vs
//! 66): robots and changing worlds in each other's way, not the dependencies, set them.
//! With boosts on every plan the median total time rose by 10–29 % (0.099 s at load 1, at the
//! 0.1 s target; over it under load), so by default they run only on plans of makespan ≥ 50
//! ([`LowLevelOptions::early_boost_makespan`]; 0 turns them on for every plan; since session
//! 16 the boosts of the last trips, the cheap kind, run on every plan).
//!
//! ## Figures (session 3, `macc batch ../shared/suites/dars24-random-200 --world 10x10x5
//! --robots auto --jobs 1`, 2 shared cores, this crate against the session-2 one with the same
//! high level)
//!
//! | | session 2 | session 3 |
//! |---|---|---|
//! | low level, median / mean (s) | 0.101 / 0.150 | 0.069 / 0.091 |
//! | total, median (s) | 0.165 | 0.102 |
//! | structures with total ≤ 0.1 s | 75 | 97 |
//!
//! Same plans on the 36 structures the published planner also solves (makespan lower / equal
//! / higher than its 24/1/11, sum of costs 29/1/6); over the 198 solved, 18 got a lower
//! (makespan, sum of costs), 11 a higher one (mostly the CBS cap of 8 nodes per round, was
//! 64). `--robots 4`: 198/198 valid (the 2 misses are high-level timeouts).
//! Where the time went (perf): the round-by-round CBS plan about half the low level, the two
//! task-by-task plans a quarter (on the second thread), the post-optimisation a quarter.

mod domain;
mod timeline;
mod trip_replanning;
mod two_threads;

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

use domain::{RoundDomain, TaskSpec};
use macc_adg::ActionGraph;
use macc_cbs::{CbsConfig, Limit, Limits, Objective, Outcome, Time};
use macc_world::{Action, Plan, World};
use serde::Serialize;
use std::num::NonZeroUsize;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};
use timeline::Committed;
use trip_replanning::SpareCore;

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

/// Options of [`plan`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LowLevelOptions {
    pub fleet: Fleet,
    /// Wall-clock limit for the whole low level.
    pub time_limit: Duration,
    /// CBS constraint-tree nodes per round before falling back to prioritized planning.
    pub max_cbs_nodes: usize,
    /// Expansions of one single-agent search before it gives up.
    pub max_low_level_expansions: usize,
    /// Expansions of one single-agent search inside a round's CBS, per cell of the world,
    /// before the round gives up on CBS and is planned agent by agent. A search that needs
    /// many more than its neighbours is mostly one under constraints that leave no good path,
    /// in a CBS that then runs out of nodes anyway: 10 (5,000 expansions in a 10x10x5 world)
    /// changed 3 of the 200 random plans (makespans +1, −1, +2) and took 12 % off the low
    /// level's CPU time and 12–15 % off its median time (session 7).
    pub round_expansions_per_cell: usize,
    /// After the round-by-round plan: a second plan in critical-chain order, trip re-planning
    /// of both, and the better one returned (see the crate documentation). Off: the
    /// round-by-round plan as it is.
    pub post_optimise: bool,
    /// How many of the three plans (the best first) get the post-optimisation (the second on
    /// another thread); the best result is returned. 2 gave 6 of the 60 anchored structures a
    /// lower (makespan, sum of costs) for about half as much low-level time again.
    pub post_optimised_plans: NonZeroUsize,
    /// Rounds of the whole post-optimisation (stopping after a round that gains nothing). 2
    /// gave 14 of the 60 anchored structures a lower (makespan, sum of costs), none a higher,
    /// for about a quarter more low-level time.
    pub post_optimise_rounds: NonZeroUsize,
    /// After the post-optimisation rounds: trip boosts (a trip re-planned as if the trips in
    /// its way were not there, then those around it; see `improve.rs`), and if one helped, one
    /// more round.
    pub trip_boosts: bool,
    /// Trip boosts of every trip (block actions earlier, earliest first) only for plans whose
    /// makespan after the post-optimisation rounds is at least this (0: every plan). On every
    /// plan they gave 26 of the 36 anchored structures no worse than the published planner on
    /// both (22 without) and 73 of the 199 random structures a lower (makespan, sum of costs),
    /// for 10–29 % more median total time (0.090 -> 0.099 s at load 1, 0.104 -> 0.134 s at
    /// load 3–5): too close to the 0.1 s target. From 50 on: 23 of 36, 26 of 199 lower, the
    /// median unchanged (0.087 s at load 1). Session 15, after the interface's climb, run
    /// structure by structure beside 50 in the same hour: 0 (both kinds of boosts on every
    /// plan) gave 50 of the 200 lower and 1 higher, 35 of the 36 anchored dominated (34), but a
    /// median total of 0.108 s against 0.089 s (30: 0.101 s), over the target again. Session 16
    /// measured why: over the 200, these boosts re-planned 5 061 trips for 149 improvements in
    /// 1.76 s, the last trips' boosts ([`LowLevelOptions::late_boost_makespan`]) 498 trips for
    /// 36 improvements in 0.45 s.
    pub early_boost_makespan: usize,
    /// Trip boosts of the trips that end last (for a lower (makespan, sum of costs)) only for
    /// plans whose makespan after the post-optimisation rounds is at least this (0: every
    /// plan, the default since session 16). Over the 200 random structures, on every plan
    /// rather than from 50 on: 20 lower (makespan, sum of costs), none higher, 35 of the 36
    /// anchored structures no worse than the published planner on both (34; random n29 (37,
    /// 172) -> (34, 172) against its (34, 207)); run structure by structure beside 50 in the
    /// same hour, a median total of 0.081 s against 0.077 s (low level 0.047 against 0.042 s).
    pub late_boost_makespan: usize,
    /// When the best plan before the post-optimisation has at least this makespan, the best
    /// two get it (as [`LowLevelOptions::post_optimised_plans`] = 2): long plans are the slow
    /// structures anyway (mostly in the high level), so the median time hardly changes.
    pub large_makespan: usize,
    /// Last, on the plan returned: at most this many groups of trips re-planned together (a
    /// trip that others keep from being short, and the trips of up to two robots near it; see
    /// `improve.rs`). 0: none. 20 gave 94 of the 200 random structures a lower sum of costs
    /// (the makespans unchanged; the sums of costs 42 605 -> 42 282; 50: 42 281) for about
    /// 16 ms more median low-level time (session 12).
    pub trip_groups: usize,
    /// Very last, on the plan returned: trip merges (a robot that has placed a block walks on
    /// to pick one up, or carries the block it picked up on to where one of that length is
    /// placed) whose block actions may move, each within the steps in which no other block
    /// action touches its cells or those above or below, then one plain pass of trip
    /// re-planning; kept only if the plan validates with a lower (makespan, sum of costs).
    /// The post-optimisation's own merges keep every block action at its step: done there,
    /// the moved merges gave lower sums of costs but higher makespans (the plain passes and
    /// boosts after them found less). Session 16, the 200 random structures, against the same
    /// code without them: 147 lower (makespan, sum of costs), none higher; sums of costs
    /// 35 570 -> 33 770, of makespans 7 379 -> 7 300; all 36 anchored structures no worse
    /// than the published planner on both (35 without; struct n5 (59, 201) -> (56, 186)
    /// against its (66, 192)).
    pub moved_merges: bool,
}

impl Default for LowLevelOptions {
    fn default() -> Self {
        LowLevelOptions {
            fleet: Fleet::Auto,
            time_limit: Duration::from_secs(30),
            max_cbs_nodes: 8,
            max_low_level_expansions: 200_000,
            round_expansions_per_cell: 10,
            post_optimise: true,
            post_optimised_plans: NonZeroUsize::MIN,
            post_optimise_rounds: NonZeroUsize::MIN,
            trip_boosts: true,
            early_boost_makespan: 50,
            late_boost_makespan: 0,
            large_makespan: 50,
            trip_groups: 20,
            moved_merges: true,
        }
    }
}

impl LowLevelOptions {
    /// The post-optimisation at its most thorough: trip boosts on every plan, up to five
    /// rounds, the best three plans post-optimised. On the 36 published-anchored structures it
    /// made the low level's median time 0.037 -> 0.062 s and gave 28 of them a plan no worse
    /// than the published planner's on both makespan and sum of costs (the defaults: 27).
    pub fn thorough() -> Self {
        LowLevelOptions {
            early_boost_makespan: 0,
            late_boost_makespan: 0,
            post_optimise_rounds: NonZeroUsize::new(5).expect("5 > 0"),
            post_optimised_plans: NonZeroUsize::new(3).expect("3 > 0"),
            trip_groups: 200,
            ..LowLevelOptions::default()
        }
    }
}

/// How the low level ended.
#[derive(Clone, Debug)]
#[allow(clippy::large_enum_variant)]
pub enum LowLevelOutcome {
    /// A plan that passed [`macc_world::validate()`].
    Solved(LowLevelPlan),
    /// No plan exists for this graph (or the graph is unusable), and why.
    Infeasible { reason: String },
    /// The budget ran out before a plan was complete.
    OutOfBudget { reason: String },
}

/// A validated multi-robot plan and how it was found.
#[derive(Clone, Debug)]
pub struct LowLevelPlan {
    pub plan: Plan,
    /// How the plan was first built (the post-optimisation may since have changed robots'
    /// paths, steps and, after trip merges, which robot does a task).
    pub rounds: Vec<RoundReport>,
    pub robots_used: usize,
    pub makespan: usize,
    pub sum_of_costs: u64,
    pub stats: LowLevelStats,
}

impl LowLevelPlan {
    /// The objective, lexicographic: (makespan, sum of costs).
    pub(crate) fn key(&self) -> Key {
        (self.makespan, self.sum_of_costs)
    }
}

/// How a (sub-)round was solved.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RoundMethod {
    /// CBS over the round's agents (optimal for the agents' weighted costs within the domain).
    Cbs,
    /// CBS hit a limit; agents planned one at a time.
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
    /// CBS constraint-tree nodes generated.
    pub cbs_nodes: usize,
    /// Wall-clock seconds spent on the round (allocation and search).
    pub seconds: f64,
    pub method: RoundMethod,
    /// Why CBS did not solve the round, if it did not.
    pub fallback_reason: Option<String>,
}

/// The alternative plans [`plan`] also makes (each followed by the post-optimisation); the
/// one with the lowest (makespan, sum of costs) is returned.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Alternative {
    /// Task by task (prioritized), the longest chain of dependent tasks first.
    CriticalOrder,
    /// Task by task, the longest estimated time from the task's block action to the end first.
    TimedOrder,
}

/// Counters of the whole low level.
#[derive(Clone, Debug, Default, Serialize)]
pub struct LowLevelStats {
    pub cbs_nodes: u64,
    pub low_level_expansions: u64,
    pub allocation_seconds: f64,
    pub cbs_seconds: f64,
    pub rounds_cbs: usize,
    pub rounds_prioritized: usize,
    pub rounds_sequential: usize,
    /// Conflicts CBS split on, by kind.
    pub conflicts: ConflictCounts,
    /// Per (sub-)round: CBS nodes, low-level expansions, allocation and search seconds.
    pub per_round: Vec<RoundStats>,
    /// Post-optimisation (trip re-planning): trips re-planned, changes kept, A* expansions,
    /// and the (makespan, sum of costs) before it.
    pub improve_trips: u64,
    pub improve_changes: u64,
    pub improve_expansions: u64,
    pub before_improve: Option<(usize, u64)>,
    /// Which alternative plan was returned, if not the first (round by round, weighted).
    pub alternative: Option<Alternative>,
    /// The time limit cut a search short: some tasks were sequentialised, an alternative plan
    /// was not made, or the post-optimisation stopped early.
    pub time_limit_reached: bool,
    /// Set when the first plan failed the validator and the whole graph was re-planned
    /// sequentially (the safety net); holds the violation. Should never happen.
    pub invalid_first_plan: Option<String>,
    /// The last step, groups of trips re-planned together: groups looked at, orders of them
    /// re-planned, groups kept.
    pub trip_groups: u64,
    pub trip_group_orders: u64,
    pub trip_groups_kept: u64,
    /// Seconds of that step.
    pub trip_group_seconds: f64,
    /// The very last step ([`LowLevelOptions::moved_merges`]): trip merges kept, and its
    /// seconds.
    pub moved_merges: u64,
    pub moved_merge_seconds: f64,
}

/// Conflicts split on, by kind (paper Defs. 21–23, then robot-robot).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct ConflictCounts {
    pub action_world: u64,
    pub robot_world: u64,
    pub edge_world: u64,
    pub vertex: u64,
    pub edge: u64,
}

impl ConflictCounts {
    fn add(&mut self, s: [u64; 5]) {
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
    pub cbs_nodes: u64,
    pub low_level_expansions: u64,
    pub allocation_seconds: f64,
    pub cbs_seconds: f64,
}

/// A robot of the fleet: its actions so far; it is at the depot from `actions.len()` on.
#[derive(Clone, Debug, Default)]
struct Robot {
    actions: Vec<Action>,
}

impl Robot {
    fn available(&self) -> Time {
        self.actions.len() as Time
    }
}

/// The state of a low-level run.
struct Run<'g> {
    graph: &'g ActionGraph,
    options: LowLevelOptions,
    deadlines: Deadlines,
    committed: Committed,
    robots: Vec<Robot>,
    /// The step of each task's block action, once planned.
    action_step: Vec<Option<Time>>,
    reports: Vec<RoundReport>,
    stats: LowLevelStats,
    /// Plan every task sequentially (the safety net).
    sequential_only: bool,
}

/// Share of the time limit after which the first plan's remaining tasks are sequentialised
/// (the rest of the limit is for that, the validation, and nothing else).
const SEARCH_SHARE: f64 = 0.8;

/// Plans the robots for `graph` from `start`. See the crate documentation.
pub fn plan(start: &World, graph: &ActionGraph, options: &LowLevelOptions) -> LowLevelOutcome {
    if start != graph.start_world() {
        return LowLevelOutcome::Infeasible {
            reason: "the start world differs from the world the action graph was built from"
                .to_string(),
        };
    }
    let goal: Vec<macc_world::Block> = graph.final_world().blocks().copied().collect();
    let started = Instant::now();
    let deadlines = Deadlines {
        search: started + options.time_limit.mul_f64(SEARCH_SHARE),
        hard: started + options.time_limit,
    };
    let out_of_budget = |what: &str| LowLevelOutcome::OutOfBudget {
        reason: format!(
            "the low level's time limit ({:.3} s) passed before {what} was complete",
            options.time_limit.as_secs_f64()
        ),
    };
    let first_plan = || {
        let _span = tracing::info_span!("first_plan").entered();
        Run::new(start, graph, options, deadlines, false).solve()
    };
    let validate = |p: &LowLevelPlan| {
        let began = Instant::now();
        let checked = macc_world::validate(start, &goal, &p.plan);
        (checked.err().map(|v| v.to_string()), began.elapsed())
    };
    // Never hand out an invalid plan: redo everything sequentially, which is valid by the
    // ADG's guarantee.
    let safety_net = |violation: String| {
        let Some(mut safe) = Run::new(start, graph, options, deadlines, true).solve() else {
            return out_of_budget("the sequential re-plan of an invalid plan");
        };
        match macc_world::validate(start, &goal, &safe.plan) {
            Ok(_) => {
                safe.stats.invalid_first_plan = Some(violation);
                LowLevelOutcome::Solved(safe)
            }
            Err(v2) => LowLevelOutcome::Infeasible {
                reason: format!(
                    "internal error: the planned multi-robot plan is invalid ({violation}) \
                     and so is the sequential one ({v2})"
                ),
            },
        }
    };
    if !options.post_optimise {
        let Some(first) = first_plan() else {
            return out_of_budget("the first plan");
        };
        return match validate(&first) {
            (None, _) => LowLevelOutcome::Solved(first),
            (Some(violation), _) => safety_net(violation),
        };
    }
    // Plan 0 is the round-by-round plan; plans 1 and 2 are made task by task in critical
    // orders. Past the search deadline an alternative would only be sequentialised, so it is
    // not started.
    let make = |i: usize| -> Option<LowLevelPlan> {
        if i == 0 {
            return first_plan();
        }
        if Instant::now() >= deadlines.search {
            return None;
        }
        let kind = [Alternative::CriticalOrder, Alternative::TimedOrder][i - 1];
        let _span = tracing::info_span!("alternative", kind = ?kind).entered();
        let timed = kind == Alternative::TimedOrder;
        let mut alt = Run::new(start, graph, options, deadlines, false).solve_ordered(timed)?;
        alt.stats.alternative = Some(kind);
        Some(alt)
    };
    let rounds = options.post_optimise_rounds.get();
    let boosts = options.trip_boosts.then_some(BoostThresholds {
        early: options.early_boost_makespan,
        late: options.late_boost_makespan,
    });
    // The post-optimisation must leave room for the final validation (one more like the
    // plan's first).
    let post =
        |plan: LowLevelPlan, validation: Duration, cancel: &AtomicBool, spare: SpareCore<'_>| {
            let budget = trip_replanning::Budget {
                deadline: deadlines
                    .hard
                    .checked_sub(validation)
                    .unwrap_or(deadlines.hard),
                validation,
                cancel: Some(cancel),
            };
            post_optimise_rounds(start, &goal, plan, budget, rounds, boosts, spare)
        };
    let work = two_threads::Work {
        make: &make,
        validate: &validate,
        post: &post,
    };
    let threads = if std::thread::available_parallelism().is_ok_and(|n| n.get() > 1) {
        2
    } else {
        1
    };
    match two_threads::run(&work, options, threads) {
        two_threads::Ended::Solved { mut best, cut } => {
            best.stats.time_limit_reached |= cut;
            let best = last_steps(start, &goal, best, options, deadlines.hard, threads);
            LowLevelOutcome::Solved(best)
        }
        two_threads::Ended::NoFirstPlan => out_of_budget("the first plan"),
        two_threads::Ended::InvalidFirstPlan(violation) => safety_net(violation),
    }
}

/// A last step ([`last_steps`]), on the plan to be returned: up to `max_groups`
/// groups of trips re-planned together (see `trip_replanning::group_pass`). The plan is returned
/// changed only if the pass kept a change (each of which it validated).
fn replan_groups(
    start: &World,
    goal: &[macc_world::Block],
    mut done: LowLevelPlan,
    max_groups: usize,
    budget: trip_replanning::Budget,
    threads: usize,
) -> LowLevelPlan {
    let _span = tracing::info_span!("trip_groups", makespan = done.makespan).entered();
    let began = Instant::now();
    let robots: Vec<Vec<Action>> = done.plan.robots.iter().map(|r| r.actions.clone()).collect();
    // The plans are made: the other thread's core, if there is one, is free.
    let free = std::sync::atomic::AtomicBool::new(threads > 1);
    let (robots, s) = trip_replanning::group_pass(
        start,
        goal,
        robots,
        budget,
        max_groups,
        SpareCore(Some(&free)),
    );
    done.stats.trip_group_seconds = began.elapsed().as_secs_f64();
    done.stats.trip_groups = s.groups;
    done.stats.trip_group_orders = s.orders;
    done.stats.trip_groups_kept = s.kept;
    done.stats.improve_expansions += s.expansions;
    done.stats.time_limit_reached |= Instant::now() >= budget.deadline;
    if s.kept > 0 {
        let plan = Plan::new(robots);
        if done.stats.before_improve.is_none() {
            done.stats.before_improve = Some(done.key());
        }
        (done.makespan, done.sum_of_costs) = (plan.makespan(), plan.sum_of_costs());
        done.plan = plan;
    }
    done
}

/// The last steps on the plan to be returned, sharing one budget: up to `hard`, less room for
/// one more validation like this plan's (timed here; the driver validates the result again):
/// the groups of trips ([`LowLevelOptions::trip_groups`]), then the merges with moved block
/// actions ([`LowLevelOptions::moved_merges`]). Nothing happens to a plan that does not
/// validate.
fn last_steps(
    start: &World,
    goal: &[macc_world::Block],
    mut done: LowLevelPlan,
    options: &LowLevelOptions,
    hard: Instant,
    threads: usize,
) -> LowLevelPlan {
    if (options.trip_groups == 0 && !options.moved_merges) || Instant::now() >= hard {
        return done;
    }
    let began = Instant::now();
    let valid = macc_world::validate(start, goal, &done.plan).is_ok();
    let validation = began.elapsed();
    if !valid {
        return done;
    }
    let budget = trip_replanning::Budget {
        deadline: hard.checked_sub(validation).unwrap_or(hard),
        validation,
        cancel: None,
    };
    if options.trip_groups > 0 {
        done = replan_groups(start, goal, done, options.trip_groups, budget, threads);
    }
    if options.moved_merges && Instant::now() < budget.deadline {
        done = merge_with_moved_actions(start, goal, done, budget, threads);
    }
    done
}

/// The very last step, on the plan to be returned: trip merges whose block actions may move
/// within their windows (`trip_replanning::merge_trips` with `MergeSteps::Movable`), then, if one was
/// kept, one plain pass of trip re-planning. The plan is returned changed only if the result
/// validates with a lower (makespan, sum of costs).
fn merge_with_moved_actions(
    start: &World,
    goal: &[macc_world::Block],
    mut done: LowLevelPlan,
    budget: trip_replanning::Budget,
    threads: usize,
) -> LowLevelPlan {
    let _span = tracing::info_span!("moved_merges", makespan = done.makespan).entered();
    let began = Instant::now();
    let mut robots: Vec<Vec<Action>> = done.plan.robots.iter().map(|r| r.actions.clone()).collect();
    let mut s = trip_replanning::ImproveStats::default();
    let movable = trip_replanning::MergeSteps::Movable;
    let merged = trip_replanning::merge_trips(start, goal, &mut robots, budget, movable, &mut s);
    done.stats.moved_merges = s.improvements;
    done.stats.improve_expansions += s.expansions;
    if merged {
        // The plans are made: the other thread's core, if there is one, is free.
        let free = std::sync::atomic::AtomicBool::new(threads > 1);
        let spare = SpareCore(Some(&free));
        let (again, s2) = trip_replanning::improve(start, goal, robots, budget, 1, false, spare);
        robots = again;
        done.stats.improve_expansions += s2.expansions;
        keep_if_better(start, goal, &mut done, Plan::new(robots));
    }
    done.stats.moved_merge_seconds = began.elapsed().as_secs_f64();
    done.stats.time_limit_reached |= Instant::now() >= budget.deadline;
    done
}

/// The critical chain of the graph in steps: each task's block action no earlier than its ADG
/// trip reaches it from `t = 0` and one step after its parents' block actions, and the plan's end
/// no earlier than any task's action plus its ADG trip's way back. Not a strict lower bound (a
/// trip in the world the plan actually has at that time may be shorter than the ADG trip, made
/// in the world after every earlier action of the sequence), but a good estimate of what the
/// schedule of the block actions allows.
pub fn chain_estimate(graph: &ActionGraph) -> u64 {
    let mut step = vec![0u64; graph.len()];
    let mut end = 0;
    // Task indices are a topological order (the high level's sequence).
    for k in 0..graph.len() {
        let trip = &graph.trips()[k];
        let to = trip.action_step() as u64;
        let s = graph
            .predecessors(k)
            .iter()
            .map(|&p| step[p] + 1)
            .max()
            .unwrap_or(0)
            .max(to);
        step[k] = s;
        end = end.max(s + trip.cost() - to);
    }
    end
}

/// The two deadlines of a run: after `search` no more searches start (tasks are
/// sequentialised, no alternative plan is begun); at `hard` an unfinished plan is abandoned
/// and the post-optimisation stops.
#[derive(Clone, Copy, Debug)]
struct Deadlines {
    search: Instant,
    hard: Instant,
}

/// A plan's (makespan, sum of costs).
pub(crate) type Key = (usize, u64);

/// Up to `rounds` rounds of [`post_optimise`], until one gains nothing; `spare_core`: a
/// second thread may help with the trip re-planning.
fn post_optimise_rounds(
    start: &World,
    goal: &[macc_world::Block],
    mut done: LowLevelPlan,
    budget: trip_replanning::Budget,
    rounds: usize,
    boosts: Option<BoostThresholds>,
    spare_core: SpareCore,
) -> LowLevelPlan {
    for _ in 0..rounds {
        let before = done.key();
        done = post_optimise(start, goal, done, budget, None, spare_core);
        if done.key() == before {
            break;
        }
    }
    // Then trip boosts, and if one helped the usual passes again (kept only if better, so
    // never worse than without).
    if let Some(t) = boosts {
        let passes = BoostPasses {
            early: done.makespan >= t.early,
            late: done.makespan >= t.late,
        };
        if passes.early || passes.late {
            done = post_optimise(start, goal, done, budget, Some(passes), spare_core);
        }
    }
    done
}

/// From which makespan on a plan gets each kind of trip boosts
/// ([`LowLevelOptions::early_boost_makespan`], [`LowLevelOptions::late_boost_makespan`]).
#[derive(Clone, Copy, Debug)]
struct BoostThresholds {
    early: usize,
    late: usize,
}

/// Which trip-boost passes [`post_optimise`] runs: every trip for an earlier block action
/// (`early`), the trips that end last for a lower (makespan, sum of costs) (`late`).
#[derive(Clone, Copy, Debug)]
struct BoostPasses {
    early: bool,
    late: bool,
}

/// Trip re-planning over a validated plan (see `improve.rs`): one pass that moves block
/// actions as early as the rest allows (so later ones can follow; the makespan never gets
/// worse, the sum of costs may), plain passes, trip merges, and one more plain pass. The result
/// is kept only if it validates and its (makespan, sum of costs) is lower.
fn post_optimise(
    start: &World,
    goal: &[macc_world::Block],
    mut done: LowLevelPlan,
    budget: trip_replanning::Budget,
    boosts: Option<BoostPasses>,
    spare_core: SpareCore,
) -> LowLevelPlan {
    let deadline = budget.deadline;
    if Instant::now() >= deadline {
        done.stats.time_limit_reached = true;
        return done;
    }
    let _span = tracing::info_span!(
        "post_optimise",
        boosts = ?boosts,
        makespan = done.makespan,
        alternative = ?done.stats.alternative
    )
    .entered();
    let robots: Vec<Vec<Action>> = done.plan.robots.iter().map(|r| r.actions.clone()).collect();
    let mut stats = Vec::new();
    let robots = if let Some(passes) = boosts {
        // Trip boosts alone (the plain passes gave all they could before): block actions
        // earlier, then the trips that end last; the usual passes follow only if one helped.
        let mut robots = robots;
        let mut helped = false;
        for (early, on) in [(true, passes.early), (false, passes.late)] {
            if on {
                let (r, s) =
                    trip_replanning::boost_pass(start, goal, robots, budget, early, spare_core);
                robots = r;
                helped |= s.improvements > 0;
                stats.push(s);
            }
        }
        if !helped {
            return done;
        }
        robots
    } else {
        robots
    };
    let (robots, s) = trip_replanning::improve(start, goal, robots, budget, 1, true, spare_core);
    stats.push(s);
    let (mut robots, s) = trip_replanning::improve(
        start,
        goal,
        robots,
        budget,
        IMPROVE_PASSES,
        false,
        spare_core,
    );
    stats.push(s);
    {
        // Last: merge trips (place, then walk on to a pick-up, or carry a picked-up block on to
        // its next place), then one plain pass for the others.
        let mut s = trip_replanning::ImproveStats::default();
        let fixed = trip_replanning::MergeSteps::Fixed;
        if trip_replanning::merge_trips(start, goal, &mut robots, budget, fixed, &mut s) {
            let (again, s2) =
                trip_replanning::improve(start, goal, robots, budget, 1, false, spare_core);
            robots = again;
            stats.push(s2);
        }
        stats.push(s);
    }
    done.stats.time_limit_reached |= Instant::now() >= deadline;
    for s in stats {
        done.stats.improve_trips += s.trips_replanned;
        done.stats.improve_changes += s.improvements;
        done.stats.improve_expansions += s.expansions;
    }
    keep_if_better(start, goal, &mut done, Plan::new(robots));
    done
}

/// Makes `plan` the plan of `done` if it validates with a lower (makespan, sum of costs), with
/// its figures (a merge can leave a robot with nothing to do) and the old key remembered as the
/// one before the post-optimisation.
fn keep_if_better(start: &World, goal: &[macc_world::Block], done: &mut LowLevelPlan, plan: Plan) {
    let key = (plan.makespan(), plan.sum_of_costs());
    if key < done.key() && macc_world::validate(start, goal, &plan).is_ok() {
        if done.stats.before_improve.is_none() {
            done.stats.before_improve = Some(done.key());
        }
        (done.makespan, done.sum_of_costs) = key;
        done.robots_used = plan.robots_used();
        done.plan = plan;
    }
}

/// Passes of trip re-planning over the whole plan (a pass stops the loop if it changes nothing).
const IMPROVE_PASSES: usize = 2;

impl<'g> Run<'g> {
    fn new(
        start: &World,
        graph: &'g ActionGraph,
        options: &LowLevelOptions,
        deadlines: Deadlines,
        sequential_only: bool,
    ) -> Self {
        let robots = match options.fleet {
            Fleet::Auto => Vec::new(),
            // More robots than tasks are never all used: at any round, the robots not used
            // yet outnumber the tasks left, and unused robots are all alike (at the depot from
            // t = 0). So the fleet is cut to the number of tasks, which keeps a fleet of
            // billions from being allocated and walked through in every round.
            Fleet::Limited(n) => vec![Robot::default(); n.get().min(graph.len().max(1))],
        };
        Run {
            graph,
            options: options.clone(),
            deadlines,
            committed: Committed::new(start),
            robots,
            action_step: vec![None; graph.len()],
            reports: Vec::new(),
            stats: LowLevelStats::default(),
            sequential_only,
        }
    }

    /// The plan round by round; `None` if the hard deadline passed first.
    fn solve(mut self) -> Option<LowLevelPlan> {
        for (index, round) in self.graph.rounds().into_iter().enumerate() {
            // One span per round (and its sub-rounds), so traces show where the time goes.
            let _span = tracing::info_span!("round", index, tasks = round.len()).entered();
            let mut remaining = round;
            while !remaining.is_empty() {
                if self.past_hard_deadline() {
                    return None;
                }
                remaining = self.sub_round(remaining);
            }
        }
        (!self.past_hard_deadline()).then(|| self.finish())
    }

    fn past_hard_deadline(&self) -> bool {
        Instant::now() >= self.deadlines.hard
    }

    /// Plans the tasks one at a time (prioritized), in a topological order that takes the task
    /// with the longest chain of descendants first (ties: lower ADG round, then index).
    /// `None` if the search deadline passed first (the plan would only be sequentialised).
    fn solve_ordered(mut self, timed: bool) -> Option<LowLevelPlan> {
        let n = self.graph.len();
        let mut tail = vec![0u64; n];
        for k in (0..n).rev() {
            // Task indices are a topological order (the high level's sequence). Timed: the
            // steps from the block action to the end, if each child acts one step after it and
            // the last robot walks its ADG trip back; otherwise the number of tasks.
            let trip = &self.graph.trips()[k];
            let back = trip.cost() - trip.action_step() as u64;
            let own = if timed { back } else { 1 };
            tail[k] = self
                .graph
                .successors(k)
                .iter()
                .map(|&s| tail[s] + 1)
                .max()
                .unwrap_or(0)
                .max(own);
        }
        let mut missing: Vec<usize> = (0..n).map(|k| self.graph.predecessors(k).len()).collect();
        let mut ready: Vec<usize> = (0..n).filter(|&k| missing[k] == 0).collect();
        while !ready.is_empty() {
            let (pos, &k) = ready
                .iter()
                .enumerate()
                .min_by_key(|&(_, &k)| (std::cmp::Reverse(tail[k]), self.graph.round_of(k), k))
                .expect("non-empty");
            ready.swap_remove(pos);
            if Instant::now() >= self.deadlines.search {
                return None;
            }
            let began = Instant::now();
            let r = self.pick_robot(k);
            let mut stats = RoundStats::default();
            let method = self.prioritized(&[k], &[r], &[0], &mut stats);
            stats.cbs_seconds = began.elapsed().as_secs_f64();
            self.stats.low_level_expansions += stats.low_level_expansions;
            self.stats.cbs_seconds += stats.cbs_seconds;
            match method {
                RoundMethod::Cbs | RoundMethod::Prioritized => self.stats.rounds_prioritized += 1,
                RoundMethod::Sequential => self.stats.rounds_sequential += 1,
            }
            self.stats.per_round.push(stats);
            let actions = &self.robots[r].actions;
            self.reports.push(RoundReport {
                tasks: vec![k],
                robots: vec![r],
                start_time: actions
                    .iter()
                    .rposition(|a| matches!(a, Action::Enter { .. }))
                    .unwrap_or(0) as u64,
                end_time: self.robots[r].available(),
                cbs_nodes: 0,
                seconds: began.elapsed().as_secs_f64(),
                method,
                fallback_reason: None,
            });
            for s in self.graph.successors(k) {
                missing[s] -= 1;
                if missing[s] == 0 {
                    ready.push(s);
                }
            }
        }
        Some(self.finish())
    }

    /// The robot for task `k` planned alone: the one with the earliest estimated completion
    /// (ties: an existing robot, lower index); with [`Fleet::Auto`] possibly a fresh one.
    fn pick_robot(&mut self, k: usize) -> usize {
        let existing = self.robots.len();
        let fresh = matches!(self.options.fleet, Fleet::Auto);
        let best = (0..existing)
            .map(|r| (self.estimate(k, self.robots[r].available()), r))
            .min();
        let fresh_estimate = self.estimate(k, 0);
        match best {
            Some((e, r)) if !fresh || e <= fresh_estimate => r,
            _ => {
                self.robots.push(Robot::default());
                existing
            }
        }
    }

    fn finish(self) -> LowLevelPlan {
        let plan = Plan::new(self.robots.iter().map(|r| r.actions.clone()).collect());
        let robots_used = plan.robots_used();
        LowLevelPlan {
            makespan: plan.makespan(),
            sum_of_costs: plan.sum_of_costs(),
            robots_used,
            plan,
            rounds: self.reports,
            stats: self.stats,
        }
    }

    /// The earliest step of task `k`'s block action (its ADG parents' steps + 1).
    fn earliest(&self, k: usize) -> Time {
        self.graph
            .predecessors(k)
            .iter()
            .map(|&p| self.action_step[p].expect("parents are planned in earlier rounds") + 1)
            .max()
            .unwrap_or(0)
    }

    /// Estimated completion time of task `k` by a robot available at `avail`.
    fn estimate(&self, k: usize, avail: Time) -> Time {
        let trip = &self.graph.trips()[k];
        let to = trip.action_step() as Time;
        let back = trip.cost() - to - 1;
        (avail + to).max(self.earliest(k)) + 1 + back
    }

    /// Plans one sub-round from `tasks` (as many as free robots allow); returns the rest.
    fn sub_round(&mut self, tasks: Vec<usize>) -> Vec<usize> {
        let began = Instant::now();
        // Candidate robots: the fleet, plus (Auto) one fresh robot per task after it.
        let existing = self.robots.len();
        let fresh = match self.options.fleet {
            Fleet::Auto => tasks.len(),
            Fleet::Limited(_) => 0,
        };
        let pool = existing + fresh;
        let avail = |r: usize| -> Time {
            if r < existing {
                self.robots[r].available()
            } else {
                0
            }
        };
        // With fewer robots than tasks: the tasks that could finish first (ties: index).
        let mut chosen = tasks.clone();
        let mut rest = Vec::new();
        if tasks.len() > pool {
            let best_avail = (0..pool).map(avail).min().unwrap_or(0);
            chosen.sort_by_key(|&k| (self.estimate(k, best_avail), k));
            rest = chosen.split_off(pool);
            chosen.sort_unstable();
            rest.sort_unstable();
        }
        let costs = macc_alloc::CostMatrix::from_fn(chosen.len(), pool, |t, r| {
            Some(self.estimate(chosen[t], avail(r)))
        });
        let assignment = match macc_alloc::min_max_assignment(&costs) {
            Ok(a) => a.agents().to_vec(),
            // Cannot happen (pool >= tasks, every entry possible); fall back to robot order.
            Err(_) => (0..chosen.len()).collect(),
        };
        let mut robot_of = Vec::with_capacity(chosen.len());
        for &r in &assignment {
            if r < existing {
                robot_of.push(r);
            } else {
                robot_of.push(self.robots.len());
                self.robots.push(Robot::default());
            }
        }
        let allocation_seconds = began.elapsed().as_secs_f64();
        let mut round_stats = RoundStats {
            allocation_seconds,
            ..RoundStats::default()
        };
        let searched = Instant::now();
        let (method, cbs_nodes, fallback_reason) =
            self.solve_group(&chosen, &robot_of, &mut round_stats);
        round_stats.cbs_seconds = searched.elapsed().as_secs_f64();
        self.stats.allocation_seconds += allocation_seconds;
        self.stats.cbs_seconds += round_stats.cbs_seconds;
        self.stats.cbs_nodes += round_stats.cbs_nodes;
        self.stats.low_level_expansions += round_stats.low_level_expansions;
        match method {
            RoundMethod::Cbs => self.stats.rounds_cbs += 1,
            RoundMethod::Prioritized => self.stats.rounds_prioritized += 1,
            RoundMethod::Sequential => self.stats.rounds_sequential += 1,
        }
        self.stats.per_round.push(round_stats);
        let start_time = robot_of
            .iter()
            .filter_map(|&r| {
                self.robots[r]
                    .actions
                    .iter()
                    .rposition(|a| matches!(a, Action::Enter { .. }))
                    .map(|i| i as u64)
            })
            .min()
            .unwrap_or(0);
        let end_time = robot_of
            .iter()
            .map(|&r| self.robots[r].available())
            .max()
            .unwrap_or(0);
        self.reports.push(RoundReport {
            tasks: chosen,
            robots: robot_of,
            start_time,
            end_time,
            cbs_nodes: cbs_nodes as usize,
            seconds: began.elapsed().as_secs_f64(),
            method,
            fallback_reason,
        });
        rest
    }

    fn spec(&self, k: usize, robot: usize) -> TaskSpec {
        TaskSpec {
            action: self.graph.actions()[k],
            start: self.robots[robot].available(),
            earliest: self.earliest(k),
            trip_len: self.graph.trips()[k].cost(),
        }
    }

    /// The cells of the blocks of the tasks not planned yet, outside `tasks`.
    fn future_cells(&self, tasks: &[usize]) -> Option<macc_world::Occupancy> {
        let mut occ = macc_world::Occupancy::empty(self.committed.dims());
        for (k, a) in self.graph.actions().iter().enumerate() {
            if self.action_step[k].is_none() && !tasks.contains(&k) {
                occ.set_block(&a.block(), true);
            }
        }
        Some(occ)
    }

    /// The expansion cap of one search in a round's CBS (at most the general one).
    fn round_expansions(&self) -> usize {
        let cells = self.committed.dims().cell_count();
        self.options
            .round_expansions_per_cell
            .saturating_mul(cells)
            .min(self.options.max_low_level_expansions)
    }

    fn cbs_config(&self, max_nodes: usize, max_expansions: usize) -> Option<CbsConfig> {
        let left = self
            .deadlines
            .search
            .checked_duration_since(Instant::now())?;
        Some(CbsConfig {
            // The domain's weighted costs: earliest block action, then earliest return.
            objective: Objective::SumOfCosts,
            limits: Limits {
                max_nodes: Some(max_nodes as u64),
                time: Some(left),
                low_level_expansions: Some(max_expansions as u64),
            },
            bypass: true,
            prioritize_conflicts: false,
        })
    }

    /// Solves and commits tasks `tasks` with robots `robots`; returns the method, the CBS nodes
    /// and why CBS did not do it.
    fn solve_group(
        &mut self,
        tasks: &[usize],
        robots: &[usize],
        stats: &mut RoundStats,
    ) -> (RoundMethod, u64, Option<String>) {
        let specs: Vec<TaskSpec> = tasks
            .iter()
            .zip(robots)
            .map(|(&k, &r)| self.spec(k, r))
            .collect();
        let reason;
        if self.sequential_only {
            reason = Some("sequential re-plan after an invalid plan".to_string());
        } else if let Some(config) =
            self.cbs_config(self.options.max_cbs_nodes, self.round_expansions())
        {
            let mut domain = RoundDomain::new(&self.committed, &specs);
            domain.weighted = true;
            domain.future = self.future_cells(tasks);
            let result = macc_cbs::cbs(&domain, &config);
            self.stats.conflicts.add(domain.splits());
            stats.cbs_nodes += result.stats.high_level_generated;
            stats.low_level_expansions += result.stats.low_level_expansions;
            match result.outcome {
                Outcome::Solved(solution) => {
                    let planned: Vec<(Time, Vec<Action>)> = solution
                        .paths
                        .iter()
                        .enumerate()
                        .map(|(a, p)| (p.start_time, domain.actions(a, p)))
                        .collect();
                    drop(domain);
                    for (i, (start, actions)) in planned.into_iter().enumerate() {
                        self.commit(tasks[i], robots[i], start, actions);
                    }
                    return (RoundMethod::Cbs, stats.cbs_nodes, None);
                }
                Outcome::Infeasible => reason = Some("CBS found no joint plan".to_string()),
                Outcome::LimitReached { which } => {
                    reason = Some(format!("CBS limit: {}", limit_name(which)));
                }
            }
        } else {
            self.stats.time_limit_reached = true;
            reason = Some("time limit reached".to_string());
        }
        // Prioritized: one agent at a time, in order of estimated completion.
        let mut order: Vec<usize> = (0..tasks.len()).collect();
        order.sort_by_key(|&i| (self.estimate(tasks[i], specs[i].start), tasks[i]));
        // Try the order and its reverse; keep the better (latest action step, then latest
        // return, then sum of action steps).
        // Past the search deadline the tasks are sequentialised: one order, no snapshot.
        let mut orders = vec![order.clone()];
        if order.len() > 1 && !self.sequential_only && Instant::now() < self.deadlines.search {
            orders.push(order.iter().rev().copied().collect());
        }
        if orders.len() == 1 {
            let method = self.prioritized(tasks, robots, &orders[0], stats);
            return (method, stats.cbs_nodes, reason);
        }
        let snapshot = (
            self.committed.clone(),
            self.robots.clone(),
            self.action_step.clone(),
        );
        let mut best: Option<((Time, Time, Time), usize)> = None;
        let mut method_best = RoundMethod::Prioritized;
        // The state after the best order so far, if it is not the current one.
        let mut kept = None;
        for (oi, order) in orders.iter().enumerate() {
            if oi > 0 {
                let (c, r, a) = snapshot.clone();
                let done = (
                    std::mem::replace(&mut self.committed, c),
                    std::mem::replace(&mut self.robots, r),
                    std::mem::replace(&mut self.action_step, a),
                );
                if best.is_some_and(|(_, b)| b == oi - 1) {
                    kept = Some(done);
                }
            }
            let method = self.prioritized(tasks, robots, order, stats);
            let score = (
                tasks
                    .iter()
                    .filter_map(|&k| self.action_step[k])
                    .max()
                    .unwrap_or(0),
                robots
                    .iter()
                    .map(|&r| self.robots[r].available())
                    .max()
                    .unwrap_or(0),
                tasks.iter().filter_map(|&k| self.action_step[k]).sum(),
            );
            if best.is_none_or(|(b, _)| score < b) {
                best = Some((score, oi));
                method_best = method;
                kept = None;
            }
        }
        if let Some(state) = kept {
            // An earlier order was the best: back to its state.
            (self.committed, self.robots, self.action_step) = state;
        }
        (method_best, stats.cbs_nodes, reason)
    }

    /// Plans and commits `tasks` one at a time in `order` (indices into `tasks`).
    fn prioritized(
        &mut self,
        tasks: &[usize],
        robots: &[usize],
        order: &[usize],
        stats: &mut RoundStats,
    ) -> RoundMethod {
        let mut method = RoundMethod::Prioritized;
        for &i in order {
            if self.past_hard_deadline() {
                // The caller abandons the plan.
                return RoundMethod::Sequential;
            }
            let spec = self.spec(tasks[i], robots[i]);
            let mut done = false;
            if !self.sequential_only
                && let Some(config) = self.cbs_config(1, self.options.max_low_level_expansions)
            {
                let mut domain = RoundDomain::new(&self.committed, &[spec]);
                domain.weighted = true;
                domain.future = self.future_cells(tasks);
                let result = macc_cbs::cbs(&domain, &config);
                stats.low_level_expansions += result.stats.low_level_expansions;
                if let Outcome::Solved(solution) = result.outcome {
                    let p = &solution.paths[0];
                    let actions = domain.actions(0, p);
                    let start = p.start_time;
                    drop(domain);
                    self.commit(tasks[i], robots[i], start, actions);
                    done = true;
                }
            }
            if !done {
                method = RoundMethod::Sequential;
                let start = self.committed.end().max(spec.start);
                let actions = self.graph.trips()[tasks[i]].actions.clone();
                self.commit(tasks[i], robots[i], start, actions);
            }
        }
        method
    }

    /// Appends `actions` (first in step `start`) to robot `robot`'s plan as task `k`.
    fn commit(&mut self, k: usize, robot: usize, start: Time, actions: Vec<Action>) {
        let r = &mut self.robots[robot];
        debug_assert!(r.available() <= start);
        while r.available() < start {
            r.actions.push(Action::Wait);
        }
        let step = actions
            .iter()
            .position(|a| matches!(a, Action::Place(_) | Action::Pickup(_)))
            .expect("a task's path contains its block action");
        self.action_step[k] = Some(start + step as Time);
        self.committed.commit(start, &actions);
        // Leading waits cost nothing; drop trailing waits so availability is the return time.
        let mut actions = actions;
        while actions.last() == Some(&Action::Wait) {
            actions.pop();
        }
        r.actions.extend(actions);
    }
}

fn limit_name(l: Limit) -> &'static str {
    match l {
        Limit::HighLevelNodes => "constraint-tree nodes",
        Limit::Time => "time",
        Limit::LowLevelExpansions => "single-agent expansions",
    }
}
