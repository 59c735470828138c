//! Conflict classification with MDDs: a conflict is cardinal when every branch raises the cost
//! of one of its agents, semi-cardinal when some do. The MDD of an agent depends only on its
//! constraints and cost, so it is cached by the node that last constrained the agent and shared
//! by all the nodes below it.

use std::rc::Rc;

use hashbrown::HashMap;

use super::{Engine, Expansion};
use crate::domain::{AgentId, Domain, NodeView, Path};
use crate::mdd::Mdd;

/// The largest MDD (in expansions) built for conflict classification.
const MDD_EXPANSION_CAP: u64 = 200_000;

/// The class of a conflict, least urgent first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum ConflictClass {
    NonCardinal,
    SemiCardinal,
    Cardinal,
}

/// An MDD shared by the nodes that give its agent the same constraints; `None` when it was too
/// large to build.
type SharedMdd<S> = Rc<Option<Mdd<S>>>;

/// MDDs by (agent, owner node, cost).
pub(crate) struct MddCache<S> {
    map: HashMap<(AgentId, u32, u64), SharedMdd<S>>,
    pub(crate) bytes: u64,
}

impl<S> Default for MddCache<S> {
    fn default() -> Self {
        MddCache {
            map: HashMap::new(),
            bytes: 0,
        }
    }
}

/// The agents a conflict involves: those of its branches, sorted.
pub(crate) fn conflict_agents<D: Domain>(domain: &D, conflict: &D::Conflict) -> Vec<AgentId> {
    let mut agents: Vec<AgentId> = domain
        .branches(conflict)
        .iter()
        .flat_map(|b| b.iter().map(|(a, _)| *a))
        .collect();
    agents.sort_unstable();
    agents.dedup();
    agents
}

impl<D: Domain> Engine<'_, D> {
    fn mdd(&mut self, node: &Expansion<D>, agent: AgentId) -> SharedMdd<D::State> {
        let owner = self.tree.owner(node.id, agent);
        let cost = node.plan.paths[agent].cost;
        if let Some(m) = self.mdds.map.get(&(agent, owner, cost)) {
            return Rc::clone(m);
        }
        let constraints = self.tree.constraints(Some(node.id), agent, &[]);
        let cap = self
            .config
            .limits
            .low_level_expansions
            .unwrap_or(MDD_EXPANSION_CAP)
            .min(MDD_EXPANSION_CAP);
        let mdd = Mdd::build(self.domain, agent, &constraints, cost, cap, self.deadline);
        self.mdds.bytes += 64 + mdd.as_ref().map_or(0, Mdd::bytes);
        let mdd = Rc::new(mdd);
        self.mdds.map.insert((agent, owner, cost), Rc::clone(&mdd));
        mdd
    }

    /// The class of `conflict` at the node being expanded.
    pub(crate) fn classify(
        &mut self,
        node: &Expansion<D>,
        conflict: &D::Conflict,
    ) -> ConflictClass {
        let branches = self.domain.branches(conflict);
        let n_branches = branches.len();
        let mut raised = 0;
        for branch in branches {
            let mut agents: Vec<AgentId> = branch.iter().map(|(a, _)| *a).collect();
            agents.sort_unstable();
            agents.dedup();
            let mut raises = false;
            for agent in agents {
                let mdd = self.mdd(node, agent);
                let Some(mdd) = mdd.as_ref() else { continue };
                let constraints = self.tree.constraints(Some(node.id), agent, &branch);
                if !mdd.has_path(self.domain, agent, &constraints) {
                    raises = true;
                    break;
                }
            }
            if raises {
                raised += 1;
            }
        }
        if raised == n_branches {
            ConflictClass::Cardinal
        } else if raised > 0 {
            ConflictClass::SemiCardinal
        } else {
            ConflictClass::NonCardinal
        }
    }

    /// The conflict of the node to split: the best by (class, the domain's
    /// [`conflict_rank`](Domain::conflict_rank)), the first in the domain's order among equals,
    /// each conflict replaced by the domain's symmetry conflict where it gives one (rectangle,
    /// corridor). Without cardinal-first selection, the first conflict (or its symmetry
    /// conflict). Stops classifying at the deadline (then the best so far).
    pub(crate) fn choose_conflict(&mut self, node: &Expansion<D>, classify: bool) -> D::Conflict {
        if !classify {
            return self.refined(node, &node.conflicts[0]);
        }
        let mut best: Option<((ConflictClass, u32), D::Conflict)> = None;
        for ci in 0..node.conflicts.len() {
            if self.past_deadline() {
                break;
            }
            let conflict = self.refined(node, &node.conflicts[ci]);
            let class = self.classify(node, &conflict);
            let key = (class, self.domain.conflict_rank(&conflict));
            if best.as_ref().is_none_or(|(k, _)| key > *k) {
                best = Some((key, conflict));
            }
        }
        match best {
            Some((_, c)) => c,
            None => node.conflicts[0].clone(),
        }
    }

    /// The domain's symmetry conflict for `conflict`, or `conflict` itself.
    fn refined(&mut self, node: &Expansion<D>, conflict: &D::Conflict) -> D::Conflict {
        let reasoning = self.config.symmetry;
        if !reasoning.any() || self.time_first() {
            return conflict.clone();
        }
        let paths: Vec<&Path<D::State>> = node.plan.paths.iter().map(|p| &**p).collect();
        let tree = &self.tree;
        let constraints = |agent: AgentId| tree.constraints(Some(node.id), agent, &[]);
        let view = NodeView::new(&paths, &constraints);
        match self.domain.symmetry_conflict(conflict, reasoning, &view) {
            Some(c) => {
                self.stats.symmetry_conflicts += 1;
                c
            }
            None => conflict.clone(),
        }
    }
}
