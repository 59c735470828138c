//! The admissible high-level heuristics: CG (cardinal conflict graph), DG (pairwise dependency
//! graph) and WDG (weighted dependency graph), each the minimum (edge-weighted) vertex cover of
//! its graph over the agents. The pairwise sub-problems of DG/WDG are solved by a small CBS
//! (`pair`) and memoised by the two agents' constraint sets; `cover` holds the vertex covers.

mod cover;
mod pair;

use std::collections::BTreeMap;

use hashbrown::HashMap;

use super::classify::{ConflictClass, conflict_agents};
use super::config::HighLevelHeuristic;
use super::{Engine, Expansion};
use crate::domain::{AgentId, Cost, Domain};

/// The high-level nodes of one pairwise sub-problem.
const PAIR_NODE_LIMIT: u64 = 64;

/// The extra cost of each pairwise sub-problem solved so far, by (agent a, owner of a's
/// constraints, agent b, owner of b's constraints, a's cost, b's cost).
#[derive(Default)]
pub(crate) struct PairCache {
    map: HashMap<(AgentId, u32, AgentId, u32, Cost, Cost), Cost>,
}

impl PairCache {
    pub(crate) fn bytes(&self) -> u64 {
        (self.map.capacity() * (size_of::<(AgentId, u32, AgentId, u32, Cost, Cost)>() + 16)) as u64
    }
}

impl<D: Domain> Engine<'_, D> {
    /// The heuristic of the node being expanded (0 when the configuration has none). Stops
    /// adding edges at the deadline (a cover of fewer edges is still admissible).
    pub(crate) fn heuristic(&mut self, node: &Expansion<D>) -> Cost {
        let kind = self.config.heuristic;
        if kind == HighLevelHeuristic::Zero || node.conflicts.is_empty() {
            return 0;
        }
        // The conflicts of each pair of agents, in the domain's order.
        let mut pairs: BTreeMap<(AgentId, AgentId), Vec<usize>> = BTreeMap::new();
        for (ci, conflict) in node.conflicts.iter().enumerate() {
            if let [a, b] = conflict_agents(self.domain, conflict)[..] {
                pairs.entry((a, b)).or_default().push(ci);
            }
        }
        let mut edges: Vec<(AgentId, AgentId, Cost)> = Vec::new();
        for (&(a, b), conflicts) in &pairs {
            if self.past_deadline() {
                break;
            }
            let weight = match kind {
                HighLevelHeuristic::Zero => 0,
                HighLevelHeuristic::Cardinal => self.cardinal_edge(node, conflicts),
                HighLevelHeuristic::Dependency | HighLevelHeuristic::WeightedDependency => {
                    self.dependency_edge(node, a, b, conflicts, kind)
                }
            };
            if weight > 0 {
                edges.push((a, b, weight));
            }
        }
        cover::min_cover(&edges)
    }

    /// 1 if some conflict of the pair is cardinal, else 0.
    fn cardinal_edge(&mut self, node: &Expansion<D>, conflicts: &[usize]) -> Cost {
        for &ci in conflicts {
            if self.classify(node, &node.conflicts[ci]) == ConflictClass::Cardinal {
                return 1;
            }
        }
        0
    }

    /// The extra cost of the pair's sub-problem (WDG), or whether there is any (DG); CG's edge
    /// when the domain has no pairwise conflicts.
    fn dependency_edge(
        &mut self,
        node: &Expansion<D>,
        a: AgentId,
        b: AgentId,
        conflicts: &[usize],
        kind: HighLevelHeuristic,
    ) -> Cost {
        let (pa, pb) = (&node.plan.paths[a], &node.plan.paths[b]);
        let key = (
            a,
            self.tree.owner(node.id, a),
            b,
            self.tree.owner(node.id, b),
            pa.cost,
            pb.cost,
        );
        if let Some(&w) = self.pairs.map.get(&key) {
            return w;
        }
        let cardinal = self.cardinal_edge(node, conflicts);
        if kind == HighLevelHeuristic::Dependency && cardinal == 1 {
            self.pairs.map.insert(key, 1);
            return 1;
        }
        let ca = self.tree.constraints(Some(node.id), a, &[]);
        let cb = self.tree.constraints(Some(node.id), b, &[]);
        let sub = pair::PairProblem {
            domain: self.domain,
            agents: [a, b],
            constraints: [ca, cb],
            paths: [pa.clone(), pb.clone()],
            node_limit: PAIR_NODE_LIMIT,
            max_expansions: self.config.limits.low_level_expansions,
            deadline: self.deadline,
        };
        let Ok(solved) = sub.solve() else {
            // The domain has no pairwise conflicts: CG's edge (not memoised by pair).
            return cardinal;
        };
        self.stats.low_level_calls += solved.low_level_calls;
        self.stats.low_level_expansions += solved.low_level_expansions;
        let extra = solved
            .lower_bound
            .saturating_sub(pa.cost + pb.cost)
            .max(cardinal);
        let w = if kind == HighLevelHeuristic::Dependency {
            extra.min(1)
        } else {
            extra
        };
        if !solved.cut_short {
            self.pairs.map.insert(key, w);
        }
        w
    }
}
