//! The estimates of the number of abstract actions still needed, one file each, behind one
//! trait ([`Heuristic`]); [`for_kind`] makes the one a [`HeuristicKind`] names.
//!
//! The A* core checks the dead ends every estimate shares (an unplaced goal block that placed
//! goal blocks make impossible to place) before it asks the estimate; an estimate may find
//! more of them (`None`).
//!
//! Adding a heuristic: a file here implementing [`Heuristic`], a variant of [`HeuristicKind`]
//! (with its name, description and place in [`HeuristicKind::ALL`]), and its arm in
//! [`for_kind`]; the command line lists every variant of [`HeuristicKind::ALL`].

mod paper;
mod pose;
mod staircase;
mod zero;

pub use crate::options::HeuristicKind;
pub use paper::PaperLevels;
pub(crate) use pose::pose_climb;
pub use pose::{PoseStaircase, pose_staircase, pose_staircase_scaffolds};
pub use staircase::{ColumnStaircase, StaircaseEstimator, staircase_scaffolds};
pub use zero::Zero;

use crate::options::Focus;
use macc_world::{Block, Cell, Dims, Occupancy};

/// What an estimate reads of a search state.
#[derive(Clone, Copy, Debug)]
pub struct EstimatedState<'a> {
    /// The world of the state.
    pub world: &'a Occupancy,
    /// The cells of the goal blocks the search ends with (present for support, as they will be).
    pub goal: &'a Occupancy,
    /// The goal blocks (and required scaffolds, as cubes) the state still lacks.
    pub unplaced: &'a [Block],
    /// The scaffolds present: each costs its REMOVE later.
    pub scaffolds: u32,
}

impl EstimatedState<'_> {
    /// `n_g + n_p`: one ADD per block still to place, one REMOVE per scaffold present.
    pub fn actions_left(&self) -> u32 {
        self.unplaced.len() as u32 + self.scaffolds
    }
}

/// An estimate of the abstract actions still needed from a state.
pub trait Heuristic {
    /// The estimate, or `None` for a dead end the estimate finds. With `staircase` (asked only
    /// when [`Heuristic::records_staircase`] holds for the pass), the scaffold cells the
    /// estimate counted are appended to it: the pass's focus offers scaffold ADDs there.
    fn estimate(
        &mut self,
        state: &EstimatedState<'_>,
        staircase: Option<&mut Vec<Cell>>,
    ) -> Option<u32>;

    /// Whether a pass with `focus` asks this estimate for its staircase cells.
    fn records_staircase(&self, focus: Focus) -> bool {
        let _ = focus;
        false
    }
}

/// The estimate `kind` names, with fresh buffers.
pub fn for_kind(kind: HeuristicKind) -> Box<dyn Heuristic> {
    match kind {
        HeuristicKind::Zero => Box::new(Zero),
        HeuristicKind::Paper => Box::new(PaperLevels),
        HeuristicKind::Staircase => Box::new(ColumnStaircase::default()),
        HeuristicKind::PoseStaircase => Box::new(PoseStaircase),
    }
}

/// The in-world horizontal neighbours of column `(x, y)`.
pub(crate) fn neighbours_in(dims: Dims, x: i32, y: i32) -> impl Iterator<Item = (i32, i32)> {
    [(1, 0), (-1, 0), (0, 1), (0, -1)]
        .into_iter()
        .map(move |(dx, dy)| (x + dx, y + dy))
        .filter(move |&(a, b)| a >= 0 && b >= 0 && a < dims.x() && b < dims.y())
}
