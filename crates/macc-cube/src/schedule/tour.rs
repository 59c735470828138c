//! One robot's tour in the prioritized low level: a space-time search against the committed
//! timeline, then committing the path to the timeline and emitting its primitive actions.

use super::timeline::Timeline;
use hashbrown::{HashMap, HashSet};
use macc_world::{Action, BlockLength, Rotation};
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::time::Instant;

/// Where a robot is in a task's search.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(super) enum Place {
    Depot,
    Column(u16),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(super) struct State {
    pub(super) place: Place,
    /// How many of the tour's block actions are done.
    pub(super) phase: u8,
    pub(super) t: u32,
}

/// What one task needs: the column, the block's level, delivery or pick-up, and the earliest
/// step its block action may take (after its planned predecessors).
#[derive(Clone, Copy, Debug)]
pub(super) struct Task {
    pub(super) column: usize,
    pub(super) level: u8,
    pub(super) deliver: bool,
    pub(super) earliest: u32,
}

/// One robot's committed path for one tour: the states at consecutive times from the depot
/// (one step before it enters) back to the depot, its cost, and the step of each block action.
pub(super) struct TourPath {
    pub(super) states: Vec<State>,
    pub(super) cost: u32,
    pub(super) action_steps: Vec<u32>,
}

/// Most states one tour search may close (memory bound: a few tens of bytes each).
pub(super) const MAX_TOUR_STATES: usize = 4_000_000;

/// Why one tour search found nothing.
pub(super) enum TourFailure {
    NoPath,
    StateLimit,
    TimeLimit,
}

/// Most tasks in one tour, and how many later tasks are tried as the next one.
pub(super) const MAX_TOUR: usize = 4;
pub(super) const TOUR_WINDOW: usize = 8;

pub(super) fn search_horizon(timeline: &Timeline, tour: &[Task], start: u32) -> u32 {
    let earliest = tour.iter().map(|t| t.earliest).max().unwrap_or(0);
    timeline.horizon.max(earliest).max(start)
        + 4 * timeline.cols.len() as u32 * tour.len() as u32
        + 16
}

/// Which part of a robot's trip one search plans: from the depot, or from the column where the
/// robot waits after its block actions; back to the depot, or to a column where it can wait
/// for good after its block actions (its return planned later, from there).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Leg {
    pub(super) from: Start,
    pub(super) to: End,
}

impl Leg {
    /// The whole trip, from the depot at time `start` back to it.
    pub(super) const fn whole(start: u32) -> Self {
        Self {
            from: Start::Depot(start),
            to: End::Depot,
        }
    }
}

/// Where a search starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Start {
    /// At the depot at this time, no block action done.
    Depot(u32),
    /// On this column from this time, every block action of the tour done (and committed).
    Parked { column: usize, t: u32 },
}

/// Where a search ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum End {
    /// Back at the depot.
    Depot,
    /// Right after the last block action.
    Acted,
    /// After the block actions, on a column that no committed robot or action touches from
    /// then on and, under [`PathGoal::EarliestReturn`], that no task still to plan changes
    /// (the robot waits there until its return is planned).
    Park,
}

/// What one tour search optimises.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum PathGoal<'a> {
    /// The lowest cost in the `macc2020` convention; ties: earlier states first.
    Cheapest,
    /// The earliest return to the depot, where every step ending on a column of `avoid` (one
    /// that tasks not yet planned change: their actions must come after every visit) counts
    /// `penalty` steps more; ties: the lowest cost.
    EarliestReturn {
        /// By column index.
        avoid: &'a [bool],
        /// Steps of the return time one step onto a column of `avoid` counts.
        penalty: u32,
    },
}

/// In the search's `g` under [`PathGoal::EarliestReturn`]: the avoided steps above this unit,
/// the cost below it.
const AVOID_UNIT: u32 = 1 << 12;

