//! The incremental reachability forest answers exactly as a breadth-first search from scratch,
//! on random worlds and random sequences of block changes.

use macc_highlevel::reach::{ReachForest, ReachScratch};
use macc_world::{Block, BlockLength, Cell, Dims, Occupancy, Pose, Rotation, is_supported};
use proptest::prelude::*;

fn random_change(occ: &Occupancy, pick: (i32, i32, i32, u8, u8)) -> Option<(Block, bool)> {
    let dims = occ.dims();
    let (x, y, z, l, r) = pick;
    let length = BlockLength::new([1, 1, 3, 5][l as usize % 4]).unwrap();
    let rotation = if r % 2 == 0 {
        Rotation::AlongX
    } else {
        Rotation::AlongY
    };
    let block = Block::new(
        length,
        rotation,
        Cell::new(x % dims.x(), y % dims.y(), z % dims.z()),
    );
    let inside = block.cells().all(|c| dims.contains(c));
    if !inside {
        return None;
    }
    let all_filled = block.cells().all(|c| occ.is_filled(c));
    let all_empty = block.cells().all(|c| !occ.is_filled(c));
    if all_empty && is_supported(occ, &block) {
        Some((block, true))
    } else if all_filled {
        Some((block, false))
    } else {
        None
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 120, .. ProptestConfig::default() })]

    #[test]
    fn incremental_update_equals_bfs(
        nx in 3i32..8, ny in 3i32..8, nz in 2i32..5,
        picks in proptest::collection::vec((0i32..64, 0i32..64, 0i32..64, 0u8..4, 0u8..2), 1..40),
    ) {
        let dims = Dims::new(nx as i64, ny as i64, nz as i64).unwrap();
        let mut occ = Occupancy::empty(dims);
        let carries = [None, Some(BlockLength::ONE), Some(BlockLength::THREE), Some(BlockLength::FIVE)];
        let mut forests: Vec<ReachForest> = carries.iter().map(|&c| ReachForest::from_scratch(&occ, c)).collect();
        let mut scratch = ReachScratch::default();
        for pick in picks {
            let Some((block, add)) = random_change(&occ, pick) else { continue };
            let before = occ.clone();
            occ.set_block(&block, add);
            let changed: Vec<Cell> = block.cells().collect();
            for (f, &carry) in forests.iter_mut().zip(&carries) {
                // Single-pose queries against the old forest agree with a fresh search.
                let fresh = ReachForest::from_scratch(&occ, carry);
                for i in 0..2 * dims.cell_count() {
                    let pose = Pose::from_index(dims, i);
                    if i % 7 == 0 {
                        prop_assert_eq!(f.reachable_after(&occ, &changed, pose, &mut scratch), fresh.contains(pose),
                            "query {:?} carry {:?} after {:?} (add {})", pose, carry, block, add);
                    }
                }
                let updated = f.updated(&occ, &changed, &mut scratch);
                prop_assert_eq!(updated.reachable_indices(), fresh.reachable_indices(),
                    "carry {:?} after {:?} (add {}) from {:?}", carry, block, add, before);
                *f = updated;
            }
        }
    }
}
