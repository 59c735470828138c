//! The trip searches of a build or of a reordering's builds ([`TripSearches`]): the crate's
//! own breadth-first searches under [`Profile::Cuboid`] (`crate::search`), the library's under
//! other profiles, remembered across the builds of a reordering or a climb.

use crate::footprint::{Footprint, block_footprint, footprint};
use crate::options::TripChoice;
use crate::search::{MobilityCache, cuboid_trip};
use hashbrown::{DefaultHashBuilder, HashMap, HashTable};
use macc_world::{
    BlockAction, Cell, Dims, Occupancy, Profile, Trip, TripError, World, shortest_trip_avoiding,
    shortest_trip_in,
};
use std::hash::BuildHasher;
use std::rc::Rc;

/// The trip searches of a build or of a reordering's builds. Under [`Profile::Cuboid`] they are
/// [`crate::search`]'s (the library's trips, with legality tables shared by the searches in one
/// world). A reordering's are also remembered: a search is a function of the occupancy, the
/// action, whether the block to remove is present, and the cells to avoid, so a repeated one
/// returns the remembered trip instead of two more BFS. A single build repeats almost none, so
/// it does not remember (a tree plan's thousands of trips would only be copied).
pub(crate) struct TripSearches {
    profile: Profile,
    /// Which trips the builds take (the searches serve both sets).
    pub(crate) choice: TripChoice,
    /// `None`: searches are not remembered.
    known: Option<KnownTrips>,
    mobility: MobilityCache,
    /// Every action's [`block_footprint`], as the trip choice reads it for each candidate.
    block_footprints: HashMap<BlockAction, Footprint>,
}

/// A search's answer: the trip and its footprint, shared by every set that holds them.
pub(crate) type Searched = Result<(Rc<Trip>, Rc<Footprint>), TripError>;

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
    pub(crate) fn single(profile: Profile, choice: TripChoice) -> Self {
        TripSearches {
            profile,
            choice,
            known: None,
            mobility: MobilityCache::default(),
            block_footprints: HashMap::new(),
        }
    }

    /// Searches that are remembered, for several builds.
    pub(crate) fn remembered(profile: Profile, choice: TripChoice) -> Self {
        TripSearches {
            profile,
            choice,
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
                (Profile::Macc2020, None) => shortest_trip_in(profile, world, action),
                (Profile::Macc2020, Some(bits)) => {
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
    pub(crate) fn shortest(&mut self, world: &World, action: BlockAction) -> Searched {
        self.search(world, action, None)
    }

    /// [`shortest_trip_avoiding`] the searches' profile, avoiding the in-world cells whose
    /// dense-index bits are set in `avoid`.
    pub(crate) fn avoiding(
        &mut self,
        world: &World,
        action: BlockAction,
        avoid: Vec<u64>,
    ) -> Searched {
        self.search(world, action, Some(avoid))
    }

    /// [`block_footprint`] of `action`, remembered.
    pub(crate) fn block_footprint(&mut self, dims: Dims, action: BlockAction) -> &Footprint {
        self.block_footprints
            .entry(action)
            .or_insert_with(|| block_footprint(dims, &action))
    }
}
