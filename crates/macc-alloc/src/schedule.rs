//! Greedy list scheduling of a task DAG on `N` agents (Algorithm 2 of the hierarchical MACC
//! planner, with dependency-aware readiness).

use std::cmp::Reverse;
use std::collections::{BTreeSet, BinaryHeap};

use crate::cost::CostMatrix;

/// What the duration callback of [`greedy_schedule`] is asked about: the estimated time for
/// `agent` to perform `task` if it starts at `start`, right after finishing `previous_task`
/// (`None` if it is the agent's first task). Use `previous_task` to model location-dependent
/// travel, as the paper's `PathLength(start, goal)` does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub struct DurationQuery {
    /// The task to perform.
    pub task: usize,
    /// The candidate agent (currently free).
    pub agent: usize,
    /// The last task this agent performed, if any.
    pub previous_task: Option<usize>,
    /// The time at which the task would start.
    pub start: u64,
}

/// One task's slot in a [`Schedule`]: it runs on `agent` during `[start, finish)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ScheduledTask {
    /// The agent performing the task.
    pub agent: usize,
    /// Start time (all predecessors have finished by then).
    pub start: u64,
    /// Finish time: `start + duration`.
    pub finish: u64,
}

/// Result of [`greedy_schedule`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Schedule {
    tasks: Vec<ScheduledTask>,
    order: Vec<usize>,
    makespan: u64,
}

impl Schedule {
    /// Slot of every task (index = task).
    #[must_use]
    pub fn tasks(&self) -> &[ScheduledTask] {
        &self.tasks
    }

    /// Slot of `task`. Panics if out of range.
    #[must_use]
    pub fn task(&self, task: usize) -> ScheduledTask {
        self.tasks[task]
    }

    /// The topological order used as the priority list (earlier = higher priority).
    #[must_use]
    pub fn priority_order(&self) -> &[usize] {
        &self.order
    }

    /// Latest finish time (0 for no tasks).
    #[must_use]
    pub fn makespan(&self) -> u64 {
        self.makespan
    }

    /// The tasks of each agent in execution order (index = agent).
    #[must_use]
    pub fn tasks_per_agent(&self, n_agents: usize) -> Vec<Vec<usize>> {
        let mut per_agent = vec![Vec::new(); n_agents];
        let mut by_start: Vec<usize> = (0..self.tasks.len()).collect();
        by_start.sort_by_key(|&t| (self.tasks[t].start, self.tasks[t].finish, t));
        for t in by_start {
            per_agent[self.tasks[t].agent].push(t);
        }
        per_agent
    }
}

/// Why [`greedy_schedule`] failed.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ScheduleError {
    /// There are tasks but no agents.
    #[error("{tasks} tasks but no agents")]
    NoAgents {
        /// Number of tasks.
        tasks: usize,
    },
    /// A predecessor index is not a task.
    #[error("task {task} has predecessor {predecessor}, which is out of range")]
    PredecessorOutOfRange {
        /// The task whose list is wrong.
        task: usize,
        /// The out-of-range predecessor.
        predecessor: usize,
    },
    /// The dependencies contain a cycle through `task`.
    #[error("the dependency graph has a cycle through task {task}")]
    Cycle {
        /// A task on a cycle.
        task: usize,
    },
    /// The task is ready, every agent is free, and the duration callback says no agent can do it.
    #[error("no agent can perform task {task}")]
    Unschedulable {
        /// The first such task in priority order.
        task: usize,
    },
    /// A finish time overflowed `u64`.
    #[error("finish time of task {task} overflows u64")]
    TimeOverflow {
        /// The task whose finish time overflowed.
        task: usize,
    },
    /// [`greedy_schedule_matrix`]: the matrix has a different number of tasks than the DAG.
    #[error("duration matrix has {matrix_tasks} rows but the DAG has {tasks} tasks")]
    ShapeMismatch {
        /// Tasks in the DAG.
        tasks: usize,
        /// Rows of the matrix.
        matrix_tasks: usize,
    },
}

