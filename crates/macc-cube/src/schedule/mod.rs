//! The low level under `macc2020`: prioritized space-time planning over a world timeline.
//!
//! Tasks (the sequence's cube actions) are planned one at a time. Under the sum-of-costs
//! objective they go in sequence order, which is a topological order of the action dependency
//! graph, and each task's robot gets a cheapest path (depot → parking column → the block action
//! → ring → depot); under the makespan objective each task's robot gets the path that returns
//! earliest (steps on columns that tasks not yet planned change count extra, since those tasks
//! must come after every visit), in sequence order or, with a lookahead, the task whose action
//! comes first among the next few that keep the rest doable. Every path is planned against
//! everything committed before it:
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
//! - under the sum-of-costs objective, the dependency graph: an action comes after its
//!   predecessors' actions (the timeline alone already keeps every plan valid).
//!
//! After the last committed robot leaves, the world stands still and equals the world after the
//! earlier tasks in an order one robot can do (a topological order of the graph; under the
//! makespan objective an order checked task by task), where the task's single-robot trip is
//! executable; so every task gets a path within a bounded horizon (complete, terminating).
//!
//! **Chained pick-ups** (makespan first, [`ScheduleOptions::chained_pickups`]): the robot of a
//! delivery may pick up a later cube on the same trip — one of the first few pick-ups whose
//! predecessors are all planned (or the delivery), that one robot could do right after the
//! delivery with the rest still doable in sequence order — when that trip returns no later than
//! the delivery's own trip and the pick-up's trip planned after it would. A robot on top of a
//! staircase then takes the staircase's top cube down with it, instead of a new robot climbing
//! up for it once it has left.
//!
//! **Tours.** A robot that has just delivered a cube is empty-handed and may go straight on to a
//! pick-up; one that has just picked up a scaffold cube may carry it straight to a delivery
//! (cubes are all alike). So a task may be chained with later tasks of alternating kind into one
//! tour (enter, act, act, …, exit) when that costs less than the tasks' separate trips. A later
//! task joins a tour only when all its predecessors are planned or in the tour, so the planning
//! order stays a topological order of the graph.

mod parked;
mod timeline;
mod tour;

use crate::Objective;
use crate::heights::Columns;
use macc_adg::ActionGraph;
use macc_world::{Action, BlockAction, BlockLength, Plan};
use std::time::Instant;
use timeline::Timeline;
use tour::{
    Leg, MAX_TOUR, MAX_TOUR_STATES, PathGoal, TOUR_WINDOW, Task, TourFailure, TourPath, commit,
    emit, plan_tour, search_horizon,
};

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

/// How [`schedule`] plans.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ScheduleOptions {
    /// `None` gives every tour its own robot; `Some(n)` hands each tour to the robot that is
    /// back at the depot first.
    pub robots: Option<usize>,
    /// Sum of costs first: tasks in sequence order, chained into tours where that saves cost,
    /// each tour's cheapest path. Makespan first: tasks one at a time, each on its own trip by
    /// the path that returns earliest (ties: the cheapest), chosen among the next
    /// `lookahead` ones.
    pub objective: Objective,
    /// Under the makespan objective: how many of the remaining tasks, in sequence order, each
    /// choice weighs (1: sequence order; see [`schedule`]'s module docs).
    pub lookahead: usize,
    /// Under the makespan objective: how many steps of a robot's return time a step onto a
    /// column that a task not yet planned changes counts in its path search, on top of the step
    /// itself (0: the plain earliest return; more keeps robots off the columns still to change,
    /// at the price of detours). [`VISIT_PENALTY`] by default.
    pub visit_penalty: u32,
    /// Under the makespan objective with a fleet of one robot per task: how many robots may
    /// wait in the world after their block action at once, their returns planned after later
    /// tasks (the module `parked`); 0 plans every trip whole.
    pub parked_robots: usize,
    /// Under the makespan objective without parked robots: how many later pick-ups are tried
    /// as the second block action of a delivering robot's trip (kept when that trip returns no
    /// later than the two trips would); 0: one block action per trip.
    pub chained_pickups: usize,
}

/// The default [`ScheduleOptions::visit_penalty`].
pub const VISIT_PENALTY: u32 = 2;

