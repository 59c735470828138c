//! The trips of a sequence's actions, chosen for parallelism ([`plan_trips`]): per action the
//! shortest trip and, for sequences up to [`PARALLEL_TRIPS_MAX_ACTIONS`], a trip a few actions
//! longer that puts it in an earlier round or keeps it off the cells later actions change;
//! both sets are kept ([`PlannedTrips`]) and the build takes one ([`TripChoice`]).

mod searches;

pub(crate) use searches::TripSearches;

use crate::AdgError;
use crate::footprint::{CellSet, Footprint};
use crate::options::TripChoice;
use macc_world::{BlockAction, Dims, Trip, World};
use std::rc::Rc;

/// One trip per action, their footprints and their rounds (source layers). Trips and footprints
/// are shared: the sets of a climb's candidates hold the same ones many times over.
#[derive(Clone)]
pub(crate) struct TripSet {
    pub(crate) trips: Vec<Rc<Trip>>,
    pub(crate) footprints: Vec<Rc<Footprint>>,
    pub(crate) rounds: Vec<usize>,
}

impl TripSet {
    pub(crate) fn new(n: usize) -> Self {
        TripSet {
            trips: Vec::with_capacity(n),
            footprints: Vec::with_capacity(n),
            rounds: Vec::with_capacity(n),
        }
    }

    pub(crate) fn push(&mut self, trip: Rc<Trip>, fp: Rc<Footprint>, round: usize) {
        self.trips.push(trip);
        self.footprints.push(fp);
        self.rounds.push(round);
    }

    pub(crate) fn round_count(&self) -> usize {
        self.rounds.iter().max().map_or(0, |&r| r + 1)
    }
}

/// Both trip choices, computed in one pass (the worlds along the sequence are the same).
#[derive(Clone)]
pub(crate) struct PlannedTrips {
    pub(crate) shortest: TripSet,
    pub(crate) parallel: TripSet,
    /// Which of the two the build takes.
    choice: TripChoice,
    /// The world after the whole sequence.
    end: World,
}

impl PlannedTrips {
    /// Whether the build takes the shortest trips: by its [`TripChoice`], for
    /// [`TripChoice::FewerRounds`] when they have fewer rounds than the parallel ones.
    fn takes_shortest(&self) -> bool {
        match self.choice {
            TripChoice::Shortest => true,
            TripChoice::Parallel => false,
            TripChoice::FewerRounds => self.shortest.round_count() < self.parallel.round_count(),
        }
    }

    /// The trip set the build takes.
    pub(crate) fn chosen(&self) -> &TripSet {
        if self.takes_shortest() {
            &self.shortest
        } else {
            &self.parallel
        }
    }

    /// The trip set the build takes, and the world after the sequence.
    pub(crate) fn into_chosen(self) -> (TripSet, World) {
        if self.takes_shortest() {
            (self.shortest, self.end)
        } else {
            (self.parallel, self.end)
        }
    }
}

pub(crate) fn plan_trips(
    searches: &mut TripSearches,
    start: &World,
    actions: &[BlockAction],
) -> Result<PlannedTrips, AdgError> {
    plan_trips_after(searches, start, actions, None)
}

/// [`plan_trips`], reusing the trips of the first `k` actions from `earlier`, planned for a
/// sequence with the same first `k` actions: the worlds up to there are the same, and so is the
/// set of actions after each of them, which is all the trip choice looks at.
pub(crate) fn plan_trips_after(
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
        choice: searches.choice,
        end: world,
    })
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
