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
    pub(crate) fn new(agent_of_task: Vec<usize>, bottleneck: Option<u64>) -> Self {
        Assignment {
            agent_of_task,
            bottleneck,
        }
    }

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

/// For every task, its possible agents with cost `<= bound`, stored contiguously (CSR). After
/// [`EdgeLists::sort_rows`], each row is ordered by `(cost, agent)`, so the edges of cost `<= B`
/// (for `B <= bound`) are a prefix of every row.
#[derive(Debug, Default)]
struct EdgeLists {
    offsets: Vec<usize>,
    agents: Vec<u32>,
    costs: Vec<u64>,
}

impl EdgeLists {
    /// Rebuilds the lists from `m`, keeping entries `<= bound`, rows in agent order. Reuses the
    /// allocations.
    fn rebuild(&mut self, m: &CostMatrix, bound: u64) {
        self.offsets.clear();
        self.agents.clear();
        self.costs.clear();
        self.offsets.push(0);
        for t in 0..m.n_tasks() {
            for (a, c) in m.row(t).iter().enumerate() {
                if let Some(c) = c.filter(|&c| c <= bound) {
                    // Lossless: CostMatrix guarantees n_agents < u32::MAX.
                    self.agents.push(a as u32);
                    self.costs.push(c);
                }
            }
            self.offsets.push(self.agents.len());
        }
    }

    /// Sorts every row by `(cost, agent)`. Keys are distinct (one entry per agent), so the
    /// unstable sort is deterministic.
    fn sort_rows(&mut self) {
        let packable = self.costs.iter().all(|&c| c <= u64::from(u32::MAX));
        let mut packed: Vec<u64> = Vec::new();
        let mut pairs: Vec<(u64, u32)> = Vec::new();
        for w in self.offsets.windows(2) {
            let (agents, costs) = (&mut self.agents[w[0]..w[1]], &mut self.costs[w[0]..w[1]]);
            if packable {
                // (cost, agent) packed into one u64 compares in the same order, and sorts faster.
                packed.clear();
                packed.extend(
                    costs
                        .iter()
                        .zip(agents.iter())
                        .map(|(&c, &a)| (c << 32) | u64::from(a)),
                );
                packed.sort_unstable();
                for ((k, a), c) in packed.iter().zip(agents.iter_mut()).zip(costs.iter_mut()) {
                    *c = k >> 32;
                    // Truncation intended: the low 32 bits hold the agent.
                    *a = *k as u32;
                }
            } else {
                pairs.clear();
                pairs.extend(costs.iter().copied().zip(agents.iter().copied()));
                pairs.sort_unstable();
                for ((&(pc, pa), a), c) in pairs.iter().zip(agents.iter_mut()).zip(costs.iter_mut())
                {
                    *c = pc;
                    *a = pa;
                }
            }
        }
    }

    fn row_costs(&self, t: usize) -> &[u64] {
        &self.costs[self.offsets[t]..self.offsets[t + 1]]
    }
}

/// The bipartite graph of an [`EdgeLists`], optionally restricted to a prefix of each row.
#[derive(Debug)]
struct Prefixes<'a> {
    rows: &'a EdgeLists,
    n_agents: usize,
    len: Vec<usize>,
}

impl<'a> Prefixes<'a> {
    /// All edges of `rows`.
    fn all(rows: &'a EdgeLists, n_agents: usize) -> Self {
        let len = rows.offsets.windows(2).map(|w| w[1] - w[0]).collect();
        Self {
            rows,
            n_agents,
            len,
        }
    }

    /// Restricts sorted rows to the edges of cost `<= bound`.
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

/// Number of equal value steps the bracketing search starts with: the first bounds tried after the
/// lower bound `L` are `L + d, L + 2d, L + 4d, ...` with `d = (M - L) / BRACKET_STEPS`.
const BRACKET_STEPS: u64 = 256;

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

    // 1. One scan: row minima (a task with none has no agent), column minima, largest cost.
    //    Lower bound L: every task needs at least its cheapest agent, and with as many tasks as
    //    agents every agent is used, so it needs at least its cheapest task.
    let mut lower = 0u64;
    let mut max_cost = 0u64;
    let mut col_min = vec![u64::MAX; n_agents];
    for t in 0..n_tasks {
        let mut row_min = None::<u64>;
        for (c, m) in costs.row(t).iter().zip(&mut col_min) {
            if let Some(c) = *c {
                row_min = Some(row_min.map_or(c, |r| r.min(c)));
                *m = (*m).min(c);
                max_cost = max_cost.max(c);
            }
        }
        let row_min = row_min.ok_or(AllocError::TaskWithoutAgent { task: t })?;
        lower = lower.max(row_min);
    }
    if n_tasks == 0 {
        return Ok(Assignment {
            agent_of_task: Vec::new(),
            bottleneck: None,
        });
    }
    // With more tasks than agents, or as many and an agent that can do nothing, no full matching
    // exists; the search then goes straight to the largest cost to report the matching size.
    let mut hopeless = n_tasks > n_agents;
    if n_tasks == n_agents {
        let col_lower = col_min.iter().copied().max().unwrap_or(0);
        if col_lower == u64::MAX {
            hopeless = true;
        } else {
            lower = lower.max(col_lower);
        }
    }

