//! A world state: the set of blocks, with its occupancy grid kept in step.

use crate::geometry::{Block, Cell, Dims};
use crate::occupancy::Occupancy;
use crate::rules::{BlockAction, is_supported};
use std::collections::BTreeMap;

/// Why a block cannot be added to or removed from a [`World`].
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum WorldError {
    /// A cell of the block to add lies outside the world.
    #[error("block {block}: cell {cell} is outside the {dims} world")]
    OutsideWorld {
        /// The block to add.
        block: Block,
        /// Its first cell outside the world.
        cell: Cell,
        /// The size of the world.
        dims: Dims,
    },
    /// A cell of the block to add is already filled.
    #[error("block {block}: cell {cell} is already filled")]
    Overlap {
        /// The block to add.
        block: Block,
        /// Its first filled cell.
        cell: Cell,
    },
    /// The block to remove is not in the world (with this length, rotation and centre).
    #[error("block {block} is not present")]
    Missing {
        /// The block to remove.
        block: Block,
    },
}

/// A set of pairwise disjoint blocks inside the world, with its occupancy.
///
/// Blocks are keyed by their centre cell (two disjoint blocks never share one), so the set is
/// iterated in a fixed order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct World {
    occupancy: Occupancy,
    blocks: BTreeMap<Cell, Block>,
}

impl World {
    /// The world of size `dims` with no block.
    pub fn empty(dims: Dims) -> Self {
        Self {
            occupancy: Occupancy::empty(dims),
            blocks: BTreeMap::new(),
        }
    }

    /// A world holding the given blocks; fails on the first block outside the world or
    /// overlapping an earlier one. Support is not checked (see [`World::unsupported_blocks`]).
    pub fn with_blocks(
        dims: Dims,
        blocks: impl IntoIterator<Item = Block>,
    ) -> Result<Self, WorldError> {
        let mut world = World::empty(dims);
        for b in blocks {
            world.add(b)?;
        }
        Ok(world)
    }

    /// The size of the world.
    pub fn dims(&self) -> Dims {
        self.occupancy.dims()
    }

    /// The cells the blocks fill.
    pub fn occupancy(&self) -> &Occupancy {
        &self.occupancy
    }

    /// The blocks, ordered by centre cell.
    pub fn blocks(&self) -> impl ExactSizeIterator<Item = &Block> {
        self.blocks.values()
    }

    /// Exactly this block (length, centre, rotation) is present.
    pub fn contains(&self, block: &Block) -> bool {
        self.blocks.get(&block.centre) == Some(block)
    }

    /// Adds `block` if its cells are inside the world and empty; support is not checked.
    /// On an error the world is unchanged.
    pub fn add(&mut self, block: Block) -> Result<(), WorldError> {
        let dims = self.dims();
        for cell in block.cells() {
            if !dims.contains(cell) {
                return Err(WorldError::OutsideWorld { block, cell, dims });
            }
            if self.occupancy.is_filled(cell) {
                return Err(WorldError::Overlap { block, cell });
            }
        }
        self.occupancy.set_block(&block, true);
        self.blocks.insert(block.centre, block);
        Ok(())
    }

    /// Removes exactly `block` (length, rotation and centre); what stands on it is not
    /// checked. On an error the world is unchanged.
    pub fn remove(&mut self, block: &Block) -> Result<(), WorldError> {
        if !self.contains(block) {
            return Err(WorldError::Missing { block: *block });
        }
        self.blocks.remove(&block.centre);
        self.occupancy.set_block(block, false);
        Ok(())
    }

    /// Applies an abstract action (an add checks bounds and overlap; a remove checks presence).
    pub fn apply(&mut self, action: &BlockAction) -> Result<(), WorldError> {
        match action {
            BlockAction::Add(b) => self.add(*b),
            BlockAction::Remove(b) => self.remove(b),
        }
    }

    /// The blocks that are not supported (RULES.md §1), in order.
    pub fn unsupported_blocks(&self) -> impl Iterator<Item = &Block> {
        self.blocks
            .values()
            .filter(|b| !is_supported(&self.occupancy, b))
    }

    /// Equal as structures (RULES.md §4.4): the same blocks with the same lengths and centres,
    /// and the same rotations for blocks longer than 1.
    pub fn same_structure(&self, goal: &[Block]) -> bool {
        self.blocks.len() == goal.len()
            && goal.iter().all(|g| {
                self.blocks
                    .get(&g.centre)
                    .is_some_and(|b| b.same_goal_block(g))
            })
    }
}
