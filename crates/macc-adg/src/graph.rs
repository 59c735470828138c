//! Building the action dependency graph and what is computed on it.

use crate::footprint::{CellSet, Footprint, block_footprint, footprint};
use crate::rotations::{cube_lifetimes, replace, worlds_before};
use crate::search::{MobilityCache, cuboid_trip};
use hashbrown::{DefaultHashBuilder, HashMap, HashSet, HashTable};
use macc_world::{
    BlockAction, Cell, Dims, Occupancy, Profile, TripError, World, WorldError, action_is_possible,
    shortest_trip_avoiding, shortest_trip_in,
};
use macc_world::{Rotation, Trip};
use petgraph::graph::{DiGraph, NodeIndex};
use serde::Serialize;
use std::fmt::Write as _;
use std::hash::BuildHasher;
use std::rc::Rc;
use std::time::Instant;

/// Why a sequence has no action dependency graph: an action is not executable after the
/// actions before it, done in sequence from the start world.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum AdgError {
    /// `shortest_trip` rejects action `index` in the world after actions `0..index`.
    #[error("action {index} is not executable after the actions before it: {reason}")]
    NotExecutable {
        index: usize,
        action: BlockAction,
        reason: TripError,
    },
    /// The world rejects the change of action `index` (a trip was found, but the world's own
    /// bookkeeping refuses the block; this indicates inconsistent rules).
    #[error("action {index} ({action}) cannot be applied to the world: {reason}")]
    NotApplicable {
        index: usize,
        action: BlockAction,
        reason: WorldError,
    },
}

/// The numbers the `macc` JSON reports about a graph (RULES.md §7).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct AdgSummary {
    /// Number of abstract actions (nodes).
    pub actions: usize,
    /// Edges after transitive reduction.
    pub edges: usize,
    /// Edges before transitive reduction (all pairwise conflicts).
    pub conflict_edges: usize,
    /// Number of rounds (source layers).
    pub rounds: usize,
    /// Size of the largest round.
    pub largest_round: usize,
    /// Longest path, counted in actions (equal to `rounds`).
    pub critical_path: usize,
    /// Longest path, weighted by each action's trip cost (primitive actions).
    pub critical_path_steps: u64,
}

/// The action dependency graph of a sequence. See the crate documentation for the edge rule
/// and its guarantee.
#[derive(Clone, Debug)]
pub struct ActionGraph {
    start: World,
    end: World,
    actions: Vec<BlockAction>,
    trips: Vec<Trip>,
    footprints: Vec<Footprint>,
    /// Transitively reduced; node `i` has weight `i`, edges go from lower to higher indices.
    graph: DiGraph<usize, ()>,
    /// All pairwise conflicts `i → j`, as sorted predecessor lists.
    conflict_preds: Vec<Vec<usize>>,
    /// Round (source layer) of each action.
    round_of: Vec<usize>,
    /// Step-weighted longest path ending at each action, and the predecessor it comes from.
    longest_steps: Vec<(u64, Option<usize>)>,
}

/// Builds the action dependency graph of `actions`, done in sequence from `start`.
///
/// Fails on the first action that `shortest_trip` rejects in the world after the actions
/// before it. Takes `O(n · (r + 1) · BFS + n² · cells / 64)` time for `r` rounds (the trip choice).
pub fn build(start: &World, actions: &[BlockAction]) -> Result<ActionGraph, AdgError> {
    build_in(Profile::Cuboid, start, actions)
}

/// [`build`] under a rules profile: the trips are [`shortest_trip_in`] that profile (for
/// `macc2020`: four-neighbour moves, cubes handled from any side). The edge rule and its
/// soundness argument are the same, because the footprint of a trip reads the same cells.
///
/// The trips are chosen for parallelism (see [`TripChoice::Parallel`]); since that choice is
/// greedy, the graph of the plain shortest trips is built too and kept when it has fewer rounds.
pub fn build_in(
    profile: Profile,
    start: &World,
    actions: &[BlockAction],
) -> Result<ActionGraph, AdgError> {
    let (set, end) = plan_trips(&mut TripSearches::single(profile), start, actions)?.into_best();
    Ok(assemble(start, end, actions, set))
}

/// How many graphs [`build_reordered`] builds at most while it looks for a better order.
pub const REORDER_BUILDS: usize = 24;
/// Longer sequences are not reordered (each try costs `O(n²)` footprint comparisons).
pub const REORDER_MAX_ACTIONS: usize = 300;

