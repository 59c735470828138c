//! The trip searches of the interface stage under RULES.md's motions: the same trips as
//! [`macc_world::shortest_trip_in`] and [`macc_world::shortest_trip_avoiding`] (the same
//! breadth-first search, visiting the same states in the same order, and the same tie-breaking),
//! but with each pose's legality and turn read from tables that the searches in one world share.
//!
//! Why: the trip choice searches up to six times (two breadth-first searches each) in the same
//! world for the same action, with different cells to avoid, and the library search re-derives
//! the legality of every pose from the occupancy each time it meets it (up to seven times per
//! pose and search). The `same_trips_as_the_library` test keeps the two in step.

use macc_world::{
    Action, BlockAction, Carry, Dims, Occupancy, Pose, PoseTable, Profile, Trip, TripError, World,
    action_is_possible, best_access,
};

const UNREACHED: u32 = u32::MAX;
/// Most target poses a search stops at (an action's access locations); with more it runs to
/// the end.
const MAX_TARGETS: usize = 4;
/// No pose or cell (outside the world).
const NONE: u32 = u32::MAX;

/// Whether cell `c` (a dense index) is set in `bits`.
fn bit(bits: &[u64], c: u32) -> bool {
    bits[(c >> 6) as usize] >> (c & 63) & 1 == 1
}

/// Which poses a robot carrying `carry` may stand in, and turn from, in one occupancy: the part
/// of a search that does not depend on the cells to avoid. Filled in as the searches meet the
/// poses (a search that stops at its targets meets a fraction of them).
struct Mobility {
    occupancy: Occupancy,
    carry: Carry,
    /// Per pose index, bits: [`LEGAL_KNOWN`], [`LEGAL`], [`TURN_KNOWN`], [`TURN_CLEAR`].
    state: Vec<u8>,
}

/// [`Mobility::state`]: whether `LEGAL` was computed.
const LEGAL_KNOWN: u8 = 1;
/// [`is_legal`](macc_world::is_legal): the robot can stand there and its robot cells are empty
/// (cells outside the world read as empty).
const LEGAL: u8 = 2;
/// [`Mobility::state`]: whether `TURN_CLEAR` was computed.
const TURN_KNOWN: u8 = 4;
/// Legal and [`turn_is_clear`](macc_world::turn_is_clear) (the turned pose may still be
/// illegal).
const TURN_CLEAR: u8 = 8;

impl Mobility {
    fn new(table: &PoseTable, occupancy: &Occupancy) -> Self {
        Mobility {
            occupancy: occupancy.clone(),
            carry: table.carry(),
            state: vec![0; table.len()],
        }
    }

    fn legal(&mut self, table: &PoseTable, p: usize) -> bool {
        let s = self.state[p];
        if s & LEGAL_KNOWN != 0 {
            return s & LEGAL != 0;
        }
        let words = self.occupancy.words();
        let below = table.below(p);
        let ok = (below == NONE || bit(words, below))
            && !table.robot_cells(p).iter().any(|&c| bit(words, c));
        self.state[p] = s | LEGAL_KNOWN | if ok { LEGAL } else { 0 };
        ok
    }

    fn turn_clear(&mut self, table: &PoseTable, p: usize) -> bool {
        let s = self.state[p];
        if s & TURN_KNOWN != 0 {
            return s & TURN_CLEAR != 0;
        }
        let ok = self.legal(table, p)
            && !table
                .turn_square(p)
                .iter()
                .any(|&c| bit(self.occupancy.words(), c));
        self.state[p] |= TURN_KNOWN | if ok { TURN_CLEAR } else { 0 };
        ok
    }
}

/// Breadth-first distances from the depot, as [`macc_world::DistanceField`] computes them, of
/// every pose or (with targets) of the poses met until the last target was reached.
struct Field {
    dims: Dims,
    carry: Carry,
    dist: Vec<u32>,
    /// The pose index each pose was first reached from, or `UNREACHED` for entry poses.
    parent: Vec<u32>,
    /// The poses reached, in order (the search's queue): the only ones the next search of
    /// these buffers has to reset.
    reached: Vec<u32>,
}

