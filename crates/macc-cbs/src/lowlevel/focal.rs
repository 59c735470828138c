//! The focal low level of bounded-suboptimal search: a space-time focal search that returns a
//! path of cost at most `w` times the least f of its open list, and that lower bound.
//!
//! Open holds every generated, unexpanded node ordered by f = g + h; focal holds those with
//! f ≤ w × (least f of open) ordered by fewer conflicts with the other agents' plans, then f,
//! then smaller h, then insertion order. The node expanded is always focal's best, so the path
//! returned, taken from focal, costs at most w times open's least f when it is taken, and open's
//! least f never exceeds the optimal cost under the constraints.

use std::collections::BTreeSet;
use std::time::Instant;

use hashbrown::HashMap;
use hashbrown::hash_map::Entry;

use super::{
    LowLevelOutcome, LowLevelQuery, LowLevelResult, NO_PARENT, SearchNode, raised, reconstruct,
};
use crate::Limit;
use crate::domain::{AgentId, Cost, Domain, Time};

/// Focal-order key: (conflicts, f, h, node index).
type FocalKey = (u32, Cost, Cost, u32);

/// Runs the focal search (sum of costs; `query.suboptimality` > 1).
pub(crate) fn plan_focal<D: Domain>(
    domain: &D,
    agent: AgentId,
    constraints: &[D::Constraint],
    query: &LowLevelQuery<'_, D::State>,
) -> LowLevelResult<D::State> {
    let w = query.suboptimality.factor();
    let horizon = domain.horizon(agent, constraints);
    let collapse = domain.time_independent_after(agent, constraints);
    let key_time = |t: Time| match collapse {
        Some(c) if t >= c => c,
        _ => t,
    };
    let threshold = |f_min: Cost| ((f_min as f64) * w + 1e-9).floor() as Cost;
    let done = |outcome, expansions, lower_bound| LowLevelResult {
        outcome,
        expansions,
        lower_bound,
    };
    let no_path = |expansions| done(LowLevelOutcome::NoPath, expansions, 0);

    let mut nodes: Vec<SearchNode<D::State>> = Vec::new();
    let mut f_of: Vec<Cost> = Vec::new();
    let mut h_of: Vec<Cost> = Vec::new();
    let mut best: HashMap<(D::State, Time), u32> = HashMap::new();
    let mut open: BTreeSet<(Cost, u32)> = BTreeSet::new();
    let mut focal: BTreeSet<FocalKey> = BTreeSet::new();
    let mut expansions = 0u64;
    let mut succ = Vec::new();
    let table = domain.conflict_table(agent, query.others);

    let (start, start_time) = domain.start(agent);
    if start_time > horizon {
        return done(LowLevelOutcome::NoPath, 0, 0);
    }
    let end = domain.earliest_end(agent, constraints);
    if end.is_some_and(|e| e > horizon) {
        return no_path(0);
    }
    let heuristic = |s: &D::State, t: Time| raised(domain.heuristic(agent, s, t), end, t);
    let Some(h0) = heuristic(&start, start_time) else {
        return done(LowLevelOutcome::NoPath, 0, 0);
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
    f_of.push(h0);
    h_of.push(h0);
    open.insert((h0, 0));
    focal.insert((0, h0, h0, 0));
    let mut bound = threshold(h0);

    loop {
        let Some(&(f_min, _)) = open.first() else {
            return done(LowLevelOutcome::NoPath, expansions, 0);
        };
        // Open's least f only grows while nodes leave it: admit the nodes the new bound reaches.
        let new_bound = threshold(f_min);
        if new_bound > bound {
            for &(f, i) in open.range((bound + 1, 0)..=(new_bound, u32::MAX)) {
                focal.insert((nodes[i as usize].conflicts, f, h_of[i as usize], i));
            }
            bound = new_bound;
        }
        let Some((_, f, _, idx)) = focal.pop_first() else {
            // Every node of focal was replaced by a cheaper copy that is not yet admitted.
            bound = threshold(f_min);
            for &(f, i) in open.range(..=(bound, u32::MAX)) {
                focal.insert((nodes[i as usize].conflicts, f, h_of[i as usize], i));
            }
            continue;
        };
        open.remove(&(f, idx));
        let node = &nodes[idx as usize];
        let (t, g, conf) = (node.time, node.g, node.conflicts);
        if domain.is_goal(agent, &node.state, t, constraints) {
            return done(
                LowLevelOutcome::Found(reconstruct(&nodes, idx)),
                expansions,
                f_min,
            );
        }
        if query.max_expansions.is_some_and(|m| expansions >= m) {
            return done(
                LowLevelOutcome::LimitReached(Limit::LowLevelExpansions),
                expansions,
                0,
            );
        }
        if expansions % 256 == 255 && query.deadline.is_some_and(|d| Instant::now() >= d) {
            return done(LowLevelOutcome::LimitReached(Limit::Time), expansions, 0);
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
                    let old_idx = *e.get();
                    let old = &mut nodes[old_idx as usize];
                    if (g2, conf2, t2) >= (old.g, old.conflicts, old.time) {
                        continue;
                    }
                    // A cheaper (or as cheap and less conflicting) copy replaces the old one,
                    // whether or not the old one was expanded (a reopening).
                    let old_f = f_of[old_idx as usize];
                    open.remove(&(old_f, old_idx));
                    focal.remove(&(old.conflicts, old_f, h_of[old_idx as usize], old_idx));
                    old.stale = true;
                    *e.get_mut() = new_idx;
                }
                Entry::Vacant(e) => {
                    e.insert(new_idx);
                }
            }
            let f2 = g2 + h;
            nodes.push(SearchNode {
                state: next,
                time: t2,
                g: g2,
                conflicts: conf2,
                parent: idx,
                stale: false,
            });
            f_of.push(f2);
            h_of.push(h);
            open.insert((f2, new_idx));
            if f2 <= bound {
                focal.insert((conf2, f2, h, new_idx));
            }
        }
    }
}
