//! The cells an abstract action changes and the cells its trip and block action depend on.

use macc_world::{Action, Block, Cell, Dims, Pose, Trip, robot_cells, turn_square};

/// A set of in-world cells, one bit per dense cell index of a [`Dims`]. Inserting a cell outside
/// the world does nothing: such cells are never filled and no rule reads them.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct CellSet {
    dims: Dims,
    words: Vec<u64>,
}

impl CellSet {
    pub(crate) fn new(dims: Dims) -> Self {
        Self {
            dims,
            words: vec![0; dims.cell_count().div_ceil(64)],
        }
    }

    pub(crate) fn insert(&mut self, cell: Cell) {
        if let Some(i) = self.dims.index(cell) {
            self.words[i >> 6] |= 1 << (i & 63);
        }
    }

    pub(crate) fn extend(&mut self, cells: impl IntoIterator<Item = Cell>) {
        for c in cells {
            self.insert(c);
        }
    }

    /// Adds the set's cells to `bits` (dense-index bits of the same world).
    pub(crate) fn add_to(&self, bits: &mut [u64]) {
        for (b, w) in bits.iter_mut().zip(&self.words) {
            *b |= w;
        }
    }

    /// Whether the cell of dense index `i` is in the set.
    pub(crate) fn contains_index(&self, i: usize) -> bool {
        self.words
            .get(i >> 6)
            .is_some_and(|w| w >> (i & 63) & 1 == 1)
    }

    /// Whether the two sets share a cell (the conflict test's definition, for its test).
    #[cfg(test)]
    pub(crate) fn intersects(&self, other: &CellSet) -> bool {
        self.words.iter().zip(&other.words).any(|(a, b)| a & b != 0)
    }

    /// The cells, in dense index order.
    pub(crate) fn cells(&self) -> Vec<Cell> {
        let mut out = Vec::new();
        for (wi, &w) in self.words.iter().enumerate() {
            let mut bits = w;
            while bits != 0 {
                let b = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                out.push(self.dims.cell(wi * 64 + b));
            }
        }
        out
    }
}

/// `C_k` and `D_k` of one action (see the crate documentation).
#[derive(Clone, Debug)]
pub(crate) struct Footprint {
    /// The cells the block action fills or empties: the block's cells.
    pub(crate) changed: CellSet,
    /// Every in-world cell whose state the trip and the block action read.
    pub(crate) depends: CellSet,
    /// The dense indices of `changed` (a block's few cells): the conflict test looks these up
    /// instead of intersecting whole sets, which is what makes the graph of a sequence of
    /// thousands of actions quick to assemble (every pair is tested).
    changed_indices: Vec<usize>,
}

impl Footprint {
    /// Two actions conflict when one changes a cell the other reads, or both change one cell.
    pub(crate) fn conflicts_with(&self, other: &Footprint) -> bool {
        self.changed_indices
            .iter()
            .any(|&i| other.depends.contains_index(i) || other.changed.contains_index(i))
            || other
                .changed_indices
                .iter()
                .any(|&i| self.depends.contains_index(i))
    }
}

/// The cells below a block that its support rule reads: below the centre, and below each pair
/// of cells at `±d` along its axis (nothing for a block on the floor).
pub(crate) fn support_cells(block: &Block) -> Vec<Cell> {
    let c = block.centre;
    if c.z == 0 {
        return Vec::new();
    }
    let (ax, ay) = block.rotation.long_axis();
    let mut cells = vec![c.below()];
    for d in 1..=block.length.half() {
        cells.push(c.offset(d * ax, d * ay, -1));
        cells.push(c.offset(-d * ax, -d * ay, -1));
    }
    cells
}

/// The part of a footprint that does not depend on the trip: `C_k`, and the cells the block
/// action itself reads (the block's cells, its support cells and the cells directly above).
pub(crate) fn block_footprint(dims: Dims, action: &macc_world::BlockAction) -> Footprint {
    let block = action.block();
    let mut changed = CellSet::new(dims);
    changed.extend(block.cells());
    let mut depends = CellSet::new(dims);
    depends.extend(block.cells());
    depends.extend(block.cells().map(Cell::above));
    depends.extend(support_cells(&block));
    let changed_indices = block.cells().filter_map(|c| dims.index(c)).collect();
    Footprint {
        changed,
        depends,
        changed_indices,
    }
}

/// Computes `C_k` and `D_k` for a trip, replaying its primitive actions geometrically.
///
/// For every in-world state: the robot's cell, the cell it stands on (`z > 0`), the carried
/// block's cells. For every turn: its turning square. For the block action: the block's cells,
/// its support cells and the cells directly above it.
pub(crate) fn footprint(dims: Dims, trip: &Trip) -> Footprint {
    let Footprint {
        changed,
        mut depends,
        changed_indices,
    } = block_footprint(dims, &trip.action);

    let mut state: Option<(Pose, Option<macc_world::BlockLength>)> = None;
    for action in &trip.actions {
        state = match (*action, state) {
            (
                Action::Enter {
                    at,
                    rotation,
                    carry,
                },
                _,
            ) => Some((Pose::new(at, rotation), carry)),
            (Action::Move { to }, Some((pose, carry))) => {
                Some((Pose::new(to, pose.rotation), carry))
            }
            (Action::Turn, Some((pose, carry))) => {
                depends.extend(turn_square(pose, carry));
                Some((Pose::new(pose.cell, pose.rotation.flipped()), carry))
            }
            (Action::Place(_), Some((pose, _))) => Some((pose, None)),
            (Action::Pickup(b), Some((pose, _))) => Some((pose, Some(b.length))),
            (Action::Exit, _) => None,
            // A wait keeps the robot at the depot; an in-world action without a state cannot
            // occur in a trip from `shortest_trip` and reads nothing.
            (_, s) => s,
        };
        if let Some((pose, carry)) = state {
            depends.extend(robot_cells(pose, carry));
            if pose.cell.z > 0 {
                depends.insert(pose.cell.below());
            }
        }
    }
    Footprint {
        changed,
        depends,
        changed_indices,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use macc_world::{BlockAction, BlockLength, Rotation};

    /// The conflict test by the changed cells' indices agrees with its definition by whole
    /// sets, on pairs of blocks of every length and rotation near each other.
    #[test]
    fn conflict_test_matches_set_intersections() {
        let dims = Dims::new(7, 7, 3).expect("dims");
        let mut footprints = Vec::new();
        for length in [BlockLength::ONE, BlockLength::THREE, BlockLength::FIVE] {
            for rotation in Rotation::BOTH {
                for (x, y, z) in [
                    (1, 1, 0),
                    (2, 1, 0),
                    (3, 3, 0),
                    (3, 2, 1),
                    (3, 3, 1),
                    (6, 6, 2),
                ] {
                    let block = Block::new(length, rotation, Cell::new(x, y, z));
                    footprints.push(block_footprint(dims, &BlockAction::Add(block)));
                }
            }
        }
        let (mut some, mut none) = (0, 0);
        for a in &footprints {
            for b in &footprints {
                let by_sets = a.changed.intersects(&b.depends)
                    || b.changed.intersects(&a.depends)
                    || a.changed.intersects(&b.changed);
                assert_eq!(a.conflicts_with(b), by_sets);
                if by_sets {
                    some += 1;
                } else {
                    none += 1;
                }
            }
        }
        assert!(
            some > 0 && none > 0,
            "both outcomes occur: {some} and {none}"
        );
    }
}
