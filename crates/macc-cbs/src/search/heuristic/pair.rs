//! The two-agent sub-problem of the dependency heuristics: a small best-first CBS over two agents
//! under their constraints at a node, starting from their current (optimal) paths. It returns a
//! proven lower bound on the pair's optimal sum of costs: the optimum when it finishes, the least
//! cost of its open list when its node limit, the deadline or a low-level limit stops it.

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::rc::Rc;
use std::time::Instant;

use crate::Objective;
use crate::domain::{AgentId, Cost, Domain, Path, Unsupported};
use crate::lowlevel::{LowLevelOutcome, LowLevelQuery, plan_agent};

/// The sub-problem of agents `agents[0]` and `agents[1]`.
pub(crate) struct PairProblem<'d, D: Domain> {
    pub(crate) domain: &'d D,
    pub(crate) agents: [AgentId; 2],
    /// The agents' constraints at the node.
    pub(crate) constraints: [Vec<D::Constraint>; 2],
    /// Their optimal paths under those constraints.
    pub(crate) paths: [Rc<Path<D::State>>; 2],
    pub(crate) node_limit: u64,
    pub(crate) max_expansions: Option<u64>,
    pub(crate) deadline: Option<Instant>,
}

/// What the sub-problem proved.
pub(crate) struct PairSolved {
    /// A lower bound on the pair's optimal sum of costs.
    pub(crate) lower_bound: Cost,
    /// Whether a limit stopped the search (the bound is then not the optimum).
    pub(crate) cut_short: bool,
    pub(crate) low_level_calls: u64,
    pub(crate) low_level_expansions: u64,
}

struct PairNode<D: Domain> {
    constraints: [Vec<D::Constraint>; 2],
    paths: [Rc<Path<D::State>>; 2],
    conflicts: Vec<D::Conflict>,
}

impl<D: Domain> PairProblem<'_, D> {
    fn conflicts(&self, paths: &[Rc<Path<D::State>>; 2]) -> Result<Vec<D::Conflict>, Unsupported> {
        let mut out = Vec::new();
        self.domain.pair_conflicts(
            self.agents[0],
            &paths[0],
            self.agents[1],
            &paths[1],
            &mut out,
        )?;
        Ok(out)
    }

    /// Solves the sub-problem; [`Unsupported`] if the domain has no pairwise conflicts.
    pub(crate) fn solve(self) -> Result<PairSolved, Unsupported> {
        let mut solved = PairSolved {
            lower_bound: 0,
            cut_short: false,
            low_level_calls: 0,
            low_level_expansions: 0,
        };
        let root_conflicts = self.conflicts(&self.paths)?;
        let mut nodes: Vec<PairNode<D>> = vec![PairNode {
            constraints: self.constraints.clone(),
            paths: self.paths.clone(),
            conflicts: root_conflicts,
        }];
        let cost = |n: &PairNode<D>| n.paths[0].cost + n.paths[1].cost;
        let mut open: BinaryHeap<Reverse<(Cost, usize, usize)>> = BinaryHeap::new();
        open.push(Reverse((cost(&nodes[0]), nodes[0].conflicts.len(), 0)));
        let mut generated = 1u64;
        while let Some(Reverse((g, _, id))) = open.pop() {
            if nodes[id].conflicts.is_empty() {
                solved.lower_bound = g;
                return Ok(solved);
            }
            let stop = |solved: &mut PairSolved| {
                solved.lower_bound = g;
                solved.cut_short = true;
            };
            if generated >= self.node_limit || self.deadline.is_some_and(|d| Instant::now() >= d) {
                stop(&mut solved);
                return Ok(solved);
            }
            let conflict = nodes[id].conflicts[0].clone();
            for branch in self.domain.branches(&conflict) {
                let mut child = PairNode {
                    constraints: nodes[id].constraints.clone(),
                    paths: nodes[id].paths.clone(),
                    conflicts: Vec::new(),
                };
                let mut slots: Vec<usize> = Vec::new();
                let mut foreign = false;
                for (agent, c) in &branch {
                    match self.agents.iter().position(|a| a == agent) {
                        Some(i) => {
                            child.constraints[i].push(c.clone());
                            slots.push(i);
                        }
                        None => foreign = true,
                    }
                }
                if foreign {
                    // A branch on a third agent: the pair alone cannot follow it.
                    stop(&mut solved);
                    return Ok(solved);
                }
                slots.sort_unstable();
                slots.dedup();
                let mut feasible = true;
                for &i in &slots {
                    let mut query = LowLevelQuery::new(Objective::SumOfCosts);
                    query.max_expansions = self.max_expansions;
                    query.deadline = self.deadline;
                    let result =
                        plan_agent(self.domain, self.agents[i], &child.constraints[i], &query);
                    solved.low_level_calls += 1;
                    solved.low_level_expansions += result.expansions;
                    match result.outcome {
                        LowLevelOutcome::Found(p) => child.paths[i] = Rc::new(p),
                        LowLevelOutcome::NoPath => {
                            feasible = false;
                            break;
                        }
                        LowLevelOutcome::LimitReached(_) => {
                            // The pair's optimum is at least the parent's cost.
                            stop(&mut solved);
                            return Ok(solved);
                        }
                    }
                }
                if !feasible {
                    continue;
                }
                child.conflicts = self.conflicts(&child.paths)?;
                generated += 1;
                open.push(Reverse((cost(&child), child.conflicts.len(), nodes.len())));
                nodes.push(child);
            }
        }
        // No joint plan of the two within their horizons: keep the bound of the current paths
        // (the main search finds the node infeasible on its own).
        solved.lower_bound = self.paths[0].cost + self.paths[1].cost;
        solved.cut_short = true;
        Ok(solved)
    }
}
