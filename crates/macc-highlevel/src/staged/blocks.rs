//! A large goal planned one block at a time ([`plan_block_by_block`]): its first sequence,
//! found within seconds where the staged plan by parts can fail after most of the budget.
//!
//! Each stage adds one goal block to the world the earlier stages left and takes its own
//! scaffolding away again, so every stage starts from goal blocks only: no scaffold can be
//! trapped by later blocks or buried under them, and each search is small (one block, its
//! staircase). A block is *ready* once the goal blocks directly below its cells are placed
//! (they could not be placed after it). Each step tries the ready blocks in order — by level,
//! then goal order — skipping one that would make another goal block impossible to place, and
//! places the first whose stage succeeds. A block whose stage failed is tried again only after
//! a block near it is placed (one that may give its robot a place to stand or climb).
//!
//! When no ready block can be placed, the plan starts again with the first of them promoted:
//! the first time first among the blocks of its level (a block that its level's neighbours
//! wall in once they are placed, such as one at the world's edge reached only across them),
//! the second time together with the blocks under it, each placed as soon as it is ready (a high
//! block whose climb lower blocks of other parts would cut off). A few restarts at most;
//! stages that an earlier attempt ran in the same world are not run again. The scaffold pairs
//! that the rest does not need, and the scaffolds taken away and put back, are dropped from the
//! whole sequence afterwards (by the caller).

use super::{Burying, Planner, Scale, StageGoal, StagePasses, StagedFailure};
use crate::options::SearchOptions;
use crate::problem::{Problem, SearchStats, goal_blocks_forbid};
use macc_world::{Block, BlockAction, Occupancy};
use std::time::Instant;

/// Most restarts of the plan, each with one more block promoted.
const RESTARTS: usize = 8;

/// Expansions per goal block of all the stages' passes together.
const EXPANSIONS_PER_BLOCK: usize = 400;

/// A failed block is tried again once a block with a cell within this many cells of one of its
/// cells (horizontally, at any level) is placed.
const NEAR: i32 = 2;

/// How a block is ordered among the ready ones.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Promotion {
    /// Placed as soon as it is ready (a promoted block and the blocks under it).
    AsSoonAsReady,
    /// First among the blocks of its level.
    FirstInLevel,
    /// In goal order within its level.
    None,
}

/// Plans `problem`'s goal one block at a time (see the module head); fails with
/// [`StagedFailure::Unsolved`] when the restarts do not place every block, or with the limit
/// that stopped a stage.
pub(crate) fn plan_block_by_block(
    problem: &Problem,
    options: &SearchOptions,
    start: Instant,
    stats: &mut SearchStats,
) -> Result<Vec<BlockAction>, StagedFailure> {
    let goal = problem.goal();
    let mut planner = Planner {
        problem,
        options,
        start,
        stats,
        left: EXPANSIONS_PER_BLOCK * goal.len(),
        scale: Scale::Large,
        burying: Burying::AsMade,
    };
    let below = blocks_below(problem);
    let mut promotion = vec![Promotion::None; goal.len()];
    // The stages run so far, in order: block and sequence (`None`: failed).
    let mut memo: Vec<(usize, Option<Vec<BlockAction>>)> = Vec::new();
    for restart in 0..=RESTARTS {
        let stuck = match planner.attempt(&below, &promotion, &mut memo)? {
            Ok(done) => return Ok(done),
            Err(stuck) => stuck,
        };
        tracing::debug!(block = stuck, restart, "block by block: stuck");
        if promotion[stuck] == Promotion::None {
            promotion[stuck] = Promotion::FirstInLevel;
        } else {
            // The block and everything under it, as soon as each is ready.
            let mut chain = vec![stuck];
            while let Some(i) = chain.pop() {
                promotion[i] = Promotion::AsSoonAsReady;
                chain.extend(
                    below[i]
                        .iter()
                        .filter(|&&j| promotion[j] != Promotion::AsSoonAsReady),
                );
            }
        }
    }
    Err(StagedFailure::Unsolved { part: 0 })
}

