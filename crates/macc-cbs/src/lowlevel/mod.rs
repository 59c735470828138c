//! The low level: a space-time A* for one agent under its constraints, and its focal variant
//! for bounded-suboptimal search (`focal`).

mod focal;

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::time::Instant;

use hashbrown::HashMap;
use hashbrown::hash_map::Entry;

use crate::domain::{AgentId, Cost, Domain, Path, Time};
use crate::{Limit, Objective, Suboptimality};

/// What a low-level search is asked for, beyond the agent and its constraints.
#[derive(Debug, Clone)]
pub struct LowLevelQuery<'a, S> {
    /// What to minimise: the path cost, or (arrival time, cost) lexicographically.
    pub objective: Objective,
    /// Under [`Objective::MakespanThenSumOfCosts`]: arrival times up to this bound all count as
    /// this bound, so the search returns the cheapest path arriving by it (if any) rather than the
    /// earliest one. Ignored under [`Objective::SumOfCosts`].
    pub makespan_lb: Time,
    /// Stop with [`LowLevelOutcome::LimitReached`] after this many expansions.
    pub max_expansions: Option<u64>,
    /// Stop with [`LowLevelOutcome::LimitReached`] at this instant.
    pub deadline: Option<Instant>,
    /// The other agents' current plans, for conflict-avoidance tie-breaking
    /// ([`Domain::transition_conflicts`]).
    pub others: &'a [&'a Path<S>],
    /// The factor `w` of a bounded-suboptimal search: above 1, the search is a focal search
    /// that returns a path of cost at most `w` times its proven lower bound, preferring paths
    /// with fewer conflicts with `others`. Used only under [`Objective::SumOfCosts`].
    pub suboptimality: Suboptimality,
}

impl<S> LowLevelQuery<'_, S> {
    /// A query with no limits, no makespan bound and no other agents.
    pub fn new(objective: Objective) -> Self {
        LowLevelQuery {
            objective,
            makespan_lb: 0,
            max_expansions: None,
            deadline: None,
            others: &[],
            suboptimality: Suboptimality::OPTIMAL,
        }
    }
}

/// How a low-level search ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum LowLevelOutcome<S> {
    /// An optimal path under the constraints (for the query's objective).
    Found(Path<S>),
    /// No accepted goal is reachable within the domain's horizon.
    NoPath,
    /// The expansion limit or the deadline stopped the search.
    LimitReached(Limit),
}

/// The outcome of a low-level search and the number of nodes it expanded.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LowLevelResult<S> {
    /// How the search ended.
    pub outcome: LowLevelOutcome<S>,
    /// The number of (state, time) nodes expanded.
    pub expansions: u64,
    /// A proven lower bound on the cost of any path under the constraints: the cost of the
    /// path found by an optimal search, the least f of the open list when a focal search
    /// stops; 0 when no path was found.
    pub lower_bound: Cost,
}

pub(crate) struct SearchNode<S> {
    pub(crate) state: S,
    pub(crate) time: Time,
    pub(crate) g: Cost,
    pub(crate) conflicts: u32,
    pub(crate) parent: u32,
    pub(crate) stale: bool,
}

#[derive(PartialEq, Eq, PartialOrd, Ord)]
struct OpenEntry {
    f_time: Time,
    f_cost: Cost,
    conflicts: u32,
    h: Cost,
    seq: u32,
}

pub(crate) const NO_PARENT: u32 = u32::MAX;

