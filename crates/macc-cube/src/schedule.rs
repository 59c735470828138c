//! The low level under `macc2020`: prioritized space-time planning over a world timeline.
//!
//! Tasks (the sequence's cube actions) are planned one at a time in sequence order, which is a
//! topological order of the action dependency graph. Each task's robot gets a cheapest path
//! (depot → parking column → the block action → ring → depot) against everything committed
//! before it:
//! - the **timeline** of column heights made by the committed block actions, so every state of
//!   the new path stands on the column's height at that time;
//! - the committed robots' **swept columns** per step (robot columns before and after the step,
//!   and the target column of a block action): two robots never sweep a common column in one
//!   step, which rules out vertex, swap and following conflicts and walking under a block
//!   being handled (in a heightmap every cell of a column above the floor is either a cube or
//!   the one cell a robot stands in, so columns are exact);
//! - the **world-mutation** rule: a new block action on column `c` at step `τ` comes after every
//!   committed visit of `c` and after every committed action on `c`, so no committed path ever
//!   sees a height it did not plan for;
//! - the dependency graph: an action comes after its predecessors' actions.
//!
//! After the last committed robot leaves, the world stands still and equals the world after the
//! earlier tasks in a topological order, where the task's single-robot trip is executable; so
//! every task gets a path within a bounded horizon (complete, terminating).
//!
//! **Tours.** A robot that has just delivered a cube is empty-handed and may go straight on to a
//! pick-up; one that has just picked up a scaffold cube may carry it straight to a delivery
//! (cubes are all alike). So a task may be chained with later tasks of alternating kind into one
//! tour (enter, act, act, …, exit) when that costs less than the tasks' separate trips. A later
//! task joins a tour only when all its predecessors are planned or in the tour, so the planning
//! order stays a topological order of the graph.

use crate::heights::Columns;
use hashbrown::{HashMap, HashSet};
use macc_adg::ActionGraph;
use macc_world::{Action, BlockAction, BlockLength, Plan, Rotation};
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::time::Instant;

/// Why the low level stopped without a plan.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ScheduleError {
    /// A task's robot finds no path before the search horizon.
    #[error("task {task} ({action}): no path within the horizon of {horizon} steps")]
    NoPath {
        /// The task's position in the sequence.
        task: usize,
        /// The task's block action.
        action: BlockAction,
        /// The last step the path search considers.
        horizon: u32,
    },
    /// The wall-clock limit passes before every task has a path.
    #[error("time limit reached after {planned} of {tasks} tasks")]
    TimeLimit {
        /// The tasks with a committed path.
        planned: usize,
        /// All tasks of the sequence.
        tasks: usize,
    },
    /// A task's path search holds more states than its limit.
    #[error("task {task} ({action}): the path search reached its limit of {limit} states")]
    StateLimit {
        /// The task's position in the sequence.
        task: usize,
        /// The task's block action.
        action: BlockAction,
        /// The most states one path search may hold.
        limit: usize,
    },
    /// A task's block is not a cube (length 1) or lies outside the world.
    #[error("task {task} ({action}) is not a cube action inside the world")]
    BadTask {
        /// The task's position in the sequence.
        task: usize,
        /// The task's block action.
        action: BlockAction,
    },
}

/// The committed world: heights over time, swept columns per step, last visits and actions.
struct Timeline<'a> {
    cols: &'a Columns,
    words: usize,
    initial: Vec<u8>,
    /// Per column: `(step, height after the step)`, in step order.
    changes: Vec<Vec<(u32, u8)>>,
    /// Per step: bitset of the columns swept by committed robots.
    swept: Vec<Vec<u64>>,
    last_visit: Vec<Option<u32>>,
    last_action: Vec<Option<u32>>,
    /// The last time any committed robot is in the world, or acts.
    horizon: u32,
}

impl<'a> Timeline<'a> {
    fn new(cols: &'a Columns, initial: Vec<u8>) -> Self {
        let n = cols.len();
        Self {
            cols,
            words: n.div_ceil(64),
            initial,
            changes: vec![Vec::new(); n],
            swept: Vec::new(),
            last_visit: vec![None; n],
            last_action: vec![None; n],
            horizon: 0,
        }
    }

    /// Height of column `c` at time `t` (after the actions of steps `< t`).
    fn height(&self, c: usize, t: u32) -> u8 {
        let mut h = self.initial[c];
        for &(step, after) in &self.changes[c] {
            if step < t {
                h = after;
            } else {
                break;
            }
        }
        h
    }

    fn is_swept(&self, step: u32, c: usize) -> bool {
        self.swept
            .get(step as usize)
            .is_some_and(|w| w[c >> 6] >> (c & 63) & 1 == 1)
    }

