//! How the goal is split into the stages of a staged plan: its parts ([`Split`],
//! [`components`]), the order they are built in ([`split_order`], `build_order`), and one
//! stage per level of each part plus its clean-up ([`stage_goals`], [`stages_in_order`]).

use super::congruence::Isometry;
use crate::problem::goal_blocks_forbid;
use macc_world::{Block, Cell, Occupancy};

/// One stage: the goal blocks present at its end, and whether it must end without scaffolding.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct StageGoal {
    pub(crate) active: Vec<bool>,
    pub(crate) clean: bool,
}

/// How the goal is split into parts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Split {
    /// Blocks whose cells share a face are in one part.
    Touching,
    /// Only blocks resting on each other (a cell directly above a cell) are in one part: side
    /// by side is not enough (two towers joined by a span of blocks at one level are two parts).
    Resting,
}

/// The goal's parts under `split`: connected components, each in goal order, the components in
/// goal order of their first block.
pub(crate) fn components(goal: &[Block], dims: macc_world::Dims, split: Split) -> Vec<Vec<usize>> {
    let mut owner: Vec<Option<usize>> = vec![None; dims.cell_count()];
    let index = |c: Cell| dims.index(c);
    for (i, b) in goal.iter().enumerate() {
        for c in b.cells() {
            if let Some(k) = index(c) {
                owner[k] = Some(i);
            }
        }
    }
    let mut comp: Vec<Option<usize>> = vec![None; goal.len()];
    let mut out: Vec<Vec<usize>> = Vec::new();
    for first in 0..goal.len() {
        if comp[first].is_some() {
            continue;
        }
        let id = out.len();
        comp[first] = Some(id);
        let mut members = vec![first];
        let mut head = 0;
        while head < members.len() {
            let b = goal[members[head]];
            head += 1;
            for c in b.cells() {
                let touching: &[(i32, i32, i32)] = match split {
                    Split::Touching => &[
                        (1, 0, 0),
                        (-1, 0, 0),
                        (0, 1, 0),
                        (0, -1, 0),
                        (0, 0, 1),
                        (0, 0, -1),
                    ],
                    Split::Resting => &[(0, 0, 1), (0, 0, -1)],
                };
                for &(dx, dy, dz) in touching {
                    let n = c.offset(dx, dy, dz);
                    if let Some(j) = index(n).and_then(|k| owner[k])
                        && comp[j].is_none()
                    {
                        comp[j] = Some(id);
                        members.push(j);
                    }
                }
            }
        }
        members.sort_unstable();
        out.push(members);
    }
    out
}

/// The splits in the order they are tried: blocks sharing a face first, unless the parts of
/// blocks resting on each other include two congruent ones of several blocks each (repeated
/// towers, piers): those are then planned once and carried over (see [`plan_staged`]), so that
/// split goes first.
pub(crate) fn split_order(goal: &[Block], dims: macc_world::Dims) -> [Split; 2] {
    let resting = components(goal, dims, Split::Resting);
    let repeated = resting.iter().enumerate().any(|(i, a)| {
        a.len() > 1
            && resting[i + 1..]
                .iter()
                .any(|b| !Isometry::mapping(goal, a, b).is_empty())
    });
    if repeated {
        [Split::Resting, Split::Touching]
    } else {
        [Split::Touching, Split::Resting]
    }
}

/// The components in the order they are built: each time the first (in goal order) whose
/// blocks, once placed, leave every block of the others placeable (nothing directly above them,
/// an access location free of placed goal blocks), or the first left when none does.
pub(crate) fn build_order(goal: &[Block], dims: macc_world::Dims, split: Split) -> Vec<Vec<usize>> {
    let mut left = components(goal, dims, split);
    let mut placed = Occupancy::empty(dims);
    let mut out = Vec::new();
    while !left.is_empty() {
        let fits = |k: usize| {
            let mut after = placed.clone();
            for &i in &left[k] {
                after.set_block(&goal[i], true);
            }
            (0..left.len())
                .filter(|&j| j != k)
                .flat_map(|j| left[j].iter())
                .all(|&i| !goal_blocks_forbid(&after, &goal[i]))
        };
        let k = (0..left.len()).find(|&k| fits(k)).unwrap_or(0);
        let members = left.remove(k);
        for &i in &members {
            placed.set_block(&goal[i], true);
        }
        out.push(members);
    }
    out
}

