//! The makespan-first low level with parked robots: a robot whose block action is done may
//! wait where it stands, its way back to the depot planned later, after the robots of later
//! tasks. Robots then climb a staircase one behind the other and come down in the reverse
//! order, instead of each trip holding the staircase from its entry to its exit.
//!
//! Tasks go in sequence order. For each, while fewer than the allowed number of robots are
//! parked, the robot's way in and its block action are planned to end on a column no committed
//! robot or action touches from then on (the parked robots count as standing there for good),
//! on a copy of the timeline; the copy is kept when, in the world after every committed action,
//! the parked robots can still leave one after another (each in turn has a way to the ring
//! around the others, [`leave_order`]). Otherwise, and when the task's robot finds no such
//! column, every parked robot's return is planned first (in that order, each from its column
//! and time, waiting there as long as it must) and the task gets a whole trip as in
//! `schedule_trips`. After the last task the parked robots return.
//!
//! Completeness is that of the whole-trip planner: whenever a task is planned whole, no robot
//! is parked, so after the committed robots leave the world stands still; a parked robot's
//! return is planned only when the static world after the committed actions gives it a way out
//! around the robots still parked, so it too finds one within the horizon.

use super::ScheduleError;
use super::timeline::Timeline;
use super::tour::{End, Leg, PathGoal, Start, Task, TourPath, commit, emit, plan_tour};
use crate::heights::Columns;
use macc_adg::ActionGraph;
use macc_world::{Action, Plan};
use std::time::Instant;

/// A robot waiting after its block action: its index, its task, its column and since when.
struct Parked {
    robot: usize,
    task: usize,
    column: usize,
    since: u32,
}

/// Plans every task with up to `max_parked` robots parked at once (module docs); `penalty` as
/// in [`super::ScheduleOptions::visit_penalty`].
pub(super) fn schedule_parked(
    mut timeline: Timeline,
    graph: &ActionGraph,
    tasks: &[Task],
    (max_parked, penalty): (usize, u32),
    deadline: Instant,
) -> Result<Plan, ScheduleError> {
    let cols = timeline.cols;
    let actions = graph.actions();
    let n = actions.len();
    let mut pending = vec![0usize; cols.len()];
    for task in tasks {
        pending[task.column] += 1;
    }
    let mut robot_actions: Vec<Vec<Action>> = Vec::new();
    let mut parked: Vec<Parked> = Vec::new();
    for i in 0..n {
        if Instant::now() >= deadline {
            return Err(ScheduleError::TimeLimit {
                planned: i,
                tasks: n,
            });
        }
        let mut avoid: Vec<bool> = pending.iter().map(|&p| p > 0).collect();
        avoid[tasks[i].column] = pending[tasks[i].column] > 1;
        let goal = PathGoal::EarliestReturn {
            avoid: &avoid,
            penalty,
        };
        let task = [tasks[i]];
        let mut done = false;
        if parked.len() < max_parked && timeline.parked[tasks[i].column].is_none() {
            let mut trial = timeline.clone();
            if let Some((first, second)) = park_trip(&mut trial, &task, goal, deadline) {
                let end = *second.states.last().expect("a path");
                let super::tour::Place::Column(column) = end.place else {
                    unreachable!("a parked path ends on a column");
                };
                let column = usize::from(column);
                trial.parked[column] = Some(end.t);
                let mut columns: Vec<usize> = parked.iter().map(|p| p.column).collect();
                columns.push(column);
                if leave_order(cols, &trial.final_heights(), &columns).is_some() {
                    timeline = trial;
                    let robot = robot_actions.len();
                    robot_actions.push(Vec::new());
                    emit(&timeline, &mut robot_actions[robot], &first, &task);
                    emit(&timeline, &mut robot_actions[robot], &second, &task);
                    parked.push(Parked {
                        robot,
                        task: i,
                        column,
                        since: end.t,
                    });
                    done = true;
                }
            }
        }
        if !done {
            release(
                &mut timeline,
                tasks,
                &mut parked,
                &mut robot_actions,
                (&pending, penalty),
                deadline,
            )?;
            let path = plan_tour(&timeline, &task, Leg::whole(0), deadline, goal).map_err(|f| {
                let horizon = super::tour::search_horizon(&timeline, &task, 0);
                f.into_error(i, actions[i], horizon, (i, n))
            })?;
            commit(&mut timeline, &task, &path);
            robot_actions.push(Vec::new());
            let robot = robot_actions.len() - 1;
            emit(&timeline, &mut robot_actions[robot], &path, &task);
        }
        pending[tasks[i].column] -= 1;
    }
    release(
        &mut timeline,
        tasks,
        &mut parked,
        &mut robot_actions,
        (&pending, penalty),
        deadline,
    )?;
    Ok(Plan::new(robot_actions))
}

/// On `trial`: the task's way in and block action at the earliest, then from where the robot
/// stands the earliest way to a column where it can park ([`End::Park`]); both legs committed,
/// or `None` (the trial is then to be dropped).
fn park_trip(
    trial: &mut Timeline,
    task: &[Task; 1],
    goal: PathGoal<'_>,
    deadline: Instant,
) -> Option<(TourPath, TourPath)> {
    let to_action = Leg {
        from: Start::Depot(0),
        to: End::Acted,
    };
    let first = plan_tour(trial, task, to_action, deadline, goal).ok()?;
    commit(trial, task, &first);
    let end = *first.states.last().expect("a path");
    let super::tour::Place::Column(column) = end.place else {
        return None;
    };
    let to_park = Leg {
        from: Start::Parked {
            column: usize::from(column),
            t: end.t,
        },
        to: End::Park,
    };
    let second = plan_tour(trial, task, to_park, deadline, goal).ok()?;
    commit(trial, &[], &second);
    Some((first, second))
}

