//! The zero estimate: plain uniform-cost search ([`crate::HeuristicKind::Zero`]).

use super::{EstimatedState, Heuristic};
use macc_world::Cell;

/// `0` for every state.
#[derive(Clone, Copy, Debug, Default)]
pub struct Zero;

impl Heuristic for Zero {
    fn estimate(&mut self, _: &EstimatedState<'_>, _: Option<&mut Vec<Cell>>) -> Option<u32> {
        Some(0)
    }
}