/// [`build_in`] of a reordering of `actions` that promises more parallelism, when moving an
/// action of a critical chain to just after its successor on that chain makes one.
///
/// Node `i` of the result is `graph.actions()[i]`, a permutation of `actions` that is
/// executable in sequence (every candidate order is built, and one that is not executable is
/// dropped); the graph's guarantees hold for it. The search is a deterministic descent on
/// (estimated makespan, rounds, actions on a longest chain; see `chain_score`): for each
/// critical edge `i → j` (both on a chain of
/// as many rounds as the graph has, `j` in the next round), the order with `S[i]` moved to
/// just after `S[j]` is tried; the first strictly better one is taken and the search starts
/// again, up to [`REORDER_BUILDS`] graphs in all (none for more than
/// [`REORDER_MAX_ACTIONS`] actions). Why: the high level orders independent
/// actions arbitrarily, and an early action whose trip touches a later one's cells ties the
/// later one (and everything after it) to it, although the other order is as valid.
pub fn build_reordered(
    profile: Profile,
    start: &World,
    actions: &[BlockAction],
) -> Result<ActionGraph, AdgError> {
    if actions.len() > REORDER_MAX_ACTIONS {
        return build_in(profile, start, actions);
    }
    // Orders that differ in a few actions see the same worlds elsewhere (the world before an
    // action depends on the set of actions before it, not on their order), so most searches
    // of a candidate order were already made for an earlier one.
    let mut searches = TripSearches::remembered(profile);
    let (seq, trips) = reordered(&mut searches, start, actions)?;
    let (set, end) = trips.into_best();
    Ok(assemble(start, end, &seq, set))
}

/// [`build_reordered`]'s order and trips, before the graph is assembled.
fn reordered(
    searches: &mut TripSearches,
    start: &World,
    actions: &[BlockAction],
) -> Result<(Vec<BlockAction>, PlannedTrips), AdgError> {
    let trips = plan_trips(searches, start, actions)?;
    let (seq, trips) = turn_for_shorter_trips(searches, start, actions.to_vec(), trips);
    let (seq, trips, _) = descend(searches, start, seq, trips, REORDER_BUILDS - 1);
    Ok((seq, trips))
}

/// The reordering descent of [`build_reordered`] from `seq` (whose trips are `trips`), with at
/// most `budget` more builds; with the result's `chain_score`.
fn descend(
    searches: &mut TripSearches,
    start: &World,
    mut seq: Vec<BlockAction>,
    mut trips: PlannedTrips,
    budget: usize,
) -> (Vec<BlockAction>, PlannedTrips, ChainScore) {
    let mut builds = 0;
    let (mut score, mut critical) = chain_score(trips.best());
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
                let (s, c) = chain_score(t.best());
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

/// Whether every action of `seq` passes the rules' checks that need no search
/// ([`action_is_possible`]) in the world after the actions before it.
fn rules_allow(profile: Profile, start: &World, seq: &[BlockAction]) -> bool {
    let mut world = start.clone();
    seq.iter()
        .all(|a| action_is_possible(profile, &world, *a).is_ok() && world.apply(a).is_ok())
}

/// Most candidate sequences [`climb`] builds by default (see `macc_driver`'s interface stage):
/// enough for nearly every climb over the paper's 200 structures to end at a sequence that no
/// move improves (docs/benchmarks.md, session 15).
pub const CLIMB_BUILDS: usize = 1000;

/// Most reorderings [`climb`] tries after each candidate (fewer than [`build_reordered`]'s
/// [`REORDER_BUILDS`]: the candidate starts from an order the descent has seen).
pub const CLIMB_DESCENT_BUILDS: usize = 4;

/// What [`climb`] did.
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
    climb_key_of(trips, chain_score(trips.best()).0)
}

/// [`climb_key`] of trips whose `chain_score` is known.
fn climb_key_of(trips: &PlannedTrips, (estimate, rounds, _): ChainScore) -> (usize, u64, u64) {
    let cost = trips.best().trips.iter().map(|t| t.cost()).sum();
    (rounds, estimate, cost)
}

