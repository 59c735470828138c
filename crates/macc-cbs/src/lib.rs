//! A generic Conflict-Based Search (CBS) engine, and the classic MAPF domain on top of it.
//!
//! # What it takes
//!
//! A [`Domain`]: the agents' start states and start times, their time-dependent successors with
//! costs, an admissible heuristic, a goal test over `(state, time)` and the agent's constraints, a
//! horizon bounding the time of any path, the conflicts of a joint plan, and the constraints of
//! each branch of a conflict, and optionally a conflict avoidance table for low-level
//! tie-breaking ([`Domain::conflict_table`], [`Domain::transition_conflicts`]). Conflicts and
//! constraints are the domain's associated types, so a domain may use point, edge, interval,
//! positive or any other kind: the engine only collects each agent's constraints along the
//! constraint tree and hands them back to [`Domain::transition_allowed`] and
//! [`Domain::is_goal`]. Optional hooks with defaults: [`Domain::pair_conflicts`] (for the DG and
//! WDG heuristics), [`Domain::earliest_end`] (goal-time reasoning in the low level),
//! [`Domain::symmetry_conflict`] (rectangle and corridor reasoning, shown a [`NodeView`]),
//! [`Domain::conflict_rank`] (which of a node's conflicts of one class is split first),
//! [`Domain::conflict_detection`] ([`ConflictDetection::Pairwise`]: a child's conflicts are
//! updated from its parent's for its replanned agents only). And a
//! [`SearchConfig`]: the [`Objective`] (sum of costs, or makespan then sum of costs), the
//! [`Bound`] (optimal, ECBS or EECBS with a [`Suboptimality`] factor), [`SearchLimits`]
//! (high-level nodes, wall-clock time, memory of the search's data, expansions of one low-level
//! search), and the typed switches [`Bypass`], [`ConflictSelection`] and
//! [`HighLevelHeuristic`], and [`SymmetryReasoning`] ([`RectangleReasoning`],
//! [`CorridorReasoning`]) (all on by default). [`CbsConfig`] with [`cbs`] is plain CBS (no
//! heuristic, no memory budget) on the same engine.
//!
//! # What it returns
//!
//! [`search`] returns a [`SearchResult`]: a [`SearchOutcome`] — [`SearchOutcome::Solved`] with a
//! [`Solution`] (one [`Path`] per agent, sum of costs, makespan), [`SearchOutcome::Infeasible`],
//! or [`SearchOutcome::LimitReached`] naming the [`Exhausted`] budget — the proven
//! `lower_bound`, and [`Stats`] (high-level nodes generated and expanded, low-level calls and
//! expansions, bypasses, peak memory of the search's data, elapsed time). [`cbs`] returns the
//! same as a [`CbsResult`]. [`plan_agent`] exposes the low level, a space-time A* (or focal
//! search) for one agent.
//!
//! # What it guarantees
//!
//! * **Bounded suboptimality**: under [`Bound::Ecbs`]/[`Bound::Eecbs`] with factor `w`, the sum
//!   of costs returned is at most `w × lower_bound`, and `lower_bound` never exceeds the optimum.
//! * **Memory**: nodes store only what they add to their parents (constraints, replanned
//!   paths); the joint plan is rebuilt when a node is expanded. The bytes held by the tree and
//!   the caches are accounted, reported, and bounded by [`SearchLimits::memory_bytes`].
//! * **Optimality** for the chosen objective, provided the domain keeps the contract documented on
//!   [`Domain`] (admissible heuristics, branches that together admit every conflict-free plan, a
//!   horizon late enough for some optimal path).
//! * **Termination** of every low-level search (no state later than the horizon is generated), and
//!   of the whole search whenever a limit is set. The deadline is checked inside every
//!   low-level search, MDD build and pairwise sub-problem, and the freeing of the tree counts in
//!   the time. `Infeasible` is reported when some agent has no
//!   path at the root, or the constraint tree is exhausted; CBS alone cannot prove infeasibility
//!   when each agent can reach its goal but the agents cannot all do so together, so domains
//!   should check feasibility up front where they can (the MAPF domain does, see
//!   [`mapf::MapfDomain::is_infeasible`]).
//! * **Determinism**: ties are broken by fixed rules (high level: cost, then fewer conflicts, then
//!   creation order; low level: f, then fewer conflicts with the other agents, then smaller h,
//!   then insertion order), never by hash-map iteration order or timing.
//! * **No panics on bad input** in the MAPF loader and entry points: errors are typed
//!   ([`mapf::MapfError`]) and name the file, line and problem.
//!
//! The makespan objective: the low level then minimises (arrival time, cost) lexicographically,
//! with g = (t, cost) and h = ([`Domain::time_heuristic`], [`Domain::heuristic`]); it is given a
//! makespan lower bound (the latest arrival of the other agents) up to which all arrival times tie,
//! so an agent may take a cheaper but later path that does not raise the makespan. When a child's
//! makespan grows, the other agents are replanned against the new bound so each node's cost is the
//! best for its constraints.
//!
//! # The MAPF domain
//!
//! [`mapf`] implements classic MAPF on 4-connected grids (vertex and swap conflicts, agents stay
//! at their goals, cost = last arrival time) with target, rectangle and corridor reasoning, a MovingAI `.map`/`.scen`
//! loader and the entry point [`mapf::solve_mapf_files`] returning a serialisable
//! [`mapf::MapfReport`].
//!
//! See the crate README for a complete small domain of one's own.

#![warn(missing_docs)]

mod cbs;
mod domain;
mod lowlevel;
pub mod mapf;
mod mdd;
mod search;

pub use cbs::{CbsConfig, CbsResult, Limit, Limits, Objective, Outcome, Solution, Stats, cbs};
pub use domain::{AgentId, ConflictDetection, Cost, Domain, NodeView, Path, Time, Unsupported};
pub use lowlevel::{LowLevelOutcome, LowLevelQuery, LowLevelResult, plan_agent};
pub use search::config::{
    Bound, Bypass, ConflictSelection, CorridorReasoning, Exhausted, HighLevelHeuristic,
    RectangleReasoning, SearchConfig, SearchLimits, SearchOutcome, SearchResult, Suboptimality,
    SymmetryReasoning,
};
pub use search::search;

#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
