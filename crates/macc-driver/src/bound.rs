//! A lower bound on the sum of costs, reported next to the plans' figures.

use macc_world::{Block, Dims, Pose};

/// `Σ over goal blocks of 2·d + 3`, where `d` is the block's *depth*: the least, over its
/// in-world access locations `a` (a cell and the rotation the robot must have there), of the
/// fewest moves and turns that bring a robot from a boundary cell at level 0 to `a`
/// in a world where every cell could be stood on.
///
/// **That count, in closed form.** Let `z` be the level of `a`, `s` the distance from `a` to
/// the boundary along the driving axis of `a`'s rotation, `o` the distance along the other
/// axis, and `m = min(s, o)`. A move changes one horizontal coordinate by one, along the
/// robot's driving axis, and the level by at most one; a turn costs a step and moves nothing.
/// - Without a turn the robot keeps the rotation it entered with, the one of `a`, so it drives
///   only along `a`'s axis: it enters on the line through `a` along that axis and needs at
///   least `max(s, z)` moves. (When that line lies on the boundary, `o = 0`, it can enter
///   anywhere on it: at least `z` moves.)
/// - With a turn it pays the turn and at least `max(m, z)` moves.
///
/// So `d = min(max(s', z), max(m, z) + 1)`, with `s' = 0` when `o = 0` and `s' = s`
/// otherwise. At level 0 of an empty world this is the exact distance (a test checks it
/// against a search over cells and rotations); above, the least a search finds when every
/// cell can be stood on is never below it (tested too).
///
/// **Why it is a bound.** A robot that brings a goal block in from the depot and places it pays
/// `enter` (1), at least `d` steps to the access location, the `place` (1), at least `d`
/// steps back to a boundary cell (the way in reversed is a way out: the same moves and turns)
/// and the `exit` (1). So every plan in which each goal block is carried in from the depot by
/// the robot that places it costs at least this much — the plans of this planner (every
/// abstract action is its own depot → action → depot trip) and of the published one are all
/// of that kind. Scaffolding, the support a robot needs to climb, waiting for other robots and
/// the detours around the structure are ignored, so the bound is loose. (A plan that picks up
/// a scaffold cube inside the world and re-places it as a goal cube without going back to the
/// depot is not covered by the argument.) Goal blocks without an in-world access location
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
        .map(|a| access_depth(dims, a))
        .min()
}

/// The closed form of [`soc_lower_bound`] for one in-world access location.
fn access_depth(dims: Dims, access: Pose) -> u32 {
    let c = access.cell;
    let along_x = c.x.min(dims.x() - 1 - c.x);
    let along_y = c.y.min(dims.y() - 1 - c.y);
    let (drive, other) = match access.rotation.drive_axis() {
        (0, _) => (along_y, along_x),
        _ => (along_x, along_y),
    };
    let straight_line = if other == 0 { 0 } else { drive };
    let level = c.z;
    let without_turn = straight_line.max(level);
    let with_turn = drive.min(other).max(level) + 1;
    // Every term is non-negative for an in-world cell.
    without_turn.min(with_turn).max(0) as u32
}

#[cfg(test)]
mod tests {
    use super::*;
    use macc_world::{BlockLength, Cell, Rotation};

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
    fn turns_count_where_the_driving_axis_is_the_long_way() {
        // A 3-long block along y in a 9×5 world: the robot drives along x, its access cells
        // (3, 1, 0) and (5, 1, 0) are three cells from the boundary along x, one along y. The
        // way in from y = 0 needs a turn: 1 move and 1 turn, or 3 moves straight.
        let dims = Dims::new(9, 5, 2).unwrap();
        let long = Block::new(BlockLength::THREE, Rotation::AlongY, Cell::new(4, 1, 0));
        assert_eq!(depth(dims, &long), Some(2));
        // Two cells from the boundary along x, one along y: straight in is as short.
        let long = Block::new(BlockLength::THREE, Rotation::AlongY, Cell::new(3, 1, 0));
        assert_eq!(depth(dims, &long), Some(2));
        // Along x the robot drives along y: one move straight in from y = 0.
        let long = Block::new(BlockLength::THREE, Rotation::AlongX, Cell::new(4, 2, 0));
        assert_eq!(depth(dims, &long), Some(1));
    }

    /// Least steps (moves and turns) from a boundary cell at level 0, any rotation, to every
    /// pose of a world in which every cell can be stood on, by breadth-first search.
    fn free_world_distances(dims: Dims) -> std::collections::HashMap<Pose, u32> {
        use std::collections::{HashMap, VecDeque};
        let mut dist = HashMap::new();
        let mut queue = VecDeque::new();
        for x in 0..dims.x() {
            for y in 0..dims.y() {
                if x == 0 || y == 0 || x == dims.x() - 1 || y == dims.y() - 1 {
                    for r in [Rotation::AlongX, Rotation::AlongY] {
                        let pose = Pose::new(Cell::new(x, y, 0), r);
                        dist.insert(pose, 0);
                        queue.push_back(pose);
                    }
                }
            }
        }
        while let Some(pose) = queue.pop_front() {
            let d = dist[&pose];
            let (dx, dy) = pose.rotation.drive_axis();
            let turned = Pose::new(
                pose.cell,
                match pose.rotation {
                    Rotation::AlongX => Rotation::AlongY,
                    Rotation::AlongY => Rotation::AlongX,
                },
            );
            let mut next = vec![turned];
            for s in [-1, 1] {
                for dz in [-1, 0, 1] {
                    let cell = pose.cell.offset(s * dx, s * dy, dz);
                    if dims.contains(cell) {
                        next.push(Pose::new(cell, pose.rotation));
                    }
                }
            }
            for n in next {
                if let std::collections::hash_map::Entry::Vacant(e) = dist.entry(n) {
                    e.insert(d + 1);
                    queue.push_back(n);
                }
            }
        }
        dist
    }

    #[test]
    fn closed_form_is_exact_at_level_0_and_never_above_the_free_world_search() {
        for (x, y, z) in [
            (1, 1, 1),
            (1, 6, 2),
            (2, 5, 3),
            (5, 5, 4),
            (7, 4, 3),
            (9, 6, 5),
        ] {
            let dims = Dims::new(x, y, z).unwrap();
            let dist = free_world_distances(dims);
            for (pose, &d) in &dist {
                let closed = access_depth(dims, *pose);
                if pose.cell.z == 0 {
                    assert_eq!(closed, d, "{pose:?} in {dims:?}");
                } else {
                    assert!(closed <= d, "{pose:?} in {dims:?}: {closed} > {d}");
                }
            }
        }
    }

    #[test]
    fn tower_bound_is_below_the_one_robot_plan() {
        let dims = Dims::new(5, 5, 4).unwrap();
        let goal: Vec<Block> = (0..3).map(|z| cube(2, 2, z, Rotation::AlongX)).collect();
        // Depths 1, 1, 2: (2+3) + (2+3) + (4+3).
        assert_eq!(soc_lower_bound(dims, &goal), 5 + 5 + 7);
    }
}