/// A hill climb over sequences, judged by the graph alone: from [`build_reordered`]'s order of
/// `actions`, each candidate of `moves(current)` (in its order) gets its trips (those of the
/// prefix it shares with the current sequence reused) and at most [`CLIMB_DESCENT_BUILDS`]
/// steps of the reordering descent, and the first whose graph has fewer rounds, or as many and
/// a lower estimated makespan, or both the same and a lower sum of trip costs, becomes the
/// current sequence. The climb ends when no candidate is better, after `budget` candidates, or
/// once `deadline` has passed (checked before each candidate). Then the cubes' rotations are
/// tried once more (a moved scaffold may be handled better turned). Returns the graph of the
/// last current sequence (for `budget = 0`, [`build_reordered`]'s) and what the climb did.
///
/// `moves` proposes sequences, unchecked: one that breaks a rule somewhere is rejected by
/// replaying its worlds, one that is not executable costs its trips up to the failing action,
/// and one whose reordered order was built already is skipped. All candidates share their trip
/// searches, so one that differs from earlier ones in a few places costs few searches. The
/// climbed graph never has more rounds than [`build_reordered`]'s. Deterministic for
/// deterministic `moves` (the deadline aside).
///
/// Why: the high level returns one of many sequences of its length, chosen by its search's
/// tie-breaking, and their graphs' parallelism differs widely. Sequences longer than
/// [`REORDER_MAX_ACTIONS`] are not climbed ([`build_in`]'s graph).
pub fn climb<I>(
    profile: Profile,
    start: &World,
    actions: &[BlockAction],
    budget: usize,
    deadline: Option<Instant>,
    mut moves: impl FnMut(&[BlockAction]) -> I,
) -> Result<(ActionGraph, ClimbStats), AdgError>
where
    I: IntoIterator<Item = Vec<BlockAction>>,
{
    let mut stats = ClimbStats::default();
    if actions.len() > REORDER_MAX_ACTIONS {
        return Ok((build_in(profile, start, actions)?, stats));
    }
    let mut searches = TripSearches::remembered(profile);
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
    let (set, end) = trips.into_best();
    Ok((assemble(start, end, &seq, set), stats))
}

/// At most this many rotations [`build_reordered`] tries for its length-1 blocks.
pub const ROTATION_TRIES: usize = 16;

