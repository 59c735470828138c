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

use crate::HeuristicKind;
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
pub(crate) fn plan_staged(
    problem: &Problem,
    options: &SearchOptions,
    goals: &[StageGoal],
    start: Instant,
    stats: &mut SearchStats,
) -> Result<Vec<BlockAction>, Option<Limit>> {
    let dims = problem.dims();
    let mut done: Vec<BlockAction> = Vec::new();
    let mut left = STAGED_EXPANSIONS;
    for g in goals {
        let stage = Stage::after(problem, &done, g.active.clone(), g.clean);
        let mut solved = None;
        let mut expanded = 0usize;
        for pass in stage_passes(options) {
            if left == 0 {
                return Err(None);
            }
            let pass = Pass {
                max_expansions: pass.max_expansions.min(STAGE_PASS_EXPANSIONS).min(left),
                ..pass
            };
            let (outcome, pass_stats) = search_stage(problem, options, &pass, start, None, &stage);
            expanded += pass_stats.expanded;
            left = left.saturating_sub(pass_stats.expanded);
            stats.absorb_counts(&pass_stats);
            match outcome {
                Outcome::Solved(actions) => {
                    solved = Some((actions, pass_stats.root_estimate));
                    break;
                }
                Outcome::OutOfBudget(l @ (Limit::Time | Limit::Memory | Limit::Nodes)) => {
                    return Err(Some(l));
                }
                _ => {}
            }
        }
        let Some((actions, root)) = solved else {
            return Err(None);
        };
        let actions = crate::polish::drop_unneeded_suffix(dims, problem.goal(), &done, actions);
        let cost = (actions.len() + crate::search::scaffolds_left(problem, &done, &actions)) as u32;
        let actions = if cost > root {
            let budget = (3 * expanded)
                .max(1000 * (cost - root) as usize)
                .min(STAGE_IMPROVEMENT_EXPANSIONS);
            let mut half = options.clone();
            half.budget.time_limit /= 2;
            improve_bounded(
                problem, &half, &stage, &done, actions, root, budget, start, stats,
            )
        } else {
            actions
        };
        done.extend(actions);
    }
    Ok(done)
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
    fn a_part_that_would_block_another_is_built_later() {
        let dims = Dims::new(6, 6, 3).unwrap();
        // A cube handled from the x sides between two cubes on its access locations: once both
        // of those are placed it cannot be, so it goes before the second of them.
        let a = Block::new(BlockLength::ONE, Rotation::AlongY, Cell::new(2, 2, 0));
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
}
