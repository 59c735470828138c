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

use crate::HeuristicKind;
use crate::heuristic::{pose_climb, pose_staircase};
use crate::search::{
    Focus, Limit, Outcome, Pass, Problem, SearchMode, SearchOptions, SearchStats, Stage,
    goal_blocks_forbid, improve_bounded, search_stage,
};
use macc_world::{Block, BlockAction, Cell, Occupancy};
use std::time::Instant;

/// Most expansions of one pass in a stage (the portfolio's unbounded last pass included).
const STAGE_PASS_EXPANSIONS: usize = 6_000;
/// Most expansions of all stages' passes together: past them the caller's search over the whole
/// goal takes over.
const STAGED_EXPANSIONS: usize = 20_000;
/// Most sequence checks of the plan-space shortening of a part that a later congruent part may
/// take over (see [`plan_staged`]).
const PART_SHORTEN_CHECKS: usize = 20_000;
/// Most expansions of a stage's improvement step.
const STAGE_IMPROVEMENT_EXPANSIONS: usize = 20_000;

/// One stage: the goal blocks present at its end, and whether it must end without scaffolding.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct StageGoal {
    pub active: Vec<bool>,
    pub clean: bool,
}

/// How the goal is split into parts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Split {
    /// Blocks whose cells share a face are in one part.
    Touching,
    /// Only blocks resting on each other (a cell directly above a cell) are in one part: side
    /// by side is not enough (two towers joined by a span of blocks at one level are two parts).
    Resting,
}

/// The goal's parts under `split`: connected components, each in goal order, the components in
/// goal order of their first block.
pub(crate) fn components(goal: &[Block], dims: macc_world::Dims, split: Split) -> Vec<Vec<usize>> {
    let mut owner: Vec<Option<usize>> = vec![None; dims.cell_count()];
    let index = |c: Cell| dims.index(c);
    for (i, b) in goal.iter().enumerate() {
        for c in b.cells() {
            if let Some(k) = index(c) {
                owner[k] = Some(i);
            }
        }
    }
    let mut comp: Vec<Option<usize>> = vec![None; goal.len()];
    let mut out: Vec<Vec<usize>> = Vec::new();
    for first in 0..goal.len() {
        if comp[first].is_some() {
            continue;
        }
        let id = out.len();
        comp[first] = Some(id);
        let mut members = vec![first];
        let mut head = 0;
        while head < members.len() {
            let b = goal[members[head]];
            head += 1;
            for c in b.cells() {
                let touching: &[(i32, i32, i32)] = match split {
                    Split::Touching => &[
                        (1, 0, 0),
                        (-1, 0, 0),
                        (0, 1, 0),
                        (0, -1, 0),
                        (0, 0, 1),
                        (0, 0, -1),
                    ],
                    Split::Resting => &[(0, 0, 1), (0, 0, -1)],
                };
                for &(dx, dy, dz) in touching {
                    let n = c.offset(dx, dy, dz);
                    if let Some(j) = index(n).and_then(|k| owner[k])
                        && comp[j].is_none()
                    {
                        comp[j] = Some(id);
                        members.push(j);
                    }
                }
            }
        }
        members.sort_unstable();
        out.push(members);
    }
    out
}

/// The splits in the order they are tried: blocks sharing a face first, unless the parts of
/// blocks resting on each other include two congruent ones of several blocks each (repeated
/// towers, piers): those are then planned once and carried over (see [`plan_staged`]), so that
/// split goes first.
pub(crate) fn split_order(goal: &[Block], dims: macc_world::Dims) -> [Split; 2] {
    let resting = components(goal, dims, Split::Resting);
    let repeated = resting.iter().enumerate().any(|(i, a)| {
        a.len() > 1
            && resting[i + 1..]
                .iter()
                .any(|b| !Isometry::mapping(goal, a, b).is_empty())
    });
    if repeated {
        [Split::Resting, Split::Touching]
    } else {
        [Split::Touching, Split::Resting]
    }
}

