//! Min-max (bottleneck) assignment: bisection over the distinct finite costs, feasibility by
//! Hopcroft–Karp on the sub-graph of edges whose cost is at most the bound.

use crate::cost::CostMatrix;
use crate::matching::{Bipartite, HkState};

/// A complete assignment of tasks to pairwise-distinct agents.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Assignment {
    agent_of_task: Vec<usize>,
    bottleneck: Option<u64>,
}

impl Assignment {
    /// Agent assigned to `task`. Panics if `task` is out of range.
    #[must_use]
    pub fn agent(&self, task: usize) -> usize {
        self.agent_of_task[task]
    }

    /// Agent of every task (index = task). All entries are distinct.
    #[must_use]
    pub fn agents(&self) -> &[usize] {
        &self.agent_of_task
    }

    /// Largest cost of an assigned (task, agent) pair: the optimal min-max value. `None` only
    /// when there are no tasks.
    #[must_use]
    pub fn bottleneck(&self) -> Option<u64> {
        self.bottleneck
    }

    /// Sum of the assigned costs in `costs` (the matrix the assignment was computed from), as
    /// `u128` so that it cannot overflow.
    ///
    /// # Panics
    /// If `costs` is not the matrix this assignment was computed from (an entry is out of range or
    /// impossible).
    #[must_use]
    pub fn total_cost(&self, costs: &CostMatrix) -> u128 {
        self.agent_of_task
            .iter()
            .enumerate()
            .map(|(t, &a)| {
                u128::from(
                    costs
                        .get(t, a)
                        .expect("assignment uses an impossible entry of this matrix"),
                )
            })
            .sum()
    }
}

/// Why no complete assignment exists.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum AllocError {
    /// Every entry of this task's row is impossible. The smallest such task is reported.
    #[error("task {task} cannot be performed by any agent")]
    TaskWithoutAgent {
        /// The task with no possible agent.
        task: usize,
    },
    /// Every task has some possible agent, but no assignment gives all tasks distinct agents
    /// (always the case when `tasks > agents`).
    #[error(
        "no complete assignment: at most {matched} of {tasks} tasks can get distinct agents \
         ({agents} agents); task {unmatched_task} is left out"
    )]
    NoFullMatching {
        /// Number of tasks.
        tasks: usize,
        /// Number of agents.
        agents: usize,
        /// Size of a maximum matching over all possible entries.
        matched: usize,
        /// The smallest task left unmatched by the maximum matching the allocator found.
        unmatched_task: usize,
    },
}

/// Every task's possible agents sorted by `(cost, agent)`, stored contiguously, so that the edges
/// of cost `<= B` of task `t` are a prefix of its row.
#[derive(Debug)]
struct SortedRows {
    offsets: Vec<usize>,
    agents: Vec<u32>,
    costs: Vec<u64>,
}

impl SortedRows {
    fn build(m: &CostMatrix) -> Result<Self, AllocError> {
        let mut offsets = Vec::with_capacity(m.n_tasks() + 1);
        offsets.push(0);
        let mut agents = Vec::with_capacity(m.n_tasks() * m.n_agents());
        let mut costs = Vec::with_capacity(m.n_tasks() * m.n_agents());
        let mut row: Vec<(u64, u32)> = Vec::with_capacity(m.n_agents());
        for t in 0..m.n_tasks() {
            row.clear();
            row.extend(
                m.row(t)
                    .iter()
                    .enumerate()
                    // Lossless: CostMatrix guarantees n_agents < u32::MAX.
                    .filter_map(|(a, c)| c.map(|c| (c, a as u32))),
            );
            if row.is_empty() {
                return Err(AllocError::TaskWithoutAgent { task: t });
            }
            // Keys are distinct (one entry per agent), so the unstable sort is deterministic.
            row.sort_unstable();
            agents.extend(row.iter().map(|&(_, a)| a));
            costs.extend(row.iter().map(|&(c, _)| c));
            offsets.push(agents.len());
        }
        Ok(Self {
            offsets,
            agents,
            costs,
        })
    }