impl Field {
    /// [`macc_world::DistanceField::from_depot_avoiding`] (or `from_depot_in` without `avoid`):
    /// entry poses in the library's order, then per pose its moves in the library's order,
    /// then its turn; a state or turn that reads an avoided cell is not taken. With `targets`
    /// (in-world pose indices), the search stops once each is reached: a pose's distance and
    /// parent are final when it is first reached, so those of every pose reached are the full
    /// search's.
    fn search(
        &mut self,
        table: &PoseTable,
        mobility: &mut Mobility,
        avoid: Option<&[u64]>,
        targets: Option<&[u32]>,
    ) {
        let state_ok = |p: usize| match avoid {
            None => true,
            Some(bits) => {
                !table.robot_cells(p).iter().any(|&c| bit(bits, c))
                    && (table.below(p) == NONE || !bit(bits, table.below(p)))
            }
        };
        for &p in &self.reached {
            self.dist[p as usize] = UNREACHED;
        }
        let queue = &mut self.reached;
        queue.clear();
        // A pose that cannot be stood in is never reached: only the others are waited for.
        let mut wanted = [NONE; MAX_TARGETS];
        let mut left = usize::MAX;
        if let Some(t) = targets.filter(|t| t.len() <= MAX_TARGETS) {
            left = 0;
            for &p in t {
                if mobility.legal(table, p as usize) && state_ok(p as usize) {
                    wanted[left] = p;
                    left += 1;
                }
            }
            if left == 0 {
                return;
            }
        }
        // Marks `q` reached; true once every target is.
        let mut reach = |dist: &mut [u32], queue: &mut Vec<u32>, q: usize, d: u32, from: u32| {
            dist[q] = d;
            self.parent[q] = from;
            queue.push(q as u32);
            if left != usize::MAX && wanted.contains(&(q as u32)) {
                left -= 1;
            }
            left == 0
        };
        let dist = &mut self.dist;
        for &p in table.entries() {
            let p = p as usize;
            if dist[p] == UNREACHED
                && mobility.legal(table, p)
                && state_ok(p)
                && reach(dist, queue, p, 1, UNREACHED)
            {
                return;
            }
        }
        let mut head = 0;
        while let Some(&p) = queue.get(head) {
            head += 1;
            let p = p as usize;
            let next = dist[p] + 1;
            for q in table.moves(p) {
                let q = q as usize;
                if q != NONE as usize
                    && dist[q] == UNREACHED
                    && mobility.legal(table, q)
                    && state_ok(q)
                    && reach(dist, queue, q, next, p as u32)
                {
                    return;
                }
            }
            // Rotation codes are 0 and 1, so the turned pose is the other index of the cell.
            let q = PoseTable::turned(p);
            if dist[q] == UNREACHED
                && mobility.turn_clear(table, p)
                && mobility.legal(table, q)
                && avoid.is_none_or(|bits| !table.turn_square(p).iter().any(|&c| bit(bits, c)))
                && state_ok(q)
                && reach(dist, queue, q, next, p as u32)
            {
                return;
            }
        }
    }

    fn distance(&self, pose: Pose) -> Option<u32> {
        let d = self.dist[pose.index(self.dims)?];
        (d != UNREACHED).then_some(d)
    }

    /// The poses from an entry pose to `pose`, inclusive (`pose` reachable).
    fn chain(&self, pose: Pose) -> Vec<Pose> {
        let mut i = pose
            .index(self.dims)
            .expect("reachable poses are in the world");
        let mut chain = vec![pose];
        while self.parent[i] != UNREACHED {
            i = self.parent[i] as usize;
            chain.push(Pose::from_index(self.dims, i));
        }
        chain.reverse();
        chain
    }
}

/// The primitive that takes a robot from one pose to an adjacent one (a move or a turn).
fn step_between(from: Pose, to: Pose) -> Action {
    if from.cell == to.cell {
        Action::Turn
    } else {
        Action::Move { to: to.cell }
    }
}