/// The sequence with length-1 blocks handled with the other rotation where that gives shorter
/// trips and no worse a graph (see [`crate::shorter_handling`] for why the rotation is free).
/// Each lifetime of a length-1 block (its ADD and the REMOVE that takes it away, if any) whose
/// shortest trips in sequence add up to less with the other rotation is tried, in sequence
/// order, up to [`ROTATION_TRIES`]: the change is kept when the graph's (estimated makespan,
/// rounds, actions on a longest chain; see `chain_score`) is no worse and the sum of its trips'
/// costs lower. Judged by the graph, not the trips alone: a shorter trip that walks over the
/// cells of later actions would tie them to it (more rounds, a longer makespan).
fn turn_for_shorter_trips(
    searches: &mut TripSearches,
    start: &World,
    mut seq: Vec<BlockAction>,
    mut trips: PlannedTrips,
) -> (Vec<BlockAction>, PlannedTrips) {
    let key = |t: &PlannedTrips| {
        let set = t.best();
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
fn chain_score(set: &TripSet) -> (ChainScore, Vec<(usize, usize)>) {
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
type ChainScore = (u64, usize, usize);

/// How [`build_with`] picks each action's trip.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TripChoice {
    /// The shortest trip ([`shortest_trip_in`]; ties to the first access location).
    Shortest,
    /// A trip a few actions longer when that puts the action in an earlier round or keeps it
    /// off the cells later actions change (crate documentation, "Choosing the trips").
    Parallel,
}

/// The graph of `actions` with the trips picked by `choice`; [`build_in`] takes the one of
/// both choices with fewer rounds (the parallel one on ties).
pub fn build_with(
    profile: Profile,
    start: &World,
    actions: &[BlockAction],
    choice: TripChoice,
) -> Result<ActionGraph, AdgError> {
    let trips = plan_trips(&mut TripSearches::single(profile), start, actions)?;
    let chosen = match choice {
        TripChoice::Shortest => trips.shortest,
        TripChoice::Parallel => trips.parallel,
    };
    Ok(assemble(start, trips.end, actions, chosen))
}

/// One trip per action, their footprints and their rounds (source layers). Trips and footprints
/// are shared: the sets of a climb's candidates hold the same ones many times over.
#[derive(Clone)]
struct TripSet {
    trips: Vec<Rc<Trip>>,
    footprints: Vec<Rc<Footprint>>,
    rounds: Vec<usize>,
}

impl TripSet {
    fn new(n: usize) -> Self {
        TripSet {
            trips: Vec::with_capacity(n),
            footprints: Vec::with_capacity(n),
            rounds: Vec::with_capacity(n),
        }
    }

    fn push(&mut self, trip: Rc<Trip>, fp: Rc<Footprint>, round: usize) {
        self.trips.push(trip);
        self.footprints.push(fp);
        self.rounds.push(round);
    }

    fn round_count(&self) -> usize {
        self.rounds.iter().max().map_or(0, |&r| r + 1)
    }
}

/// Both trip choices, computed in one pass (the worlds along the sequence are the same).
#[derive(Clone)]
struct PlannedTrips {
    shortest: TripSet,
    parallel: TripSet,
    /// The world after the whole sequence.
    end: World,
}

impl PlannedTrips {
    /// The trip set with fewer rounds, the parallel one on ties.
    fn best(&self) -> &TripSet {
        if self.shortest.round_count() < self.parallel.round_count() {
            &self.shortest
        } else {
            &self.parallel
        }
    }

    fn into_best(self) -> (TripSet, World) {
        if self.shortest.round_count() < self.parallel.round_count() {
            (self.shortest, self.end)
        } else {
            (self.parallel, self.end)
        }
    }
}

/// The trip searches of a build or of a reordering's builds. Under [`Profile::Cuboid`] they are
/// [`crate::search`]'s (the library's trips, with legality tables shared by the searches in one
/// world). A reordering's are also remembered: a search is a function of the occupancy, the
/// action, whether the block to remove is present, and the cells to avoid, so a repeated one
/// returns the remembered trip instead of two more BFS. A single build repeats almost none, so
/// it does not remember (a tree plan's thousands of trips would only be copied).
struct TripSearches {
    profile: Profile,
    /// `None`: searches are not remembered.
    known: Option<KnownTrips>,
    mobility: MobilityCache,
    /// Every action's [`block_footprint`], as the trip choice reads it for each candidate.
    block_footprints: HashMap<BlockAction, Footprint>,
}

/// A search's answer: the trip and its footprint, shared by every set that holds them.
type Searched = Result<(Rc<Trip>, Rc<Footprint>), TripError>;

/// Remembered searches. A search is a function of what its [`TripQuery`] holds; a query is
/// looked up from borrowed parts, so a repeated search copies nothing.
#[derive(Default)]
struct KnownTrips {
    table: HashTable<(TripQuery, Searched)>,
    hasher: DefaultHashBuilder,
}

/// The hash of a query's parts: one function for lookups and for rehashing stored queries,
/// so that the two cannot disagree.
fn query_hash(
    hasher: &DefaultHashBuilder,
    occupancy: &Occupancy,
    action: BlockAction,
    block_present: bool,
    avoid: Option<&[u64]>,
) -> u64 {
    hasher.hash_one((occupancy, action, block_present, avoid))
}

/// Everything a trip search reads.
#[derive(PartialEq, Eq)]
struct TripQuery {
    occupancy: Occupancy,
    action: BlockAction,
    /// [`World::contains`] of the action's block (what a removal checks beyond the occupancy).
    block_present: bool,
    /// The cells to avoid, as dense-index bits; `None`: no filter.
    avoid: Option<Vec<u64>>,
}

impl TripSearches {
    /// Searches that are not remembered.
    fn single(profile: Profile) -> Self {
        TripSearches {
            profile,
            known: None,
            mobility: MobilityCache::default(),
            block_footprints: HashMap::new(),
        }
    }

    /// Searches that are remembered, for several builds.
    fn remembered(profile: Profile) -> Self {
        TripSearches {
            profile,
            known: Some(KnownTrips::default()),
            mobility: MobilityCache::default(),
            block_footprints: HashMap::new(),
        }
    }

    /// The remembered answer, or a new search's, remembered: [`shortest_trip_in`] the
    /// searches' profile, or [`shortest_trip_avoiding`] the in-world cells whose dense-index
    /// bits are set in `avoid`; with the trip's footprint.
    fn search(&mut self, world: &World, action: BlockAction, avoid: Option<Vec<u64>>) -> Searched {
        let mobility = &mut self.mobility;
        let profile = self.profile;
        let dims = world.dims();
        let mut search = |avoid: Option<&[u64]>| -> Searched {
            let trip = match (profile, avoid) {
                (Profile::Cuboid, _) => cuboid_trip(mobility, world, action, avoid),
                (_, None) => shortest_trip_in(profile, world, action),
                (_, Some(bits)) => {
                    let filter = |c: Cell| {
                        dims.index(c)
                            .is_some_and(|i| bits[i / 64] >> (i % 64) & 1 == 1)
                    };
                    shortest_trip_avoiding(profile, world, action, &filter)
                }
            }?;
            let fp = footprint(dims, &trip);
            Ok((Rc::new(trip), Rc::new(fp)))
        };
        let Some(known) = &mut self.known else {
            return search(avoid.as_deref());
        };
        let occupancy = world.occupancy();
        let block_present = world.contains(&action.block());
        let hash = query_hash(
            &known.hasher,
            occupancy,
            action,
            block_present,
            avoid.as_deref(),
        );
        let same = |(q, _): &(TripQuery, Searched)| {
            q.action == action
                && q.block_present == block_present
                && q.avoid.as_deref() == avoid.as_deref()
                && q.occupancy == *occupancy
        };
        if let Some((_, found)) = known.table.find(hash, same) {
            return found.clone();
        }
        let found = search(avoid.as_deref());
        let query = TripQuery {
            occupancy: occupancy.clone(),
            action,
            block_present,
            avoid,
        };
        let KnownTrips { table, hasher } = known;
        table.insert_unique(hash, (query, found.clone()), |(q, _)| {
            query_hash(
                hasher,
                &q.occupancy,
                q.action,
                q.block_present,
                q.avoid.as_deref(),
            )
        });
        found
    }

    /// [`shortest_trip_in`] the searches' profile.
    fn shortest(&mut self, world: &World, action: BlockAction) -> Searched {
        self.search(world, action, None)
    }

    /// [`shortest_trip_avoiding`] the searches' profile, avoiding the in-world cells whose
    /// dense-index bits are set in `avoid`.
    fn avoiding(&mut self, world: &World, action: BlockAction, avoid: Vec<u64>) -> Searched {
        self.search(world, action, Some(avoid))
    }

    /// [`block_footprint`] of `action`, remembered.
    fn block_footprint(&mut self, dims: Dims, action: BlockAction) -> &Footprint {
        self.block_footprints
            .entry(action)
            .or_insert_with(|| block_footprint(dims, &action))
    }
}

fn plan_trips(
    searches: &mut TripSearches,
    start: &World,
    actions: &[BlockAction],
) -> Result<PlannedTrips, AdgError> {
    plan_trips_after(searches, start, actions, None)
}

/// [`plan_trips`], reusing the trips of the first `k` actions from `earlier`, planned for a
/// sequence with the same first `k` actions: the worlds up to there are the same, and so is the
/// set of actions after each of them, which is all the trip choice looks at.
fn plan_trips_after(
    searches: &mut TripSearches,
    start: &World,
    actions: &[BlockAction],
    earlier: Option<(&PlannedTrips, usize)>,
) -> Result<PlannedTrips, AdgError> {
    let dims = start.dims();
    let mut world = start.clone();
    let mut plain = TripSet::new(actions.len());
    let mut parallel = TripSet::new(actions.len());
    let reused = earlier.map_or(0, |(_, k)| k);
    // Long sequences (a tree plan's thousands of actions in a large world) keep the shortest
    // trips: the choice's extra searches and round computations would cost seconds there.
    let choose = actions.len() <= PARALLEL_TRIPS_MAX_ACTIONS;
    if let Some((earlier, k)) = earlier {
        for (i, action) in actions.iter().enumerate().take(k) {
            for (set, from) in [
                (&mut plain, &earlier.shortest),
                (&mut parallel, &earlier.parallel),
            ] {
                set.push(
                    from.trips[i].clone(),
                    from.footprints[i].clone(),
                    from.rounds[i],
                );
            }
            world
                .apply(action)
                .expect("the reused prefix was applied before");
        }
    }
    for (index, &action) in actions.iter().enumerate().skip(reused) {
        let (shortest, fp) =
            searches
                .shortest(&world, action)
                .map_err(|reason| AdgError::NotExecutable {
                    index,
                    action,
                    reason,
                })?;
        let plain_context = TripContext {
            set: &plain,
            actions,
            dims,
            index,
        };
        // Without the choice the rounds of the sets are never read (both sets are the same,
        // and `assemble` computes the graph's own rounds), so their `O(n²)` is saved.
        let round = if choose {
            plain_context.round_of(&fp)
        } else {
            0
        };
        let context = TripContext {
            set: &parallel,
            actions,
            dims,
            index,
        };
        if choose {
            let (trip, trip_fp, trip_round) =
                choose_trip(searches, &world, (&shortest, &fp), &context);
            parallel.push(trip, trip_fp, trip_round);
        } else {
            parallel.push(Rc::clone(&shortest), Rc::clone(&fp), round);
        }
        plain.push(shortest, fp, round);
        world
            .apply(&action)
            .map_err(|reason| AdgError::NotApplicable {
                index,
                action,
                reason,
            })?;
    }
    Ok(PlannedTrips {
        shortest: plain,
        parallel,
        end: world,
    })
}

/// The graph of a sequence whose trips are chosen: conflicts, reduction, rounds, longest paths.
fn assemble(start: &World, end: World, actions: &[BlockAction], set: TripSet) -> ActionGraph {
    let trips: Vec<Trip> = set.trips.into_iter().map(Rc::unwrap_or_clone).collect();
    let footprints: Vec<Footprint> = set
        .footprints
        .into_iter()
        .map(Rc::unwrap_or_clone)
        .collect();
    let n = actions.len();
    let mut conflict_preds = vec![Vec::new(); n];
    let mut conflict_succs = vec![Vec::new(); n];
    for j in 0..n {
        for i in 0..j {
            if footprints[i].conflicts_with(&footprints[j]) {
                conflict_preds[j].push(i);
                conflict_succs[i].push(j);
            }
        }
    }

    let reduced = transitive_reduction(&conflict_succs);
    let mut graph = DiGraph::with_capacity(n, reduced.iter().map(Vec::len).sum());
    for i in 0..n {
        graph.add_node(i);
    }
    for (i, succs) in reduced.iter().enumerate() {
        for &j in succs {
            graph.add_edge(NodeIndex::new(i), NodeIndex::new(j), ());
        }
    }

    // Indices are a topological order, so one forward pass gives layers and longest paths.
    let mut round_of = vec![0usize; n];
    let mut longest_steps: Vec<(u64, Option<usize>)> = Vec::with_capacity(n);
    for j in 0..n {
        let mut best: (u64, Option<usize>) = (0, None);
        for &i in &conflict_preds[j] {
            round_of[j] = round_of[j].max(round_of[i] + 1);
            if best.1.is_none() || longest_steps[i].0 > best.0 {
                best = (longest_steps[i].0, Some(i));
            }
        }
        longest_steps.push((best.0 + trips[j].cost(), best.1));
    }

    ActionGraph {
        start: start.clone(),
        end,
        actions: actions.to_vec(),
        trips,
        footprints,
        graph,
        conflict_preds,
        round_of,
        longest_steps,
    }
}

/// How much longer than the shortest trip a trip may be to put its action in an earlier round.
const EARLIER_ROUND_SLACK: u64 = 4;
/// Longer sequences keep the shortest trips ([`TripChoice::Parallel`] is then the same).
pub const PARALLEL_TRIPS_MAX_ACTIONS: usize = 300;
/// How many earlier rounds are tried for one action.
const EARLIER_ROUND_TRIES: usize = 4;
/// How much longer a trip may be to stay off the cells that later actions change.
const LATER_CELLS_SLACK: u64 = 2;

/// What the choice of a trip knows about the other actions of the sequence.
struct TripContext<'a> {
    /// The trips of the actions before this one.
    set: &'a TripSet,
    /// The whole sequence.
    actions: &'a [BlockAction],
    dims: Dims,
    /// This action's index in the sequence.
    index: usize,
}

impl TripContext<'_> {
    /// The round an action with this footprint gets: one after its latest conflicting action.
    fn round_of(&self, fp: &Footprint) -> usize {
        self.set
            .footprints
            .iter()
            .zip(&self.set.rounds)
            .filter(|(earlier, _)| earlier.conflicts_with(fp))
            .map(|(_, &r)| r + 1)
            .max()
            .unwrap_or(0)
    }

    /// The in-world cells changed in round `round` or later, and with `later` also those that
    /// a later action changes, as dense-index bits.
    fn avoid_bits(&self, round: usize, later: bool) -> Vec<u64> {
        let mut bits = vec![0u64; self.dims.cell_count().div_ceil(64)];
        for (fp, _) in
            (self.set.footprints.iter().zip(&self.set.rounds)).filter(|(_, r)| **r >= round)
        {
            fp.changed.add_to(&mut bits);
        }
        if later {
            for i in self.changed_later_indices() {
                bits[i / 64] |= 1 << (i % 64);
            }
        }
        bits
    }

    /// Whether an action after this one changes one of `cells`.
    fn changed_later(&self, cells: &CellSet) -> bool {
        self.changed_later_indices()
            .any(|i| cells.contains_index(i))
    }

    /// The dense indices of the in-world cells the actions after this one change (a cell
    /// several change comes as often).
    fn changed_later_indices(&self) -> impl Iterator<Item = usize> + '_ {
        self.actions[self.index + 1..]
            .iter()
            .flat_map(|a| a.block().cells())
            .filter_map(|c| self.dims.index(c))
    }
}