/// The components in the order they are built: each time the first (in goal order) whose
/// blocks, once placed, leave every block of the others placeable (nothing directly above them,
/// an access location free of placed goal blocks), or the first left when none does.
fn build_order(goal: &[Block], dims: macc_world::Dims, split: Split) -> Vec<Vec<usize>> {
    let mut left = components(goal, dims, split);
    let mut placed = Occupancy::empty(dims);
    let mut out = Vec::new();
    while !left.is_empty() {
        let fits = |k: usize| {
            let mut after = placed.clone();
            for &i in &left[k] {
                after.set_block(&goal[i], true);
            }
            (0..left.len())
                .filter(|&j| j != k)
                .flat_map(|j| left[j].iter())
                .all(|&i| !goal_blocks_forbid(&after, &goal[i]))
        };
        let k = (0..left.len()).find(|&k| fits(k)).unwrap_or(0);
        let members = left.remove(k);
        for &i in &members {
            placed.set_block(&goal[i], true);
        }
        out.push(members);
    }
    out
}

/// The stages: per component (in [`build_order`]), one stage per level of its blocks from the
/// bottom up, then one that removes the component's scaffolding.
pub(crate) fn stage_goals(goal: &[Block], dims: macc_world::Dims, split: Split) -> Vec<StageGoal> {
    let mut active = vec![false; goal.len()];
    let mut out = Vec::new();
    for members in build_order(goal, dims, split) {
        let mut levels: Vec<i32> = members.iter().map(|&i| goal[i].centre.z).collect();
        levels.sort_unstable();
        levels.dedup();
        for &z in &levels {
            for &i in &members {
                if goal[i].centre.z == z {
                    active[i] = true;
                }
            }
            out.push(StageGoal {
                active: active.clone(),
                clean: false,
            });
        }
        out.push(StageGoal {
            active: active.clone(),
            clean: true,
        });
    }
    out
}

