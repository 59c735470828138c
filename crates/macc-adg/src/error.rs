//! Why a sequence has no action dependency graph ([`AdgError`]).

use macc_world::{BlockAction, TripError, WorldError};

/// Why a sequence has no action dependency graph: an action is not executable after the
/// actions before it, done in sequence from the start world.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum AdgError {
    /// `shortest_trip` rejects action `index` in the world after actions `0..index`.
    #[error("action {index} is not executable after the actions before it: {reason}")]
    NotExecutable {
        /// The action's position in the sequence.
        index: usize,
        /// The rejected action.
        action: BlockAction,
        /// Why no trip does it.
        reason: TripError,
    },
    /// The world rejects the change of action `index` (a trip was found, but the world's own
    /// bookkeeping refuses the block; this indicates inconsistent rules).
    #[error("action {index} ({action}) cannot be applied to the world: {reason}")]
    NotApplicable {
        /// The action's position in the sequence.
        index: usize,
        /// The refused action.
        action: BlockAction,
        /// The world's reason.
        reason: WorldError,
    },
}
