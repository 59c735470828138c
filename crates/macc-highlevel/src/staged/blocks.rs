//! A large goal planned one block at a time ([`plan_block_by_block`]): the fallback when its
//! staged plans by parts fail.
//!
//! Each stage adds one goal block to the world the earlier stages left and takes its own
//! scaffolding away again, so every stage starts from goal blocks only: no scaffold can be
//! trapped by later blocks or buried under them, and each search is small (one block, its
//! staircase). The blocks go level by level from the bottom up, in goal order within a level.
//! A block whose stage fails is deferred and tried again after each block that succeeds (the
//! others may give it a way up). When a level's deferred blocks all fail, the level is planned
//! again from where it started with those blocks first (a block that its neighbours wall in
//! once they are placed, such as one at the world's edge reached only across them), a few
//! times at most. The scaffold pairs that the rest does not need, and the scaffolds taken away
//! and put back, are dropped from the whole sequence afterwards.

use super::{Burying, Planner, Scale, StageGoal, StagePasses, StagedFailure};
use crate::options::SearchOptions;
use crate::problem::{Problem, SearchStats, goal_blocks_forbid};
use macc_world::{BlockAction, Occupancy};
use std::time::Instant;

/// Most times one level is planned again with its failed blocks first.
const LEVEL_RESTARTS: usize = 4;

/// Most failed stages of one block in one plan of its level.
const BLOCK_TRIES: usize = 3;

/// Expansions per goal block of all the stages' passes together.
const EXPANSIONS_PER_BLOCK: usize = 400;

/// Plans `problem`'s goal one block at a time (see the module head); fails with
/// [`StagedFailure::Unsolved`] when a level's blocks cannot all be placed, or with the limit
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
    let mut levels: Vec<i32> = goal.iter().map(|b| b.centre.z).collect();
    levels.sort_unstable();
    levels.dedup();
    let mut placed = vec![false; goal.len()];
    let mut done: Vec<BlockAction> = Vec::new();
    for z in levels {
        let mut order: Vec<usize> = (0..goal.len()).filter(|&i| goal[i].centre.z == z).collect();
        let (mark, placed_before) = (done.len(), placed.clone());
        let mut restarts = 0;
        loop {
            let failed = planner.plan_level_blocks(&order, &mut placed, &mut done)?;
            if failed.is_empty() {
                break;
            }
            tracing::debug!(level = z, ?failed, restarts, "block by block: level failed");
            if restarts == LEVEL_RESTARTS {
                return Err(StagedFailure::Unsolved { part: 0 });
            }
            restarts += 1;
            done.truncate(mark);
            placed.clone_from(&placed_before);
            // The blocks that failed first, then the others in their order.
            let rest: Vec<usize> = order
                .iter()
                .copied()
                .filter(|i| !failed.contains(i))
                .collect();
            order = failed.into_iter().chain(rest).collect();
        }
    }
    Ok(done)
}

impl Planner<'_> {
    /// Places the blocks `order` (one level's) one stage each after `done`, a failed one
    /// deferred and tried again after each success; returns the blocks left unplaced (empty
    /// when all are placed).
    fn plan_level_blocks(
        &mut self,
        order: &[usize],
        placed: &mut [bool],
        done: &mut Vec<BlockAction>,
    ) -> Result<Vec<usize>, StagedFailure> {
        let mut waiting: Vec<usize> = order.to_vec();
        // How often each block's stage failed: past `BLOCK_TRIES`, it is given up for this
        // plan of the level (a stage that fails can use up its passes' whole budgets).
        let mut fails = vec![0usize; self.problem.goal().len()];
        let mut given_up: Vec<usize> = Vec::new();
        loop {
            let mut progress = false;
            let mut still: Vec<usize> = Vec::new();
            for (k, &i) in waiting.iter().enumerate() {
                if progress {
                    // After a success the deferred blocks go first again.
                    still.extend_from_slice(&waiting[k..]);
                    break;
                }
                let mut active = placed.to_vec();
                active[i] = true;
                if forbids_another(self.problem, &active) {
                    // Its stage would fail at once: tried again after another block.
                    still.push(i);
                    continue;
                }
                let stage = StageGoal {
                    active,
                    clean: true,
                };
                let ok = self
                    .plan_stage(&stage, &[], StagePasses::All, done)
                    .map_err(StagedFailure::Stopped)?;
                tracing::trace!(block = i, ok, actions = done.len(), "block by block: stage");
                if ok {
                    placed[i] = true;
                    progress = true;
                } else {
                    fails[i] += 1;
                    if fails[i] == BLOCK_TRIES {
                        given_up.push(i);
                    } else {
                        still.push(i);
                    }
                }
            }
            if still.is_empty() || !progress {
                given_up.extend(still);
                return Ok(given_up);
            }
            waiting = still;
        }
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