/// The table of each carried length, and the mobility tables of the latest occupancies
/// searched, so that the searches of one action (and an action's way back and the next one's
/// way there, when they carry alike) share them; and the buffers of finished searches, so that
/// a search allocates nothing.
#[derive(Default)]
pub(crate) struct MobilityCache {
    tables: Vec<PoseTable>,
    recent: Vec<Mobility>,
    spare: Vec<Field>,
}

/// How many mobility tables the cache keeps: one action's two, and the next action's.
const RECENT_MOBILITIES: usize = 3;

impl MobilityCache {
    fn get(&mut self, occupancy: &Occupancy, carry: Carry) -> (&PoseTable, &mut Mobility) {
        let g = match self.tables.iter().position(|g| g.carry() == carry) {
            Some(g) => g,
            None => {
                self.tables.push(PoseTable::new(occupancy.dims(), carry));
                self.tables.len() - 1
            }
        };
        let found = self
            .recent
            .iter()
            .position(|m| m.carry == carry && m.occupancy == *occupancy);
        let m = match found {
            Some(m) => m,
            None => {
                if self.recent.len() == RECENT_MOBILITIES {
                    self.recent.remove(0);
                }
                self.recent.push(Mobility::new(&self.tables[g], occupancy));
                self.recent.len() - 1
            }
        };
        (&self.tables[g], &mut self.recent[m])
    }

    /// The distance field of `carry` in `occupancy`, of every pose or only until each of
    /// `targets` (poses) is reached. Hand it back with [`MobilityCache::recycle`].
    fn field(
        &mut self,
        occupancy: &Occupancy,
        carry: Carry,
        avoid: Option<&[u64]>,
        targets: Option<&[Pose]>,
    ) -> Field {
        let dims = occupancy.dims();
        let mut field = self.spare.pop().unwrap_or_else(|| Field {
            dims,
            carry,
            dist: vec![UNREACHED; 2 * dims.cell_count()],
            parent: vec![UNREACHED; 2 * dims.cell_count()],
            reached: Vec::new(),
        });
        field.carry = carry;
        let mut wanted = [NONE; MAX_TARGETS];
        let mut count = 0;
        let targets = targets.filter(|t| t.len() <= MAX_TARGETS).map(|t| {
            for i in t.iter().filter_map(|p| p.index(dims)) {
                wanted[count] = i as u32;
                count += 1;
            }
            &wanted[..count]
        });
        let (table, mobility) = self.get(occupancy, carry);
        field.search(table, mobility, avoid, targets);
        field
    }

    fn recycle(&mut self, field: Field) {
        self.spare.push(field);
    }
}

