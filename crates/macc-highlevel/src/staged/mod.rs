//! Staged planning: the goal split into parts that are built one after another, each part planned
//! from the world the earlier ones left.
//!
//! The parts are the goal's connected components — of blocks sharing a face, or, when that
//! fails, of blocks resting on each other (see [`Split`]) — in an order that keeps the later
//! parts placeable, and within a component its levels from the bottom up. A stage's goal is every
//! block of the earlier parts and of its own; a stage that ends a component must also leave no
//! scaffolding, the others may keep theirs for the next stage (a staircase often serves several
//! levels). Each stage runs the portfolio of passes with bounded budgets and the bounded A* of the
//! improvement step; when a stage fails, the staged plan fails and the caller goes on with the
//! search over the whole goal.
//!
//! A level whose last block needs a climb that the estimates miss ([`last_block_climb`]) is
//! planned in three steps: a stage that builds the climb (its cubes are that stage's goal), the
//! level without that block (recursively, with the climb kept), then the block. The estimates
//! let each block of a level be placed from the cells of the others, so when three long blocks
//! lie side by side (the middle one has no access location of its own; the outer one placed
//! last can only be reached from outside, high up, past the others) every estimate stays low
//! and the search wanders; the climb built on purpose turns the level into easy stages.
//!
//! A large goal is first planned one block at a time (`blocks.rs`, [`plan_block_by_block`]):
//! its first sequence within seconds; the plan by parts then only looks for a shorter one.
//!
//! A large goal ([`Scale::Large`]) plans its stages with the greedy passes of the portfolio's
//! first round only, with small expansion caps and no improvement step (over a large world an
//! expansion that evaluates every child costs tens of milliseconds, and a stage the greedy
//! passes miss is better planned another way). A clean-up that fails is planned together with
//! the stages before it; a part that still fails is planned again with the stages that prune
//! burying a scaffold under a goal block; and the failure names the part
//! ([`StagedFailure::Unsolved`]) so that the caller can build that part earlier.

mod blocks;
mod climb;
mod congruence;
mod parts;
#[cfg(test)]
mod tests;

pub(crate) use blocks::plan_block_by_block;
pub(crate) use parts::{StageGoal, build_order, split_order, stage_goals, stages_in_order};

use crate::astar::{Stage, run_pass};
use crate::improvement::{BoundedCaps, BoundedImprovement};
use crate::options::{Focus, HeuristicKind, Pass, SearchMode, SearchOptions, Strategy};
use crate::problem::{Limit, Outcome, Problem, SearchStats, scaffolds_left};
use climb::last_block_climb;
use congruence::{Isometry, carried_over};
use macc_world::{BlockAction, Cell, Occupancy};
use std::time::Instant;

/// Most expansions of one pass in a stage (the portfolio's unbounded last pass included).
const STAGE_PASS_EXPANSIONS: usize = 6_000;
/// Most expansions of one pass in a stage of a large goal: the stages its passes solve take a
/// few dozen, and a stage they do not solve is better planned another way (merged with the
/// stages before it, without burying, or with its part built earlier) than searched longer.
const LARGE_STAGE_PASS_EXPANSIONS: usize = 300;
/// The same for a pass on the pose estimate, whose evaluation over a large world costs tens of
/// times the column estimate's.
const LARGE_STAGE_POSE_PASS_EXPANSIONS: usize = 40;
/// Most expansions of all stages' passes together: past them the caller's search over the whole
/// goal takes over. A large goal gets [`LARGE_STAGED_EXPANSIONS_PER_BLOCK`] per goal block when
/// that is more.
const STAGED_EXPANSIONS: usize = 20_000;
/// Expansions per goal block of all stages' passes together, for a large goal.
const LARGE_STAGED_EXPANSIONS_PER_BLOCK: usize = 400;

/// From this many goal blocks on, a goal is [`Scale::Large`].
pub(crate) const LARGE_GOAL_BLOCKS: usize = 40;

/// How a staged plan adapts to the size of the goal.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Scale {
    /// Fewer than [`LARGE_GOAL_BLOCKS`] goal blocks: every stage runs all the portfolio's passes,
    /// and a failed part ends the staged plan.
    Small,
    /// [`LARGE_GOAL_BLOCKS`] goal blocks or more: the stages skip the passes that offer scaffolds
    /// everywhere, and a failed part is planned again with burying pruned before the plan fails.
    Large,
}