/// Plans every task of `graph` (a `macc2020` action graph over cubes) and returns the
/// multi-robot plan (not yet validated: the caller validates).
pub fn schedule(
    cols: &Columns,
    graph: &ActionGraph,
    options: &ScheduleOptions,
    deadline: Instant,
) -> Result<Plan, ScheduleError> {
    let start_blocks: Vec<_> = graph.start_world().blocks().copied().collect();
    let timeline = Timeline::new(cols, crate::sequence::goal_heights(cols, &start_blocks));
    let tasks = tasks_of(cols, graph)?;
    let fleet = options.robots.map(|n| n.max(1));
    match options.objective {
        Objective::SumOfCosts => schedule_tours(timeline, graph, &tasks, fleet, deadline),
        Objective::MakespanThenSumOfCosts if fleet.is_none() && options.parked_robots > 0 => {
            parked::schedule_parked(
                timeline,
                graph,
                &tasks,
                (options.parked_robots, options.visit_penalty),
                deadline,
            )
        }
        Objective::MakespanThenSumOfCosts => schedule_trips(
            timeline,
            graph,
            &tasks,
            (
                fleet,
                options.lookahead,
                options.visit_penalty,
                options.chained_pickups,
            ),
            deadline,
        ),
    }
}

/// The task of every action of `graph`, or the first action that is not a cube in the world.
fn tasks_of(cols: &Columns, graph: &ActionGraph) -> Result<Vec<Task>, ScheduleError> {
    let actions = graph.actions();
    let mut tasks = Vec::with_capacity(actions.len());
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
    Ok(tasks)
}

/// The step after which task `j`'s action may come: after each planned predecessor's action.
fn earliest(graph: &ActionGraph, j: usize, steps: &[Option<u32>]) -> u32 {
    graph
        .predecessors(j)
        .iter()
        .filter_map(|&p| steps[p].map(|s| s + 1))
        .max()
        .unwrap_or(0)
}

/// The robot for the next tour: a new one while the fleet allows, else the one back first.
fn next_robot(
    fleet: Option<usize>,
    robot_actions: &mut Vec<Vec<Action>>,
    free_at: &mut Vec<u32>,
) -> usize {
    match fleet {
        Some(limit) if robot_actions.len() >= limit => (0..free_at.len())
            .min_by_key(|&r| (free_at[r], r))
            .expect("a robot"),
        _ => {
            robot_actions.push(Vec::new());
            free_at.push(0);
            robot_actions.len() - 1
        }
    }
}