/// A best path for one tour under `goal`, starting at the depot at time `start`.
pub(super) fn plan_tour(
    timeline: &Timeline,
    tour: &[Task],
    leg: Leg,
    deadline: Instant,
    goal: PathGoal<'_>,
) -> Result<TourPath, TourFailure> {
    let cols = timeline.cols;
    let start = match leg.from {
        Start::Depot(t) | Start::Parked { t, .. } => t,
    };
    // From a parked start the tour's own changes are in the timeline already.
    let own_changes_pending = matches!(leg.from, Start::Depot(_));
    let stops_inside = leg.to != End::Depot;
    let top = cols.dims().z() as u8;
    let len = tour.len() as u8;
    let limit = search_horizon(timeline, tour, start);
    // Waiting at the depot past this time cannot help: the world no longer changes.
    let last_useful_wait = timeline
        .horizon
        .max(start)
        .max(tour.iter().map(|t| t.earliest).max().unwrap_or(0));
    let last = tour[tour.len() - 1];
    let back_from_last =
        u32::from(cols.ring_distance(last.column).saturating_sub(1)).max(u32::from(last.level));
    // Lower bound of the moves between consecutive tasks' parking places, from task k on.
    let mut between_from = vec![0u32; tour.len() + 1];
    for k in (0..tour.len().saturating_sub(1)).rev() {
        let (a, b) = (tour[k], tour[k + 1]);
        let moves = u32::from(cols.manhattan(a.column, b.column).saturating_sub(2))
            .max(u32::from(a.level.abs_diff(b.level)));
        between_from[k] = between_from[k + 1] + moves;
    }
    let estimate = |s: &State, height: u8| -> u32 {
        let phase = usize::from(s.phase);
        if phase == tour.len() {
            if stops_inside {
                return 0;
            }
            return match s.place {
                Place::Depot => 0,
                Place::Column(p) => {
                    u32::from(cols.ring_distance(usize::from(p))).max(u32::from(height)) + 1
                }
            };
        }
        let next = tour[phase];
        let to_park = match s.place {
            Place::Depot => u32::from(cols.ring_distance(next.column).saturating_sub(1))
                .max(u32::from(next.level)),
            Place::Column(p) => u32::from(
                cols.manhattan(usize::from(p), next.column)
                    .saturating_sub(1),
            )
            .max(u32::from(height.abs_diff(next.level))),
        };
        to_park + (tour.len() - phase) as u32 + between_from[phase] + back_from_last + 1
    };
    let start_state = match leg.from {
        Start::Depot(t) => State {
            place: Place::Depot,
            phase: 0,
            t,
        },
        Start::Parked { column, t } => State {
            place: Place::Column(column as u16),
            phase: len,
            t,
        },
    };
    let mut parent: HashMap<State, State> = HashMap::new();
    let mut best_g: HashMap<State, u32> = HashMap::new();
    let mut closed: HashSet<State> = HashSet::new();
    // (first key, second key, state order, g): cost then time, or time then cost.
    type Entry = (Reverse<u32>, Reverse<u32>, Reverse<State>, u32);
    let keys = |s: &State, g: u32, estimate: u32| match goal {
        PathGoal::Cheapest => (g + estimate, s.t),
        PathGoal::EarliestReturn { penalty, .. } => {
            (s.t + estimate + penalty * (g / AVOID_UNIT), g + estimate)
        }
    };
    let mut open: BinaryHeap<Entry> = BinaryHeap::new();
    best_g.insert(start_state, 0);
    let (k1, k2) = keys(&start_state, 0, estimate(&start_state, 0));
    open.push((Reverse(k1), Reverse(k2), Reverse(start_state), 0));
    let mut found = None;
    while let Some((_, _, Reverse(s), g)) = open.pop() {
        if !closed.insert(s) {
            continue;
        }
        if closed.len() >= MAX_TOUR_STATES {
            return Err(TourFailure::StateLimit);
        }
        if closed.len().is_multiple_of(4096) && Instant::now() >= deadline {
            return Err(TourFailure::TimeLimit);
        }
        let arrived = match (leg.to, s.place) {
            (End::Depot, Place::Depot) => s.phase == len,
            (End::Acted, Place::Column(_)) => s.phase == len,
            (End::Park, Place::Column(p)) => {
                let p = usize::from(p);
                let settled = match goal {
                    PathGoal::EarliestReturn { avoid, .. } => !avoid[p],
                    PathGoal::Cheapest => true,
                };
                s.phase == len && settled && timeline.free_from(p, s.t)
            }
            (End::Acted | End::Park, Place::Depot) | (End::Depot, Place::Column(_)) => false,
        };
        if arrived {
            found = Some((s, g));
            break;
        }
        if s.t >= limit {
            continue;
        }
        let t = s.t;
        let mut next: Vec<(State, u32)> = Vec::with_capacity(8);
        match s.place {
            Place::Depot => {
                if t < last_useful_wait {
                    next.push((State { t: t + 1, ..s }, 0));
                }
                for r in 0..cols.len() {
                    if cols.is_ring(r) && timeline.height(r, t + 1) == 0 && !timeline.is_swept(t, r)
                    {
                        let place = Place::Column(r as u16);
                        next.push((
                            State {
                                place,
                                phase: 0,
                                t: t + 1,
                            },
                            0,
                        ));
                    }
                }
            }
            Place::Column(p16) => {
                let p = usize::from(p16);
                let hp = timeline.height(p, t);
                if !timeline.is_swept(t, p) {
                    next.push((State { t: t + 1, ..s }, 1));
                    if s.phase == len && cols.is_ring(p) {
                        let to = State {
                            place: Place::Depot,
                            phase: len,
                            t: t + 1,
                        };
                        next.push((to, 1));
                    }
                    for &m in cols.neighbours(p) {
                        // After its own block actions the robot keeps off the changed columns:
                        // the timeline does not hold those changes yet.
                        if own_changes_pending
                            && tour[..usize::from(s.phase)].iter().any(|k| k.column == m)
                        {
                            continue;
                        }
                        let hm = timeline.height(m, t + 1);
                        if hm.abs_diff(hp) <= 1
                            && hm < top
                            && timeline.height(m, t) == hm
                            && !timeline.is_swept(t, m)
                        {
                            let place = Place::Column(m as u16);
                            next.push((
                                State {
                                    place,
                                    t: t + 1,
                                    ..s
                                },
                                1,
                            ));
                        }
                    }
                    if s.phase < len {
                        let task = tour[usize::from(s.phase)];
                        let c = task.column;
                        if t >= task.earliest
                            && cols.neighbours(p).contains(&c)
                            && hp == task.level
                            && timeline.last_visit[c].is_none_or(|v| v < t)
                            && timeline.last_action[c].is_none_or(|a| a < t)
                            && timeline.parked[c].is_none()
                            && !timeline.is_swept(t, c)
                        {
                            let hc = timeline.height(c, t);
                            let ok = if task.deliver {
                                hc == task.level
                            } else {
                                hc == task.level + 1
                            };
                            if ok {
                                next.push((
                                    State {
                                        phase: s.phase + 1,
                                        t: t + 1,
                                        ..s
                                    },
                                    1,
                                ));
                            }
                        }
                    }
                }
            }
        }
        for (n, cost) in next {
            if closed.contains(&n) {
                continue;
            }
            let avoided = match (goal, n.place) {
                (PathGoal::EarliestReturn { avoid, .. }, Place::Column(q))
                    if avoid[usize::from(q)] =>
                {
                    AVOID_UNIT
                }
                _ => 0,
            };
            let g2 = g + cost + avoided;
            if best_g.get(&n).is_some_and(|&old| old <= g2) {
                continue;
            }
            best_g.insert(n, g2);
            parent.insert(n, s);
            let height = match n.place {
                Place::Column(q) => timeline.height(usize::from(q), n.t),
                Place::Depot => 0,
            };
            let (k1, k2) = keys(&n, g2, estimate(&n, height));
            open.push((Reverse(k1), Reverse(k2), Reverse(n), g2));
        }
    }
    let (goal, g) = found.ok_or(TourFailure::NoPath)?;
    let cost = g % AVOID_UNIT;
    let mut states = vec![goal];
    let mut cur = goal;
    while let Some(&p) = parent.get(&cur) {
        states.push(p);
        cur = p;
    }
    states.reverse();
    // Drop the leading depot waits: the robot's list is padded when emitted.
    let first_enter = states
        .iter()
        .position(|s| s.place != Place::Depot)
        .expect("a path enters the world");
    let states = states[first_enter.saturating_sub(1)..].to_vec();
    let action_steps = states
        .windows(2)
        .filter(|w| w[1].phase > w[0].phase)
        .map(|w| w[0].t)
        .collect();
    Ok(TourPath {
        states,
        cost,
        action_steps,
    })
}