/// For each goal block, the goal blocks with a cell directly below one of its cells.
fn blocks_below(problem: &Problem) -> Vec<Vec<usize>> {
    let goal = problem.goal();
    let dims = problem.dims();
    let mut owner: Vec<Option<usize>> = vec![None; dims.cell_count()];
    for (i, b) in goal.iter().enumerate() {
        for c in b.cells() {
            if let Some(k) = dims.index(c) {
                owner[k] = Some(i);
            }
        }
    }
    (goal.iter())
        .map(|b| {
            let mut under: Vec<usize> = (b.cells())
                .filter_map(|c| dims.index(c.below()).and_then(|k| owner[k]))
                .collect();
            under.sort_unstable();
            under.dedup();
            under
        })
        .collect()
}

/// Whether two blocks have cells within [`NEAR`] cells of each other horizontally.
fn near(a: &Block, b: &Block) -> bool {
    a.cells().any(|p| {
        b.cells()
            .any(|q| (p.x - q.x).abs() <= NEAR && (p.y - q.y).abs() <= NEAR)
    })
}

impl Planner<'_> {
    /// One attempt under `promotion`: the whole sequence, or the first ready block that could
    /// not be placed when none could. `memo` holds the stages of the previous attempt in order;
    /// while this attempt runs the same stages (the same block after the same ones), their
    /// results are taken from it, and it ends holding this attempt's.
    fn attempt(
        &mut self,
        below: &[Vec<usize>],
        promotion: &[Promotion],
        memo: &mut Vec<(usize, Option<Vec<BlockAction>>)>,
    ) -> Result<Result<Vec<BlockAction>, usize>, StagedFailure> {
        let goal = self.problem.goal();
        let key = |i: usize| (promotion[i], goal[i].centre.z, i);
        let mut placed = vec![false; goal.len()];
        // Failed and not yet worth trying again.
        let mut failed = vec![false; goal.len()];
        let mut done: Vec<BlockAction> = Vec::new();
        let previous = std::mem::take(memo);
        let mut same = true;
        while placed.iter().any(|&p| !p) {
            let mut ready: Vec<usize> = (0..goal.len())
                .filter(|&i| !placed[i] && below[i].iter().all(|&j| placed[j]))
                .collect();
            ready.sort_by_key(|&i| key(i));
            let mut next = None;
            for &i in &ready {
                if failed[i] {
                    continue;
                }
                let mut active = placed.clone();
                active[i] = true;
                if forbids_another(self.problem, &active) {
                    continue;
                }
                let k = memo.len();
                let result = match previous.get(k) {
                    Some((b, result)) if same && *b == i => result.clone(),
                    _ => {
                        same = false;
                        let stage = StageGoal {
                            active,
                            clean: true,
                        };
                        let mut with = done.clone();
                        let ok = self
                            .plan_stage(&stage, &[], StagePasses::All, &mut with)
                            .map_err(StagedFailure::Stopped)?;
                        ok.then(|| with[done.len()..].to_vec())
                    }
                };
                memo.push((i, result.clone()));
                match result {
                    Some(actions) => {
                        done.extend(actions);
                        next = Some(i);
                        break;
                    }
                    None => failed[i] = true,
                }
            }
            let Some(i) = next else {
                let stuck = ready.iter().copied().find(|&i| failed[i]);
                // Every ready block would make another impossible: the first of them.
                return Ok(Err(stuck.unwrap_or(ready[0])));
            };
            placed[i] = true;
            for j in 0..goal.len() {
                if failed[j] && near(&goal[i], &goal[j]) {
                    failed[j] = false;
                }
            }
        }
        Ok(Ok(done))
    }
}