impl Scale {
    /// The scale of `problem`'s goal.
    pub(crate) fn of(problem: &Problem) -> Scale {
        if problem.goal().len() >= LARGE_GOAL_BLOCKS {
            Scale::Large
        } else {
            Scale::Small
        }
    }
}

/// Whether a stage's searches prune the states that bury a scaffold (see `Stage::strict`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Burying {
    /// As the stage is made: pruned only around a climb built on purpose.
    AsMade,
    /// Pruned in every stage (a large goal's part planned again).
    Pruned,
}
/// Most sequence checks of the plan-space shortening of a part that a later congruent part may
/// take over (see [`plan_staged`]).
const PART_SHORTEN_CHECKS: usize = 20_000;
/// Most expansions of a stage's improvement step.
const STAGE_IMPROVEMENT_EXPANSIONS: usize = 20_000;

/// Why a staged plan was not found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum StagedFailure {
    /// A stage of part `part` (its index in the build order) was not solved within its budgets:
    /// the search over the whole goal goes on.
    Unsolved {
        /// The part that failed.
        part: usize,
    },
    /// A limit of the whole search (time, memory, nodes) stopped a stage.
    Stopped(Limit),
}

/// A stage's sequence, its root estimate and the expansions its passes spent.
type Solved = (Vec<BlockAction>, u32, usize);

/// Plans the stages one after another; fails when a stage is not solved within its budgets
/// ([`StagedFailure`]).
///
/// A part congruent to an earlier one (the same blocks after a horizontal rotation or
/// reflection and a translation) also gets the earlier part's sequence carried over by that
/// isometry ([`carried_over`]): when it is executable where the part is built and leaves the
/// later blocks placeable, the shorter of it and the part's own stages wins (and it stands in
/// for a part whose stages fail). A staircase on the open side of the first of two towers is
/// there on the open side of the second as well, where a search that starts next to the first
/// tower may climb on it instead.
pub(crate) fn plan_staged(
    problem: &Problem,
    options: &SearchOptions,
    goals: &[StageGoal],
    start: Instant,
    stats: &mut SearchStats,
) -> Result<Vec<BlockAction>, StagedFailure> {
    let goal = problem.goal();
    let dims = problem.dims();
    let mut done: Vec<BlockAction> = Vec::new();
    let mut planner = Planner {
        problem,
        options,
        start,
        stats,
        left: match Scale::of(problem) {
            Scale::Small => STAGED_EXPANSIONS,
            Scale::Large => STAGED_EXPANSIONS.max(LARGE_STAGED_EXPANSIONS_PER_BLOCK * goal.len()),
        },
        scale: Scale::of(problem),
        burying: Burying::AsMade,
    };
    // The parts: their stages (`goals[k..=end]`, the last one clean) and their blocks.
    let mut spans: Vec<(usize, usize, Vec<usize>)> = Vec::new();
    let mut k = 0;
    while k < goals.len() {
        let end = (k..goals.len())
            .find(|&i| goals[i].clean)
            .unwrap_or(goals.len() - 1);
        let members: Vec<usize> = (0..goal.len())
            .filter(|&i| goals[end].active[i] && (k == 0 || !goals[k - 1].active[i]))
            .collect();
        spans.push((k, end, members));
        k = end + 1;
    }
    // The parts built so far: their blocks and their sequences.
    let mut parts: Vec<(Vec<usize>, Vec<BlockAction>)> = Vec::new();
    for (p, (k, end, members)) in spans.iter().enumerate() {
        let (k, end) = (*k, *end);
        let reused = carried_over(problem, &parts, members, &done, &goals[end].active);
        let part_start = done.len();
        let mut planned = planner.plan_part(&goals[k..=end], &mut done);
        if matches!(planned, Err(StagedFailure::Unsolved { .. }))
            && planner.scale == Scale::Large
            && reused.is_none()
        {
            // Planned again from where the part started, never burying a scaffold: a scaffold
            // left under a goal block makes the part's clean-up impossible.
            done.truncate(part_start);
            planner.burying = Burying::Pruned;
            planned = planner.plan_part(&goals[k..=end], &mut done);
            planner.burying = Burying::AsMade;
        }
        match planned {
            Ok(()) => {}
            Err(e @ StagedFailure::Stopped(_)) => return Err(e),
            Err(StagedFailure::Unsolved { .. }) if reused.is_none() => {
                return Err(StagedFailure::Unsolved { part: p });
            }
            Err(StagedFailure::Unsolved { .. }) => done.truncate(part_start),
        }
        // A part whose sequence a later congruent part may take over is shortened first, over
        // its stages together (pairs kept from one stage to a later one, blocks moved across
        // stages), so that the later part starts from the short sequence.
        let congruent_later = spans[p + 1..]
            .iter()
            .any(|(_, _, later)| !Isometry::mapping(goal, members, later).is_empty());
        if congruent_later && done.len() > part_start {
            let own = done.split_off(part_start);
            let own = if part_start == 0 {
                // Part of building the staged plan, like its stages' searches: within the whole
                // time budget (its count of checks normally ends it well before).
                let deadline = start.checked_add(options.budget.time_limit);
                crate::polish::shorten(dims, goal, own, PART_SHORTEN_CHECKS, deadline)
            } else {
                crate::polish::drop_unneeded_suffix(dims, goal, &done, own)
            };
            done.extend(own);
        }
        if let Some(seq) = reused
            && (done.len() == part_start || seq.len() < done.len() - part_start)
        {
            done.truncate(part_start);
            done.extend(seq);
        }
        parts.push((members.clone(), done[part_start..].to_vec()));
    }
    Ok(done)
}