/// The stages: per component (in [`build_order`]), one stage per level of its blocks from the
/// bottom up, then one that removes the component's scaffolding.
pub(crate) fn stage_goals(goal: &[Block], dims: macc_world::Dims, split: Split) -> Vec<StageGoal> {
    stages_in_order(goal, &build_order(goal, dims, split))
}

/// The stages of the parts `order` (each a list of goal indices) built in that order: per part,
/// one stage per level of its blocks from the bottom up, then one that removes its scaffolding.
pub(crate) fn stages_in_order(goal: &[Block], order: &[Vec<usize>]) -> Vec<StageGoal> {
    let mut active = vec![false; goal.len()];
    let mut out = Vec::new();
    for members in order {
        let mut levels: Vec<i32> = members.iter().map(|&i| goal[i].centre.z).collect();
        levels.sort_unstable();
        levels.dedup();
        for &z in &levels {
            for &i in members {
                if goal[i].centre.z == z {
                    active[i] = true;
                }
            }
            out.push(StageGoal {
                active: active.clone(),
                clean: false,
            });
        }
        out.push(StageGoal {
            active: active.clone(),
            clean: true,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use macc_world::{BlockLength, Cell, Dims, Rotation};

    fn cube(x: i32, y: i32, z: i32) -> Block {
        Block::new(BlockLength::ONE, Rotation::AlongX, Cell::new(x, y, z))
    }

    #[test]
    fn side_by_side_towers_are_one_touching_part_and_two_resting_ones() {
        let dims = Dims::new(6, 6, 3).unwrap();
        let goal = [cube(2, 2, 0), cube(2, 2, 1), cube(3, 2, 0), cube(3, 2, 1)];
        assert_eq!(
            components(&goal, dims, Split::Touching),
            vec![vec![0, 1, 2, 3]]
        );
        assert_eq!(
            components(&goal, dims, Split::Resting),
            vec![vec![0, 1], vec![2, 3]]
        );
        // Per part: its levels, then its clean-up.
        let stages = stage_goals(&goal, dims, Split::Resting);
        let counts: Vec<(usize, bool)> = stages
            .iter()
            .map(|s| (s.active.iter().filter(|&&a| a).count(), s.clean))
            .collect();
        assert_eq!(
            counts,
            vec![
                (1, false),
                (2, false),
                (2, true),
                (3, false),
                (4, false),
                (4, true)
            ]
        );
    }

    #[test]
    fn repeated_resting_parts_put_that_split_first() {
        let dims = Dims::new(6, 6, 3).unwrap();
        let twins = [cube(2, 2, 0), cube(2, 2, 1), cube(3, 2, 0), cube(3, 2, 1)];
        assert_eq!(split_order(&twins, dims), [Split::Resting, Split::Touching]);
        // A tower and a lone cube beside it: nothing repeated of several blocks.
        let single = [cube(2, 2, 0), cube(2, 2, 1), cube(3, 2, 0)];
        assert_eq!(
            split_order(&single, dims),
            [Split::Touching, Split::Resting]
        );
    }

    #[test]
    fn a_part_that_would_block_another_is_built_later() {
        let dims = Dims::new(6, 6, 3).unwrap();
        // A block along y handled from the x sides, between two cubes on its access
        // locations: once both of those are placed it cannot be, so it goes before the second
        // of them. (A cube would not do: it can be handled from the y sides too.)
        let a = Block::new(BlockLength::THREE, Rotation::AlongY, Cell::new(2, 2, 0));
        let goal = [cube(1, 2, 0), cube(3, 2, 0), a];
        let order = build_order(&goal, dims, Split::Resting);
        assert_eq!(order, vec![vec![0], vec![2], vec![1]]);
    }
}
