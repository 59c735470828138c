//! Congruent parts of a goal: the horizontal isometries that map one part onto another
//! ([`Isometry::mapping`]), and an earlier part's sequence carried over onto a later one
//! ([`carried_over`]).

use super::goal_only;
use crate::problem::{Problem, goal_blocks_forbid};
use macc_world::{Block, BlockAction, Cell};

/// The eight isometries of the horizontal plane that keep the axes: `(swap, flip x, flip y)`,
/// applied as swap first, then the flips (a translation follows).
const ISOMETRIES: [(bool, bool, bool); 8] = [
    (false, false, false),
    (false, true, false),
    (false, false, true),
    (false, true, true),
    (true, false, false),
    (true, true, false),
    (true, false, true),
    (true, true, true),
];

/// A horizontal isometry followed by a translation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Isometry {
    pub(crate) swap: bool,
    flip_x: bool,
    flip_y: bool,
    dx: i32,
    dy: i32,
}

impl Isometry {
    fn cell(self, c: Cell) -> Cell {
        let (x, y) = if self.swap { (c.y, c.x) } else { (c.x, c.y) };
        let x = if self.flip_x { -x } else { x };
        let y = if self.flip_y { -y } else { y };
        Cell::new(x + self.dx, y + self.dy, c.z)
    }

    pub(crate) fn block(self, b: &Block) -> Block {
        let rotation = if self.swap {
            b.rotation.flipped()
        } else {
            b.rotation
        };
        Block::new(b.length, rotation, self.cell(b.centre))
    }

    fn action(self, a: &BlockAction) -> BlockAction {
        match a {
            BlockAction::Add(b) => BlockAction::Add(self.block(b)),
            BlockAction::Remove(b) => BlockAction::Remove(self.block(b)),
        }
    }

    /// The isometries (in [`ISOMETRIES`] order) that map the blocks `from` onto the blocks `to`.
    pub(crate) fn mapping(goal: &[Block], from: &[usize], to: &[usize]) -> Vec<Isometry> {
        if from.len() != to.len() || from.is_empty() {
            return Vec::new();
        }
        let min_corner = |cells: &mut dyn Iterator<Item = Cell>| {
            cells.fold((i32::MAX, i32::MAX), |(x, y), c| (x.min(c.x), y.min(c.y)))
        };
        let target = min_corner(&mut to.iter().flat_map(|&i| goal[i].cells()));
        ISOMETRIES
            .iter()
            .filter_map(|&(swap, flip_x, flip_y)| {
                let linear = Isometry {
                    swap,
                    flip_x,
                    flip_y,
                    dx: 0,
                    dy: 0,
                };
                let corner = min_corner(
                    &mut from
                        .iter()
                        .flat_map(|&i| goal[i].cells())
                        .map(|c| linear.cell(c)),
                );
                let t = Isometry {
                    dx: target.0 - corner.0,
                    dy: target.1 - corner.1,
                    ..linear
                };
                from.iter()
                    .all(|&i| {
                        let b = t.block(&goal[i]);
                        to.iter().any(|&j| goal[j].same_goal_block(&b))
                    })
                    .then_some(t)
            })
            .collect()
    }
}

