//! The evaluation of a state in the A* core: the dead ends every estimate shares, then the
//! pass's estimate ([`crate::heuristics::Heuristic`]).

use super::Search;
use super::key::Layout;
use crate::heuristics::EstimatedState;
use crate::problem::goal_blocks_forbid;
use macc_world::{Block, Occupancy};

impl Search<'_> {
    /// The goal blocks of this stage a state still lacks, in goal order, then the stage's
    /// required scaffolds it lacks (as cubes).
    pub(super) fn unplaced(&self, key: &[u64]) -> Vec<Block> {
        (self.problem.goal.iter().enumerate())
            .filter(|(g, _)| self.stage.active[*g] && !Layout::get(key, self.layout.goal_bit(*g)))
            .map(|(_, b)| *b)
            .chain(
                (self.stage.required.iter())
                    .filter(|&&(s, _)| !self.layout.has_scaffold(key, s))
                    .map(|&(_, b)| b),
            )
            .collect()
    }

    /// The estimate of the actions still needed, or `None` for a dead end: an unplaced goal block
    /// that placed goal blocks (never removed) make impossible to place.
    pub(super) fn evaluate(&mut self, id: u32, key: &[u64], occ: &Occupancy) -> Option<u32> {
        let problem = self.problem;
        let unplaced = self.unplaced(key);
        let mut placed_goal = Occupancy::empty(problem.dims);
        for (g, b) in problem.goal.iter().enumerate() {
            if Layout::get(key, self.layout.goal_bit(g)) {
                placed_goal.set_block(b, true);
            }
        }
        // Every goal block, this stage's or a later one's, must stay placeable.
        let blocked = (problem.goal.iter().enumerate())
            .filter(|(g, _)| !Layout::get(key, self.layout.goal_bit(*g)))
            .any(|(_, b)| goal_blocks_forbid(&placed_goal, b));
        if blocked {
            return None;
        }
        // A scaffold under a placed goal block can never be removed (nothing may be directly
        // above a block taken away, and goal blocks stay): no clean goal is reachable. A stage
        // that may end with scaffolding would otherwise leave its clean-up impossible.
        let buried = self.stage.strict
            && (problem.scaffold_cells.iter().enumerate()).any(|(s, &c)| {
                self.layout.has_scaffold(key, s) && placed_goal.is_filled(c.above())
            });
        if buried {
            return None;
        }
        // Also in a stage that may end with scaffolding: each scaffold left costs its REMOVE
        // later, so a goal state is popped in the order of its actions plus those REMOVEs.
        let scaffolds = (0..problem.scaffold_cells.len())
            .filter(|&s| self.layout.has_scaffold(key, s))
            .count() as u32;
        let state = EstimatedState {
            world: occ,
            goal: &self.stage.goal_occ,
            unplaced: &unplaced,
            scaffolds,
        };
        // The staircase the estimate counts is kept for this node's focus (see `focus_cells`).
        if !self.heuristic.records_staircase(self.focus) {
            return self.heuristic.estimate(&state, None);
        }
        self.stair_cells.clear();
        self.stair_node = u32::MAX;
        let h = self
            .heuristic
            .estimate(&state, Some(&mut self.stair_cells))?;
        self.stair_node = id;
        Some(h)
    }
}