    // 2. Bracket the optimum: find bounds `below < upper` (or `upper == L`) such that the edges
    //    `<= below` admit no full matching and those `<= upper` do, trying L, then L + d, L + 2d,
    //    L + 4d, ... up to the largest cost M (straight to M if hopeless).
    //    Each step augments the previous (maximum) matching, which stays valid for larger bounds.
    let mut edges = EdgeLists::default();
    let mut hk = HkState::new(n_tasks, n_agents);
    let step = ((max_cost - lower) / BRACKET_STEPS).max(1);
    let mut below: Option<u64> = None;
    let mut bound = if hopeless { max_cost } else { lower };
    let mut next_step = step;
    let upper = loop {
        edges.rebuild(costs, bound);
        let graph = Prefixes::all(&edges, n_agents);
        hk.greedy_init(&graph);
        let matched = hk.run(&graph);
        if matched == n_tasks {
            break bound;
        }
        if bound == max_cost {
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
        below = Some(bound);
        bound = lower.saturating_add(next_step).min(max_cost);
        next_step = next_step.saturating_mul(2);
    };

    // 3. Sorted distinct finite costs in [L, upper] above `below`: the optimum is one of them
    //    (`upper` may lie between two costs; the largest cost <= upper is then feasible). Each task's
    //    agents of cost <= upper are sorted by (cost, agent) once, so that the edges of cost <= B
    //    are a prefix of every row.
    // The lists already hold exactly the edges <= upper (last bracketing step).
    edges.sort_rows();
    let mut candidates: Vec<u64> = edges
        .costs
        .iter()
        .copied()
        .filter(|&c| c >= lower && below.is_none_or(|b| c > b))
        .collect();
    candidates.sort_unstable();
    candidates.dedup();
    debug_assert!(candidates.last().is_some_and(|&c| c <= upper));

    // 4. Bisection over the candidates for the smallest feasible one. The matching of the previous
    //    step is the warm start: pairs above the new bound are dropped, the rest is augmented.
    //    `best` keeps the last full matching; it only uses edges <= candidates[hi].
    let full_matching = |hk: &HkState| -> Vec<usize> {
        (0..n_tasks)
            .map(|t| hk.partner_of_left(t).expect("full matching"))
            .collect()
    };
    let mut best = full_matching(&hk);
    let mut graph = Prefixes::all(&edges, n_agents);
    let (mut lo, mut hi) = (0, candidates.len() - 1);
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        let bound = candidates[mid];
        graph.set_bound(bound);
        hk.retain(|t, a| costs.get(t, a).is_some_and(|c| c <= bound));
        if hk.run(&graph) == n_tasks {
            hi = mid;
            best = full_matching(&hk);
        } else {
            lo = mid + 1;
        }
    }
    let bottleneck = candidates[lo];

    // 5. Secondary objective (cheap, deterministic): one pass over the tasks in index order, each
    //    moving to its cheapest unassigned agent (ties: lower index) if that is cheaper than its
    //    current one. Never increases a task's cost, so the bottleneck is kept.
    let mut assigned = vec![false; n_agents];
    for &a in &best {
        assigned[a] = true;
    }
    for (t, agent) in best.iter_mut().enumerate() {
        let current = costs.get(t, *agent).expect("matched edges are possible");
        debug_assert!(current <= bottleneck);
        let row = edges.offsets[t]..edges.offsets[t + 1];
        let cheaper = edges.costs[row.clone()]
            .iter()
            .zip(&edges.agents[row])
            .take_while(|&(&c, _)| c < current)
            .find(|&(_, &a)| !assigned[a as usize]);
        if let Some((_, &a)) = cheaper {
            assigned[*agent] = false;
            assigned[a as usize] = true;
            *agent = a as usize;
        }
    }
    Ok(Assignment {
        agent_of_task: best,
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
    fn tasks_move_to_cheaper_free_agents() {
        // Bottleneck 5 (task 1 only fits agent 2). Whatever matching the search ends with, task 0
        // is then moved to the cheapest agent left free (agent 3 at cost 1; agent 4 ties at 1 but
        // has the higher index). Task 2 costs 2 with agent 0 or 1; equal cost is not a move.
        let c = m(&[
            &[Some(4), Some(3), Some(6), Some(1), Some(1)],
            &[None, None, Some(5), None, None],
            &[Some(2), Some(2), None, None, None],
        ]);
        let a = min_max_assignment(&c).unwrap();
        assert_eq!(a.bottleneck(), Some(5));
        assert_eq!((a.agent(0), a.agent(1)), (3, 2));
        assert!(a.agent(2) < 2);
        assert_eq!(a.total_cost(&c), 1 + 5 + 2);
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
        let c = m(&[
            &[Some(1), None, None],
            &[Some(2), None, None],
            &[Some(1), Some(1), Some(1)],
        ]);
        let err = min_max_assignment(&c).unwrap_err();
        assert!(
            matches!(err, AllocError::NoFullMatching { matched: 2, tasks: 3, agents: 3, unmatched_task } if unmatched_task < 2),
            "{err:?}"
        );
    }
}
