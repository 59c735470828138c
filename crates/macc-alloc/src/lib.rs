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
//! **Algorithm.** Each task's possible agents are sorted once by `(cost, agent index)`, so the
//! edges of cost `<= B` are a prefix of every row. A Hopcroft–Karp run over all edges checks that a
//! complete assignment exists; its bottleneck is an upper bound `U`. A lower bound `L` is the
//! largest row minimum (and, for square matrices, the largest column minimum). The optimum is the
//! smallest bound `B` among the sorted distinct finite costs in `[L, U]` for which the sub-graph of
//! edges `<= B` has a matching covering all tasks; it is found by bisection over those costs. Each
//! bisection step warm-starts from the previous step's matching (dropping pairs above the new
//! bound) and augments it with Hopcroft–Karp.
//!
//! **Complexity.** With `T` tasks, `A` agents, `E <= T·A` possible entries and `K <= E` distinct
//! costs: `O(E log A)` for sorting rows, `O(K log K)` for the candidate costs, and
//! `O(log K)` Hopcroft–Karp runs of `O(E·√(T+A))` each (in practice much less thanks to the warm
//! start). Memory `O(E)`.
//!
//! **Determinism and tie-breaking.** No hashing or randomness is involved; the same matrix always
//! gives the same assignment. Among assignments with the optimal bottleneck `B`, the returned one
//! is the matching computed *from scratch* (independent of the bisection path) by Hopcroft–Karp on
//! the edges of cost `<= B`, with each task's agents listed by increasing `(cost, agent index)`:
//! first a greedy pass gives each task, in increasing task index, its cheapest still-free agent
//! (ties to the lower agent index), then shortest augmenting paths fix the tasks left over, trying
//! cheaper agents first. This is a cheap heuristic for a low total cost, not a min-sum optimum.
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

mod cost;
mod matching;
mod minmax;
mod schedule;

pub use cost::{CostMatrix, RaggedRowsError};
pub use matching::{Matching, hopcroft_karp};
pub use minmax::{AllocError, Assignment, min_max_assignment};
pub use schedule::{
    DurationQuery, Schedule, ScheduleError, ScheduledTask, greedy_schedule, greedy_schedule_matrix,
};
