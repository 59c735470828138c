//! Generic task allocation for macc: min-max (bottleneck) assignment, maximum bipartite matching,
//! and a greedy list scheduler for task DAGs. This crate depends on no other macc crate; callers
//! express their problem as a cost matrix or a duration callback.
//!
//! # Min-max assignment — [`min_max_assignment`]
//!
//! **Takes** a [`CostMatrix`]: **rows are tasks, columns are agents**; entry `(t, a)` is
//! `Some(cost)` if agent `a` can do task `t` at that cost (e.g. its available time plus estimated
//! travel) and `None` if it cannot (e.g. it carries the wrong block). Impossibility is a `None`,
//! never a sentinel cost, and the matrix shape is fixed at construction.
//!
//! **Returns** an [`Assignment`]: one agent per task, all distinct (each agent does at most one
//! task; agents may stay idle), minimising the largest assigned cost, which is reported as
//! [`Assignment::bottleneck`]. Or an [`AllocError`]: [`AllocError::TaskWithoutAgent`] naming the
//! smallest task whose row is all `None`, or [`AllocError::NoFullMatching`] with the maximum
//! matching size and an unmatched task when the tasks cannot all get distinct agents (always the
//! case with more tasks than agents).
//!
//! **Algorithm.** One scan of the matrix gives a lower bound `L` (the largest row minimum and, for
//! square matrices, the largest column minimum: every task needs an agent, and every agent is then
//! used) and the largest cost `M`. The bound is bracketed by testing `L`, `L + d`, `L + 2d`,
//! `L + 4d`, ... (`d = (M - L) / 256`, capped at `M`) until the sub-graph of edges `<= bound` has a
//! matching covering every task; infeasibility at `M` is reported as [`AllocError::NoFullMatching`]
//! (with more tasks than agents `M` is tested directly). The edges `<= upper` of each task are then
//! sorted once by `(cost, agent index)` — so the edges `<= B` for any `B <= upper` are a prefix of
//! every row — and the optimum is found by **bisection over the sorted distinct finite costs** in
//! the bracket. Feasibility of every bound is a maximum-matching test by [`hopcroft_karp`]'s
//! algorithm, warm-started from the previous test's matching (pairs above a lower bound are
//! dropped, then the matching is augmented).
//!
//! **Complexity.** With `T` tasks, `A` agents, `E <= T·A` possible entries, `K` distinct costs in
//! the bracket and `E' <= E` entries `<= upper`: `O(T·A)` per bracketing step (at most ~10, usually
//! 1), `O(E' log A + K log K)` for sorting, and `O(log K)` Hopcroft–Karp runs of `O(E'·√(T+A))`
//! each (much less in practice thanks to the warm start). Memory `O(T·A)` for the matrix plus
//! `O(E')`. Measured (release, `benches/alloc.rs`): 1000 × 1000 dense uniform random costs ≈ 2 ms,
//! 1000 robots × 1000 tasks (available time + travel, one third impossible) ≈ 13–15 ms, an
//! adversarial upper-triangular 1000 × 1000 ≈ 40–60 ms.
//!
//! **Determinism and tie-breaking.** No hashing, randomness or parallelism is involved; the same
//! matrix always gives the same assignment. The bottleneck is exact (the minimum over all complete
//! assignments). Among assignments with that bottleneck `B`, the one returned is the full matching
//! of the last feasible bisection step (its edges are all `<= B`; augmenting paths try each task's
//! agents in increasing `(cost, agent index)` order), followed by one pass over the tasks in
//! increasing index in which each task moves to its cheapest unassigned agent (ties: lower agent
//! index) if that is strictly cheaper than its current one. This is a cheap heuristic towards a low
//! total cost, not a min-sum optimum; no task's cost ever exceeds `B`.
//! [`min_max_assignment_with`] with [`TieBreak::MinSum`] returns instead the lowest total cost
//! among all assignments with bottleneck `B`: the Hungarian method (`pathfinding`'s
//! `kuhn_munkres`) on the entries `<= B`, `O(T²·A)` more.
//!
//! ```
//! use macc_alloc::{AllocError, CostMatrix, min_max_assignment};
//!
//! // 2 tasks × 3 agents; agent 2 cannot do task 0.
//! let costs = CostMatrix::from_rows(&[
//!     [Some(4), Some(7), None],
//!     [Some(3), Some(9), Some(8)],
//! ])?;
//! let a = min_max_assignment(&costs).expect("feasible");
//! assert_eq!(a.bottleneck(), Some(7));
//! assert_eq!(a.agents(), &[1, 0]); // costs 7 and 3; the alternative 4 + 8 has bottleneck 8
//!
//! let impossible = CostMatrix::from_rows(&[[Some(1)], [Some(2)]])?;
//! assert!(matches!(
//!     min_max_assignment(&impossible),
//!     Err(AllocError::NoFullMatching { matched: 1, .. })
//! ));
//! # Ok::<(), macc_alloc::RaggedRowsError>(())
//! ```
//!
//! # Maximum bipartite matching — [`hopcroft_karp`]
//!
//! `hopcroft_karp(n_left, n_right, adjacency) -> Matching`, usable on its own: `adjacency[u]`
//! lists the right neighbours of left vertex `u`. `O(E·√V)` time, `O(V + E)` memory,
//! deterministic; neighbours are tried in list order. The returned [`Matching`] never matches a
//! vertex twice and only uses listed edges.
//!
//! # Greedy list scheduler — [`greedy_schedule`], [`greedy_schedule_matrix`]
//!
//! Algorithm 2 ("Allocate tasks to N agents") of the hierarchical MACC planner (2023): tasks are
//! taken in topological order of the dependency DAG and each is given, among the free agents, the
//! one with the smallest estimated task time. Here the DAG is given as predecessor lists
//! (`predecessors[t]` must finish before `t` starts) and durations by a callback
//! (`FnMut(DurationQuery) -> Option<u64>`, which sees the agent's previous task so travel from the
//! agent's current location can be estimated) or by a tasks × agents [`CostMatrix`].
//!
//! **Returns** a [`Schedule`]: per task the agent and `[start, finish)`, plus the priority order
//! and the makespan. **Guarantees:** a task starts only after all its predecessors have finished;
//! an agent runs one task at a time; the schedule is work-conserving (at every event time, no
//! free agent that could take a ready task is left idle). **Priority / tie-breaking:** ready tasks
//! in order of their position in the lexicographically smallest topological order (Kahn's
//! algorithm taking the smallest task index first); each takes the free agent with the smallest
//! estimated duration, ties to the lowest agent index. Deterministic (given a deterministic
//! callback). Cost: `O((V + E) log V)` plus `O(A)` callback calls per (event, ready task)
//! examined — `O(V·A)` calls when every ready task finds a capable free agent.

#![warn(missing_docs)]

mod cost;
mod matching;
mod min_sum;
mod minmax;
mod schedule;

pub use cost::{CostMatrix, RaggedRowsError};
pub use matching::{Matching, hopcroft_karp};
pub use min_sum::{TieBreak, min_max_assignment_with};
pub use minmax::{AllocError, Assignment, min_max_assignment};
pub use schedule::{
    DurationQuery, Schedule, ScheduleError, ScheduledTask, greedy_schedule, greedy_schedule_matrix,
};
