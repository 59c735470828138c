//! The reordering of a sequence for parallelism: cubes turned where their trips get shorter
//! and the graph no worse ([`turn_for_shorter_trips`]), then a descent that moves an action of
//! a critical chain to just after its successor ([`descend`]), judged by [`chain_score`].

use crate::AdgError;
use crate::rotations::{cube_lifetimes, replace, worlds_before};
use crate::trips::{PlannedTrips, TripSearches, TripSet, plan_trips, plan_trips_after};
use macc_world::{BlockAction, World};

/// How many graphs the reordering builds at most while it looks for a better order.
pub const REORDER_BUILDS: usize = 24;
/// Longer sequences are not reordered (each try costs `O(n²)` footprint comparisons).
pub const REORDER_MAX_ACTIONS: usize = 300;

/// The reordered sequence of `actions` ([`crate::SequenceOrder::Reordered`]) and its trips,
/// before the graph is assembled.
///
/// First the cubes are turned where their trips get shorter ([`turn_for_shorter_trips`]); then
/// a deterministic descent on (estimated makespan, rounds, actions on a longest chain; see
/// [`chain_score`]): for each critical edge `i → j` (both on a chain of as many rounds as the
/// graph has, `j` in the next round), the order with `S[i]` moved to just after `S[j]` is
/// tried; the first strictly better one is taken and the descent starts again, up to
/// [`REORDER_BUILDS`] graphs in all. Every candidate order is built, and one that is not
/// executable is dropped. Why: the high level orders independent actions arbitrarily, and an
/// early action whose trip touches a later one's cells ties the later one (and everything
/// after it) to it, although the other order is as valid.
pub(crate) fn reordered(
    searches: &mut TripSearches,
    start: &World,
    actions: &[BlockAction],
) -> Result<(Vec<BlockAction>, PlannedTrips), AdgError> {
    let trips = plan_trips(searches, start, actions)?;
    let (seq, trips) = turn_for_shorter_trips(searches, start, actions.to_vec(), trips);
    let (seq, trips, _) = descend(searches, start, seq, trips, REORDER_BUILDS - 1);
    Ok((seq, trips))
}

/// The reordering descent of the reordering from `seq` (whose trips are `trips`), with at
/// most `budget` more builds; with the result's `chain_score`.
pub(crate) fn descend(
    searches: &mut TripSearches,
    start: &World,
    mut seq: Vec<BlockAction>,
    mut trips: PlannedTrips,
    budget: usize,
) -> (Vec<BlockAction>, PlannedTrips, ChainScore) {
    let mut builds = 0;
    let (mut score, mut critical) = chain_score(trips.chosen());
    'descent: loop {
        for &(i, j) in &critical {
            if builds >= budget {
                break 'descent;
            }
            builds += 1;
            let mut candidate = seq.clone();
            let moved = candidate.remove(i);
            candidate.insert(j, moved);
            if let Ok(t) = plan_trips_after(searches, start, &candidate, Some((&trips, i))) {
                let (s, c) = chain_score(t.chosen());
                if s < score {
                    (seq, trips, score, critical) = (candidate, t, s, c);
                    continue 'descent;
                }
            }
        }
        break;
    }
    (seq, trips, score)
}

/// At most this many rotations the reordering tries for its length-1 blocks.
pub const ROTATION_TRIES: usize = 16;