/// Finds an optimal path for `agent` under `constraints`.
///
/// Space-time A*: nodes are `(state, time)` with duplicate detection on that pair (on the state
/// alone from [`Domain::time_independent_after`] on, under [`Objective::SumOfCosts`]). The open
/// list is ordered by f (under the makespan objective: `(max(t + h_t, makespan_lb), g + h)`),
/// then by fewer conflicts with `query.others`, then by smaller h, then by insertion order, so the
/// result is deterministic. Nodes later than [`Domain::horizon`] are never generated, so the
/// search terminates whenever the domain has finitely many successors per node. An `agent` out of
/// range (`>= domain.num_agents()`) gets [`LowLevelOutcome::NoPath`] without calling the domain.
pub fn plan_agent<D: Domain>(
    domain: &D,
    agent: AgentId,
    constraints: &[D::Constraint],
    query: &LowLevelQuery<'_, D::State>,
) -> LowLevelResult<D::State> {
    if agent >= domain.num_agents() {
        return LowLevelResult {
            outcome: LowLevelOutcome::NoPath,
            expansions: 0,
            lower_bound: 0,
        };
    }
    let time_first = query.objective == Objective::MakespanThenSumOfCosts;
    if !time_first && query.suboptimality.factor() > 1.0 {
        return focal::plan_focal(domain, agent, constraints, query);
    }
    let horizon = domain.horizon(agent, constraints);
    let collapse = if time_first {
        None
    } else {
        domain.time_independent_after(agent, constraints)
    };
    let key_time = |t: Time| match collapse {
        Some(c) if t >= c => c,
        _ => t,
    };

    let mut nodes: Vec<SearchNode<D::State>> = Vec::new();
    let mut best: HashMap<(D::State, Time), u32> = HashMap::new();
    let mut open: BinaryHeap<Reverse<(OpenEntry, u32)>> = BinaryHeap::new();
    let mut expansions = 0u64;
    let mut succ = Vec::new();
    let table = domain.conflict_table(agent, query.others);

    let (start, start_time) = domain.start(agent);
    let no_path = |expansions| LowLevelResult {
        outcome: LowLevelOutcome::NoPath,
        expansions,
        lower_bound: 0,
    };
    if start_time > horizon {
        return no_path(0);
    }
    let end = domain.earliest_end(agent, constraints);
    if end.is_some_and(|e| e > horizon) {
        return no_path(0);
    }
    let heuristic = |s: &D::State, t: Time| raised(domain.heuristic(agent, s, t), end, t);
    let Some(h0) = heuristic(&start, start_time) else {
        return no_path(0);
    };
    let ht0 = if time_first {
        domain.time_heuristic(agent, &start, start_time)
    } else {
        0
    };
    best.insert((start.clone(), key_time(start_time)), 0);
    nodes.push(SearchNode {
        state: start,
        time: start_time,
        g: 0,
        conflicts: 0,
        parent: NO_PARENT,
        stale: false,
    });
    open.push(Reverse((
        OpenEntry {
            f_time: if time_first {
                (start_time + ht0).max(query.makespan_lb)
            } else {
                0
            },
            f_cost: h0,
            conflicts: 0,
            h: h0,
            seq: 0,
        },
        0,
    )));

    while let Some(Reverse((_, idx))) = open.pop() {
        let node = &nodes[idx as usize];
        if node.stale {
            continue;
        }
        let (t, g, conf) = (node.time, node.g, node.conflicts);
        if domain.is_goal(agent, &node.state, t, constraints) {
            return LowLevelResult {
                outcome: LowLevelOutcome::Found(reconstruct(&nodes, idx)),
                expansions,
                lower_bound: g,
            };
        }
        if query.max_expansions.is_some_and(|m| expansions >= m) {
            return LowLevelResult {
                outcome: LowLevelOutcome::LimitReached(Limit::LowLevelExpansions),
                expansions,
                lower_bound: 0,
            };
        }
        if expansions % 256 == 255 && query.deadline.is_some_and(|d| Instant::now() >= d) {
            return LowLevelResult {
                outcome: LowLevelOutcome::LimitReached(Limit::Time),
                expansions,
                lower_bound: 0,
            };
        }
        expansions += 1;
        if t >= horizon {
            continue;
        }
        let state = node.state.clone();
        succ.clear();
        domain.successors(agent, &state, t, &mut succ);
        for (next, step_cost) in succ.drain(..) {
            if !domain.transition_allowed(agent, &state, &next, t, constraints) {
                continue;
            }
            let t2 = t + 1;
            // No goal is reachable by the horizon from here.
            if t2 + domain.time_heuristic(agent, &next, t2) > horizon {
                continue;
            }
            let Some(h) = heuristic(&next, t2) else {
                continue;
            };
            let g2 = g + step_cost;
            let conf2 = conf.saturating_add(domain.transition_conflicts(&table, &state, &next, t));
            let new_idx = nodes.len() as u32;
            match best.entry((next.clone(), key_time(t2))) {
                Entry::Occupied(mut e) => {
                    let old = &mut nodes[*e.get() as usize];
                    if (g2, t2, conf2) >= (old.g, old.time, old.conflicts) {
                        continue;
                    }
                    old.stale = true;
                    *e.get_mut() = new_idx;
                }
                Entry::Vacant(e) => {
                    e.insert(new_idx);
                }
            }
            let f_time = if time_first {
                (t2 + domain.time_heuristic(agent, &next, t2)).max(query.makespan_lb)
            } else {
                0
            };
            nodes.push(SearchNode {
                state: next,
                time: t2,
                g: g2,
                conflicts: conf2,
                parent: idx,
                stale: false,
            });
            open.push(Reverse((
                OpenEntry {
                    f_time,
                    f_cost: g2 + h,
                    conflicts: conf2,
                    h,
                    seq: new_idx,
                },
                new_idx,
            )));
        }
    }
    no_path(expansions)
}

/// The heuristic `h` at `time` raised to the agent's earliest end.
pub(crate) fn raised(h: Option<Cost>, end: Option<Time>, time: Time) -> Option<Cost> {
    match (h, end) {
        (Some(h), Some(end)) => Some(h.max(end.saturating_sub(time))),
        (h, _) => h,
    }
}

pub(crate) fn reconstruct<S: Clone>(nodes: &[SearchNode<S>], mut idx: u32) -> Path<S> {
    let end = &nodes[idx as usize];
    let cost = end.g;
    let mut states = Vec::new();
    let mut start_time = end.time;
    while idx != NO_PARENT {
        let n = &nodes[idx as usize];
        states.push(n.state.clone());
        start_time = n.time;
        idx = n.parent;
    }
    states.reverse();
    Path {
        start_time,
        states,
        cost,
    }
}