/// The sum-of-costs low level: tasks in sequence order, chained into tours.
fn schedule_tours(
    mut timeline: Timeline,
    graph: &ActionGraph,
    tasks: &[Task],
    fleet: Option<usize>,
    deadline: Instant,
) -> Result<Plan, ScheduleError> {
    let actions = graph.actions();
    let n = actions.len();
    // A task's separate trip cost in the profile's convention (the trip's actions, less the
    // free enter): what chaining it into a tour must beat.
    let alone: Vec<u32> = graph
        .trips()
        .iter()
        .map(|t| t.cost().saturating_sub(1) as u32)
        .collect();
    let mut action_steps: Vec<Option<u32>> = vec![None; n];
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
        let robot = next_robot(fleet, &mut robot_actions, &mut free_at);
        let start = free_at[robot];
        let earliest = |j: usize, steps: &[Option<u32>]| earliest(graph, j, steps);
        let mut tour = vec![i];
        let mut task_list = vec![Task {
            earliest: earliest(i, &action_steps),
            ..tasks[i]
        }];
        let mut best = plan_tour(
            &timeline,
            &task_list,
            Leg::whole(start),
            deadline,
            PathGoal::Cheapest,
        )
        .map_err(|f| {
            let horizon = search_horizon(&timeline, &task_list, start);
            f.into_error(i, actions[i], horizon, (planned, n))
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
                if let Ok(path) = plan_tour(
                    &timeline,
                    &list,
                    Leg::whole(start),
                    deadline,
                    PathGoal::Cheapest,
                ) {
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

/// The makespan-first low level: greedy list scheduling of single trips. At each choice, of the
/// first `lookahead` remaining tasks (in sequence order) those that one robot could do next in
/// the world the committed tasks leave — with the rest still doable in sequence order after
/// it, so that the schedule never runs into a dead end — get their path that returns earliest
/// (steps on columns that other remaining tasks change count `penalty` steps extra, since those
/// tasks must come after every visit), and the one whose action comes first is committed (ties: the
/// earlier return, then the sequence order). Each choice's world is one a single robot reaches
/// in some order, so the completeness argument of the module docs holds for every task.
fn schedule_trips(
    mut timeline: Timeline,
    graph: &ActionGraph,
    tasks: &[Task],
    (fleet, lookahead, penalty, chain): (Option<usize>, usize, u32, usize),
    deadline: Instant,
) -> Result<Plan, ScheduleError> {
    let cols = timeline.cols;
    let actions = graph.actions();
    let n = actions.len();
    let mut heights = timeline.initial.clone();
    let mut done = vec![false; n];
    let mut pending = vec![0usize; cols.len()];
    for task in tasks {
        pending[task.column] += 1;
    }
    let mut robot_actions: Vec<Vec<Action>> = Vec::new();
    let mut free_at: Vec<u32> = Vec::new();
    let mut planned = 0;
    while planned < n {
        if Instant::now() >= deadline {
            return Err(ScheduleError::TimeLimit { planned, tasks: n });
        }
        let robot = next_robot(fleet, &mut robot_actions, &mut free_at);
        let start = free_at[robot];
        let remaining: Vec<usize> = (0..n).filter(|&i| !done[i]).collect();
        let mut best: Option<((u32, u32, usize), TourPath)> = None;
        let mut first_error = None;
        for (rank, &i) in remaining.iter().take(lookahead.max(1)).enumerate() {
            // The first remaining task always keeps the rest doable (it is the sequence's next).
            if rank > 0 && !keeps_order(cols, &heights, tasks, &remaining, i) {
                continue;
            }
            let mut avoid: Vec<bool> = pending.iter().map(|&p| p > 0).collect();
            avoid[tasks[i].column] = pending[tasks[i].column] > 1;
            let task = [tasks[i]];
            match plan_tour(
                &timeline,
                &task,
                Leg::whole(start),
                deadline,
                PathGoal::EarliestReturn {
                    avoid: &avoid,
                    penalty,
                },
            ) {
                Ok(path) => {
                    let back = path.states.last().expect("a path").t;
                    let key = (path.action_steps[0], back, i);
                    if best.as_ref().is_none_or(|(k, _)| key < *k) {
                        best = Some((key, path));
                    }
                }
                Err(f) => {
                    if first_error.is_none() {
                        let horizon = search_horizon(&timeline, &task, start);
                        first_error = Some(f.into_error(i, actions[i], horizon, (planned, n)));
                    }
                }
            }
        }
        let Some(((_, _, i), path)) = best else {
            return Err(first_error.unwrap_or(ScheduleError::TimeLimit { planned, tasks: n }));
        };
        let chained = if chain > 0 && tasks[i].deliver {
            let world = Chaining {
                graph,
                tasks,
                done: &done,
                heights: &heights,
                pending: &pending,
            };
            chain_pickup(
                &timeline,
                &world,
                (i, &path),
                (start, chain, penalty),
                deadline,
            )
        } else {
            None
        };
        let (tour, path): (Vec<usize>, TourPath) = match chained {
            Some((j, tour_path)) => (vec![i, j], tour_path),
            None => (vec![i], path),
        };
        let list: Vec<Task> = tour.iter().map(|&k| tasks[k]).collect();
        commit(&mut timeline, &list, &path);
        emit(&timeline, &mut robot_actions[robot], &path, &list);
        free_at[robot] = path.states.last().expect("a path").t;
        for &k in &tour {
            done[k] = true;
            pending[tasks[k].column] -= 1;
            apply(&mut heights, &tasks[k]);
        }
        planned += tour.len();
    }
    Ok(Plan::new(robot_actions))
}

/// What [`chain_pickup`] reads of the makespan-first schedule's state.
struct Chaining<'a> {
    graph: &'a ActionGraph,
    tasks: &'a [Task],
    done: &'a [bool],
    /// The heights after the committed tasks.
    heights: &'a [u8],
    /// Per column, the tasks not yet committed that change it.
    pending: &'a [usize],
}

/// A later pick-up `j` that the robot of delivery `i` (whose own trip is `alone`) does on the
/// same trip, when that trip returns no later than the two trips would (`i`'s, then `j`'s
/// planned after it): the first `tries` pick-ups (in sequence order) whose predecessors are all
/// committed or `i`, on another column, that one robot could do right after `i` with the rest
/// still doable in sequence order; the earliest such trip (ties: the cheapest, then the
/// sequence order), or `None`.
fn chain_pickup(
    timeline: &Timeline,
    world: &Chaining<'_>,
    (i, alone): (usize, &TourPath),
    (start, tries, penalty): (u32, usize, u32),
    deadline: Instant,
) -> Option<(usize, TourPath)> {
    let tasks = world.tasks;
    let cols = timeline.cols;
    let n = tasks.len();
    let mut after_i = world.heights.to_vec();
    apply(&mut after_i, &tasks[i]);
    let remaining: Vec<usize> = (0..n).filter(|&k| !world.done[k] && k != i).collect();
    let candidates: Vec<usize> = remaining
        .iter()
        .copied()
        .filter(|&j| !tasks[j].deliver && tasks[j].column != tasks[i].column)
        .filter(|&j| {
            world
                .graph
                .predecessors(j)
                .iter()
                .all(|&p| world.done[p] || p == i)
        })
        .filter(|&j| keeps_order(cols, &after_i, tasks, &remaining, j))
        .take(tries)
        .collect();
    let back = |p: &TourPath| p.states.last().expect("a path").t;
    let mut best: Option<((u32, u32, usize), TourPath)> = None;
    for j in candidates {
        let mut avoid: Vec<bool> = world.pending.iter().map(|&p| p > 0).collect();
        avoid[tasks[i].column] = world.pending[tasks[i].column] > 1;
        avoid[tasks[j].column] = world.pending[tasks[j].column] > 1;
        let goal = PathGoal::EarliestReturn {
            avoid: &avoid,
            penalty,
        };
        let Ok(tour) = plan_tour(
            timeline,
            &[tasks[i], tasks[j]],
            Leg::whole(start),
            deadline,
            goal,
        ) else {
            continue;
        };
        // The two trips: `i`'s committed on a copy, then `j`'s.
        let mut trial = timeline.clone();
        commit(&mut trial, &[tasks[i]], alone);
        let separate = match plan_tour(&trial, &[tasks[j]], Leg::whole(start), deadline, goal) {
            Ok(p) => back(alone).max(back(&p)),
            Err(_) => u32::MAX,
        };
        let key = (back(&tour), tour.cost, j);
        if back(&tour) <= separate && best.as_ref().is_none_or(|(k, _)| key < *k) {
            best = Some((key, tour));
        }
    }
    best.map(|((_, _, j), tour)| (j, tour))
}

/// Whether task `i` fits the world of `heights` now (its block's level and one robot's trip,
/// [`Columns::is_executable`]) and every other task of `remaining` still does after it, in
/// their order.
fn keeps_order(
    cols: &Columns,
    heights: &[u8],
    tasks: &[Task],
    remaining: &[usize],
    i: usize,
) -> bool {
    let fits = |h: &[u8], t: &Task| {
        let level_ok = if t.deliver {
            h[t.column] == t.level
        } else {
            h[t.column] == t.level + 1
        };
        level_ok && cols.is_executable(h, t.column, t.deliver)
    };
    let mut h = heights.to_vec();
    if !fits(&h, &tasks[i]) {
        return false;
    }
    apply(&mut h, &tasks[i]);
    for &j in remaining {
        if j == i {
            continue;
        }
        if !fits(&h, &tasks[j]) {
            return false;
        }
        apply(&mut h, &tasks[j]);
    }
    true
}

/// The heights after task `t`'s block action.
fn apply(heights: &mut [u8], t: &Task) {
    heights[t.column] = if t.deliver { t.level + 1 } else { t.level };
}

impl TourFailure {
    /// The schedule's error for task `task` whose tour search failed; `progress` is
    /// `(tasks planned, all tasks)`.
    fn into_error(
        self,
        task: usize,
        action: BlockAction,
        horizon: u32,
        (planned, tasks): (usize, usize),
    ) -> ScheduleError {
        match self {
            TourFailure::NoPath => ScheduleError::NoPath {
                task,
                action,
                horizon,
            },
            TourFailure::StateLimit => ScheduleError::StateLimit {
                task,
                action,
                limit: MAX_TOUR_STATES,
            },
            TourFailure::TimeLimit => ScheduleError::TimeLimit { planned, tasks },
        }
    }
}