pub(super) fn commit(timeline: &mut Timeline, tour: &[Task], path: &TourPath) {
    for w in path.states.windows(2) {
        let (a, b) = (w[0], w[1]);
        for s in [a, b] {
            if let Place::Column(c) = s.place {
                let c = usize::from(c);
                timeline.sweep(a.t, c);
                timeline.last_visit[c] = Some(timeline.last_visit[c].map_or(s.t, |v| v.max(s.t)));
            }
        }
        if b.phase > a.phase {
            timeline.sweep(a.t, tour[usize::from(a.phase)].column);
        }
    }
    for (task, &step) in tour.iter().zip(&path.action_steps) {
        let c = task.column;
        let after = if task.deliver {
            task.level + 1
        } else {
            task.level
        };
        timeline.changes[c].push((step, after));
        timeline.last_action[c] = Some(step);
    }
    let end = path.states.last().expect("a path").t;
    timeline.horizon = timeline.horizon.max(end);
}

/// Appends the path's primitive actions to a robot's list, padded with depot waits. The
/// timeline must include the path (heights of the columns it stands on at each time).
pub(super) fn emit(timeline: &Timeline, list: &mut Vec<Action>, path: &TourPath, tour: &[Task]) {
    let cols = timeline.cols;
    let first = path.states[0];
    while (list.len() as u32) < first.t {
        list.push(Action::Wait);
    }
    for w in path.states.windows(2) {
        let (a, b) = (w[0], w[1]);
        let action = match (a.place, b.place) {
            (Place::Depot, Place::Depot) => Action::Wait,
            (Place::Depot, Place::Column(c)) => Action::Enter {
                at: cols.standing_cell(usize::from(c), 0),
                rotation: Rotation::AlongX,
                carry: tour[0].deliver.then_some(BlockLength::ONE),
            },
            (Place::Column(_), Place::Depot) => Action::Exit,
            (Place::Column(_), Place::Column(_)) if b.phase > a.phase => {
                let task = tour[usize::from(a.phase)];
                let block = cols.cube(task.column, task.level);
                if task.deliver {
                    Action::Place(block)
                } else {
                    Action::Pickup(block)
                }
            }
            (Place::Column(p), Place::Column(q)) if p == q => Action::Wait,
            (Place::Column(_), Place::Column(q)) => {
                let q = usize::from(q);
                Action::Move {
                    to: cols.standing_cell(q, timeline.height(q, b.t)),
                }
            }
        };
        list.push(action);
    }
}
