//! The region plan turned into a plan of the real world: its trips, the shift, the walks and
//! the real robots (see the module head of `region`).

use super::Region;
use super::walks::{
    self, Direction, Hold, Reservations, Swept, Timeline, Walk, WalkGoal, WalkWorld,
};
use macc_world::{Action, Carry, Occupancy, Plan, Pose, RobotState};
use std::num::NonZeroUsize;

/// The slacks added to the least shift, in turn, when a walk is not found.
const SLACKS: [usize; 4] = [0, 2, 6, 14];

/// Why a region plan could not be expanded into the real world.
#[derive(Debug, thiserror::Error)]
pub(crate) enum ExpandError {
    /// The region plan breaks the action grammar (it was validated in the region, so this is an
    /// internal error).
    #[error("robot {robot} of the region plan: {what} at step {step}")]
    Malformed {
        robot: usize,
        step: usize,
        what: &'static str,
    },
    /// A walk between the world's boundary and the region was not found with any slack.
    #[error(
        "no {direction} walk for the trip of region robot {robot} at region step {step} (shift up to {shift} steps)"
    )]
    NoWalk {
        direction: &'static str,
        robot: usize,
        step: usize,
        shift: usize,
    },
    /// The trips overlap in time more than the fleet allows.
    #[error("the walks make {needed} trips overlap in time, more than the {fleet} robots allowed")]
    Fleet { needed: usize, fleet: usize },
}

/// One depot → world → depot trip of a region robot, in region coordinates.
struct Trip {
    robot: usize,
    /// The region steps of its `enter` and its `exit`.
    enter_step: usize,
    exit_step: usize,
    /// The actions between the two, and the states from just after `enter` to just before
    /// `exit` (one more than the actions).
    inner: Vec<Action>,
    states: Vec<RobotState>,
}

impl Trip {
    fn pose_carry(s: RobotState) -> (Pose, Carry) {
        match s {
            RobotState::InWorld { pose, carry } => (pose, carry),
            RobotState::Depot => unreachable!("a trip's states are in the world"),
        }
    }
}

/// The state after `action` from `state`, by the action grammar alone.
fn next_state(state: RobotState, action: &Action) -> Option<RobotState> {
    match (state, *action) {
        (RobotState::Depot, Action::Wait) => Some(RobotState::Depot),
        (
            RobotState::Depot,
            Action::Enter {
                at,
                rotation,
                carry,
            },
        ) => Some(RobotState::at(Pose::new(at, rotation), carry)),
        (RobotState::InWorld { .. }, Action::Exit) => Some(RobotState::Depot),
        (RobotState::InWorld { pose, carry }, Action::Move { to }) => {
            Some(RobotState::at(Pose::new(to, pose.rotation), carry))
        }
        (RobotState::InWorld { pose, carry }, Action::Turn) => Some(RobotState::at(
            Pose::new(pose.cell, pose.rotation.flipped()),
            carry,
        )),
        (RobotState::InWorld { pose, .. }, Action::Place(_)) => Some(RobotState::at(pose, None)),
        (RobotState::InWorld { pose, .. }, Action::Pickup(b)) => {
            Some(RobotState::at(pose, Some(b.length)))
        }
        _ => None,
    }
}

fn trips(plan: &Plan) -> Result<Vec<Trip>, ExpandError> {
    let mut out = Vec::new();
    for (robot, r) in plan.robots.iter().enumerate() {
        let mut state = RobotState::Depot;
        let mut open: Option<Trip> = None;
        for (step, action) in r.actions.iter().enumerate() {
            let next = next_state(state, action).ok_or(ExpandError::Malformed {
                robot,
                step,
                what: "an action that does not fit the robot's state",
            })?;
            match (state, next) {
                (RobotState::Depot, RobotState::InWorld { .. }) => {
                    open = Some(Trip {
                        robot,
                        enter_step: step,
                        exit_step: 0,
                        inner: Vec::new(),
                        states: vec![next],
                    });
                }
                (RobotState::InWorld { .. }, RobotState::Depot) => {
                    let mut trip = open.take().ok_or(ExpandError::Malformed {
                        robot,
                        step,
                        what: "an exit without an enter",
                    })?;
                    trip.exit_step = step;
                    out.push(trip);
                }
                (RobotState::InWorld { .. }, RobotState::InWorld { .. }) => {
                    let trip = open.as_mut().ok_or(ExpandError::Malformed {
                        robot,
                        step,
                        what: "an action outside a trip",
                    })?;
                    trip.inner.push(*action);
                    trip.states.push(next);
                }
                (RobotState::Depot, RobotState::Depot) => {}
            }
            state = next;
        }
        if open.is_some() {
            return Err(ExpandError::Malformed {
                robot,
                step: r.actions.len(),
                what: "a robot that does not end at the depot",
            });
        }
    }
    Ok(out)
}

