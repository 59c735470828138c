//! The walks between the world's boundary and the region's border: a space-time A* over real
//! poses against the region plan's worlds over time and a reservation table of swept cells.

use super::Region;
use macc_world::{Action, Carry, Cell, Dims, Occupancy, Pose, RobotState, swept_cell_iter};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap, HashSet};

/// Most nodes one walk's search expands.
pub(super) const MAX_EXPANSIONS: usize = 20_000;

/// The real world over time as the region plan, delayed by `shift`, changes it.
pub(super) struct Timeline {
    /// `(first time, world)` in the region's coordinates, by time; the first at time 0 is empty.
    pub(super) epochs: Vec<(usize, Occupancy)>,
    /// The delay of the region plan in the real plan.
    pub(super) shift: usize,
}

impl Timeline {
    fn at(&self, t: usize) -> &Occupancy {
        let t = t.saturating_sub(self.shift);
        let i = self.epochs.partition_point(|(from, _)| *from <= t);
        &self.epochs[i.saturating_sub(1)].1
    }
}

/// What a walk may not touch: the swept cells of every step already planned, by step, with the
/// trip they belong to (a trip's walk may replace its own first or last region steps).
#[derive(Default)]
pub(super) struct Reservations {
    taken: HashMap<(u32, u32), usize>,
}

impl Reservations {
    fn key(world: Dims, step: usize, c: Cell) -> Option<(u32, u32)> {
        let i = world.index(c)?;
        Some((u32::try_from(step).ok()?, u32::try_from(i).ok()?))
    }

    /// Reserves the swept cells of one step (`start` –`action`→ `end`) at `step` for `trip`, or
    /// releases the ones `trip` holds when `hold` is [`Hold::Release`].
    pub(super) fn set(&mut self, world: Dims, step: usize, trip: usize, swept: Swept, hold: Hold) {
        for c in swept_cell_iter(swept.start, swept.action, swept.end) {
            if let Some(k) = Self::key(world, step, c) {
                match hold {
                    Hold::Reserve => {
                        self.taken.insert(k, trip);
                    }
                    Hold::Release => {
                        if self.taken.get(&k) == Some(&trip) {
                            self.taken.remove(&k);
                        }
                    }
                }
            }
        }
    }

    fn free(&self, world: Dims, step: usize, trip: usize, swept: Swept) -> bool {
        swept_cell_iter(swept.start, swept.action, swept.end)
            .filter_map(|c| Self::key(world, step, c))
            .all(|k| self.taken.get(&k).is_none_or(|&o| o == trip))
    }
}

/// One step of one robot: start state, action, end state.
#[derive(Clone, Copy)]
pub(super) struct Swept<'a> {
    pub(super) start: &'a RobotState,
    pub(super) action: &'a Action,
    pub(super) end: &'a RobotState,
}

/// Whether [`Reservations::set`] takes or gives back cells.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Hold {
    /// Take the cells for the trip.
    Reserve,
    /// Give back the ones the trip holds.
    Release,
}

/// Which way a walk goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Direction {
    /// From the world's boundary to a pose, arriving at a fixed time.
    In,
    /// From a pose at a fixed time to the world's boundary.
    Out,
}

/// One walk to find.
pub(super) struct WalkGoal {
    pub(super) direction: Direction,
    /// The trip the walk is for (its own reservations do not block it).
    pub(super) trip: usize,
    /// The poses (real coordinates) of the trip the walk may end (in) or start (out) at, each
    /// with its time and the cost of the trip's region steps it keeps beyond the first seed's
    /// (so that the search minimises the whole trip's length); the first is the trip's border
    /// pose.
    pub(super) seeds: Vec<(Pose, usize, usize)>,
    /// What the robot carries on the walk.
    pub(super) carry: Carry,
}

/// A walk found: the step its first action happens in, its actions (an in-walk starts with
/// `enter`, an out-walk ends with `exit`), and the seed it ends or starts at.
pub(super) struct Walk {
    pub(super) first_step: usize,
    pub(super) actions: Vec<Action>,
    pub(super) seed: usize,
}

/// The search's view of the real world.
pub(super) struct WalkWorld<'a> {
    pub(super) region: &'a Region,
    pub(super) timeline: &'a Timeline,
}

impl WalkWorld<'_> {
    fn filled(&self, t: usize, c: Cell) -> bool {
        let r = self.region.to_region(c);
        let occ = self.timeline.at(t);
        occ.dims().contains(r) && occ.is_filled(r)
    }

    fn legal(&self, t: usize, pose: Pose, carry: Carry) -> bool {
        let world = self.region.world;
        let c = pose.cell;
        if !world.contains(c) || !(c.z == 0 || self.filled(t, c.below())) {
            return false;
        }
        macc_world::robot_cells(pose, carry).all(|k| !self.filled(t, k))
    }

    fn turn_clear(&self, t: usize, pose: Pose, carry: Carry) -> bool {
        macc_world::turn_square(pose, carry).all(|k| !self.filled(t, k))
    }

    /// The motion `from` → `to` in step `step` (a move or a turn, else `None`) when it is
    /// allowed against the worlds before and after the step.
    fn motion(&self, step: usize, from: Pose, to: Pose, carry: Carry) -> Option<Action> {
        let action = if from.cell == to.cell && from.rotation != to.rotation {
            if !(self.turn_clear(step, from, carry) && self.turn_clear(step + 1, from, carry)) {
                return None;
            }
            Action::Turn
        } else {
            Action::Move { to: to.cell }
        };
        (self.legal(step, to, carry) && self.legal(step + 1, to, carry)).then_some(action)
    }
}