/// The searches of a staged plan: what its stages share.
pub(crate) struct Planner<'a> {
    problem: &'a Problem,
    options: &'a SearchOptions,
    /// When the whole search started (its time budget counts from there).
    start: Instant,
    /// The whole search's counters.
    stats: &'a mut SearchStats,
    /// The expansions the stages' passes may still make, together.
    left: usize,
    /// Which passes the stages run.
    scale: Scale,
    /// Whether the stages prune burying a scaffold.
    burying: Burying,
}

/// Which of a stage's passes run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum StagePasses {
    /// Only the first (cheap, greedy) one.
    First,
    /// All of [`stage_passes`].
    All,
}

impl Planner<'_> {
    /// Plans one part's stages after `done`, appending their actions to it (on an error, `done`
    /// may hold some of the part's stages).
    fn plan_part(
        &mut self,
        goals: &[StageGoal],
        done: &mut Vec<BlockAction>,
    ) -> Result<(), StagedFailure> {
        // Where each stage started.
        let mut marks = Vec::with_capacity(goals.len());
        'stages: for (i, g) in goals.iter().enumerate() {
            marks.push(done.len());
            let planned = self.plan_level(g, &[], done);
            tracing::debug!(
                blocks = g.active.iter().filter(|&&a| a).count(),
                clean = g.clean,
                ?planned,
                actions = done.len(),
                expansions_left = self.left,
                seconds = self.start.elapsed().as_secs_f64(),
                "stage"
            );
            if planned.map_err(StagedFailure::Stopped)? {
                continue;
            }
            // Within the first half of the time budget: the merged searches are the dearest.
            let early = self.start.elapsed() < self.options.budget.time_limit / 2;
            if self.scale == Scale::Large && g.clean && early {
                // A clean-up that fails (a scaffold no robot can take away once the level is
                // built) is planned together with the stage before it, then with the whole part:
                // one search that may take the scaffolds away before the blocks that trap them
                // (its first pass only: over a whole part the others cost seconds).
                let mut merged_from = vec![i.saturating_sub(1), 0];
                merged_from.dedup();
                for from in merged_from.into_iter().filter(|&f| f < i) {
                    done.truncate(marks[from]);
                    let planned = self.plan_stage(g, &[], StagePasses::First, done);
                    tracing::debug!(from, ?planned, "clean-up merged with earlier stages");
                    if planned.map_err(StagedFailure::Stopped)? {
                        continue 'stages;
                    }
                }
            }
            return Err(StagedFailure::Unsolved { part: 0 });
        }
        Ok(())
    }

    /// Plans stage `g` after `done` and appends its actions; `false` when it fails.
    ///
    /// When the stage's last block needs a climb that the estimates cannot see
    /// ([`last_block_climb`]), the climb is built first, by a stage whose goal is its cubes (see
    /// [`Stage::requiring`]); then the stage's other blocks are planned (the same way, so the
    /// block last among them may get its own climb), and the block the climb is for comes last.
    /// Every one of those stages must keep the climbs built for it (`keep`): the estimates count
    /// a scaffold as a REMOVE to come, so a search would otherwise take the climb away before the
    /// block that needs it. When any of it fails, the stage is planned as usual from where it
    /// started.
    fn plan_level(
        &mut self,
        g: &StageGoal,
        keep: &[Cell],
        done: &mut Vec<BlockAction>,
    ) -> Result<bool, Limit> {
        let (problem, options) = (self.problem, self.options);
        if !g.clean
            && let Some((climb, last)) = last_block_climb(problem, done, &g.active)
        {
            // The stage's first (cheap, greedy) pass first: where it finds the stage, the stage
            // is planned as it was without the climb (the bound says only that the estimates are
            // low, not that the search fails).
            if self.plan_stage(g, keep, StagePasses::First, done)? {
                return Ok(true);
            }
            let world = crate::polish::world_after(problem.dims(), done, &[])
                .expect("the empty suffix is executable");
            // The blocks already there stay the goal; the climb's cubes are added to it.
            let earlier: Vec<bool> = (problem.goal().iter().enumerate())
                .map(|(i, b)| g.active[i] && b.cells().all(|c| world.is_filled(c)))
                .collect();
            let mut kept = keep.to_vec();
            kept.extend(climb.iter().filter(|c| !keep.contains(c)));
            let build = Stage::after(problem, done, earlier, false).requiring(problem, &kept);
            if let Some(build) = build
                && let Some((actions, _, _)) =
                    self.solve_stage(&stage_passes(options, self.scale), &build)?
            {
                // Not shortened here: its scaffolds are what the rest needs (the whole sequence
                // loses what it does not need at the end).
                let mut with = done.clone();
                with.extend(actions);
                let mut rest = g.clone();
                rest.active[last] = false;
                if self.plan_level(&rest, &kept, &mut with)?
                    && self.plan_stage(g, keep, StagePasses::All, &mut with)?
                {
                    *done = with;
                    return Ok(true);
                }
            }
        }
        self.plan_stage(g, keep, StagePasses::All, done)
    }

    /// Plans stage `g` after `done`, ending with the scaffolds in `keep`, and appends its actions;
    /// `false` when none of the `passes` solves it.
    fn plan_stage(
        &mut self,
        g: &StageGoal,
        keep: &[Cell],
        passes: StagePasses,
        done: &mut Vec<BlockAction>,
    ) -> Result<bool, Limit> {
        let (problem, options) = (self.problem, self.options);
        let dims = problem.dims();
        let mut stage = Stage::after(problem, done, g.active.clone(), g.clean);
        if self.burying == Burying::Pruned {
            stage.strict = true;
        }
        let stage = if keep.is_empty() {
            stage
        } else {
            match stage.requiring(problem, keep) {
                Some(stage) => stage,
                None => return Ok(false),
            }
        };
        let mut passes_run = stage_passes(options, self.scale);
        if passes == StagePasses::First {
            passes_run.truncate(1);
        }
        let Some((actions, root, expanded)) = self.solve_stage(&passes_run, &stage)? else {
            if tracing::enabled!(tracing::Level::DEBUG) {
                self.explain_failure(g, done);
            }
            return Ok(false);
        };
        let actions = crate::polish::drop_unneeded_suffix(dims, problem.goal(), done, actions);
        let cost = (actions.len() + scaffolds_left(problem, done, &actions)) as u32;
        // A large goal's stages keep what their passes find: an expansion of the improvement
        // step's A* evaluates every child, which over a large world costs tens of milliseconds.
        let actions = if cost > root && self.scale == Scale::Small {
            let budget = (3 * expanded)
                .max(1000 * (cost - root) as usize)
                .min(STAGE_IMPROVEMENT_EXPANSIONS);
            let mut half = options.clone();
            half.budget.time_limit /= 2;
            let bounded = BoundedImprovement {
                stage: &stage,
                done,
                root,
                caps: BoundedCaps {
                    total: budget,
                    cones: budget,
                },
            };
            bounded.run(problem, &half, actions, self.start, self.stats)
        } else {
            actions
        };
        done.extend(actions);
        Ok(true)
    }

    /// Logs (at debug level) what a failed stage `g` after `done` asked for: each of its blocks
    /// not yet there, whether the world allows it now, and which unplaced goal blocks it would
    /// make impossible to place once there.
    fn explain_failure(&self, g: &StageGoal, done: &[BlockAction]) {
        let problem = self.problem;
        let Some(world) = crate::polish::world_after(problem.dims(), done, &[]) else {
            return;
        };
        let active_placed = |i: usize| problem.goal()[i].cells().all(|c| world.is_filled(c));
        let placed: Vec<bool> = (0..problem.goal().len()).map(active_placed).collect();
        let mut placed_goal = Occupancy::empty(problem.dims());
        for (i, b) in problem.goal().iter().enumerate() {
            if placed[i] {
                placed_goal.set_block(b, true);
            }
        }
        for (i, b) in problem.goal().iter().enumerate() {
            if !g.active[i] || placed[i] {
                continue;
            }
            let mut after = placed_goal.clone();
            after.set_block(b, true);
            let forbids: Vec<usize> = (0..problem.goal().len())
                .filter(|&j| j != i && !placed[j])
                .filter(|&j| crate::problem::goal_blocks_forbid(&after, &problem.goal()[j]))
                .collect();
            tracing::debug!(
                block = i,
                at = %b,
                now = ?macc_world::placeability(&world, b),
                ?forbids,
                "failed stage's block"
            );
        }
    }

    /// Runs the stage's passes until one solves it ([`Solved`]); `None` when none does within the
    /// budgets.
    fn solve_stage(&mut self, passes: &[Pass], stage: &Stage) -> Result<Option<Solved>, Limit> {
        let (problem, options) = (self.problem, self.options);
        let mut expanded = 0usize;
        for pass in passes {
            if self.left == 0 {
                return Ok(None);
            }
            let pose = pass.heuristic.unwrap_or(options.heuristic) == HeuristicKind::PoseStaircase;
            let cap = match self.scale {
                Scale::Small => STAGE_PASS_EXPANSIONS,
                Scale::Large if pose => LARGE_STAGE_POSE_PASS_EXPANSIONS,
                Scale::Large => LARGE_STAGE_PASS_EXPANSIONS,
            };
            let pass = Pass {
                max_expansions: pass.max_expansions.min(cap).min(self.left),
                ..*pass
            };
            let (outcome, pass_stats) = run_pass(problem, options, &pass, self.start, None, stage);
            tracing::trace!(
                ?pass,
                solved = matches!(outcome, Outcome::Solved(_)),
                expanded = pass_stats.expanded,
                generated = pass_stats.generated,
                seconds = self.start.elapsed().as_secs_f64(),
                "stage pass"
            );
            expanded += pass_stats.expanded;
            self.left = self.left.saturating_sub(pass_stats.expanded);
            self.stats.absorb_counts(&pass_stats);
            match outcome {
                Outcome::Solved(actions) => {
                    return Ok(Some((actions, pass_stats.root_estimate, expanded)));
                }
                Outcome::OutOfBudget(l @ (Limit::Time | Limit::Memory | Limit::Nodes)) => {
                    return Err(l);
                }
                _ => {}
            }
        }
        Ok(None)
    }
}