/// The region's worlds over region time: empty at 0, then after every step with block actions.
fn epochs(region: &Region, plan: &Plan) -> Vec<(usize, Occupancy)> {
    let mut changes: Vec<(usize, Action)> = plan
        .robots
        .iter()
        .flat_map(|r| r.actions.iter().copied().enumerate())
        .filter(|(_, a)| matches!(a, Action::Place(_) | Action::Pickup(_)))
        .collect();
    changes.sort();
    let mut out = vec![(0, Occupancy::empty(region.dims))];
    for (step, action) in changes {
        let mut occ = out.last().expect("the empty world").1.clone();
        match action {
            Action::Place(b) => occ.set_block(&b, true),
            Action::Pickup(b) => occ.set_block(&b, false),
            _ => {}
        }
        if out.last().is_some_and(|(t, _)| *t == step + 1) {
            out.pop();
        }
        out.push((step + 1, occ));
    }
    out
}

/// A region state in real coordinates.
fn state_to_world(region: &Region, s: RobotState) -> RobotState {
    match s {
        RobotState::InWorld { pose, carry } => {
            RobotState::at(Pose::new(region.to_world(pose.cell), pose.rotation), carry)
        }
        RobotState::Depot => RobotState::Depot,
    }
}

/// A region action in real coordinates.
fn action_to_world(region: &Region, a: Action) -> Action {
    match a {
        Action::Move { to } => Action::Move {
            to: region.to_world(to),
        },
        Action::Enter {
            at,
            rotation,
            carry,
        } => Action::Enter {
            at: region.to_world(at),
            rotation,
            carry,
        },
        Action::Place(b) => Action::Place(region.block_to_world(b)),
        Action::Pickup(b) => Action::Pickup(region.block_to_world(b)),
        other => other,
    }
}

/// Region steps at each end of a trip that its walks may replace (they may join the trip
/// later than at its border pose, or leave it earlier).
const JOIN: usize = 3;

/// Reserves (or releases) the steps of `actions` from `state` in step `first` for `trip`.
fn hold_run(
    region: &Region,
    reserved: &mut Reservations,
    trip: usize,
    (first, mut state): (usize, RobotState),
    actions: &[Action],
    hold: Hold,
) {
    for (k, a) in actions.iter().enumerate() {
        let end = next_state(state, a).expect("a walk follows the action grammar");
        let swept = Swept {
            start: &state,
            action: a,
            end: &end,
        };
        reserved.set(region.world, first + k, trip, swept, hold);
        state = end;
    }
}

/// Reserves (or releases) a trip's region steps `range` (indices into `inner`) for it.
fn hold_inner(
    region: &Region,
    reserved: &mut Reservations,
    (i, trip): (usize, &Trip),
    shift: usize,
    range: std::ops::Range<usize>,
    hold: Hold,
) {
    for k in range {
        let start = state_to_world(region, trip.states[k]);
        let end = state_to_world(region, trip.states[k + 1]);
        let action = action_to_world(region, trip.inner[k]);
        let swept = Swept {
            start: &start,
            action: &action,
            end: &end,
        };
        reserved.set(
            region.world,
            trip.enter_step + 1 + shift + k,
            i,
            swept,
            hold,
        );
    }
}

/// A trip's walks in the real world, and the region steps between them (`inner[keep]`).
struct Walks {
    walk_in: Walk,
    walk_out: Walk,
    keep: std::ops::Range<usize>,
}

