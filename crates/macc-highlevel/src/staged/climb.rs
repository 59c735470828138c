//! The climb a level's last block needs when the estimates miss it ([`last_block_climb`]):
//! the staged plan builds it first, by a stage of its own.

use super::goal_only;
use crate::heuristics::{pose_climb, pose_staircase};
use crate::problem::{Problem, goal_blocks_forbid};
use macc_world::{Block, BlockAction, Cell};

/// How many cubes the last block's bound must exceed the level's pose estimate by for the
/// climb to be built first. A gap of one is left to the stage's own passes, which often
/// absorb it (and a climb built for so small a gap can leave the whole sequence longer than
/// the stage's own passes would); three long blocks side by side give gaps of several cubes.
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
pub(crate) fn last_block_climb(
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
