//! The state key of the A* core: which goal blocks are present and which scaffolds, with the
//! rotations each scaffold's ADD allowed, as one bit string per state.

use crate::problem::Problem;
use macc_world::Rotation;

/// A state key: goal blocks present, then scaffolds whose ADD was executable with rotation 0,
/// then with rotation 1 (a scaffold is present iff either bit is set).
pub(crate) struct Layout {
    goal_words: usize,
    scaffold_words: usize,
}

impl Layout {
    pub(crate) fn words(&self) -> usize {
        self.goal_words + 2 * self.scaffold_words
    }
    pub(crate) fn get(key: &[u64], bit: usize) -> bool {
        key[bit / 64] >> (bit % 64) & 1 == 1
    }
    pub(crate) fn set(key: &mut [u64], bit: usize, on: bool) {
        if on {
            key[bit / 64] |= 1 << (bit % 64);
        } else {
            key[bit / 64] &= !(1 << (bit % 64));
        }
    }
    pub(crate) fn goal_bit(&self, g: usize) -> usize {
        g
    }
    pub(crate) fn rot_bit(&self, s: usize, r: Rotation) -> usize {
        64 * (self.goal_words + r.code() as usize * self.scaffold_words) + s
    }
    pub(crate) fn has_scaffold(&self, key: &[u64], s: usize) -> bool {
        Self::get(key, self.rot_bit(s, Rotation::AlongX))
            || Self::get(key, self.rot_bit(s, Rotation::AlongY))
    }
}

/// The key layout of `problem`'s states.
pub(crate) fn layout(problem: &Problem) -> Layout {
    Layout {
        goal_words: problem.goal.len().div_ceil(64).max(1),
        scaffold_words: problem.scaffold_cells.len().div_ceil(64).max(1),
    }
}