/// The trip for the next action, its footprint and its round (source layer).
///
/// Any valid trip keeps the graph sound (its footprint is what the edges use), so the trip is
/// chosen for parallelism, at the price of a few primitive actions:
/// 1. **Earliest round.** The shortest trip may step on or through cells that late actions
///    changed (a scaffold of the previous round, say), which puts the action in a later round
///    than its block needs. The round the block itself forces (its cells, support and the cells
///    above, and the cells earlier trips read) is fixed; for each round from there on, a
///    shortest trip that reads no cell changed in that round or later is tried, and the first
///    one within [`EARLIER_ROUND_SLACK`] extra actions is taken.
/// 2. **Off later cells.** A trip that reads a cell a later action changes makes that action
///    wait for this one. If the trip does, a shortest trip that also avoids every such cell
///    is taken when it is at most [`LATER_CELLS_SLACK`] actions longer.
fn choose_trip(
    searches: &mut TripSearches,
    world: &World,
    (shortest, shortest_fp): (&Rc<Trip>, &Rc<Footprint>),
    context: &TripContext,
) -> (Rc<Trip>, Rc<Footprint>, usize) {
    let shortest_round = context.round_of(shortest_fp);
    let forced = context.round_of(searches.block_footprint(world.dims(), shortest.action));
    let mut chosen = (Rc::clone(shortest), Rc::clone(shortest_fp), shortest_round);
    // A few rounds from the forced one are tried: each try is two searches, and long
    // sequences (a tree plan's thousands of actions) have hundreds of rounds.
    for limit in (forced..shortest_round).take(EARLIER_ROUND_TRIES) {
        let avoid = context.avoid_bits(limit, false);
        let Ok((trip, fp)) = searches.avoiding(world, chosen.0.action, avoid) else {
            continue;
        };
        if trip.cost() <= chosen.0.cost() + EARLIER_ROUND_SLACK {
            let round = context.round_of(&fp);
            debug_assert!(
                round <= limit,
                "the trip reads no cell of round {limit} or later"
            );
            chosen = (trip, fp, round);
            break;
        }
    }

    let (trip, fp, round) = &chosen;
    if context.changed_later(&fp.depends) {
        let avoid = context.avoid_bits(*round, true);
        if let Ok((off, fp)) = searches.avoiding(world, trip.action, avoid)
            && off.cost() <= trip.cost() + LATER_CELLS_SLACK
        {
            let round = context.round_of(&fp);
            return (off, fp, round);
        }
    }
    chosen
}