/// Kahn's algorithm, always taking the smallest-index available task: the lexicographically
/// smallest topological order. Returns the successor lists too.
fn topological_order<P: AsRef<[usize]>>(
    predecessors: &[P],
) -> Result<(Vec<usize>, Vec<Vec<usize>>), ScheduleError> {
    let n = predecessors.len();
    let mut successors = vec![Vec::new(); n];
    let mut indegree = vec![0usize; n];
    for (task, preds) in predecessors.iter().enumerate() {
        for &p in preds.as_ref() {
            if p >= n {
                return Err(ScheduleError::PredecessorOutOfRange {
                    task,
                    predecessor: p,
                });
            }
            successors[p].push(task);
            indegree[task] += 1;
        }
    }
    let mut heap: BinaryHeap<Reverse<usize>> =
        (0..n).filter(|&t| indegree[t] == 0).map(Reverse).collect();
    let mut remaining = indegree;
    let mut order = Vec::with_capacity(n);
    while let Some(Reverse(t)) = heap.pop() {
        order.push(t);
        for &s in &successors[t] {
            remaining[s] -= 1;
            if remaining[s] == 0 {
                heap.push(Reverse(s));
            }
        }
    }
    if order.len() < n {
        // Every unsorted task has an unsorted predecessor; walking predecessors from any unsorted
        // task must revisit a task, which lies on a cycle.
        let mut seen = vec![false; n];
        let mut t = (0..n)
            .find(|&t| remaining[t] > 0)
            .expect("an unsorted task exists");
        while !seen[t] {
            seen[t] = true;
            t = *predecessors[t]
                .as_ref()
                .iter()
                .find(|&&p| remaining[p] > 0)
                .expect("an unsorted task has an unsorted predecessor");
        }
        return Err(ScheduleError::Cycle { task: t });
    }
    Ok((order, successors))
}

/// Greedy list scheduler for `predecessors.len()` tasks with temporal dependencies on `n_agents`
/// agents. `predecessors[t]` lists the tasks that must finish before `t` may start.
/// `duration(query)` estimates how long `query.agent` needs for `query.task`, or returns `None`
/// if that agent cannot do it (in its current state).
///
/// Event-driven simulation starting at time 0 with all agents free. At each event time (0 and
/// every finish time), finished tasks release their agents and successors; then the **ready**
/// tasks (all predecessors finished), in priority order (position in the lexicographically
/// smallest topological order), are each given the free agent with the smallest estimated
/// duration (ties: lowest agent index), until no free agent can take any ready task. Zero
/// durations are allowed (the agent is free again at the same instant).
///
/// # Errors
/// See [`ScheduleError`].
pub fn greedy_schedule<P, F>(
    n_agents: usize,
    predecessors: &[P],
    mut duration: F,
) -> Result<Schedule, ScheduleError>
where
    P: AsRef<[usize]>,
    F: FnMut(DurationQuery) -> Option<u64>,
{
    let n = predecessors.len();
    let (order, successors) = topological_order(predecessors)?;
    if n == 0 {
        return Ok(Schedule {
            tasks: Vec::new(),
            order,
            makespan: 0,
        });
    }
    if n_agents == 0 {
        return Err(ScheduleError::NoAgents { tasks: n });
    }
    let mut position = vec![0usize; n];
    for (i, &t) in order.iter().enumerate() {
        position[t] = i;
    }
    let mut waiting_on: Vec<usize> = predecessors.iter().map(|p| p.as_ref().len()).collect();
    // Ready tasks keyed by priority position.
    let mut ready: BTreeSet<usize> = (0..n)
        .filter(|&t| waiting_on[t] == 0)
        .map(|t| position[t])
        .collect();
    let mut free = vec![true; n_agents];
    let mut n_free = n_agents;
    let mut previous: Vec<Option<usize>> = vec![None; n_agents];
    // Running tasks as (finish, agent, task), earliest first.
    let mut running: BinaryHeap<Reverse<(u64, usize, usize)>> = BinaryHeap::new();
    let mut slots: Vec<Option<ScheduledTask>> = vec![None; n];
    let mut assigned = 0;
    let mut started: Vec<usize> = Vec::new();
    let mut now = 0u64;
    loop {
        while let Some(&Reverse((finish, agent, task))) = running.peek() {
            if finish > now {
                break;
            }
            running.pop();
            free[agent] = true;
            n_free += 1;
            for &s in &successors[task] {
                waiting_on[s] -= 1;
                if waiting_on[s] == 0 {
                    ready.insert(position[s]);
                }
            }
        }
        started.clear();
        for &pos in &ready {
            if n_free == 0 {
                break;
            }
            let task = order[pos];
            let best = (0..n_agents)
                .filter(|&a| free[a])
                .filter_map(|agent| {
                    duration(DurationQuery {
                        task,
                        agent,
                        previous_task: previous[agent],
                        start: now,
                    })
                    .map(|d| (d, agent))
                })
                .min();
            let Some((d, agent)) = best else { continue };
            let finish = now
                .checked_add(d)
                .ok_or(ScheduleError::TimeOverflow { task })?;
            free[agent] = false;
            n_free -= 1;
            previous[agent] = Some(task);
            slots[task] = Some(ScheduledTask {
                agent,
                start: now,
                finish,
            });
            running.push(Reverse((finish, agent, task)));
            started.push(pos);
            assigned += 1;
        }
        for pos in &started {
            ready.remove(pos);
        }
        if assigned == n {
            break;
        }
        match running.peek() {
            Some(&Reverse((finish, _, _))) => now = now.max(finish),
            None => {
                // Nothing runs, so every agent is free, yet no ready task could be placed.
                let pos = *ready
                    .first()
                    .expect("an acyclic DAG with unassigned tasks has a ready task");
                return Err(ScheduleError::Unschedulable { task: order[pos] });
            }
        }
    }
    let tasks: Vec<ScheduledTask> = slots
        .into_iter()
        .map(|s| s.expect("every task was assigned"))
        .collect();
    let makespan = tasks.iter().map(|s| s.finish).max().unwrap_or(0);
    Ok(Schedule {
        tasks,
        order,
        makespan,
    })
}