/// [`macc_world::shortest_trip_avoiding`] under [`Profile::Cuboid`] with the cells to avoid
/// given as dense-index bits (`None`: [`macc_world::shortest_trip_in`]): the same checks in the
/// same order, the same errors, the same trip.
pub(crate) fn cuboid_trip(
    cache: &mut MobilityCache,
    world: &World,
    action: BlockAction,
    avoid: Option<&[u64]>,
) -> Result<Trip, TripError> {
    let profile = Profile::Cuboid;
    action_is_possible(profile, world, action)?;
    let occ = world.occupancy();
    let block = action.block();
    let mut after = occ.clone();
    action.apply_to(&mut after);
    // Only the access locations' distances are read, so the searches stop there; the way back
    // is searched only to the locations the way there reaches.
    let access = block.access_locations();
    let to = cache.field(occ, action.carry_before(), avoid, Some(&access));
    let mut open = access;
    let mut count = 0;
    for a in access {
        if to.distance(a).is_some() {
            open[count] = a;
            count += 1;
        }
    }
    if count == 0 {
        cache.recycle(to);
        return Err(TripError::Unreachable { action });
    }
    let back = cache.field(&after, action.carry_after(), avoid, Some(&open[..count]));
    let Some(access) = best_access(profile, &block, |a| to.distance(a), |a| back.distance(a))
    else {
        cache.recycle(to);
        cache.recycle(back);
        return Err(TripError::Unreachable { action });
    };
    let there = to.chain(access);
    let mut actions = vec![Action::Enter {
        at: there[0].cell,
        rotation: there[0].rotation,
        carry: to.carry,
    }];
    actions.extend(there.windows(2).map(|w| step_between(w[0], w[1])));
    actions.push(action.primitive());
    let home = back.chain(access);
    actions.extend(home.windows(2).rev().map(|w| step_between(w[1], w[0])));
    actions.push(Action::Exit);
    cache.recycle(to);
    cache.recycle(back);
    Ok(Trip {
        action,
        access,
        actions,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use macc_world::{
        Block, BlockLength, Cell, DistanceField, Rotation, shortest_trip_avoiding, shortest_trip_in,
    };
    use rand::{Rng, SeedableRng};

    /// Every pose's distance and path from the depot are the library's.
    fn same_fields(cache: &mut MobilityCache, occ: &Occupancy, carry: Carry, bits: Option<&[u64]>) {
        let dims = occ.dims();
        let ours = cache.field(occ, carry, bits, None);
        let theirs = match bits {
            None => DistanceField::from_depot_in(Profile::Cuboid, occ, carry),
            Some(bits) => {
                let avoid = |c: Cell| dims.index(c).is_some_and(|i| bit(bits, i as u32));
                DistanceField::from_depot_avoiding(Profile::Cuboid, occ, carry, &avoid)
            }
        };
        for i in 0..2 * dims.cell_count() {
            let p = Pose::from_index(dims, i);
            assert_eq!(ours.distance(p), theirs.distance(p), "{p}");
            if let Some(path) = theirs.path_from_depot(p) {
                let chain = ours.chain(p);
                assert_eq!(
                    path[0],
                    Action::Enter {
                        at: chain[0].cell,
                        rotation: chain[0].rotation,
                        carry
                    }
                );
                let steps: Vec<Action> =
                    chain.windows(2).map(|w| step_between(w[0], w[1])).collect();
                assert_eq!(path[1..], steps[..], "{p}");
            }
        }
    }

    /// Random worlds and actions (executable or not), with and without cells to avoid: the
    /// distance fields, trips and errors are the library's.
    #[test]
    fn same_trips_as_the_library() {
        let dims = Dims::new(8, 7, 4).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut world = World::empty(dims);
        let mut cache = MobilityCache::default();
        let mut found = 0;
        for _ in 0..400 {
            let present: Vec<Block> = world.blocks().copied().collect();
            let action = if !present.is_empty() && rng.random_bool(0.15) {
                BlockAction::Remove(present[rng.random_range(0..present.len())])
            } else {
                let length = BlockLength::new([1, 1, 3, 5][rng.random_range(0..4)]).unwrap();
                let rotation = Rotation::from_code(rng.random_range(0..2)).unwrap();
                let (x, y) = (rng.random_range(0..dims.x()), rng.random_range(0..dims.y()));
                let z = (0..dims.z())
                    .find(|&z| !world.occupancy().is_filled(Cell::new(x, y, z)))
                    .unwrap_or(dims.z());
                BlockAction::Add(Block::new(length, rotation, Cell::new(x, y, z)))
            };
            let plain = shortest_trip_in(Profile::Cuboid, &world, action);
            assert_eq!(cuboid_trip(&mut cache, &world, action, None), plain);
            for density in [0.05, 0.2] {
                let mut bits = vec![0u64; dims.cell_count().div_ceil(64)];
                for i in 0..dims.cell_count() {
                    if rng.random_bool(density) {
                        bits[i / 64] |= 1 << (i % 64);
                    }
                }
                let avoid = |c: Cell| dims.index(c).is_some_and(|i| bit(&bits, i as u32));
                same_fields(&mut cache, world.occupancy(), None, Some(&bits));
                assert_eq!(
                    cuboid_trip(&mut cache, &world, action, Some(&bits)),
                    shortest_trip_avoiding(Profile::Cuboid, &world, action, &avoid),
                    "{action} avoiding {density}"
                );
            }
            let carry = BlockLength::new([1, 3, 5][rng.random_range(0..3)]);
            same_fields(&mut cache, world.occupancy(), carry, None);
            if plain.is_ok() {
                found += 1;
                world.apply(&action).expect("executable");
            }
        }
        assert!(found > 80, "only {found} executable actions");
    }
}