    fn row_costs(&self, t: usize) -> &[u64] {
        &self.costs[self.offsets[t]..self.offsets[t + 1]]
    }
}

/// The bipartite sub-graph of edges with cost `<= bound`: a prefix of each sorted row.
#[derive(Debug)]
struct Prefixes<'a> {
    rows: &'a SortedRows,
    n_agents: usize,
    len: Vec<usize>,
}

impl<'a> Prefixes<'a> {
    fn new(rows: &'a SortedRows, n_agents: usize) -> Self {
        let n = rows.offsets.len() - 1;
        Self {
            rows,
            n_agents,
            len: vec![0; n],
        }
    }

    fn set_bound(&mut self, bound: u64) {
        for (t, len) in self.len.iter_mut().enumerate() {
            *len = self.rows.row_costs(t).partition_point(|&c| c <= bound);
        }
    }
}

impl Bipartite for Prefixes<'_> {
    fn n_left(&self) -> usize {
        self.len.len()
    }
    fn n_right(&self) -> usize {
        self.n_agents
    }
    fn neighbors(&self, u: usize) -> &[u32] {
        let start = self.rows.offsets[u];
        &self.rows.agents[start..start + self.len[u]]
    }
}

/// Min-max assignment of the tasks (rows) of `costs` to distinct agents (columns).
///
/// See the crate documentation for the algorithm, complexity and tie-breaking rule.
///
/// # Errors
/// [`AllocError::TaskWithoutAgent`] if some task has no possible agent;
/// [`AllocError::NoFullMatching`] if the tasks cannot all get distinct agents.
pub fn min_max_assignment(costs: &CostMatrix) -> Result<Assignment, AllocError> {
    let n_tasks = costs.n_tasks();
    let n_agents = costs.n_agents();
    let rows = SortedRows::build(costs)?;
    if n_tasks == 0 {
        return Ok(Assignment {
            agent_of_task: Vec::new(),
            bottleneck: None,
        });
    }

    // 1. Feasibility with every possible edge.
    let mut graph = Prefixes::new(&rows, n_agents);
    graph.set_bound(u64::MAX);
    let mut hk = HkState::new(n_tasks, n_agents);
    hk.greedy_init(&graph);
    let matched = hk.run(&graph);
    if matched < n_tasks {
        let unmatched_task = (0..n_tasks)
            .find(|&t| hk.partner_of_left(t).is_none())
            .expect("a matching smaller than n_tasks leaves a task unmatched");
        return Err(AllocError::NoFullMatching {
            tasks: n_tasks,
            agents: n_agents,
            matched,
            unmatched_task,
        });
    }

    // 2. Bracket the optimum. Lower bound: every task needs at least its cheapest agent, and with
    //    as many tasks as agents every agent is used, so it needs at least its cheapest task.
    //    Upper bound: the bottleneck of the full matching just found.
    let mut lower = (0..n_tasks).map(|t| rows.row_costs(t)[0]).max().unwrap_or(0);
    if n_tasks == n_agents {
        let mut col_min = vec![u64::MAX; n_agents];
        for (&a, &c) in rows.agents.iter().zip(&rows.costs) {
            let m = &mut col_min[a as usize];
            *m = (*m).min(c);
        }
        lower = lower.max(col_min.into_iter().max().unwrap_or(0));
    }
    let upper = (0..n_tasks)
        .map(|t| {
            let a = hk.partner_of_left(t).expect("full matching");
            costs.get(t, a).expect("matched edges are possible")
        })
        .max()
        .unwrap_or(0);

    // 3. Sorted distinct finite costs in [lower, upper]; `upper` is feasible, and every cost below
    //    `lower` is infeasible, so the optimum is one of them.
    let mut candidates: Vec<u64> = Vec::new();
    for t in 0..n_tasks {
        let row = rows.row_costs(t);
        let lo = row.partition_point(|&c| c < lower);
        let hi = row.partition_point(|&c| c <= upper);
        candidates.extend_from_slice(&row[lo..hi]);
    }
    candidates.sort_unstable();
    candidates.dedup();
    debug_assert_eq!(candidates.last(), Some(&upper));

    // 4. Bisection for the smallest feasible candidate. The matching of the previous step is the
    //    warm start: pairs above the new bound are dropped, the rest is augmented.
    let (mut lo, mut hi) = (0, candidates.len() - 1);
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        let bound = candidates[mid];
        graph.set_bound(bound);
        hk.retain(|t, a| costs.get(t, a).is_some_and(|c| c <= bound));
        if hk.run(&graph) == n_tasks {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    let bottleneck = candidates[lo];

    // 5. Tie-breaking among optimal assignments, independent of the bisection path: a cold
    //    Hopcroft–Karp on the edges of cost <= bottleneck, adjacency sorted by (cost, agent).
    graph.set_bound(bottleneck);
    let mut hk = HkState::new(n_tasks, n_agents);
    hk.greedy_init(&graph);
    let size = hk.run(&graph);
    assert_eq!(size, n_tasks, "the bottleneck bound was found feasible");
    let agent_of_task = (0..n_tasks)
        .map(|t| hk.partner_of_left(t).expect("full matching"))
        .collect();
    Ok(Assignment {
        agent_of_task,
        bottleneck: Some(bottleneck),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(rows: &[&[Option<u64>]]) -> CostMatrix {
        CostMatrix::from_rows(rows).unwrap()
    }

    #[test]
    fn no_tasks() {
        let a = min_max_assignment(&CostMatrix::new(0, 3)).unwrap();
        assert_eq!(a.agents(), &[] as &[usize]);
        assert_eq!(a.bottleneck(), None);
    }

    #[test]
    fn bottleneck_beats_greedy() {
        // Greedy by row would give task 0 agent 0 (cost 1), forcing task 1 onto agent 1 (cost 9).
        let c = m(&[&[Some(1), Some(2)], &[Some(3), Some(9)]]);
        let a = min_max_assignment(&c).unwrap();
        assert_eq!(a.agents(), &[1, 0]);
        assert_eq!(a.bottleneck(), Some(3));
        assert_eq!(a.total_cost(&c), 5);
    }

    #[test]
    fn ties_prefer_cheaper_then_lower_index_agents() {
        // Bottleneck is 5 (task 1 only fits agent 2). Task 0 prefers agent 2 (cost 1) but must
        // give it up; its next cheapest is agent 1 (3) rather than agent 0 (4). Task 2 ties agents
        // 0 and 1 at cost 2 and gets the lower index.
        let c = m(&[
            &[Some(4), Some(3), Some(1)],
            &[None, None, Some(5)],
            &[Some(2), Some(2), None],
        ]);
        let a = min_max_assignment(&c).unwrap();
        assert_eq!(a.bottleneck(), Some(5));
        assert_eq!(a.agent(1), 2);
        assert_eq!(a.agent(2), 0);
        assert_eq!(a.agent(0), 1);
    }

    #[test]
    fn task_without_agent() {
        let c = m(&[&[Some(1), Some(1)], &[None, None], &[None, None]]);
        assert_eq!(
            min_max_assignment(&c),
            Err(AllocError::TaskWithoutAgent { task: 1 })
        );
    }

    #[test]
    fn more_tasks_than_agents() {
        let c = m(&[&[Some(1)], &[Some(2)]]);
        assert_eq!(
            min_max_assignment(&c),
            Err(AllocError::NoFullMatching {
                tasks: 2,
                agents: 1,
                matched: 1,
                unmatched_task: 1
            })
        );
    }

    #[test]
    fn hall_violation_with_enough_agents() {
        // Tasks 0 and 1 both only fit agent 0.
        let c = m(&[&[Some(1), None, None], &[Some(2), None, None], &[
            Some(1),
            Some(1),
            Some(1),
        ]]);
        let err = min_max_assignment(&c).unwrap_err();
        assert!(
            matches!(err, AllocError::NoFullMatching { matched: 2, tasks: 3, agents: 3, unmatched_task } if unmatched_task < 2),
            "{err:?}"
        );
    }
}