/// Transitive reduction of a DAG whose edges go from lower to higher indices, given as sorted
/// successor lists. Successors of `i` are visited in increasing order, so every path
/// `i → k → … → j` has its `k < j` visited first: `j` is then already in `reach(i)` and the
/// edge `i → j` is redundant; otherwise it is kept.
fn transitive_reduction(succs: &[Vec<usize>]) -> Vec<Vec<usize>> {
    let n = succs.len();
    let words = n.div_ceil(64);
    let mut reach = vec![vec![0u64; words]; n];
    let mut kept = vec![Vec::new(); n];
    for i in (0..n).rev() {
        let (lo, hi) = reach.split_at_mut(i + 1);
        let ri = &mut lo[i];
        for &j in &succs[i] {
            if ri[j >> 6] >> (j & 63) & 1 == 1 {
                continue;
            }
            kept[i].push(j);
            ri[j >> 6] |= 1 << (j & 63);
            for (a, b) in ri.iter_mut().zip(&hi[j - i - 1]) {
                *a |= b;
            }
        }
    }
    kept
}

impl ActionGraph {
    /// The world the sequence starts from.
    pub fn start_world(&self) -> &World {
        &self.start
    }

    /// The world after the whole sequence (the same for every topological order).
    pub fn final_world(&self) -> &World {
        &self.end
    }