/// [`greedy_schedule`] with durations from a tasks × agents matrix (`None` = the agent cannot do
/// the task); the number of agents is `durations.n_agents()`.
///
/// # Errors
/// [`ScheduleError::ShapeMismatch`] if `durations.n_tasks() != predecessors.len()`, otherwise as
/// [`greedy_schedule`].
pub fn greedy_schedule_matrix<P: AsRef<[usize]>>(
    predecessors: &[P],
    durations: &CostMatrix,
) -> Result<Schedule, ScheduleError> {
    if durations.n_tasks() != predecessors.len() {
        return Err(ScheduleError::ShapeMismatch {
            tasks: predecessors.len(),
            matrix_tasks: durations.n_tasks(),
        });
    }
    greedy_schedule(durations.n_agents(), predecessors, |q| {
        durations.get(q.task, q.agent)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn slot(agent: usize, start: u64, finish: u64) -> ScheduledTask {
        ScheduledTask {
            agent,
            start,
            finish,
        }
    }

    #[test]
    fn diamond_on_two_agents() {
        // 0 -> {1, 2} -> 3. Durations (agent 0, agent 1):
        //   0: (2, 3)  1: (4, 1)  2: (2, 5)  3: (1, 1)
        // t=0: only 0 ready; both free; agent 0 is faster (2 < 3) -> [0, 2) on agent 0.
        // t=2: 1 and 2 ready, both agents free. Task 1 first (priority): agent 1 (1 < 4) -> [2, 3).
        //      Task 2: only agent 0 free -> [2, 4).
        // t=3: task 1 done; 3 still waits for 2.  t=4: 3 ready, both free, tie 1 = 1 -> agent 0.
        let d = CostMatrix::from_rows(&[
            vec![Some(2), Some(3)],
            vec![Some(4), Some(1)],
            vec![Some(2), Some(5)],
            vec![Some(1), Some(1)],
        ])
        .unwrap();
        let preds: Vec<Vec<usize>> = vec![vec![], vec![0], vec![0], vec![1, 2]];
        let s = greedy_schedule_matrix(&preds, &d).unwrap();
        assert_eq!(
            s.tasks(),
            &[slot(0, 0, 2), slot(1, 2, 3), slot(0, 2, 4), slot(0, 4, 5)]
        );
        assert_eq!(s.makespan(), 5);
        assert_eq!(s.priority_order(), &[0, 1, 2, 3]);
        assert_eq!(s.tasks_per_agent(2), vec![vec![0, 2, 3], vec![1]]);
    }

    #[test]
    fn priority_is_topological_position_and_impossible_agents_wait() {
        // Task 0 depends on 2; tasks 1 and 2 are independent. Topological order: 1, 2, 0.
        // One agent can do everything (duration 3); agent 1 can only do task 1 (duration 10).
        // t=0: ready {1, 2}. Task 1 -> agent 0 (3 < 10). Task 2 -> agent 1 impossible: waits.
        // t=3: task 2 -> agent 0 [3, 6). t=6: task 0 -> agent 0 [6, 9).
        let preds: Vec<Vec<usize>> = vec![vec![2], vec![], vec![]];
        let s = greedy_schedule(2, &preds, |q| match (q.task, q.agent) {
            (_, 0) => Some(3),
            (1, 1) => Some(10),
            _ => None,
        })
        .unwrap();
        assert_eq!(s.priority_order(), &[1, 2, 0]);
        assert_eq!(s.tasks(), &[slot(0, 6, 9), slot(0, 0, 3), slot(0, 3, 6)]);
    }

    #[test]
    fn location_dependent_durations() {
        // Tasks on a line at positions 0, 10, 1; agents start at 0 and 10. Duration = distance
        // from the agent's current position (start or last task) + 1.
        let task_pos = [0i64, 10, 1];
        let agent_pos = [0i64, 10];
        let preds: Vec<Vec<usize>> = vec![vec![], vec![], vec![0]];
        let s = greedy_schedule(2, &preds, |q| {
            let from = q.previous_task.map_or(agent_pos[q.agent], |p| task_pos[p]);
            Some(from.abs_diff(task_pos[q.task]) + 1)
        })
        .unwrap();
        // t=0: task 0 -> agent 0 (1 vs 11), task 1 -> agent 1 (only free one, 1).
        // t=1: both free; task 2 from agent 0 at pos 0: 2, agent 1 at pos 10: 10 -> agent 0.
        assert_eq!(s.tasks(), &[slot(0, 0, 1), slot(1, 0, 1), slot(0, 1, 3)]);
    }

    #[test]
    fn zero_durations_chain_at_one_instant() {
        let preds: Vec<Vec<usize>> = vec![vec![], vec![0], vec![1]];
        let s = greedy_schedule(1, &preds, |_| Some(0)).unwrap();
        assert_eq!(s.tasks(), &[slot(0, 0, 0); 3]);
        assert_eq!(s.makespan(), 0);
    }

    #[test]
    fn errors() {
        let none: Vec<Vec<usize>> = vec![];
        assert!(
            greedy_schedule(0, &none, |_| Some(1))
                .unwrap()
                .tasks()
                .is_empty()
        );
        let one: Vec<Vec<usize>> = vec![vec![]];
        assert_eq!(
            greedy_schedule(0, &one, |_| Some(1)),
            Err(ScheduleError::NoAgents { tasks: 1 })
        );
        assert_eq!(
            greedy_schedule(1, &[vec![3usize]], |_| Some(1)),
            Err(ScheduleError::PredecessorOutOfRange {
                task: 0,
                predecessor: 3
            })
        );
        // 0 -> 1 -> 2 -> 1: task 0 sorts, 1 and 2 form a cycle.
        let cyc: Vec<Vec<usize>> = vec![vec![], vec![0, 2], vec![1]];
        let err = greedy_schedule(1, &cyc, |_| Some(1)).unwrap_err();
        assert!(
            matches!(err, ScheduleError::Cycle { task: 1 | 2 }),
            "{err:?}"
        );
        assert_eq!(
            greedy_schedule(2, &[vec![], vec![0usize]], |q| (q.task == 0).then_some(1)),
            Err(ScheduleError::Unschedulable { task: 1 })
        );
        assert_eq!(
            greedy_schedule(1, &[vec![], vec![0usize]], |_| Some(u64::MAX)),
            Err(ScheduleError::TimeOverflow { task: 1 })
        );
        let d = CostMatrix::new(2, 1);
        assert_eq!(
            greedy_schedule_matrix(&one, &d),
            Err(ScheduleError::ShapeMismatch {
                tasks: 1,
                matrix_tasks: 2
            })
        );
    }
}
