//! A compact occupancy grid: one bit per cell.

use crate::geometry::{Block, Cell, Dims};
use std::fmt;

/// Which cells of a world are filled, as a bitset over the dense cell index of [`Dims`].
///
/// Equality and hashing look at the bits (and the size), so an `Occupancy` is directly usable as
/// a search-state key. Cells outside the world read as empty.
#[derive(Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Occupancy {
    dims: Dims,
    words: Box<[u64]>,
}

impl Occupancy {
    /// A world of size `dims` with every cell empty.
    pub fn empty(dims: Dims) -> Self {
        Self {
            dims,
            words: vec![0; dims.cell_count().div_ceil(64)].into_boxed_slice(),
        }
    }

    /// The size of the world.
    pub fn dims(&self) -> Dims {
        self.dims
    }

    /// Whether an in-world cell is filled; cells outside the world are never filled.
    #[inline]
    pub fn is_filled(&self, c: Cell) -> bool {
        match self.dims.index(c) {
            Some(i) => self.words[i >> 6] >> (i & 63) & 1 == 1,
            None => false,
        }
    }

    /// Fills or empties an in-world cell; returns false (and does nothing) outside the world.
    pub fn set(&mut self, c: Cell, filled: bool) -> bool {
        let Some(i) = self.dims.index(c) else {
            return false;
        };
        let bit = 1u64 << (i & 63);
        if filled {
            self.words[i >> 6] |= bit;
        } else {
            self.words[i >> 6] &= !bit;
        }
        true
    }

    /// Fills (or empties) every cell of a block.
    pub fn set_block(&mut self, block: &Block, filled: bool) {
        for c in block.cells() {
            self.set(c, filled);
        }
    }

    /// Number of filled cells.
    pub fn count(&self) -> usize {
        self.words.iter().map(|w| w.count_ones() as usize).sum()
    }

    /// The filled cells, in index order.
    pub fn filled_cells(&self) -> impl Iterator<Item = Cell> + '_ {
        self.words.iter().enumerate().flat_map(move |(wi, &w)| {
            let mut bits = w;
            std::iter::from_fn(move || {
                if bits == 0 {
                    return None;
                }
                let b = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                Some(self.dims.cell(wi * 64 + b))
            })
        })
    }

    /// Keeps only the cells filled in both (the sizes must match).
    pub fn intersect_with(&mut self, other: &Occupancy) {
        assert_eq!(self.dims, other.dims, "occupancies of different worlds");
        for (a, b) in self.words.iter_mut().zip(other.words.iter()) {
            *a &= b;
        }
    }

    /// Fills every cell filled in either (the sizes must match).
    pub fn union_with(&mut self, other: &Occupancy) {
        assert_eq!(self.dims, other.dims, "occupancies of different worlds");
        for (a, b) in self.words.iter_mut().zip(other.words.iter()) {
            *a |= b;
        }
    }

    /// The raw words of the bitset (for hashing and fingerprints).
    pub fn words(&self) -> &[u64] {
        &self.words
    }
}

impl fmt::Debug for Occupancy {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Occupancy({} filled of {})", self.count(), self.dims)
    }
}
