//! Multi-valued decision diagrams: every optimal path of one agent, used to classify conflicts.

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::time::Instant;

use hashbrown::HashMap;

use crate::domain::{AgentId, Cost, Domain, Time};
use crate::lowlevel::raised;

/// The (state, time) nodes and transitions lying on some path of minimal cost `cost` for one agent
/// under its constraints.
#[derive(Debug)]
pub(crate) struct Mdd<S> {
    nodes: Vec<MddNode<S>>,
}

#[derive(Debug)]
struct MddNode<S> {
    state: S,
    time: Time,
    goal: bool,
    succ: Vec<u32>,
}

impl<S: Clone + Eq + std::hash::Hash> Mdd<S> {
    /// Builds the MDD of `agent` for paths of cost exactly `cost` (the optimal cost under
    /// `constraints`). `None` if more than `max_expansions` nodes would be expanded or the
    /// `deadline` passes.
    pub(crate) fn build<D: Domain<State = S>>(
        domain: &D,
        agent: AgentId,
        constraints: &[D::Constraint],
        cost: Cost,
        max_expansions: u64,
        deadline: Option<Instant>,
    ) -> Option<Self> {
        let horizon = domain.horizon(agent, constraints);
        let (start, t0) = domain.start(agent);
        let mut index: HashMap<(S, Time), u32> = HashMap::new();
        let mut states: Vec<(S, Time)> = Vec::new();
        let mut g: Vec<Cost> = Vec::new();
        let mut done: Vec<bool> = Vec::new();
        let mut goal: Vec<bool> = Vec::new();
        let mut edges: Vec<Vec<(u32, Cost)>> = Vec::new();
        let mut open = BinaryHeap::new();
        let mut succ = Vec::new();
        let mut expansions = 0u64;

        let end = domain.earliest_end(agent, constraints);
        let heuristic = |s: &S, t: Time| raised(domain.heuristic(agent, s, t), end, t);
        let h0 = heuristic(&start, t0)?;
        if h0 > cost || t0 > horizon {
            return Some(Mdd { nodes: Vec::new() });
        }
        index.insert((start.clone(), t0), 0);
        states.push((start, t0));
        g.push(0);
        done.push(false);
        goal.push(false);
        edges.push(Vec::new());
        open.push(Reverse((0, 0u32)));

        while let Some(Reverse((gu, u))) = open.pop() {
            let ui = u as usize;
            if done[ui] || gu != g[ui] {
                continue;
            }
            done[ui] = true;
            let (su, tu) = states[ui].clone();
            if gu == cost && domain.is_goal(agent, &su, tu, constraints) {
                goal[ui] = true;
            }
            if tu >= horizon {
                continue;
            }
            expansions += 1;
            if expansions > max_expansions
                || (expansions % 256 == 255 && deadline.is_some_and(|d| Instant::now() >= d))
            {
                return None;
            }
            succ.clear();
            domain.successors(agent, &su, tu, &mut succ);
            for (sv, c) in succ.drain(..) {
                if !domain.transition_allowed(agent, &su, &sv, tu, constraints) {
                    continue;
                }
                let gv = gu + c;
                let Some(h) = heuristic(&sv, tu + 1) else {
                    continue;
                };
                if gv + h > cost {
                    continue;
                }
                let key = (sv, tu + 1);
                let v = match index.get(&key) {
                    Some(&v) => v,
                    None => {
                        let v = states.len() as u32;
                        index.insert(key.clone(), v);
                        states.push(key);
                        g.push(Cost::MAX);
                        done.push(false);
                        goal.push(false);
                        edges.push(Vec::new());
                        v
                    }
                };
                edges[ui].push((v, c));
                if gv < g[v as usize] {
                    g[v as usize] = gv;
                    open.push(Reverse((gv, v)));
                }
            }
        }

        // Backward pass in decreasing time: a node is on an optimal path if it is an accepted goal
        // of cost `cost` or has a tight transition to such a node.
        let mut order: Vec<u32> = (0..states.len() as u32)
            .filter(|&v| done[v as usize])
            .collect();
        order.sort_by_key(|&v| Reverse(states[v as usize].1));
        let mut on = goal.clone();
        let mut tight: Vec<Vec<u32>> = vec![Vec::new(); states.len()];
        for &u in &order {
            let ui = u as usize;
            for &(v, c) in &edges[ui] {
                let vi = v as usize;
                if on[vi] && g[ui] + c == g[vi] {
                    tight[ui].push(v);
                    on[ui] = true;
                }
            }
        }
        let mut remap = vec![u32::MAX; states.len()];
        let mut nodes = Vec::new();
        // Node 0 (the start) first, then in discovery order.
        for (i, &is_on) in on.iter().enumerate() {
            if is_on {
                remap[i] = nodes.len() as u32;
                nodes.push(MddNode {
                    state: states[i].0.clone(),
                    time: states[i].1,
                    goal: goal[i],
                    succ: Vec::new(),
                });
            }
        }
        for (i, succs) in tight.into_iter().enumerate() {
            if remap[i] != u32::MAX {
                nodes[remap[i] as usize].succ =
                    succs.into_iter().map(|v| remap[v as usize]).collect();
            }
        }
        if !on[0] {
            nodes.clear();
        }
        Some(Mdd { nodes })
    }

    /// The bytes the MDD holds.
    pub(crate) fn bytes(&self) -> u64 {
        self.nodes
            .iter()
            .map(|n| size_of::<MddNode<S>>() + n.succ.len() * size_of::<u32>())
            .sum::<usize>() as u64
    }

    /// Whether some path of the MDD satisfies all of `constraints` (the agent's constraints plus
    /// the new ones of a branch). `false` means the branch raises the agent's cost.
    pub(crate) fn has_path<D: Domain<State = S>>(
        &self,
        domain: &D,
        agent: AgentId,
        constraints: &[D::Constraint],
    ) -> bool {
        if self.nodes.is_empty() {
            return false;
        }
        let mut seen = vec![false; self.nodes.len()];
        let mut stack = vec![0u32];
        seen[0] = true;
        while let Some(u) = stack.pop() {
            let n = &self.nodes[u as usize];
            if n.goal && domain.is_goal(agent, &n.state, n.time, constraints) {
                return true;
            }
            for &v in &n.succ {
                let m = &self.nodes[v as usize];
                if !seen[v as usize]
                    && domain.transition_allowed(agent, &n.state, &m.state, n.time, constraints)
                {
                    seen[v as usize] = true;
                    stack.push(v);
                }
            }
        }
        false
    }
}
