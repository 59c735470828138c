//! A hill climb over sequences of the same actions' variations, judged by the graph alone
//! ([`climb_sequences`]).

use crate::AdgError;
use crate::action_graph::{ActionGraph, assemble};
use crate::build::build;
use crate::options::{AdgOptions, ClimbOptions, TripChoice};
use crate::reorder::{
    ChainScore, REORDER_MAX_ACTIONS, chain_score, descend, reordered, turn_for_shorter_trips,
};
use crate::trips::{PlannedTrips, TripSearches, plan_trips_after};
use hashbrown::HashSet;
use macc_world::{BlockAction, Profile, World, action_is_possible};
use serde::Serialize;
use std::time::Instant;

/// Whether every action of `seq` passes the rules' checks that need no search
/// ([`action_is_possible`]) in the world after the actions before it.
fn rules_allow(profile: Profile, start: &World, seq: &[BlockAction]) -> bool {
    let mut world = start.clone();
    seq.iter()
        .all(|a| action_is_possible(profile, &world, *a).is_ok() && world.apply(a).is_ok())
}

/// Most candidate sequences [`climb_sequences`] builds by default (see `macc_driver`'s
/// interface stage): enough for nearly every climb over the paper's 200 structures to end at a
/// sequence that no move improves (docs/benchmarks.md).
pub const CLIMB_BUILDS: usize = 1000;

/// Most reorderings [`climb_sequences`] tries after each candidate (fewer than the reordering's
/// [`crate::REORDER_BUILDS`]: the candidate starts from an order the descent has seen).
pub const CLIMB_DESCENT_BUILDS: usize = 4;

/// What [`climb_sequences`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, serde::Deserialize)]
pub struct ClimbStats {
    /// Candidate sequences taken from `moves` (executable or not).
    pub builds: usize,
    /// Candidates that replaced the current sequence.
    pub kept: usize,
}

/// The climb's estimate of a graph: rounds, then the estimated makespan (every action as early
/// as its trip's approach and its predecessors allow), then the sum of the trips' costs.
fn climb_key(trips: &PlannedTrips) -> (usize, u64, u64) {
    climb_key_of(trips, chain_score(trips.chosen()).0)
}

/// [`climb_key`] of trips whose `chain_score` is known.
fn climb_key_of(trips: &PlannedTrips, (estimate, rounds, _): ChainScore) -> (usize, u64, u64) {
    let cost = trips.chosen().trips.iter().map(|t| t.cost()).sum();
    (rounds, estimate, cost)
}

/// A hill climb over sequences, judged by the graph alone: from the reordered order ([`crate::SequenceOrder::Reordered`]) of
/// `actions`, each candidate of `moves(current)` (in its order) gets its trips (those of the
/// prefix it shares with the current sequence reused) and at most [`CLIMB_DESCENT_BUILDS`]
/// steps of the reordering descent, and the first whose graph has fewer rounds, or as many and
/// a lower estimated makespan, or both the same and a lower sum of trip costs, becomes the
/// current sequence. The climb ends when no candidate is better, after `options.max_candidates`
/// candidates, or once `options.deadline` has passed (checked before each candidate). Then the cubes' rotations are
/// tried once more (a moved scaffold may be handled better turned). Returns the graph of the
/// last current sequence (with no candidates, the reordered graph) and what the climb did.
///
/// `moves` proposes sequences, unchecked: one that breaks a rule somewhere is rejected by
/// replaying its worlds, one that is not executable costs its trips up to the failing action,
/// and one whose reordered order was built already is skipped. All candidates share their trip
/// searches, so one that differs from earlier ones in a few places costs few searches. The
/// climbed graph never has more rounds than the reordered one. Deterministic for
/// deterministic `moves` (the deadline aside).
///
/// Why: the high level returns one of many sequences of its length, chosen by its search's
/// tie-breaking, and their graphs' parallelism differs widely. Sequences longer than
/// [`REORDER_MAX_ACTIONS`] are not climbed (the graph of
/// the given order).
pub fn climb_sequences<I>(
    start: &World,
    actions: &[BlockAction],
    options: &ClimbOptions,
    mut moves: impl FnMut(&[BlockAction]) -> I,
) -> Result<(ActionGraph, ClimbStats), AdgError>
where
    I: IntoIterator<Item = Vec<BlockAction>>,
{
    let ClimbOptions {
        profile,
        max_candidates: budget,
        deadline,
    } = *options;
    let mut stats = ClimbStats::default();
    if actions.len() > REORDER_MAX_ACTIONS {
        let given = AdgOptions {
            profile,
            ..AdgOptions::default()
        };
        return Ok((build(start, actions, &given)?, stats));
    }
    let mut searches = TripSearches::remembered(profile, TripChoice::FewerRounds);
    let (mut seq, mut trips) = reordered(&mut searches, start, actions)?;
    let mut score = climb_key(&trips);
    let mut built: HashSet<Vec<BlockAction>> = HashSet::new();
    built.insert(seq.clone());
    'climb: loop {
        for candidate in moves(&seq) {
            if stats.builds >= budget || deadline.is_some_and(|d| Instant::now() >= d) {
                break 'climb;
            }
            stats.builds += 1;
            // Most moves break a rule (support, a block above, a cell taken) somewhere: found by
            // replaying the worlds, before any of the candidate's searches.
            if !rules_allow(profile, start, &candidate) {
                continue;
            }
            // The trips of the prefix the candidate shares with the current sequence stay.
            let same = seq
                .iter()
                .zip(&candidate)
                .take_while(|(a, b)| a == b)
                .count();
            let Ok(t) = plan_trips_after(&mut searches, start, &candidate, Some((&trips, same)))
            else {
                continue;
            };
            let (order, t, chain) =
                descend(&mut searches, start, candidate, t, CLIMB_DESCENT_BUILDS);
            if !built.insert(order.clone()) {
                continue;
            }
            let k = climb_key_of(&t, chain);
            if k < score {
                (seq, trips, score) = (order, t, k);
                stats.kept += 1;
                continue 'climb;
            }
        }
        break;
    }
    if stats.kept > 0 {
        // Scaffolds the moves put elsewhere may be handled better turned.
        let (turned, t) = turn_for_shorter_trips(&mut searches, start, seq.clone(), trips.clone());
        if climb_key(&t) < score {
            (seq, trips) = (turned, t);
        }
    }
    let (set, end) = trips.into_chosen();
    Ok((assemble(start, end, &seq, set), stats))
}
