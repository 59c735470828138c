//! Which rotation each length-1 block is handled with.
//!
//! A length-1 block fills one cell whatever its rotation, and the goal does not fix it
//! (RULES.md §4, rule 4), but the rotation decides from which two sides a robot can place or
//! pick it up (the access locations, RULES.md §3). The high level records the first rotation
//! its reachability test accepts (for a goal cube the goal file's, when that one reaches it),
//! so a cube may be handled from the far side of a wall when the near side would do.

use macc_world::{Block, BlockAction, BlockLength, Profile, World, shortest_trip_in};

/// `actions` with each length-1 block's rotation chosen so that the trips handling it are as
/// short as they can be in sequence: for every `CubeLifetime` the rotation with the lower sum
/// of [`shortest_trip_in`] costs, in the world after the actions before each, ties to the
/// rotation given. Nothing else changes: rotation does not change which cells are filled, so
/// every other action's trip, and whether it is executable, stays the same. An action that is
/// not executable in sequence is left as it is (the caller's graph reports it). Sequences
/// longer than [`crate::REORDER_MAX_ACTIONS`] are returned unchanged (the extra searches would
/// cost seconds on a tree plan's thousands of cubes). A reordered [`crate::build`] makes this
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
    let Some(before) = worlds_before(start, actions) else {
        return out;
    };
    let mut trip =
        |w: &World, a: BlockAction| shortest_trip_in(profile, w, a).ok().map(|t| t.cost());
    // Lifetimes are independent: turning one changes no other action's trip.
    for life in cube_lifetimes(actions) {
        let turned = life.block.turned();
        if let (Some(new), Some(old)) = (
            life.cost(turned, &before, &mut trip),
            life.cost(life.block, &before, &mut trip),
        ) && new < old
        {
            life.turn(&mut out, turned);
        }
    }
    out
}

/// A length-1 block's stay in a sequence: its ADD, and the REMOVE that takes it away, if any
/// (which must handle the same block, so both get one rotation).
pub(crate) struct CubeLifetime {
    pub(crate) add: usize,
    pub(crate) remove: Option<usize>,
    /// The block as the sequence has it.
    pub(crate) block: Block,
}

impl CubeLifetime {
    /// The index of the last action that sees the block in the world before it (the REMOVE,
    /// or the sequence's last action).
    pub(crate) fn last_seen(&self, len: usize) -> usize {
        self.remove.unwrap_or(len - 1)
    }

    /// The sum of `trip`'s costs of the lifetime's actions handling `block` (the same cube,
    /// perhaps turned), each in the world before it (`before`, holding `self.block`); `None`
    /// if one is not executable so.
    pub(crate) fn cost(
        &self,
        block: Block,
        before: &[World],
        trip: &mut impl FnMut(&World, BlockAction) -> Option<u64>,
    ) -> Option<u64> {
        let mut cost = trip(&before[self.add], BlockAction::Add(block))?;
        if let Some(j) = self.remove {
            let mut w = before[j].clone();
            replace(&mut w, &self.block, block)?;
            cost += trip(&w, BlockAction::Remove(block))?;
        }
        Some(cost)
    }

    /// Rewrites the lifetime's actions in `seq` to handle `block`.
    pub(crate) fn turn(&self, seq: &mut [BlockAction], block: Block) {
        seq[self.add] = BlockAction::Add(block);
        if let Some(j) = self.remove {
            seq[j] = BlockAction::Remove(block);
        }
    }
}

/// The lifetimes of the length-1 blocks added in `actions`, in ADD order.
pub(crate) fn cube_lifetimes(actions: &[BlockAction]) -> Vec<CubeLifetime> {
    let is_cube_at = |a: &BlockAction, b: &Block| {
        a.block().length == BlockLength::ONE && a.block().centre == b.centre
    };
    (0..actions.len())
        .filter_map(|add| match actions[add] {
            BlockAction::Add(block) if block.length == BlockLength::ONE => Some(CubeLifetime {
                add,
                remove: (add + 1..actions.len()).find(|&j| {
                    matches!(actions[j], BlockAction::Remove(_)) && is_cube_at(&actions[j], &block)
                }),
                block,
            }),
            _ => None,
        })
        .collect()
}

/// The world before each action of `actions` done in sequence from `start`; `None` if the
/// world refuses one of them.
pub(crate) fn worlds_before(start: &World, actions: &[BlockAction]) -> Option<Vec<World>> {
    let mut out = Vec::with_capacity(actions.len());
    let mut world = start.clone();
    for action in actions {
        out.push(world.clone());
        world.apply(action).ok()?;
    }
    Some(out)
}

/// `world` with block `old` replaced by `new` (the same cells); `None` if `old` is not there.
pub(crate) fn replace(world: &mut World, old: &Block, new: Block) -> Option<()> {
    world.remove(old).ok()?;
    world.add(new).ok()
}

#[cfg(test)]
mod tests {
    use super::*;
    use macc_world::{Cell, Dims, Rotation};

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
        let reordered = crate::AdgOptions {
            order: crate::SequenceOrder::Reordered,
            ..crate::AdgOptions::default()
        };
        let graph = crate::build(&start, &seq, &reordered).unwrap();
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