/// The sequence with length-1 blocks handled with the other rotation where that gives shorter
/// trips and no worse a graph (see [`crate::shorter_handling`] for why the rotation is free).
/// Each lifetime of a length-1 block (its ADD and the REMOVE that takes it away, if any) whose
/// shortest trips in sequence add up to less with the other rotation is tried, in sequence
/// order, up to [`ROTATION_TRIES`]: the change is kept when the graph's (estimated makespan,
/// rounds, actions on a longest chain; see `chain_score`) is no worse and the sum of its trips'
/// costs lower. Judged by the graph, not the trips alone: a shorter trip that walks over the
/// cells of later actions would tie them to it (more rounds, a longer makespan).
pub(crate) fn turn_for_shorter_trips(
    searches: &mut TripSearches,
    start: &World,
    mut seq: Vec<BlockAction>,
    mut trips: PlannedTrips,
) -> (Vec<BlockAction>, PlannedTrips) {
    let key = |t: &PlannedTrips| {
        let set = t.chosen();
        let cost: u64 = set.trips.iter().map(|t| t.cost()).sum();
        (chain_score(set).0, cost)
    };
    let Some(mut before) = worlds_before(start, &seq) else {
        return (seq, trips);
    };
    let mut tries = 0;
    for life in cube_lifetimes(&seq) {
        if tries >= ROTATION_TRIES {
            break;
        }
        let turned = life.block.turned();
        let mut trip =
            |w: &World, a: BlockAction| searches.shortest(w, a).ok().map(|(t, _)| t.cost());
        let Some(new_cost) = life.cost(turned, &before, &mut trip) else {
            continue;
        };
        let old_cost = trips.shortest.trips[life.add].cost()
            + life.remove.map_or(0, |j| trips.shortest.trips[j].cost());
        if new_cost >= old_cost {
            continue;
        }
        tries += 1;
        let mut candidate = seq.clone();
        life.turn(&mut candidate, turned);
        if let Ok(t) = plan_trips_after(searches, start, &candidate, Some((&trips, life.add)))
            && key(&t) < key(&trips)
        {
            seq = candidate;
            trips = t;
            // The worlds before the later actions that see the cube hold it turned now.
            for w in &mut before[life.add + 1..=life.last_seen(seq.len())] {
                replace(w, &life.block, turned);
            }
        }
    }
    (seq, trips)
}

/// (estimated makespan, rounds, actions on a chain of that many rounds), and the critical edges
/// `i → j` (both on such a chain, `j` one round after `i`), in order of `i`, then `j`. The
/// estimate ignores the robots' interference: every action as early as its trip's approach and
/// its predecessors allow, then its trip's way back.
pub(crate) fn chain_score(set: &TripSet) -> (ChainScore, Vec<(usize, usize)>) {
    let n = set.trips.len();
    let rounds = set.round_count();
    // Conflicts, as ascending successor and predecessor lists.
    let mut succs: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut preds: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (i, a) in set.footprints.iter().enumerate() {
        for (j, b) in set.footprints.iter().enumerate().skip(i + 1) {
            if a.conflicts_with(b) {
                succs[i].push(j);
                preds[j].push(i);
            }
        }
    }
    // Longest chain of conflicts after each action, counted in actions after it.
    let mut after = vec![0usize; n];
    for i in (0..n).rev() {
        after[i] = succs[i].iter().map(|&j| after[j] + 1).max().unwrap_or(0);
    }
    let on_chain = |i: usize| set.rounds[i] + after[i] + 1 == rounds;
    let mut critical = Vec::new();
    for i in (0..n).filter(|&i| on_chain(i)) {
        critical.extend(
            succs[i]
                .iter()
                .filter(|&&j| on_chain(j) && set.rounds[j] == set.rounds[i] + 1)
                .map(|&j| (i, j)),
        );
    }
    let count = (0..n).filter(|&i| on_chain(i)).count();
    // When each action could be done at the earliest — its trip's approach from the depot, and
    // one step after each action it depends on — and when its robot would be back.
    let mut done_at = vec![0u64; n];
    let mut estimate = 0;
    for j in 0..n {
        let approach = set.trips[j].action_step() as u64;
        let after_preds = preds[j].iter().map(|&i| done_at[i] + 1).max().unwrap_or(0);
        done_at[j] = approach.max(after_preds);
        estimate = estimate.max(done_at[j] + set.trips[j].cost() - approach);
    }
    ((estimate, rounds, count), critical)
}

/// (estimated makespan, rounds, actions on a chain of that many rounds): see `chain_score`.
pub(crate) type ChainScore = (u64, usize, usize);
