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

#[cfg(test)]
mod tests {
    use super::*;
    use macc_world::{Block, BlockLength, Cell, Dims};

    fn cube(x: i32, y: i32, z: i32) -> Block {
        Block::new(BlockLength::ONE, Rotation::AlongX, Cell::new(x, y, z))
    }

    #[test]
    fn goal_bits_and_the_two_rotation_bits_of_a_scaffold_are_distinct() {
        // 70 goal blocks take two words; the scaffold bits start after them.
        let dims = Dims::new(20, 20, 3).unwrap();
        let goal: Vec<Block> = (0..70).map(|i| cube(i % 20, i / 20, 0)).collect();
        let problem = Problem::new(dims, &goal);
        let layout = layout(&problem);
        assert_eq!(layout.goal_words, 2);
        assert_eq!(
            layout.words(),
            2 + 2 * problem.scaffold_cells.len().div_ceil(64).max(1)
        );
        let mut key = vec![0u64; layout.words()];
        Layout::set(&mut key, layout.goal_bit(69), true);
        assert!(Layout::get(&key, 69));
        assert!(!layout.has_scaffold(&key, 0));
        let x = layout.rot_bit(0, Rotation::AlongX);
        let y = layout.rot_bit(0, Rotation::AlongY);
        assert!(x >= 128 && y > x && y != layout.goal_bit(69));
        // Either rotation's bit makes the scaffold present; clearing both removes it.
        Layout::set(&mut key, y, true);
        assert!(layout.has_scaffold(&key, 0));
        assert!(!Layout::get(&key, x));
        Layout::set(&mut key, y, false);
        assert!(!layout.has_scaffold(&key, 0));
        assert!(Layout::get(&key, 69), "the goal bit is untouched");
    }
}