/// Plans the stages one after another. `None` when a stage is not solved within its budgets
/// (the limit that stopped it is in the error when it was time or memory).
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
) -> Result<Vec<BlockAction>, Option<Limit>> {
    let goal = problem.goal();
    let dims = problem.dims();
    let mut done: Vec<BlockAction> = Vec::new();
    let mut left = STAGED_EXPANSIONS;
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
        match plan_part(
            problem,
            options,
            &goals[k..=end],
            start,
            stats,
            &mut done,
            &mut left,
        ) {
            Ok(()) => {}
            Err(e @ Some(_)) => return Err(e),
            Err(None) if reused.is_none() => return Err(None),
            Err(None) => done.truncate(part_start),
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
                // time budget (its checks end it well before on the structures we measured).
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

/// Plans one part's stages after `done`, appending their actions to it (on an error, `done`
/// may hold some of the part's stages).
fn plan_part(
    problem: &Problem,
    options: &SearchOptions,
    goals: &[StageGoal],
    start: Instant,
    stats: &mut SearchStats,
    done: &mut Vec<BlockAction>,
    left: &mut usize,
) -> Result<(), Option<Limit>> {
    for g in goals {
        if !plan_level(problem, options, g, &[], start, stats, done, left)? {
            return Err(None);
        }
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
#[allow(clippy::too_many_arguments)]
fn plan_level(
    problem: &Problem,
    options: &SearchOptions,
    g: &StageGoal,
    keep: &[Cell],
    start: Instant,
    stats: &mut SearchStats,
    done: &mut Vec<BlockAction>,
    left: &mut usize,
) -> Result<bool, Option<Limit>> {
    if !g.clean
        && let Some((climb, last)) = last_block_climb(problem, done, &g.active)
    {
        // The stage's first (cheap, greedy) pass first: where it finds the stage, the stage
        // is planned as it was without the climb (the bound says only that the estimates are
        // low, not that the search fails).
        if plan_stage(problem, options, g, keep, true, start, stats, done, left)? {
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
            && let Some((actions, _, _)) = solve_stage(
                problem,
                options,
                &stage_passes(options),
                &build,
                start,
                stats,
                left,
            )?
        {
            // Not shortened here: its scaffolds are what the rest needs (the whole sequence
            // loses what it does not need at the end).
            let mut with = done.clone();
            with.extend(actions);
            let mut rest = g.clone();
            rest.active[last] = false;
            if plan_level(
                problem, options, &rest, &kept, start, stats, &mut with, left,
            )? && plan_stage(
                problem, options, g, keep, false, start, stats, &mut with, left,
            )? {
                *done = with;
                return Ok(true);
            }
        }
    }
    plan_stage(problem, options, g, keep, false, start, stats, done, left)
}

/// Plans stage `g` after `done`, ending with the scaffolds in `keep`, and appends its actions;
/// `false` when no pass solves it (only the first one when `first_only`).
#[allow(clippy::too_many_arguments)]
fn plan_stage(
    problem: &Problem,
    options: &SearchOptions,
    g: &StageGoal,
    keep: &[Cell],
    first_only: bool,
    start: Instant,
    stats: &mut SearchStats,
    done: &mut Vec<BlockAction>,
    left: &mut usize,
) -> Result<bool, Option<Limit>> {
    let dims = problem.dims();
    let stage = Stage::after(problem, done, g.active.clone(), g.clean);
    let stage = if keep.is_empty() {
        stage
    } else {
        match stage.requiring(problem, keep) {
            Some(stage) => stage,
            None => return Ok(false),
        }
    };
    let mut passes = stage_passes(options);
    if first_only {
        passes.truncate(1);
    }
    let Some((actions, root, expanded)) =
        solve_stage(problem, options, &passes, &stage, start, stats, left)?
    else {
        return Ok(false);
    };
    let actions = crate::polish::drop_unneeded_suffix(dims, problem.goal(), done, actions);
    let cost = (actions.len() + crate::search::scaffolds_left(problem, done, &actions)) as u32;
    let actions = if cost > root {
        let budget = (3 * expanded)
            .max(1000 * (cost - root) as usize)
            .min(STAGE_IMPROVEMENT_EXPANSIONS);
        let mut half = options.clone();
        half.budget.time_limit /= 2;
        improve_bounded(
            problem, &half, &stage, done, actions, root, budget, budget, start, stats,
        )
    } else {
        actions
    };
    done.extend(actions);
    Ok(true)
}

/// A stage's sequence, its root estimate and the expansions its passes spent.
type Solved = (Vec<BlockAction>, u32, usize);

/// Runs the stage's passes until one solves it ([`Solved`]); `None` when none does within the
/// budgets.
fn solve_stage(
    problem: &Problem,
    options: &SearchOptions,
    passes: &[Pass],
    stage: &Stage,
    start: Instant,
    stats: &mut SearchStats,
    left: &mut usize,
) -> Result<Option<Solved>, Option<Limit>> {
    let mut expanded = 0usize;
    for pass in passes {
        if *left == 0 {
            return Ok(None);
        }
        let pass = Pass {
            max_expansions: pass.max_expansions.min(STAGE_PASS_EXPANSIONS).min(*left),
            ..*pass
        };
        let (outcome, pass_stats) = search_stage(problem, options, &pass, start, None, stage);
        expanded += pass_stats.expanded;
        *left = left.saturating_sub(pass_stats.expanded);
        stats.absorb_counts(&pass_stats);
        match outcome {
            Outcome::Solved(actions) => {
                return Ok(Some((actions, pass_stats.root_estimate, expanded)));
            }
            Outcome::OutOfBudget(l @ (Limit::Time | Limit::Memory | Limit::Nodes)) => {
                return Err(Some(l));
            }
            _ => {}
        }
    }
    Ok(None)
}

/// How many cubes the last block's bound must exceed the level's pose estimate by for the
/// climb to be built first. A gap of one is left to the stage's own passes, which often
/// absorb it: on `n150` a gap of one fired and gave a staged plan whose improvement ends at
/// 23 actions where the stage's own passes lead to 21 (under a 100 s budget). `n118`'s gap is
/// six (and one for the middle block once the climb is built, which its stage then finds).
const MIN_CLIMB_GAP: u32 = 2;

/// The climb a level's last block needs, when the estimates miss it: the scaffold cells to
/// build first, or `None`.
///
/// Whatever the order, the level's block placed last is placed with all the others there: its
/// access locations inside them are gone and its carried block must pass beside them (three
/// long blocks side by side leave the middle one no access location of its own, and the outer
/// ones only the outside, high up). So the cheapest climb over robot poses
/// ([`pose_climb`]) to a block of the level in the world with the level's other
/// blocks added is a lower bound of the scaffolding the level needs. The estimates see every
/// block in the world as it is, where the level's blocks give each other access from above;
/// when that bound is higher than the pose estimate of the level, the estimates are blind to
/// the climb and the search wanders. The climb is then that of the block with the cheapest
/// bound (the first in goal order among equals), with the cubes it takes to place its cubes
/// ([`pose_staircase`]).
fn last_block_climb(
    problem: &Problem,
    done: &[BlockAction],
    active: &[bool],
) -> Option<(Vec<Cell>, usize)> {
    let world = crate::polish::world_after(problem.dims(), done, &[])?;
    let goal = problem.goal();
    let index: Vec<usize> = (goal.iter().enumerate())
        .filter(|&(i, b)| active[i] && !b.cells().all(|c| world.is_filled(c)))
        .map(|(i, _)| i)
        .collect();
    let unplaced: Vec<Block> = index.iter().map(|&i| goal[i]).collect();
    if unplaced.len() < 2 || unplaced.iter().any(|b| b.centre.z == 0) {
        return None;
    }
    let mut goal_occ = goal_only(problem, &world, &vec![true; goal.len()]);
    for b in &unplaced {
        goal_occ.set_block(b, true);
    }
    let seen = pose_staircase(&world, &goal_occ, &unplaced, None);
    let last_world = |k: usize| {
        let mut w = world.clone();
        for (j, b) in unplaced.iter().enumerate() {
            if j != k {
                w.set_block(b, true);
            }
        }
        w
    };
    // The cheapest bound over the blocks that can be last (first in goal order among equals).
    let mut cheapest: Option<(u32, usize)> = None;
    for (k, b) in unplaced.iter().enumerate() {
        let w = last_world(k);
        // No access location left, or none the climb reaches: never the last one.
        if goal_blocks_forbid(&w, b) {
            continue;
        }
        let Some(need) = pose_climb(&w, &goal_occ, std::slice::from_ref(b)) else {
            continue;
        };
        if cheapest.is_none_or(|(n, _)| need < n) {
            cheapest = Some((need, k));
        }
    }
    let (need, k) = cheapest?;
    if need < seen + MIN_CLIMB_GAP {
        return None;
    }
    let mut cells = Vec::new();
    pose_staircase(
        &last_world(k),
        &goal_occ,
        &unplaced[k..=k],
        Some(&mut cells),
    );
    (!cells.is_empty()).then_some((cells, index[k]))
}

/// The eight isometries of the horizontal plane that keep the axes: `(swap, flip x, flip y)`,
/// applied as swap first, then the flips (a translation follows).
const ISOMETRIES: [(bool, bool, bool); 8] = [
    (false, false, false),
    (false, true, false),
    (false, false, true),
    (false, true, true),
    (true, false, false),
    (true, true, false),
    (true, false, true),
    (true, true, true),
];

/// A horizontal isometry followed by a translation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Isometry {
    swap: bool,
    flip_x: bool,
    flip_y: bool,
    dx: i32,
    dy: i32,
}

impl Isometry {
    fn cell(self, c: Cell) -> Cell {
        let (x, y) = if self.swap { (c.y, c.x) } else { (c.x, c.y) };
        let x = if self.flip_x { -x } else { x };
        let y = if self.flip_y { -y } else { y };
        Cell::new(x + self.dx, y + self.dy, c.z)
    }

    fn block(self, b: &Block) -> Block {
        let rotation = if self.swap {
            b.rotation.flipped()
        } else {
            b.rotation
        };
        Block::new(b.length, rotation, self.cell(b.centre))
    }

    fn action(self, a: &BlockAction) -> BlockAction {
        match a {
            BlockAction::Add(b) => BlockAction::Add(self.block(b)),
            BlockAction::Remove(b) => BlockAction::Remove(self.block(b)),
        }
    }

    /// The isometries (in [`ISOMETRIES`] order) that map the blocks `from` onto the blocks `to`.
    fn mapping(goal: &[Block], from: &[usize], to: &[usize]) -> Vec<Isometry> {
        if from.len() != to.len() || from.is_empty() {
            return Vec::new();
        }
        let min_corner = |cells: &mut dyn Iterator<Item = Cell>| {
            cells.fold((i32::MAX, i32::MAX), |(x, y), c| (x.min(c.x), y.min(c.y)))
        };
        let target = min_corner(&mut to.iter().flat_map(|&i| goal[i].cells()));
        ISOMETRIES
            .iter()
            .filter_map(|&(swap, flip_x, flip_y)| {
                let linear = Isometry {
                    swap,
                    flip_x,
                    flip_y,
                    dx: 0,
                    dy: 0,
                };
                let corner = min_corner(
                    &mut from
                        .iter()
                        .flat_map(|&i| goal[i].cells())
                        .map(|c| linear.cell(c)),
                );
                let t = Isometry {
                    dx: target.0 - corner.0,
                    dy: target.1 - corner.1,
                    ..linear
                };
                from.iter()
                    .all(|&i| {
                        let b = t.block(&goal[i]);
                        to.iter().any(|&j| goal[j].same_goal_block(&b))
                    })
                    .then_some(t)
            })
            .collect()
    }
}

/// The shortest sequence of an earlier part congruent to `members`, carried over onto them,
/// that is executable after `done` and leaves every goal block not in `after` placeable; `None`
/// when there is none.
fn carried_over(
    problem: &Problem,
    parts: &[(Vec<usize>, Vec<BlockAction>)],
    members: &[usize],
    done: &[BlockAction],
    after: &[bool],
) -> Option<Vec<BlockAction>> {
    let dims = problem.dims();
    let goal = problem.goal();
    let mut best: Option<Vec<BlockAction>> = None;
    for (from, seq) in parts {
        for t in Isometry::mapping(goal, from, members) {
            if best.as_ref().is_some_and(|b| b.len() <= seq.len()) {
                continue;
            }
            let mapped: Vec<BlockAction> = seq.iter().map(|a| t.action(a)).collect();
            if !mapped
                .iter()
                .all(|a| a.block().cells().all(|c| dims.contains(c)))
            {
                continue;
            }
            let Some(world) = crate::polish::world_after(dims, done, &mapped) else {
                continue;
            };
            let placed = goal_only(problem, &world, after);
            if (0..goal.len()).any(|i| !after[i] && goal_blocks_forbid(&placed, &goal[i])) {
                continue;
            }
            best = Some(mapped);
        }
    }
    best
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
/// last blocks are often high ones whose staircase the column estimate misjudges.
fn stage_passes(options: &SearchOptions) -> Vec<Pass> {
    let mut passes = options.passes.clone();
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

/// Expansions of a stage's greedy pass on the pose estimate's climb.
const STAGE_POSE_EXPANSIONS: usize = 1_000;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::single_robot_plan;
    use macc_world::{BlockLength, Dims, Rotation, World, validate};

    fn cube(x: i32, y: i32, z: i32) -> Block {
        Block::new(BlockLength::ONE, Rotation::AlongX, Cell::new(x, y, z))
    }

    #[test]
    fn side_by_side_towers_are_one_touching_part_and_two_resting_ones() {
        let dims = Dims::new(6, 6, 3).unwrap();
        let goal = [cube(2, 2, 0), cube(2, 2, 1), cube(3, 2, 0), cube(3, 2, 1)];
        assert_eq!(
            components(&goal, dims, Split::Touching),
            vec![vec![0, 1, 2, 3]]
        );
        assert_eq!(
            components(&goal, dims, Split::Resting),
            vec![vec![0, 1], vec![2, 3]]
        );
        // Per part: its levels, then its clean-up.
        let stages = stage_goals(&goal, dims, Split::Resting);
        let counts: Vec<(usize, bool)> = stages
            .iter()
            .map(|s| (s.active.iter().filter(|&&a| a).count(), s.clean))
            .collect();
        assert_eq!(
            counts,
            vec![
                (1, false),
                (2, false),
                (2, true),
                (3, false),
                (4, false),
                (4, true)
            ]
        );
    }

    #[test]
    fn repeated_resting_parts_put_that_split_first() {
        let dims = Dims::new(6, 6, 3).unwrap();
        let twins = [cube(2, 2, 0), cube(2, 2, 1), cube(3, 2, 0), cube(3, 2, 1)];
        assert_eq!(split_order(&twins, dims), [Split::Resting, Split::Touching]);
        // A tower and a lone cube beside it: nothing repeated of several blocks.
        let single = [cube(2, 2, 0), cube(2, 2, 1), cube(3, 2, 0)];
        assert_eq!(
            split_order(&single, dims),
            [Split::Touching, Split::Resting]
        );
    }

    #[test]
    fn a_part_that_would_block_another_is_built_later() {
        let dims = Dims::new(6, 6, 3).unwrap();
        // A block along y handled from the x sides, between two cubes on its access
        // locations: once both of those are placed it cannot be, so it goes before the second
        // of them. (A cube would not do: it can be handled from the y sides too.)
        let a = Block::new(BlockLength::THREE, Rotation::AlongY, Cell::new(2, 2, 0));
        let goal = [cube(1, 2, 0), cube(3, 2, 0), a];
        let order = build_order(&goal, dims, Split::Resting);
        assert_eq!(order, vec![vec![0], vec![2], vec![1]]);
    }

    #[test]
    fn a_staged_plan_builds_the_goal_and_removes_its_scaffolding() {
        let dims = Dims::new(7, 7, 3).unwrap();
        // Two separate two-cube towers: each top cube needs a step.
        let goal = [cube(2, 2, 0), cube(2, 2, 1), cube(4, 4, 0), cube(4, 4, 1)];
        let problem = Problem::new(dims, &goal);
        let options = SearchOptions::default();
        let stages = stage_goals(&goal, dims, Split::Touching);
        assert_eq!(stages.len(), 6);
        let mut stats = SearchStats::default();
        let actions = plan_staged(&problem, &options, &stages, Instant::now(), &mut stats)
            .expect("both towers are easy");
        let start = World::empty(dims);
        let plan = single_robot_plan(&start, &actions).expect("every action is executable");
        validate(&start, &goal, &plan).expect("the plan builds the goal");
        // Four goal cubes and one step per tower, each added and removed.
        assert_eq!(actions.len(), 8, "{actions:?}");
    }
    /// Three three-blocks side by side along y on a bar along x, one level up on a cube: the
    /// middle one's access locations lie in the outer two, so one of those comes last, and then
    /// its only access location is outside, two levels up, where the estimates (which let each
    /// block be placed from the others' cells, one cube up) see a climb of one cube only.
    #[test]
    fn a_level_whose_last_block_needs_a_climb_gets_it_built_first() {
        let dims = Dims::new(8, 6, 4).unwrap();
        let top = |x| Block::new(BlockLength::THREE, Rotation::AlongY, Cell::new(x, 2, 2));
        let bar = Block::new(BlockLength::THREE, Rotation::AlongX, Cell::new(3, 2, 1));
        let goal = [cube(3, 2, 0), bar, top(2), top(3), top(4)];
        let problem = Problem::new(dims, &goal);
        // The levels below, with a step to place the bar from.
        let done = vec![
            BlockAction::Add(goal[0]),
            BlockAction::Add(cube(3, 1, 0)),
            BlockAction::Add(bar),
            BlockAction::Remove(cube(3, 1, 0)),
        ];
        assert!(crate::polish::world_after(dims, &done, &[]).is_some());
        let (climb, last) =
            last_block_climb(&problem, &done, &[true; 5]).expect("the estimates miss the climb");
        // An outer block (the first in goal order among equals), on a climb of cubes outside.
        assert_eq!(last, 2);
        assert!(
            climb.len() >= 2 && climb.iter().all(|c| c.x <= 1),
            "{climb:?}"
        );
        // One block alone has no other blocks to come before it: nothing to build.
        let lone = [goal[0], bar, top(3)];
        assert_eq!(
            last_block_climb(&Problem::new(dims, &lone), &done, &[true; 3]),
            None
        );
        // The level is planned with the climb first and the outer block last.
        let g = StageGoal {
            active: vec![true; 5],
            clean: false,
        };
        let mut planned = done.clone();
        let mut left = STAGED_EXPANSIONS;
        let mut stats = SearchStats::default();
        let options = SearchOptions::default();
        let ok = plan_level(
            &problem,
            &options,
            &g,
            &[],
            Instant::now(),
            &mut stats,
            &mut planned,
            &mut left,
        )
        .expect("no time or memory limit");
        assert!(ok);
        assert!(crate::polish::world_after(dims, &planned, &[]).is_some());
        // Here the stage's first pass finds the level by itself; the climb's own steps: a
        // stage that ends with the climb's cubes, then the other blocks keeping it, then the
        // outer block.
        let earlier = vec![true, true, false, false, false];
        let build = Stage::after(&problem, &done, earlier, false)
            .requiring(&problem, &climb)
            .expect("the climb's cells are scaffold candidates");
        let passes = stage_passes(&options);
        let (built, _, _) = solve_stage(
            &problem,
            &options,
            &passes,
            &build,
            Instant::now(),
            &mut stats,
            &mut left,
        )
        .expect("no time or memory limit")
        .expect("the climb is built");
        let mut with = done.clone();
        with.extend(built);
        let world = crate::polish::world_after(dims, &with, &[]).expect("executable");
        assert!(climb.iter().all(|&c| world.is_filled(c)));
        let mut rest = g.clone();
        rest.active[last] = false;
        for (goal_of, keep) in [(&rest, &climb[..]), (&g, &[][..])] {
            let ok = plan_stage(
                &problem,
                &options,
                goal_of,
                keep,
                false,
                Instant::now(),
                &mut stats,
                &mut with,
                &mut left,
            )
            .expect("no time or memory limit");
            assert!(ok);
        }
        let last_add = (with.iter())
            .rposition(|a| matches!(a, BlockAction::Add(b) if b.length == BlockLength::THREE))
            .unwrap();
        assert_eq!(with[last_add], BlockAction::Add(goal[2]), "{with:?}");
        assert!(crate::polish::world_after(dims, &with, &[]).is_some());
        // The whole staged plan builds the goal and is executable.
        let stages = stage_goals(&goal, dims, Split::Touching);
        let actions = plan_staged(&problem, &options, &stages, Instant::now(), &mut stats)
            .expect("the levels are solved");
        let start = World::empty(dims);
        let plan = single_robot_plan(&start, &actions).expect("every action is executable");
        validate(&start, &goal, &plan).expect("the plan builds the goal");
    }

    #[test]
    fn congruent_parts_are_found_under_reflections_and_rotations() {
        let along_y =
            |x, y, z| Block::new(BlockLength::THREE, Rotation::AlongY, Cell::new(x, y, z));
        let along_x =
            |x, y, z| Block::new(BlockLength::THREE, Rotation::AlongX, Cell::new(x, y, z));
        // An L of a cube and a three-block, its mirror image in y, and the same turned by a
        // quarter (the three-block then lies along x); a lone cube fits none of them.
        let goal = [
            cube(1, 1, 0),
            along_y(2, 2, 0),
            cube(1, 8, 0),
            along_y(2, 7, 0),
            along_x(6, 2, 0),
            cube(5, 1, 0),
            cube(8, 8, 0),
        ];
        let maps = Isometry::mapping(&goal, &[0, 1], &[2, 3]);
        assert!(!maps.is_empty());
        for t in &maps {
            assert!(t.block(&goal[0]).same_goal_block(&goal[2]));
            assert!(t.block(&goal[1]).same_goal_block(&goal[3]));
        }
        let turned = Isometry::mapping(&goal, &[0, 1], &[5, 4]);
        assert!(!turned.is_empty() && turned.iter().all(|t| t.swap));
        assert!(Isometry::mapping(&goal, &[0, 1], &[6]).is_empty());
        assert!(Isometry::mapping(&goal, &[0, 1], &[5, 6]).is_empty());
    }

    #[test]
    fn a_congruent_part_gets_the_earlier_parts_sequence_carried_over() {
        let dims = Dims::new(9, 9, 3).unwrap();
        // Two mirrored towers: a cube with a cube on top, each top cube needing a step.
        let goal = [cube(2, 2, 0), cube(2, 2, 1), cube(2, 6, 0), cube(2, 6, 1)];
        let problem = Problem::new(dims, &goal);
        let first = vec![
            BlockAction::Add(goal[0]),
            BlockAction::Add(cube(2, 1, 0)),
            BlockAction::Add(goal[1]),
            BlockAction::Remove(cube(2, 1, 0)),
        ];
        let parts = vec![(vec![0, 1], first.clone())];
        let after = vec![true; 4];
        let seq = carried_over(&problem, &parts, &[2, 3], &first, &after)
            .expect("the first tower's sequence fits the second");
        assert_eq!(seq.len(), 4);
        let mut all = first.clone();
        all.extend(seq);
        let start = World::empty(dims);
        let plan = single_robot_plan(&start, &all).expect("every action is executable");
        validate(&start, &goal, &plan).expect("the plan builds the goal");
        // Not carried over where it does not fit: the step would be outside the world.
        let edge = [cube(2, 0, 0), cube(2, 0, 1), cube(2, 6, 0), cube(2, 6, 1)];
        let problem = Problem::new(dims, &edge);
        let from_inside = vec![
            BlockAction::Add(edge[2]),
            BlockAction::Add(cube(2, 5, 0)),
            BlockAction::Add(edge[3]),
            BlockAction::Remove(cube(2, 5, 0)),
        ];
        let parts = vec![(vec![2, 3], from_inside.clone())];
        let carried = carried_over(&problem, &parts, &[0, 1], &from_inside, &after)
            .expect("the identity-like mirror keeps the step inside");
        assert!(
            carried
                .iter()
                .all(|a| a.block().cells().all(|c| dims.contains(c)))
        );
    }
}
