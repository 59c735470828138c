//! Which rotation each length-1 block is handled with.
//!
//! A length-1 block fills one cell whatever its rotation, and the goal does not fix it
//! (RULES.md §4, rule 4), but the rotation decides from which two sides a robot can place or
//! pick it up (the access locations, RULES.md §3). The high level takes the goal file's
//! rotation its reachability test met first (the given one, for a goal block), so a block may
//! be handled from the far side of a wall when the near side would do.

use macc_world::{Block, BlockAction, BlockLength, Profile, Rotation, World, shortest_trip_in};

/// `actions` with each length-1 block's rotation chosen so that the trips handling it are as
/// short as they can be in sequence: for every *lifetime* of a length-1 block (its ADD and the
/// REMOVE that takes it away, if any, which must handle the same block) the rotation with the
/// lower sum of [`shortest_trip_in`] costs, in the world after the actions before each, ties to
/// the rotation given. Nothing else changes: rotation does not change which cells are filled,
/// so every other action's trip, and whether it is executable, stays the same. An action that
/// is not executable in sequence is left as it is (the caller's graph reports it). Sequences
/// longer than [`crate::REORDER_MAX_ACTIONS`] are returned unchanged (the extra searches would
/// cost seconds on a tree plan's thousands of cubes). [`crate::build_reordered`] makes this
/// choice itself, judged by the graph too.
pub fn shorter_handling(
    profile: Profile,
    start: &World,
    actions: &[BlockAction],
) -> Vec<BlockAction> {
    let mut out = actions.to_vec();
    if actions.len() > crate::REORDER_MAX_ACTIONS {
        return out;
    }
    // Trip cost of each length-1 action under each rotation (None: not executable so).
    let mut cost: Vec<[Option<u64>; 2]> = vec![[None; 2]; actions.len()];
    let mut world = start.clone();
    for (k, action) in actions.iter().enumerate() {
        let block = action.block();
        if block.length == BlockLength::ONE {
            for (i, r) in Rotation::BOTH.into_iter().enumerate() {
                let turned = Block {
                    rotation: r,
                    ..block
                };
                cost[k][i] = match action {
                    BlockAction::Add(_) => {
                        shortest_trip_in(profile, &world, BlockAction::Add(turned)).ok()
                    }
                    BlockAction::Remove(_) => {
                        let mut w = world.clone();
                        if w.remove(&block).is_err() || w.add(turned).is_err() {
                            None
                        } else {
                            shortest_trip_in(profile, &w, BlockAction::Remove(turned)).ok()
                        }
                    }
                }
                .map(|t| t.cost());
            }
        }
        if world.apply(action).is_err() {
            return out;
        }
    }
    for (i, action) in actions.iter().enumerate() {
        let BlockAction::Add(block) = *action else {
            continue;
        };
        if block.length != BlockLength::ONE {
            continue;
        }
        let removal = actions[i + 1..]
            .iter()
            .position(|a| matches!(a, BlockAction::Remove(b) if b.centre == block.centre && b.length == BlockLength::ONE))
            .map(|p| i + 1 + p);
        let total = |r: usize| -> Option<u64> {
            let add = cost[i][r]?;
            match removal {
                Some(j) => Some(add + cost[j][r]?),
                None => Some(add),
            }
        };
        let given = Rotation::BOTH
            .iter()
            .position(|&r| r == block.rotation)
            .expect("two rotations");
        let other = 1 - given;
        if let (Some(o), Some(g)) = (total(other), total(given))
            && o < g
        {
            let turned = Block {
                rotation: Rotation::BOTH[other],
                ..block
            };
            out[i] = BlockAction::Add(turned);
            if let Some(j) = removal {
                out[j] = BlockAction::Remove(turned);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use macc_world::{Cell, Dims};

    fn cube(x: i32, y: i32, r: Rotation) -> Block {
        Block::new(BlockLength::ONE, r, Cell::new(x, y, 0))
    }

    #[test]
    fn cubes_are_handled_from_the_nearer_sides() {
        let dims = Dims::new(5, 5, 2).unwrap();
        let start = World::empty(dims);
        // (1, 2, 0) along x is handled from (1, 1, 0) or (1, 3, 0), a step in (5 actions);
        // along y from (0, 2, 0) on the boundary (3 actions).
        let near_edge = cube(1, 2, Rotation::AlongX);
        // (2, 2, 0) is two steps in on either axis: the given rotation stays.
        let centre = cube(2, 2, Rotation::AlongX);
        let seq = [
            BlockAction::Add(near_edge),
            BlockAction::Add(centre),
            BlockAction::Remove(near_edge),
        ];
        let turned = cube(1, 2, Rotation::AlongY);
        assert_eq!(
            shorter_handling(Profile::Cuboid, &start, &seq),
            [
                BlockAction::Add(turned),
                BlockAction::Add(centre),
                BlockAction::Remove(turned),
            ]
        );
        // The graph builder for fleets makes the same choice (its graph is no worse).
        let graph = crate::build_reordered(Profile::Cuboid, &start, &seq).unwrap();
        assert!(graph.actions().contains(&BlockAction::Add(turned)));
        assert!(graph.actions().contains(&BlockAction::Remove(turned)));
        let add = graph
            .actions()
            .iter()
            .position(|a| *a == BlockAction::Add(turned))
            .unwrap();
        assert_eq!(graph.trips()[add].cost(), 3);
    }

    #[test]
    fn long_blocks_and_long_sequences_are_left_alone() {
        let dims = Dims::new(5, 5, 2).unwrap();
        let start = World::empty(dims);
        let long = Block::new(BlockLength::THREE, Rotation::AlongX, Cell::new(2, 1, 0));
        let seq = [BlockAction::Add(long)];
        assert_eq!(shorter_handling(Profile::Cuboid, &start, &seq), seq);
        let many =
            vec![BlockAction::Add(cube(1, 2, Rotation::AlongX)); crate::REORDER_MAX_ACTIONS + 1];
        assert_eq!(shorter_handling(Profile::Cuboid, &start, &many), many);
    }
}