    /// The abstract actions, in sequence order (node `i` is `actions()[i]`).
    pub fn actions(&self) -> &[BlockAction] {
        &self.actions
    }

    /// Number of actions (nodes).
    pub fn len(&self) -> usize {
        self.actions.len()
    }

    pub fn is_empty(&self) -> bool {
        self.actions.is_empty()
    }

    /// For each action, its shortest single-robot trip in the world after the actions before it
    /// in sequence. Each stays valid in every topological order.
    pub fn trips(&self) -> &[Trip] {
        &self.trips
    }

    /// The transitively reduced graph: node `i` (weight `i`) is action `i`, and every edge
    /// `i → j` has `i < j`.
    pub fn graph(&self) -> &DiGraph<usize, ()> {
        &self.graph
    }

    /// The direct parents of action `i` in the reduced graph, ascending. Every action that must
    /// precede `i` is an ancestor through these.
    pub fn predecessors(&self, i: usize) -> Vec<usize> {
        self.neighbours(i, petgraph::Direction::Incoming)
    }

    /// The direct children of action `i` in the reduced graph, ascending.
    pub fn successors(&self, i: usize) -> Vec<usize> {
        self.neighbours(i, petgraph::Direction::Outgoing)
    }

    fn neighbours(&self, i: usize, dir: petgraph::Direction) -> Vec<usize> {
        let mut v: Vec<usize> = self
            .graph
            .neighbors_directed(NodeIndex::new(i), dir)
            .map(NodeIndex::index)
            .collect();
        v.sort_unstable();
        v
    }

    /// Every earlier action that conflicts with action `i` (the unreduced edges), ascending.
    pub fn conflict_predecessors(&self, i: usize) -> &[usize] {
        &self.conflict_preds[i]
    }

    /// Number of edges of the reduced graph.
    pub fn edge_count(&self) -> usize {
        self.graph.edge_count()
    }

    /// Number of unreduced conflict edges.
    pub fn conflict_edge_count(&self) -> usize {
        self.conflict_preds.iter().map(Vec::len).sum()
    }

    /// The cells action `i` changes (`C_i`), in dense index order.
    pub fn changed_cells(&self, i: usize) -> Vec<Cell> {
        self.footprints[i].changed.cells()
    }