/// The first and one past the last index of `inner` that change the carried block.
fn block_span(trip: &Trip) -> (usize, usize) {
    let is_block = |a: &Action| matches!(a, Action::Place(_) | Action::Pickup(_));
    let first = trip.inner.iter().position(is_block);
    let last = trip.inner.iter().rposition(is_block);
    match (first, last) {
        (Some(f), Some(l)) => (f, l + 1),
        _ => (trip.inner.len(), trip.inner.len()),
    }
}

/// Every trip's walks with the region plan delayed by `shift`, or the first walk not found.
/// `first`: walks planned before all others, in this order (walks that failed before).
fn walks_with_shift(
    region: &Region,
    trips: &[Trip],
    timeline: &Timeline,
    first: &[(Direction, usize)],
) -> Result<Vec<Walks>, (Direction, usize)> {
    let shift = timeline.shift;
    let mut reserved = Reservations::default();
    for (i, trip) in trips.iter().enumerate() {
        hold_inner(
            region,
            &mut reserved,
            (i, trip),
            shift,
            0..trip.inner.len(),
            Hold::Reserve,
        );
    }
    // Every in-walk first, in order of arrival: its last steps are forced (it arrives from
    // outside the region at a fixed time); then the out-walks, which may leave through free
    // region cells and take as long as they need.
    let mut order: Vec<(usize, Direction, usize)> = Vec::with_capacity(2 * trips.len());
    for (i, trip) in trips.iter().enumerate() {
        order.push((trip.enter_step + 1 + shift, Direction::In, i));
        order.push((trip.exit_step + shift, Direction::Out, i));
    }
    order.sort_by_key(|&(t, d, i)| {
        let promoted = first.iter().position(|&w| w == (d, i));
        (promoted.unwrap_or(usize::MAX), d == Direction::Out, t, i)
    });
    let world = WalkWorld { region, timeline };
    let mut found: Vec<(Option<Walk>, usize, Option<Walk>, usize)> =
        trips.iter().map(|_| (None, 0, None, 0)).collect();
    for (_, direction, i) in order {
        let trip = &trips[i];
        let arrive = trip.enter_step + 1 + shift;
        let (first_block, after_blocks) = block_span(trip);
        let pose_at = |k: usize| Trip::pose_carry(state_to_world(region, trip.states[k]));
        let carry = match direction {
            Direction::In => pose_at(0).1,
            Direction::Out => pose_at(trip.inner.len()).1,
        };
        // The states a walk may join (in) or leave (out) the trip at.
        let seeds: Vec<(Pose, usize, usize)> = match direction {
            Direction::In => (0..=first_block.min(JOIN))
                .map(|k| (pose_at(k).0, arrive + k, 0))
                .collect(),
            Direction::Out => {
                let joined = found[i].1;
                let last = trip.inner.len();
                let from = after_blocks.max(joined).max(last.saturating_sub(JOIN));
                (from..=last)
                    .rev()
                    .map(|k| (pose_at(k).0, arrive + k, k - from))
                    .collect()
            }
        };
        let goal = WalkGoal {
            direction,
            trip: i,
            seeds,
            carry,
        };
        let walk = walks::find(&world, &reserved, &goal).ok_or((direction, i))?;
        match direction {
            Direction::In => {
                let joined = walk.seed;
                hold_inner(
                    region,
                    &mut reserved,
                    (i, trip),
                    shift,
                    0..joined,
                    Hold::Release,
                );
                hold_run(
                    region,
                    &mut reserved,
                    i,
                    (walk.first_step, RobotState::Depot),
                    &walk.actions,
                    Hold::Reserve,
                );
                found[i].0 = Some(walk);
                found[i].1 = joined;
            }
            Direction::Out => {
                let left = goal.seeds[walk.seed].1 - arrive;
                let last = trip.inner.len();
                hold_inner(
                    region,
                    &mut reserved,
                    (i, trip),
                    shift,
                    left..last,
                    Hold::Release,
                );
                let (pose, _) = pose_at(left);
                hold_run(
                    region,
                    &mut reserved,
                    i,
                    (walk.first_step, RobotState::at(pose, carry)),
                    &walk.actions,
                    Hold::Reserve,
                );
                found[i].2 = Some(walk);
                found[i].3 = left;
            }
        }
    }
    Ok(found
        .into_iter()
        .map(|(a, joined, b, left)| Walks {
            walk_in: a.expect("every in-walk is found"),
            walk_out: b.expect("every out-walk is found"),
            keep: joined..left,
        })
        .collect())
}