/// Plans the return of every parked robot, in [`leave_order`] (the latest parked first where
/// the world allows), each from its column and time back to the depot.
fn release(
    timeline: &mut Timeline,
    tasks: &[Task],
    parked: &mut Vec<Parked>,
    robot_actions: &mut [Vec<Action>],
    (pending, penalty): (&[usize], u32),
    deadline: Instant,
) -> Result<(), ScheduleError> {
    let columns: Vec<usize> = parked.iter().map(|p| p.column).collect();
    // Robots are parked only while they can leave in some order, and no block action comes
    // between the last parking and the release, so an order exists; a missing one is reported
    // as the first parked robot's missing path.
    let Some(order) = leave_order(timeline.cols, &timeline.final_heights(), &columns) else {
        let first = &parked[0];
        return Err(ScheduleError::NoPath {
            task: first.task,
            action: block_action(tasks, first.task, timeline),
            horizon: super::tour::search_horizon(timeline, &[tasks[first.task]], first.since),
        });
    };
    let avoid: Vec<bool> = pending.iter().map(|&p| p > 0).collect();
    for k in order {
        let p = &parked[k];
        timeline.parked[p.column] = None;
        let task = [tasks[p.task]];
        let leg = Leg {
            from: Start::Parked {
                column: p.column,
                t: p.since,
            },
            to: End::Depot,
        };
        let goal = PathGoal::EarliestReturn {
            avoid: &avoid,
            penalty,
        };
        let path: TourPath = plan_tour(timeline, &task, leg, deadline, goal).map_err(|f| {
            let horizon = super::tour::search_horizon(timeline, &task, p.since);
            let action = block_action(tasks, p.task, timeline);
            f.into_error(p.task, action, horizon, (p.task, tasks.len()))
        })?;
        commit(timeline, &[], &path);
        emit(timeline, &mut robot_actions[p.robot], &path, &task);
    }
    parked.clear();
    Ok(())
}

/// The block action of task `i`, for an error message.
fn block_action(tasks: &[Task], i: usize, timeline: &Timeline) -> macc_world::BlockAction {
    let t = tasks[i];
    let cube = timeline.cols.cube(t.column, t.level);
    if t.deliver {
        macc_world::BlockAction::Add(cube)
    } else {
        macc_world::BlockAction::Remove(cube)
    }
}

/// An order in which robots standing on `columns` (indices into it) can leave the world of
/// `heights` one after another, each around the ones still there, the latest first where
/// several can; `None` when some robot is shut in.
pub(super) fn leave_order(cols: &Columns, heights: &[u8], columns: &[usize]) -> Option<Vec<usize>> {
    let mut left = vec![false; columns.len()];
    let mut order = Vec::with_capacity(columns.len());
    while order.len() < columns.len() {
        let mut blocked = vec![false; cols.len()];
        for (k, &c) in columns.iter().enumerate() {
            blocked[c] = !left[k];
        }
        let next = (0..columns.len()).rev().find(|&k| {
            if left[k] {
                return false;
            }
            blocked[columns[k]] = false;
            let out = has_way_out(cols, heights, columns[k], &blocked);
            blocked[columns[k]] = true;
            out
        })?;
        left[next] = true;
        order.push(next);
    }
    Some(order)
}

/// Whether a robot standing on column `from` can walk to a ring column at the floor and leave,
/// keeping off `blocked` columns (moves between neighbours at most one level apart).
fn has_way_out(cols: &Columns, heights: &[u8], from: usize, blocked: &[bool]) -> bool {
    let top = cols.dims().z() as u8;
    let mut seen = vec![false; cols.len()];
    let mut stack = vec![from];
    seen[from] = true;
    while let Some(c) = stack.pop() {
        if cols.is_ring(c) && heights[c] == 0 {
            return true;
        }
        for &m in cols.neighbours(c) {
            if !seen[m] && !blocked[m] && heights[m].abs_diff(heights[c]) <= 1 && heights[m] < top {
                seen[m] = true;
                stack.push(m);
            }
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;
    use macc_world::Dims;

    #[test]
    fn robots_in_a_dead_end_leave_nearest_first() {
        // A 5x5 world: the corridor (1,2) -> (2,2) -> (3,2) between walls of height 2.
        let cols = Columns::new(Dims::new(5, 5, 4).unwrap());
        let mut heights = vec![0u8; cols.len()];
        for x in 1..4 {
            for y in [1, 3] {
                heights[cols.index(x, y)] = 2;
            }
        }
        heights[cols.index(3, 2)] = 2;
        heights[cols.index(1, 2)] = 0;
        let deep = cols.index(2, 2);
        let near = cols.index(1, 2);
        // The deep robot cannot pass the near one; the near one leaves first.
        assert_eq!(
            leave_order(&cols, &heights, &[deep, near]),
            Some(vec![1, 0])
        );
        assert_eq!(
            leave_order(&cols, &heights, &[near, deep]),
            Some(vec![0, 1])
        );
        // A robot on top of a two-high wall is shut in.
        let wall = cols.index(3, 2);
        assert_eq!(leave_order(&cols, &heights, &[wall]), None);
    }
}
