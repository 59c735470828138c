//! The paper's estimate ([`crate::HeuristicKind::Paper`]): the actions left plus `N(N+1)`,
//! `N` the number of distinct levels holding an unplaced goal block whose ADD is not
//! executable now.

use super::{EstimatedState, Heuristic};
use crate::reach::ReachForest;
use macc_world::Cell;

/// `n_g + n_p + N(N+1)`, with `N` the distinct levels of the unplaced blocks none of whose
/// access locations a robot carrying the block reaches. Reachability is computed from scratch
/// in every state: this estimate exists for comparison.
#[derive(Clone, Copy, Debug, Default)]
pub struct PaperLevels;

impl Heuristic for PaperLevels {
    fn estimate(&mut self, state: &EstimatedState<'_>, _: Option<&mut Vec<Cell>>) -> Option<u32> {
        let mut levels: Vec<i32> = Vec::new();
        for b in state.unplaced {
            if levels.contains(&b.centre.z) {
                continue;
            }
            let forest = ReachForest::from_scratch(state.world, Some(b.length));
            let reachable = (b.goal_alternatives().flat_map(|b| b.access_locations()))
                .any(|a| forest.contains(a));
            if !reachable {
                levels.push(b.centre.z);
            }
        }
        let n = levels.len() as u32;
        Some(state.actions_left() + n * (n + 1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use macc_world::{Block, BlockLength, Dims, Occupancy, Rotation};

    fn cube(x: i32, y: i32, z: i32) -> Block {
        Block::new(BlockLength::ONE, Rotation::AlongX, Cell::new(x, y, z))
    }

    #[test]
    fn counts_the_levels_out_of_reach() {
        let dims = Dims::new(6, 6, 4).unwrap();
        let world = Occupancy::empty(dims);
        let goal = Occupancy::empty(dims);
        // A floor cube is reachable; cubes at levels 1 and 2 over nothing are not: N = 2.
        let unplaced = [cube(2, 2, 0), cube(3, 3, 1), cube(4, 4, 1), cube(2, 4, 2)];
        let state = EstimatedState {
            world: &world,
            goal: &goal,
            unplaced: &unplaced,
            scaffolds: 1,
        };
        assert_eq!(PaperLevels.estimate(&state, None), Some(4 + 1 + 2 * 3));
    }
}