/// The poses one motion away from `p` (moves along the driving axis, up, level or down, and
/// the turn); motions are reversible, so these are also the poses one motion before `p`.
fn neighbours(p: Pose) -> impl Iterator<Item = Pose> {
    let moves = p.drive_neighbours().into_iter().flat_map(move |flat| {
        [0, 1, -1]
            .into_iter()
            .map(move |dz| Pose::new(flat.offset(0, 0, dz), p.rotation))
    });
    moves.chain(std::iter::once(Pose::new(p.cell, p.rotation.flipped())))
}

/// Finds one walk, or `None` when none exists within [`MAX_EXPANSIONS`] (or, for an in-walk,
/// none that starts at step 0 or later).
pub(super) fn find(
    world: &WalkWorld<'_>,
    reserved: &Reservations,
    goal: &WalkGoal,
) -> Option<Walk> {
    let dims = world.region.world;
    let carry = goal.carry;
    let h = |p: Pose| world.region.to_side(p.cell) as usize;
    let at = |p: Pose| RobotState::at(p, carry);
    let index = |p: Pose, t: usize| (p.index(dims).unwrap_or(usize::MAX), t);
    // Heap entries: (estimate of the walk's length, most steps walked first, insertion order).
    let mut heap = BinaryHeap::new();
    let mut parent: HashMap<(usize, usize), Option<(Pose, usize)>> = HashMap::new();
    let mut pushed = 0usize;
    for &(pose, time, bias) in &goal.seeds {
        if dims.contains(pose.cell) && parent.insert(index(pose, time), None).is_none() {
            heap.push(Reverse((
                bias + h(pose),
                Reverse(bias),
                pushed,
                (pose, time),
            )));
            pushed += 1;
        }
    }
    let mut closed: HashSet<(usize, usize)> = HashSet::new();
    let mut expansions = 0;
    while let Some(Reverse((_, Reverse(g), _, (p, t)))) = heap.pop() {
        if !closed.insert(index(p, t)) {
            continue;
        }
        expansions += 1;
        if expansions > MAX_EXPANSIONS {
            return None;
        }
        // The walk's end at the world's boundary: `enter` into `p` in step `t - 1`, or `exit`
        // from `p` in step `t`.
        if dims.is_boundary(p.cell) {
            let done = match goal.direction {
                Direction::In => {
                    t >= 1
                        && world.legal(t - 1, p, carry)
                        && world.legal(t, p, carry)
                        && reserved.free(
                            dims,
                            t - 1,
                            goal.trip,
                            Swept {
                                start: &RobotState::Depot,
                                action: &enter(p, carry),
                                end: &at(p),
                            },
                        )
                }
                Direction::Out => reserved.free(
                    dims,
                    t,
                    goal.trip,
                    Swept {
                        start: &at(p),
                        action: &Action::Exit,
                        end: &RobotState::Depot,
                    },
                ),
            };
            if done {
                return Some(path(goal, &parent, (p, t), carry, dims));
            }
        }
        for q in neighbours(p) {
            if !dims.contains(q.cell) {
                continue;
            }
            // The step between the two poses, and the times of the pose reached.
            let (step, from, to, tq) = match goal.direction {
                Direction::In => {
                    // `q` at `t - 1`, then `q → p` in step `t - 1`; `q` must still leave
                    // time to enter.
                    if t < 2 + h(q) {
                        continue;
                    }
                    (t - 1, q, p, t - 1)
                }
                Direction::Out => (t, p, q, t + 1),
            };
            if closed.contains(&index(q, tq)) {
                continue;
            }
            let Some(action) = world.motion(step, from, to, carry) else {
                continue;
            };
            let swept = Swept {
                start: &at(from),
                action: &action,
                end: &at(to),
            };
            if !reserved.free(dims, step, goal.trip, swept) {
                continue;
            }
            parent.entry(index(q, tq)).or_insert(Some((p, t)));
            pushed += 1;
            heap.push(Reverse((g + 1 + h(q), Reverse(g + 1), pushed, (q, tq))));
        }
    }
    None
}

fn enter(p: Pose, carry: Carry) -> Action {
    Action::Enter {
        at: p.cell,
        rotation: p.rotation,
        carry,
    }
}

/// The walk from the search's parents: from the boundary node `end` back to the goal pose.
fn path(
    goal: &WalkGoal,
    parent: &HashMap<(usize, usize), Option<(Pose, usize)>>,
    end: (Pose, usize),
    carry: Carry,
    dims: Dims,
) -> Walk {
    // The chain from `end` to the goal node; for an in-walk it runs forward in time.
    let mut chain = vec![end];
    let mut at = end;
    while let Some(Some(next)) = parent.get(&(at.0.index(dims).unwrap_or(usize::MAX), at.1)) {
        chain.push(*next);
        at = *next;
    }
    let (last_pose, last_time) = *chain.last().expect("the chain has its end");
    let seed = goal
        .seeds
        .iter()
        .position(|&(p, t, _)| p == last_pose && t == last_time)
        .expect("a chain ends at a seed");
    let motion = |from: Pose, to: Pose| {
        if from.cell == to.cell {
            Action::Turn
        } else {
            Action::Move { to: to.cell }
        }
    };
    match goal.direction {
        Direction::In => {
            let (first, t0) = chain[0];
            let mut actions = vec![enter(first, carry)];
            actions.extend(chain.windows(2).map(|w| motion(w[0].0, w[1].0)));
            Walk {
                first_step: t0 - 1,
                actions,
                seed,
            }
        }
        Direction::Out => {
            chain.reverse();
            let mut actions: Vec<Action> =
                chain.windows(2).map(|w| motion(w[0].0, w[1].0)).collect();
            actions.push(Action::Exit);
            Walk {
                first_step: last_time,
                actions,
                seed,
            }
        }
    }
}
