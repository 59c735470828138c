//! The build of an action dependency graph ([`build`]): the trips of the sequence (or of a
//! reordering of it), then the graph they give.

use crate::AdgError;
use crate::action_graph::{ActionGraph, assemble};
use crate::options::{AdgOptions, SequenceOrder};
use crate::reorder::{REORDER_MAX_ACTIONS, reordered};
use crate::trips::{TripSearches, plan_trips};
use macc_world::{BlockAction, World};

/// Builds the action dependency graph of `actions`, done in sequence from `start`, under
/// `options` (see [`AdgOptions`]).
///
/// Node `i` of the result is `graph.actions()[i]`: `actions[i]` for
/// [`SequenceOrder::AsGiven`], a permutation of `actions` (up to the rotations of length-1
/// blocks) that is executable in sequence for [`SequenceOrder::Reordered`]; the graph's
/// guarantees (crate documentation) hold for it.
///
/// Fails on the first action that the trip search rejects in the world after the actions
/// before it. In the given order it takes `O(n · (r + 1) · BFS + n² · cells / 64)` time for
/// `r` rounds (the trip choice); a reordering builds at most [`crate::REORDER_BUILDS`] graphs.
pub fn build(
    start: &World,
    actions: &[BlockAction],
    options: &AdgOptions,
) -> Result<ActionGraph, AdgError> {
    match options.order {
        SequenceOrder::Reordered if actions.len() <= REORDER_MAX_ACTIONS => {
            // Orders that differ in a few actions see the same worlds elsewhere (the world
            // before an action depends on the set of actions before it, not on their order),
            // so most searches of a candidate order were already made for an earlier one.
            let mut searches = TripSearches::remembered(options.profile, options.trips);
            let (seq, trips) = reordered(&mut searches, start, actions)?;
            let (set, end) = trips.into_chosen();
            Ok(assemble(start, end, &seq, set))
        }
        SequenceOrder::Reordered | SequenceOrder::AsGiven => {
            let mut searches = TripSearches::single(options.profile, options.trips);
            let (set, end) = plan_trips(&mut searches, start, actions)?.into_chosen();
            Ok(assemble(start, end, actions, set))
        }
    }
}