/// Whether the goal blocks `placed` make one of the others impossible to place (a goal cell
/// above it, or each of its access locations taken).
fn forbids_another(problem: &Problem, placed: &[bool]) -> bool {
    let goal = problem.goal();
    let mut occ = Occupancy::empty(problem.dims());
    for (b, _) in goal.iter().zip(placed).filter(|(_, p)| **p) {
        occ.set_block(b, true);
    }
    (goal.iter().zip(placed))
        .filter(|(_, p)| !**p)
        .any(|(b, _)| goal_blocks_forbid(&occ, b))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::single_robot_plan;
    use macc_world::{BlockLength, Cell, Dims, Rotation, World, validate};

    fn cube(x: i32, y: i32, z: i32) -> Block {
        Block::new(BlockLength::ONE, Rotation::AlongX, Cell::new(x, y, z))
    }

    #[test]
    fn the_blocks_under_a_block_are_those_with_a_cell_directly_below() {
        let dims = Dims::new(7, 7, 3).unwrap();
        let bar = Block::new(BlockLength::THREE, Rotation::AlongX, Cell::new(3, 3, 1));
        let goal = [
            cube(2, 3, 0),
            cube(4, 3, 0),
            bar,
            cube(5, 5, 0),
            cube(3, 3, 2),
        ];
        let problem = Problem::new(dims, &goal);
        let below = blocks_below(&problem);
        assert_eq!(below[2], vec![0, 1]);
        assert_eq!(below[4], vec![2]);
        assert!(below[0].is_empty() && below[3].is_empty());
        assert!(near(&goal[0], &goal[2]) && !near(&goal[3], &cube(0, 0, 0)));
    }

    #[test]
    fn a_goal_planned_block_by_block_is_built_and_left_clean() {
        let dims = Dims::new(8, 8, 4).unwrap();
        // A tower of three cubes and a bar on two cubes: each upper block needs a climb.
        let bar = Block::new(BlockLength::THREE, Rotation::AlongX, Cell::new(5, 5, 1));
        let goal = [
            cube(2, 2, 0),
            cube(2, 2, 1),
            cube(2, 2, 2),
            cube(4, 5, 0),
            cube(6, 5, 0),
            bar,
        ];
        let problem = Problem::new(dims, &goal);
        let mut stats = SearchStats::default();
        let actions = plan_block_by_block(
            &problem,
            &SearchOptions::default(),
            Instant::now(),
            &mut stats,
        )
        .expect("every block has an easy climb");
        let start = World::empty(dims);
        let plan = single_robot_plan(&start, &actions).expect("every action is executable");
        validate(&start, &goal, &plan).expect("the plan builds the goal without scaffolding");
        // Each goal block once, and each scaffold added and removed.
        let adds = actions
            .iter()
            .filter(|a| matches!(a, BlockAction::Add(_)))
            .count();
        assert_eq!(actions.len() - adds, adds - goal.len());
    }

    #[test]
    fn a_block_that_would_wall_another_in_waits_for_it() {
        // A block along y handled from the x sides, between two cubes on its access
        // locations: the second cube would wall it in, so it is placed before that cube.
        let dims = Dims::new(6, 6, 3).unwrap();
        let long = Block::new(BlockLength::THREE, Rotation::AlongY, Cell::new(2, 2, 0));
        let goal = [cube(1, 2, 0), cube(3, 2, 0), long];
        let problem = Problem::new(dims, &goal);
        assert!(forbids_another(&problem, &[true, true, false]));
        assert!(!forbids_another(&problem, &[true, false, true]));
        let mut stats = SearchStats::default();
        let actions = plan_block_by_block(
            &problem,
            &SearchOptions::default(),
            Instant::now(),
            &mut stats,
        )
        .expect("the long block goes before the second cube");
        let at = |b: &Block| actions.iter().position(|a| *a == BlockAction::Add(*b));
        assert!(at(&long) < at(&goal[1]), "{actions:?}");
        let start = World::empty(dims);
        let plan = single_robot_plan(&start, &actions).expect("every action is executable");
        validate(&start, &goal, &plan).expect("the plan builds the goal");
    }
}