/// The expanded plan and the shift its region plan got.
pub(crate) struct Expansion {
    pub(crate) plan: Plan,
    pub(crate) shift: usize,
}

/// The real world's plan of a region plan (module head of `region`): every trip walked in from
/// and out to the world's boundary, the region plan delayed by the least shift that works, and
/// the trips given real robots (at most `fleet` of them when it is given).
pub(crate) fn expand(
    region: &Region,
    plan: &Plan,
    fleet: Option<NonZeroUsize>,
) -> Result<Expansion, ExpandError> {
    let trips = trips(plan)?;
    let least = trips
        .iter()
        .map(|t| {
            let (pose, _) = Trip::pose_carry(state_to_world(region, t.states[0]));
            (region.to_side(pose.cell) as usize).saturating_sub(t.enter_step)
        })
        .max()
        .unwrap_or(0);
    let epochs = epochs(region, plan);
    let mut last_failure = None;
    let mut chosen = None;
    'slacks: for slack in SLACKS {
        let timeline = Timeline {
            epochs: epochs.clone(),
            shift: least + slack,
        };
        // Prioritized planning with restarts: a walk not found goes first next time, until one
        // fails that went first already.
        let mut first: Vec<(Direction, usize)> = Vec::new();
        loop {
            match walks_with_shift(region, &trips, &timeline, &first) {
                Ok(w) => {
                    chosen = Some((w, least + slack));
                    break 'slacks;
                }
                Err(f) => {
                    last_failure = Some(f);
                    if first.contains(&f) {
                        break;
                    }
                    first.insert(0, f);
                }
            }
        }
    }
    let Some((walks, shift)) = chosen else {
        let (direction, i) = last_failure.expect("a slack was tried");
        let trip = &trips[i];
        return Err(ExpandError::NoWalk {
            direction: match direction {
                Direction::In => "in",
                Direction::Out => "out",
            },
            robot: trip.robot,
            step: match direction {
                Direction::In => trip.enter_step,
                Direction::Out => trip.exit_step,
            },
            shift: least + SLACKS[SLACKS.len() - 1],
        });
    };
    // Real robots: trips by their entering step, each to the lowest-numbered robot back at the
    // depot by then.
    let window = |w: &Walks| {
        let last = w.walk_out.first_step + w.walk_out.actions.len() - 1;
        (w.walk_in.first_step, last)
    };
    let mut order: Vec<usize> = (0..trips.len()).collect();
    order.sort_by_key(|&i| (window(&walks[i]).0, i));
    let mut robots: Vec<Vec<Action>> = Vec::new();
    let mut back_at: Vec<usize> = Vec::new();
    for i in order {
        let (first, last) = window(&walks[i]);
        let r = match back_at.iter().position(|&b| b <= first) {
            Some(r) => r,
            None => {
                if fleet.is_some_and(|n| robots.len() >= n.get()) {
                    return Err(ExpandError::Fleet {
                        needed: robots.len() + 1,
                        fleet: robots.len(),
                    });
                }
                robots.push(Vec::new());
                back_at.push(0);
                robots.len() - 1
            }
        };
        let actions = &mut robots[r];
        actions.resize(first, Action::Wait);
        actions.extend(walks[i].walk_in.actions.iter().copied());
        actions.extend(
            trips[i].inner[walks[i].keep.clone()]
                .iter()
                .map(|a| action_to_world(region, *a)),
        );
        debug_assert_eq!(actions.len(), walks[i].walk_out.first_step);
        actions.extend(walks[i].walk_out.actions.iter().copied());
        back_at[r] = last + 1;
    }
    Ok(Expansion {
        plan: Plan::new(robots),
        shift,
    })
}