    /// The in-world cells whose state action `i`'s trip and block action read (`D_i`).
    pub fn dependency_cells(&self, i: usize) -> Vec<Cell> {
        self.footprints[i].depends.cells()
    }

    /// The round (source layer) of action `i`: 0 without parents, else one more than its
    /// latest parent.
    pub fn round_of(&self, i: usize) -> usize {
        self.round_of[i]
    }

    /// The source layers: round 0 = the actions without parents; remove them and repeat. Each
    /// round is ascending.
    pub fn rounds(&self) -> Vec<Vec<usize>> {
        let mut rounds: Vec<Vec<usize>> = vec![Vec::new(); self.round_count()];
        for (i, &r) in self.round_of.iter().enumerate() {
            rounds[r].push(i);
        }
        rounds
    }

    /// Number of rounds (0 for an empty sequence).
    pub fn round_count(&self) -> usize {
        self.round_of.iter().max().map_or(0, |&r| r + 1)
    }

    /// Size of the largest round (0 for an empty sequence).
    pub fn largest_round(&self) -> usize {
        self.rounds().iter().map(Vec::len).max().unwrap_or(0)
    }

    /// Longest path counted in actions (0 for an empty sequence); equals the number of rounds.
    pub fn critical_path_actions(&self) -> usize {
        self.round_count()
    }

    /// Longest path weighted by each action's trip cost (its number of primitive actions).
    pub fn critical_path_steps(&self) -> u64 {
        self.longest_steps
            .iter()
            .map(|&(s, _)| s)
            .max()
            .unwrap_or(0)
    }

    /// A path of the graph achieving [`ActionGraph::critical_path_steps`], first action first
    /// (the lowest-indexed end when there are ties). Trip costs are positive, so a redundant
    /// edge never lies on a longest path: consecutive actions are joined by reduced edges.
    pub fn critical_path(&self) -> Vec<usize> {
        let best = self.critical_path_steps();
        let Some(mut at) = self.longest_steps.iter().position(|&(s, _)| s == best) else {
            return Vec::new();
        };
        let mut path = vec![at];
        while let Some(p) = self.longest_steps[at].1 {
            path.push(p);
            at = p;
        }
        path.reverse();
        path
    }

    /// Whether `order` is a permutation of the actions that respects every edge.
    pub fn is_topological_order(&self, order: &[usize]) -> bool {
        let n = self.len();
        let mut position = vec![usize::MAX; n];
        for (p, &a) in order.iter().enumerate() {
            if a >= n || position[a] != usize::MAX {
                return false;
            }
            position[a] = p;
        }
        order.len() == n
            && self
                .graph
                .edge_indices()
                .filter_map(|e| self.graph.edge_endpoints(e))
                .all(|(a, b)| position[a.index()] < position[b.index()])
    }

    /// The numbers reported with a plan.
    pub fn summary(&self) -> AdgSummary {
        AdgSummary {
            actions: self.len(),
            edges: self.edge_count(),
            conflict_edges: self.conflict_edge_count(),
            rounds: self.round_count(),
            largest_round: self.largest_round(),
            critical_path: self.critical_path_actions(),
            critical_path_steps: self.critical_path_steps(),
        }
    }

    /// The reduced graph in Graphviz DOT: one node per action labelled with its index, ADD or
    /// REMOVE, length, rotation, centre and trip cost; the nodes of a round share a rank.
    pub fn to_dot(&self) -> String {
        let mut out = String::from("digraph adg {\n  rankdir=TB;\n  node [shape=box];\n");
        for (i, (action, trip)) in self.actions.iter().zip(&self.trips).enumerate() {
            let (kind, b) = match action {
                BlockAction::Add(b) => ("ADD", b),
                BlockAction::Remove(b) => ("REMOVE", b),
            };
            let r = match b.rotation {
                Rotation::AlongX => 0,
                Rotation::AlongY => 1,
            };
            let c = b.centre;
            let _ = writeln!(
                out,
                "  a{i} [label=\"{i}: {kind} L{} r{r} ({}, {}, {})\\ntrip {} steps\"];",
                b.length,
                c.x,
                c.y,
                c.z,
                trip.cost()
            );
        }
        for (r, round) in self.rounds().iter().enumerate() {
            let names: Vec<String> = round.iter().map(|i| format!("a{i};")).collect();
            let _ = writeln!(
                out,
                "  {{ rank=same; /* round {r} */ {} }}",
                names.join(" ")
            );
        }
        let mut edges: Vec<(usize, usize)> = self
            .graph
            .edge_indices()
            .filter_map(|e| self.graph.edge_endpoints(e))
            .map(|(a, b)| (a.index(), b.index()))
            .collect();
        edges.sort_unstable();
        for (a, b) in edges {
            let _ = writeln!(out, "  a{a} -> a{b};");
        }
        out.push_str("}\n");
        out
    }
}
