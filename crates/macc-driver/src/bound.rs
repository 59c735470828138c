//! A lower bound on the sum of costs, reported next to the plans' figures.

use macc_world::{Block, Cell, Dims};

/// `Σ over goal blocks of 2·d + 3`, where `d` is the block's *depth*: the least, over its
/// in-world access locations `a`, of `max(m(a), a.z)` with `m(a)` the horizontal Manhattan
/// distance from `a` to the nearest boundary cell.
///
/// **Why it is a bound.** A robot that brings a goal block in from the depot and places it pays
/// `enter` (1), at least `d` moves to the access location (a move changes one horizontal
/// coordinate by one and the level by at most one, and it enters at a boundary cell at level 0),
/// the `place` (1), at least `d` moves back to a boundary cell and the `exit` (1). So every plan in
/// which each goal block is carried in from the depot by the robot that places it costs at least
/// this much — the plans of this planner (every abstract action is its own depot → action → depot
/// trip) and of the published one are all of that kind. Scaffolding, turns, waiting for other
/// robots and the detours around the structure are ignored, so the bound is loose. (A plan that
/// picks up a scaffold cube inside the world and re-places it as a goal cube without going back to
/// the depot is not covered by the argument.) Goal blocks without an in-world access location
/// contribute nothing (no plan can place them).
pub fn soc_lower_bound(dims: Dims, goal: &[Block]) -> u64 {
    goal.iter()
        .filter_map(|b| depth(dims, b))
        .map(|d| 2 * u64::from(d) + 3)
        .sum()
}

/// The block's depth (see [`soc_lower_bound`]), or `None` without an in-world access location.
/// A length-1 block may be placed with either rotation (RULES.md §4.4), so its access locations
/// are those of both.
pub fn depth(dims: Dims, block: &Block) -> Option<u32> {
    block
        .goal_alternatives()
        .flat_map(|b| b.access_locations())
        .filter(|a| dims.contains(a.cell))
        .map(|a| cell_depth(dims, a.cell))
        .min()
}

fn cell_depth(dims: Dims, c: Cell) -> u32 {
    let to_boundary = c.x.min(dims.x() - 1 - c.x).min(c.y).min(dims.y() - 1 - c.y);
    // Both terms are non-negative for an in-world cell.
    to_boundary.max(c.z).max(0) as u32
}

#[cfg(test)]
mod tests {
    use super::*;
    use macc_world::{BlockLength, Rotation};

    fn cube(x: i32, y: i32, z: i32, r: Rotation) -> Block {
        Block::new(BlockLength::ONE, r, Cell::new(x, y, z))
    }

    #[test]
    fn depth_of_blocks() {
        let dims = Dims::new(5, 5, 4).unwrap();
        // Access (2, 1, 0) and (2, 3, 0): one cell from the boundary each.
        assert_eq!(depth(dims, &cube(2, 2, 0, Rotation::AlongX)), Some(1));
        // Level 2 dominates the horizontal distance.
        assert_eq!(depth(dims, &cube(2, 2, 2, Rotation::AlongX)), Some(2));
        // Access (0, 1, 0) lies on the boundary; (0, -1, 0) is outside the world.
        assert_eq!(depth(dims, &cube(0, 0, 0, Rotation::AlongX)), Some(0));
        // Rotation 1 with the block at x = 0: access (-1, 0, 0) outside, (1, 0, 0) on the boundary.
        assert_eq!(depth(dims, &cube(0, 0, 0, Rotation::AlongY)), Some(0));
        // A cube is placed with either rotation: at (1, 2, 0) rotation 0 reads (1, 1, 0) and
        // (1, 3, 0), one cell in, but rotation 1 has (0, 2, 0) on the boundary.
        assert_eq!(depth(dims, &cube(1, 2, 0, Rotation::AlongX)), Some(0));
        // A long block keeps its rotation: access (2, 1, 0) and (2, 3, 0).
        let long = Block::new(BlockLength::THREE, Rotation::AlongX, Cell::new(2, 2, 0));
        assert_eq!(depth(dims, &long), Some(1));
        let dims1 = Dims::new(1, 1, 2).unwrap();
        assert_eq!(depth(dims1, &cube(0, 0, 0, Rotation::AlongX)), None);
    }

    #[test]
    fn tower_bound_is_below_the_one_robot_plan() {
        let dims = Dims::new(5, 5, 4).unwrap();
        let goal: Vec<Block> = (0..3).map(|z| cube(2, 2, z, Rotation::AlongX)).collect();
        // Depths 1, 1, 2: (2+3) + (2+3) + (4+3).
        assert_eq!(soc_lower_bound(dims, &goal), 5 + 5 + 7);
    }
}