/// The cells of the goal blocks in `active` (what stays forever once they are placed), when the
/// world holds them.
fn goal_only(problem: &Problem, world: &Occupancy, active: &[bool]) -> Occupancy {
    let mut placed = Occupancy::empty(problem.dims());
    for (i, b) in problem.goal().iter().enumerate() {
        if active[i] && b.cells().all(|c| world.is_filled(c)) {
            placed.set_block(b, true);
        }
    }
    placed
}

/// The portfolio's passes, with a greedy pass on the pose estimate's climb second: a stage's
/// last blocks are often high ones whose staircase the column estimate misjudges. At
/// [`Scale::Large`], only the greedy ones of the first [`LARGE_STAGE_PASSES`]: they evaluate
/// children one at a time (lazily), where a weighted pass evaluates all of them.
fn stage_passes(options: &SearchOptions, scale: Scale) -> Vec<Pass> {
    let mut passes = match &options.strategy {
        Strategy::Portfolio(passes) => passes.clone(),
        Strategy::SinglePass(_) => Vec::new(),
    };
    if scale == Scale::Large {
        passes.truncate(LARGE_STAGE_PASSES);
        passes.retain(|p| p.mode == SearchMode::Greedy);
    }
    passes.insert(
        1.min(passes.len()),
        Pass {
            focus: Focus::PoseStaircase,
            heuristic: Some(HeuristicKind::PoseStaircase),
            mode: SearchMode::Greedy,
            max_expansions: STAGE_POSE_EXPANSIONS,
        },
    );
    passes
}

/// How many of the portfolio's passes a stage of a large goal runs (the first round).
const LARGE_STAGE_PASSES: usize = 5;

/// Expansions of a stage's greedy pass on the pose estimate's climb.
const STAGE_POSE_EXPANSIONS: usize = 1_000;