/// The shortest sequence of an earlier part congruent to `members`, carried over onto them,
/// that is executable after `done` and leaves every goal block not in `after` placeable; `None`
/// when there is none.
pub(crate) fn carried_over(
    problem: &Problem,
    parts: &[(Vec<usize>, Vec<BlockAction>)],
    members: &[usize],
    done: &[BlockAction],
    after: &[bool],
) -> Option<Vec<BlockAction>> {
    let dims = problem.dims();
    let goal = problem.goal();
    let mut best: Option<Vec<BlockAction>> = None;
    for (from, seq) in parts {
        for t in Isometry::mapping(goal, from, members) {
            if best.as_ref().is_some_and(|b| b.len() <= seq.len()) {
                continue;
            }
            let mapped: Vec<BlockAction> = seq.iter().map(|a| t.action(a)).collect();
            if !mapped
                .iter()
                .all(|a| a.block().cells().all(|c| dims.contains(c)))
            {
                continue;
            }
            let Some(world) = crate::polish::world_after(dims, done, &mapped) else {
                continue;
            };
            let placed = goal_only(problem, &world, after);
            if (0..goal.len()).any(|i| !after[i] && goal_blocks_forbid(&placed, &goal[i])) {
                continue;
            }
            best = Some(mapped);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::single_robot_plan;
    use macc_world::{BlockLength, Dims, Rotation, World, validate};

    fn cube(x: i32, y: i32, z: i32) -> Block {
        Block::new(BlockLength::ONE, Rotation::AlongX, Cell::new(x, y, z))
    }

    #[test]
    fn congruent_parts_are_found_under_reflections_and_rotations() {
        let along_y =
            |x, y, z| Block::new(BlockLength::THREE, Rotation::AlongY, Cell::new(x, y, z));
        let along_x =
            |x, y, z| Block::new(BlockLength::THREE, Rotation::AlongX, Cell::new(x, y, z));
        // An L of a cube and a three-block, its mirror image in y, and the same turned by a
        // quarter (the three-block then lies along x); a lone cube fits none of them.
        let goal = [
            cube(1, 1, 0),
            along_y(2, 2, 0),
            cube(1, 8, 0),
            along_y(2, 7, 0),
            along_x(6, 2, 0),
            cube(5, 1, 0),
            cube(8, 8, 0),
        ];
        let maps = Isometry::mapping(&goal, &[0, 1], &[2, 3]);
        assert!(!maps.is_empty());
        for t in &maps {
            assert!(t.block(&goal[0]).same_goal_block(&goal[2]));
            assert!(t.block(&goal[1]).same_goal_block(&goal[3]));
        }
        let turned = Isometry::mapping(&goal, &[0, 1], &[5, 4]);
        assert!(!turned.is_empty() && turned.iter().all(|t| t.swap));
        assert!(Isometry::mapping(&goal, &[0, 1], &[6]).is_empty());
        assert!(Isometry::mapping(&goal, &[0, 1], &[5, 6]).is_empty());
    }

    #[test]
    fn a_congruent_part_gets_the_earlier_parts_sequence_carried_over() {
        let dims = Dims::new(9, 9, 3).unwrap();
        // Two mirrored towers: a cube with a cube on top, each top cube needing a step.
        let goal = [cube(2, 2, 0), cube(2, 2, 1), cube(2, 6, 0), cube(2, 6, 1)];
        let problem = Problem::new(dims, &goal);
        let first = vec![
            BlockAction::Add(goal[0]),
            BlockAction::Add(cube(2, 1, 0)),
            BlockAction::Add(goal[1]),
            BlockAction::Remove(cube(2, 1, 0)),
        ];
        let parts = vec![(vec![0, 1], first.clone())];
        let after = vec![true; 4];
        let seq = carried_over(&problem, &parts, &[2, 3], &first, &after)
            .expect("the first tower's sequence fits the second");
        assert_eq!(seq.len(), 4);
        let mut all = first.clone();
        all.extend(seq);
        let start = World::empty(dims);
        let plan = single_robot_plan(&start, &all).expect("every action is executable");
        validate(&start, &goal, &plan).expect("the plan builds the goal");
        // Not carried over where it does not fit: the step would be outside the world.
        let edge = [cube(2, 0, 0), cube(2, 0, 1), cube(2, 6, 0), cube(2, 6, 1)];
        let problem = Problem::new(dims, &edge);
        let from_inside = vec![
            BlockAction::Add(edge[2]),
            BlockAction::Add(cube(2, 5, 0)),
            BlockAction::Add(edge[3]),
            BlockAction::Remove(cube(2, 5, 0)),
        ];
        let parts = vec![(vec![2, 3], from_inside.clone())];
        let carried = carried_over(&problem, &parts, &[0, 1], &from_inside, &after)
            .expect("the identity-like mirror keeps the step inside");
        assert!(
            carried
                .iter()
                .all(|a| a.block().cells().all(|c| dims.contains(c)))
        );
    }
}