    fn sweep(&mut self, step: u32, c: usize) {
        let step = step as usize;
        if self.swept.len() <= step {
            self.swept.resize(step + 1, vec![0; self.words]);
        }
        self.swept[step][c >> 6] |= 1 << (c & 63);
    }
}

/// Where a robot is in a task's search.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
enum Place {
    Depot,
    Column(u16),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
struct State {
    place: Place,
    /// How many of the tour's block actions are done.
    phase: u8,
    t: u32,
}

/// What one task needs: the column, the block's level, delivery or pick-up, and the earliest
/// step its block action may take (after its planned predecessors).
#[derive(Clone, Copy, Debug)]
struct Task {
    column: usize,
    level: u8,
    deliver: bool,
    earliest: u32,
}

/// One robot's committed path for one tour: the states at consecutive times from the depot
/// (one step before it enters) back to the depot, its cost, and the step of each block action.
struct TourPath {
    states: Vec<State>,
    cost: u32,
    action_steps: Vec<u32>,
}

/// Most states one tour search may close (memory bound: a few tens of bytes each).
const MAX_TOUR_STATES: usize = 4_000_000;

/// Why one tour search found nothing.
enum TourFailure {
    NoPath,
    StateLimit,
    TimeLimit,
}

/// Most tasks in one tour, and how many later tasks are tried as the next one.
const MAX_TOUR: usize = 4;
const TOUR_WINDOW: usize = 8;

/// Plans every task of `graph` (a `macc2020` action graph over cubes) and returns the
/// multi-robot plan (not yet validated: the caller validates). `robots = None` gives every tour
/// its own robot; `Some(n)` hands each tour to the robot that is back at the depot first.
pub fn schedule(
    cols: &Columns,
    graph: &ActionGraph,
    robots: Option<usize>,
    deadline: Instant,
) -> Result<Plan, ScheduleError> {
    let start_blocks: Vec<_> = graph.start_world().blocks().copied().collect();
    let mut timeline = Timeline::new(cols, crate::sequence::goal_heights(cols, &start_blocks));
    let actions = graph.actions();
    let n = actions.len();
    let mut tasks = Vec::with_capacity(n);
    for (i, action) in actions.iter().enumerate() {
        let block = action.block();
        let (x, y, z) = (block.centre.x, block.centre.y, block.centre.z);
        let dims = cols.dims();
        if block.length != BlockLength::ONE
            || !(0..dims.x()).contains(&x)
            || !(0..dims.y()).contains(&y)
            || !(0..dims.z()).contains(&z)
        {
            return Err(ScheduleError::BadTask {
                task: i,
                action: *action,
            });
        }
        tasks.push(Task {
            column: cols.index(x, y),
            level: z as u8,
            deliver: matches!(action, BlockAction::Add(_)),
            earliest: 0,
        });
    }
    // A task's separate trip cost in the profile's convention (the trip's actions, less the
    // free enter): what chaining it into a tour must beat.
    let alone: Vec<u32> = graph
        .trips()
        .iter()
        .map(|t| t.cost().saturating_sub(1) as u32)
        .collect();
    let mut action_steps: Vec<Option<u32>> = vec![None; n];
    let fleet = robots.map(|n| n.max(1));
    let mut robot_actions: Vec<Vec<Action>> = Vec::new();
    // Time each robot is back at the depot.
    let mut free_at: Vec<u32> = Vec::new();
    let mut planned = 0;
    for i in 0..n {
        if action_steps[i].is_some() {
            continue;
        }
        if Instant::now() >= deadline {
            return Err(ScheduleError::TimeLimit { planned, tasks: n });
        }
        let robot = match fleet {
            Some(limit) if robot_actions.len() >= limit => (0..free_at.len())
                .min_by_key(|&r| (free_at[r], r))
                .expect("a robot"),
            _ => {
                robot_actions.push(Vec::new());
                free_at.push(0);
                robot_actions.len() - 1
            }
        };
        let start = free_at[robot];
        let earliest = |j: usize, steps: &[Option<u32>]| -> u32 {
            graph
                .predecessors(j)
                .iter()
                .filter_map(|&p| steps[p].map(|s| s + 1))
                .max()
                .unwrap_or(0)
        };
        let mut tour = vec![i];
        let mut task_list = vec![Task {
            earliest: earliest(i, &action_steps),
            ..tasks[i]
        }];
        let mut best = plan_tour(&timeline, &task_list, start, deadline).map_err(|f| match f {
            TourFailure::NoPath => ScheduleError::NoPath {
                task: i,
                action: actions[i],
                horizon: search_horizon(&timeline, &task_list, start),
            },
            TourFailure::StateLimit => ScheduleError::StateLimit {
                task: i,
                action: actions[i],
                limit: MAX_TOUR_STATES,
            },
            TourFailure::TimeLimit => ScheduleError::TimeLimit { planned, tasks: n },
        })?;
        // Greedy chaining: add the later task that saves most, while one saves anything.
        while tour.len() < MAX_TOUR {
            let last = *tour.last().expect("a task");
            let mut choice: Option<(i64, usize, TourPath)> = None;
            let candidates = (last + 1..n)
                .filter(|&j| action_steps[j].is_none())
                .filter(|&j| tasks[j].deliver != tasks[last].deliver)
                .filter(|&j| tour.iter().all(|&k| tasks[k].column != tasks[j].column))
                .filter(|&j| {
                    graph
                        .predecessors(j)
                        .iter()
                        .all(|p| action_steps[*p].is_some() || tour.contains(p))
                })
                .take(TOUR_WINDOW)
                .collect::<Vec<_>>();
            for j in candidates {
                let mut list = task_list.clone();
                list.push(Task {
                    earliest: earliest(j, &action_steps),
                    ..tasks[j]
                });
                if let Ok(path) = plan_tour(&timeline, &list, start, deadline) {
                    let saving = i64::from(best.cost) + i64::from(alone[j]) - i64::from(path.cost);
                    if saving > 0 && choice.as_ref().is_none_or(|c| saving > c.0) {
                        choice = Some((saving, j, path));
                    }
                }
            }
            let Some((_, j, path)) = choice else {
                break;
            };
            tour.push(j);
            task_list.push(Task {
                earliest: earliest(j, &action_steps),
                ..tasks[j]
            });
            best = path;
        }
        commit(&mut timeline, &task_list, &best);
        for (k, &j) in tour.iter().enumerate() {
            action_steps[j] = Some(best.action_steps[k]);
        }
        planned += tour.len();
        emit(&timeline, &mut robot_actions[robot], &best, &task_list);
        free_at[robot] = best.states.last().expect("a path").t;
    }
    Ok(Plan::new(robot_actions))
}

fn search_horizon(timeline: &Timeline, tour: &[Task], start: u32) -> u32 {
    let earliest = tour.iter().map(|t| t.earliest).max().unwrap_or(0);
    timeline.horizon.max(earliest).max(start)
        + 4 * timeline.cols.len() as u32 * tour.len() as u32
        + 16
}

/// A cheapest path for one tour (cost in the `macc2020` convention; ties: earlier states
/// first), starting at the depot at time `start`.
fn plan_tour(
    timeline: &Timeline,
    tour: &[Task],
    start: u32,
    deadline: Instant,
) -> Result<TourPath, TourFailure> {
    let cols = timeline.cols;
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
    let start_state = State {
        place: Place::Depot,
        phase: 0,
        t: start,
    };
    let mut parent: HashMap<State, State> = HashMap::new();
    let mut best_g: HashMap<State, u32> = HashMap::new();
    let mut closed: HashSet<State> = HashSet::new();
    // (f, earlier first, state order, g)
    type Entry = (Reverse<u32>, Reverse<u32>, Reverse<State>, u32);
    let mut open: BinaryHeap<Entry> = BinaryHeap::new();
    best_g.insert(start_state, 0);
    open.push((
        Reverse(estimate(&start_state, 0)),
        Reverse(start),
        Reverse(start_state),
        0,
    ));
    let mut goal = None;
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
        if s.place == Place::Depot && s.phase == len {
            goal = Some((s, g));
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
                        if tour[..usize::from(s.phase)].iter().any(|k| k.column == m) {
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
            let g2 = g + cost;
            if best_g.get(&n).is_some_and(|&old| old <= g2) {
                continue;
            }
            best_g.insert(n, g2);
            parent.insert(n, s);
            let height = match n.place {
                Place::Column(q) => timeline.height(usize::from(q), n.t),
                Place::Depot => 0,
            };
            open.push((
                Reverse(g2 + estimate(&n, height)),
                Reverse(n.t),
                Reverse(n),
                g2,
            ));
        }
    }
    let (goal, cost) = goal.ok_or(TourFailure::NoPath)?;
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
    let states = states[first_enter - 1..].to_vec();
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

fn commit(timeline: &mut Timeline, tour: &[Task], path: &TourPath) {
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
fn emit(timeline: &Timeline, list: &mut Vec<Action>, path: &TourPath, tour: &[Task]) {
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
