//! The high level: the constraint tree.

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::rc::Rc;
use std::time::{Duration, Instant};

use crate::domain::{AgentId, Cost, Domain, Path, Time};
use crate::lowlevel::{LowLevelOutcome, LowLevelQuery, plan_agent};
use crate::mdd::Mdd;

/// What CBS minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Objective {
    /// The sum over agents of their path costs.
    #[default]
    SumOfCosts,
    /// The makespan (latest arrival time) first, then the sum of costs.
    MakespanThenSumOfCosts,
}

/// Which limit stopped a search.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Limit {
    /// [`Limits::max_nodes`] high-level nodes were generated.
    HighLevelNodes,
    /// [`Limits::time`] elapsed.
    Time,
    /// One low-level search hit [`Limits::low_level_expansions`].
    LowLevelExpansions,
}

/// Resource limits; `None` means unlimited.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Limits {
    /// The maximum number of high-level (constraint tree) nodes generated.
    pub max_nodes: Option<u64>,
    /// The maximum wall-clock time.
    pub time: Option<Duration>,
    /// The maximum number of expansions of any single low-level search.
    pub low_level_expansions: Option<u64>,
}

/// How CBS runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CbsConfig {
    /// What to minimise.
    pub objective: Objective,
    /// Resource limits.
    pub limits: Limits,
    /// Bypassing (Boyarski et al. 2015): when a child has the cost of its parent and fewer
    /// conflicts, adopt its path in the parent instead of branching.
    pub bypass: bool,
    /// Resolve cardinal conflicts first, then semi-cardinal ones (classified with MDDs; only under
    /// [`Objective::SumOfCosts`]).
    pub prioritize_conflicts: bool,
}

impl Default for CbsConfig {
    fn default() -> Self {
        CbsConfig {
            objective: Objective::SumOfCosts,
            limits: Limits::default(),
            bypass: true,
            prioritize_conflicts: true,
        }
    }
}

/// Counters of one CBS run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct Stats {
    /// High-level nodes generated (the root included).
    pub high_level_generated: u64,
    /// High-level nodes expanded (taken from the open list).
    pub high_level_expanded: u64,
    /// Low-level searches run.
    pub low_level_calls: u64,
    /// Low-level nodes expanded, over all searches.
    pub low_level_expansions: u64,
    /// Children adopted by bypassing.
    pub bypasses: u64,
    /// Wall-clock time of the run.
    pub elapsed: Duration,
}

/// A conflict-free joint plan.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct Solution<S> {
    /// `paths[a]` is agent `a`'s plan.
    pub paths: Vec<Path<S>>,
    /// The sum of the path costs.
    pub sum_of_costs: Cost,
    /// The latest arrival time.
    pub makespan: Time,
}

/// How a CBS run ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Outcome<S> {
    /// An optimal conflict-free joint plan for the objective.
    Solved(Solution<S>),
    /// No conflict-free joint plan exists (within the domain's horizons).
    Infeasible,
    /// A limit stopped the search before it could decide.
    LimitReached {
        /// The limit that was hit.
        which: Limit,
    },
}

/// The outcome of a CBS run and its statistics.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CbsResult<S> {
    /// How the run ended.
    pub outcome: Outcome<S>,
    /// What it cost.
    pub stats: Stats,
}

/// A node's MDD of one agent: not built yet (`None`), or built (`Some(None)` if it was too large).
type MddSlot<S> = Option<Rc<Option<Mdd<S>>>>;

/// High-level open list entry: (cost key, number of conflicts, node id), smallest first.
type OpenEntry = ((Cost, Cost), usize, usize);

struct CtNode<D: Domain> {
    parent: Option<usize>,
    added: Vec<(AgentId, D::Constraint)>,
    paths: Vec<Rc<Path<D::State>>>,
    sum_of_costs: Cost,
    makespan: Time,
    conflicts: Vec<D::Conflict>,
    mdds: Vec<MddSlot<D::State>>,
}

impl<D: Domain> CtNode<D> {
    fn key(&self, objective: Objective) -> (Cost, Cost) {
        match objective {
            Objective::SumOfCosts => (self.sum_of_costs, 0),
            Objective::MakespanThenSumOfCosts => (self.makespan, self.sum_of_costs),
        }
    }
}

struct Search<'d, D: Domain> {
    domain: &'d D,
    config: CbsConfig,
    deadline: Option<Instant>,
    nodes: Vec<CtNode<D>>,
    stats: Stats,
}

enum Replan<S> {
    Ok(Rc<Path<S>>),
    NoPath,
    Limit(Limit),
}

/// The largest MDD (in expansions) built for conflict classification.
const MDD_EXPANSION_CAP: u64 = 200_000;

/// Runs Conflict-Based Search on `domain`.
///
/// Returns [`Outcome::Solved`] with a joint plan that is conflict-free (per
/// [`Domain::conflicts`]) and optimal for `config.objective` under the domain's contract,
/// [`Outcome::Infeasible`] if some agent has no path at the root or the constraint tree is
/// exhausted, or [`Outcome::LimitReached`] naming the limit that stopped it. The result is
/// deterministic: it depends only on the domain's answers, never on hash or timing order (except
/// for which limit, if any, is hit).
pub fn cbs<D: Domain>(domain: &D, config: &CbsConfig) -> CbsResult<D::State> {
    let started = Instant::now();
    let mut search = Search {
        domain,
        config: *config,
        deadline: config.limits.time.map(|d| started + d),
        nodes: Vec::new(),
        stats: Stats::default(),
    };
    let outcome = search.run();
    let mut stats = search.stats;
    stats.elapsed = started.elapsed();
    CbsResult { outcome, stats }
}

impl<D: Domain> Search<'_, D> {
    fn time_first(&self) -> bool {
        self.config.objective == Objective::MakespanThenSumOfCosts
    }

    fn run(&mut self) -> Outcome<D::State> {
        let n = self.domain.num_agents();
        let mut paths: Vec<Rc<Path<D::State>>> = Vec::with_capacity(n);
        for agent in 0..n {
            match self.replan(agent, &[], &paths, 0) {
                Replan::Ok(p) => paths.push(p),
                Replan::NoPath => return Outcome::Infeasible,
                Replan::Limit(which) => return Outcome::LimitReached { which },
            }
        }
        if self.time_first() {
            let makespan = paths.iter().map(|p| p.end_time()).max().unwrap_or(0);
            if let Err(which) = self.relax_to_makespan(None, &[], &mut paths, makespan) {
                return Outcome::LimitReached { which };
            }
        }
        let root = self.make_node(None, Vec::new(), paths, vec![None; n]);
        self.nodes.push(root);
        self.stats.high_level_generated = 1;
        let mut open: BinaryHeap<Reverse<OpenEntry>> = BinaryHeap::new();
        let key = self.nodes[0].key(self.config.objective);
        open.push(Reverse((key, self.nodes[0].conflicts.len(), 0)));

        while let Some(Reverse((_, _, id))) = open.pop() {
            if self.deadline.is_some_and(|d| Instant::now() >= d) {
                return Outcome::LimitReached { which: Limit::Time };
            }
            self.stats.high_level_expanded += 1;
            'node: loop {
                if self.nodes[id].conflicts.is_empty() {
                    let node = &self.nodes[id];
                    return Outcome::Solved(Solution {
                        paths: node.paths.iter().map(|p| (**p).clone()).collect(),
                        sum_of_costs: node.sum_of_costs,
                        makespan: node.makespan,
                    });
                }
                let conflict = match self.choose_conflict(id) {
                    Ok(c) => c,
                    Err(which) => return Outcome::LimitReached { which },
                };
                let mut children = Vec::new();
                for branch in self.domain.branches(&conflict) {
                    if self
                        .config
                        .limits
                        .max_nodes
                        .is_some_and(|m| self.stats.high_level_generated >= m)
                    {
                        return Outcome::LimitReached {
                            which: Limit::HighLevelNodes,
                        };
                    }
                    let child = match self.make_child(id, branch) {
                        Ok(Some(child)) => child,
                        Ok(None) => continue,
                        Err(which) => return Outcome::LimitReached { which },
                    };
                    self.stats.high_level_generated += 1;
                    let parent = &self.nodes[id];
                    if self.config.bypass
                        && child.key(self.config.objective) == parent.key(self.config.objective)
                        && child.conflicts.len() < parent.conflicts.len()
                    {
                        self.stats.bypasses += 1;
                        // The adopted paths have the parent's optimal costs under the parent's
                        // constraints, so the parent's MDDs stay valid.
                        let parent = &mut self.nodes[id];
                        parent.paths = child.paths;
                        parent.conflicts = child.conflicts;
                        // Equal keys; under the sum of costs the makespan may still differ.
                        parent.sum_of_costs = child.sum_of_costs;
                        parent.makespan = child.makespan;
                        continue 'node;
                    }
                    children.push(child);
                }
                for child in children {
                    let cid = self.nodes.len();
                    let key = child.key(self.config.objective);
                    open.push(Reverse((key, child.conflicts.len(), cid)));
                    self.nodes.push(child);
                }
                break;
            }
        }
        Outcome::Infeasible
    }

    /// The constraints of `agent` at node `id`, root first, followed by `extra`.
    fn constraints(
        &self,
        id: Option<usize>,
        agent: AgentId,
        extra: &[(AgentId, D::Constraint)],
    ) -> Vec<D::Constraint> {
        let mut chain = Vec::new();
        let mut cur = id;
        while let Some(i) = cur {
            let node = &self.nodes[i];
            chain.push(i);
            cur = node.parent;
        }
        let mut out = Vec::new();
        for &i in chain.iter().rev() {
            for (a, c) in &self.nodes[i].added {
                if *a == agent {
                    out.push(c.clone());
                }
            }
        }
        for (a, c) in extra {
            if *a == agent {
                out.push(c.clone());
            }
        }
        out
    }

    fn replan(
        &mut self,
        agent: AgentId,
        constraints: &[D::Constraint],
        paths: &[Rc<Path<D::State>>],
        makespan_lb: Time,
    ) -> Replan<D::State> {
        let others: Vec<&Path<D::State>> = paths.iter().map(|p| &**p).collect();
        let query = LowLevelQuery {
            objective: self.config.objective,
            makespan_lb,
            max_expansions: self.config.limits.low_level_expansions,
            deadline: self.deadline,
            others: &others,
        };
        let result = plan_agent(self.domain, agent, constraints, &query);
        self.stats.low_level_calls += 1;
        self.stats.low_level_expansions += result.expansions;
        match result.outcome {
            LowLevelOutcome::Found(p) => Replan::Ok(Rc::new(p)),
            LowLevelOutcome::NoPath => Replan::NoPath,
            LowLevelOutcome::LimitReached(l) => Replan::Limit(l),
        }
    }

    /// Under the makespan objective: replans every agent that arrives before `makespan` to the
    /// cheapest path arriving by `makespan`, so that the node cost is the best
    /// (makespan, sum of costs) for its constraints (those of node `id` plus `extra`).
    fn relax_to_makespan(
        &mut self,
        id: Option<usize>,
        extra: &[(AgentId, D::Constraint)],
        paths: &mut [Rc<Path<D::State>>],
        makespan: Time,
    ) -> Result<(), Limit> {
        for agent in 0..paths.len() {
            if paths[agent].end_time() >= makespan {
                continue;
            }
            let constraints = self.constraints(id, agent, extra);
            match self.replan(agent, &constraints, paths, makespan) {
                Replan::Ok(p) => paths[agent] = p,
                // A path arriving by the makespan exists (the current one), so this cannot
                // happen unless the domain breaks its contract; keep the current path.
                Replan::NoPath => {}
                Replan::Limit(l) => return Err(l),
            }
        }
        Ok(())
    }

    fn make_node(
        &self,
        parent: Option<usize>,
        added: Vec<(AgentId, D::Constraint)>,
        paths: Vec<Rc<Path<D::State>>>,
        mdds: Vec<MddSlot<D::State>>,
    ) -> CtNode<D> {
        let refs: Vec<&Path<D::State>> = paths.iter().map(|p| &**p).collect();
        let mut conflicts = Vec::new();
        self.domain.conflicts(&refs, &mut conflicts);
        CtNode {
            parent,
            added,
            sum_of_costs: paths.iter().map(|p| p.cost).sum(),
            makespan: paths.iter().map(|p| p.end_time()).max().unwrap_or(0),
            paths,
            conflicts,
            mdds,
        }
    }

    /// The child of node `id` that adds `branch`; `Ok(None)` if some agent has no path under it.
    fn make_child(
        &mut self,
        id: usize,
        branch: Vec<(AgentId, D::Constraint)>,
    ) -> Result<Option<CtNode<D>>, Limit> {
        let mut paths = self.nodes[id].paths.clone();
        let mut mdds = self.nodes[id].mdds.clone();
        let mut agents: Vec<AgentId> = branch.iter().map(|(a, _)| *a).collect();
        agents.sort_unstable();
        agents.dedup();
        let old_makespan = self.nodes[id].makespan;
        for &agent in &agents {
            let constraints = self.constraints(Some(id), agent, &branch);
            let lb = if self.time_first() {
                paths
                    .iter()
                    .enumerate()
                    .filter(|&(a, _)| a != agent)
                    .map(|(_, p)| p.end_time())
                    .max()
                    .unwrap_or(0)
            } else {
                0
            };
            match self.replan(agent, &constraints, &paths, lb) {
                Replan::Ok(p) => paths[agent] = p,
                Replan::NoPath => return Ok(None),
                Replan::Limit(l) => return Err(l),
            }
            mdds[agent] = None;
        }
        let makespan = paths.iter().map(|p| p.end_time()).max().unwrap_or(0);
        if self.time_first() && makespan > old_makespan {
            // The other agents may now arrive later for less: give the node its true cost.
            self.relax_to_makespan(Some(id), &branch, &mut paths, makespan)?;
            for m in mdds.iter_mut() {
                *m = None;
            }
        }
        Ok(Some(self.make_node(Some(id), branch, paths, mdds)))
    }

    fn mdd(&mut self, id: usize, agent: AgentId) -> Rc<Option<Mdd<D::State>>> {
        if let Some(m) = &self.nodes[id].mdds[agent] {
            return Rc::clone(m);
        }
        let constraints = self.constraints(Some(id), agent, &[]);
        let cost = self.nodes[id].paths[agent].cost;
        let cap = self
            .config
            .limits
            .low_level_expansions
            .unwrap_or(MDD_EXPANSION_CAP)
            .min(MDD_EXPANSION_CAP);
        let mdd = Rc::new(Mdd::build(self.domain, agent, &constraints, cost, cap));
        self.nodes[id].mdds[agent] = Some(Rc::clone(&mdd));
        mdd
    }

    /// The conflict to split on: the first cardinal one, else the first semi-cardinal one, else
    /// the first one (in the domain's order).
    fn choose_conflict(&mut self, id: usize) -> Result<D::Conflict, Limit> {
        let conflicts = &self.nodes[id].conflicts;
        if !self.config.prioritize_conflicts || self.time_first() || conflicts.len() == 1 {
            return Ok(conflicts[0].clone());
        }
        let conflicts = conflicts.clone();
        let mut best: Option<(usize, usize)> = None;
        for (ci, conflict) in conflicts.iter().enumerate() {
            if self.deadline.is_some_and(|d| Instant::now() >= d) {
                return Err(Limit::Time);
            }
            let mut raised = 0;
            let branches = self.domain.branches(conflict);
            let n_branches = branches.len();
            for branch in branches {
                let mut agents: Vec<AgentId> = branch.iter().map(|(a, _)| *a).collect();
                agents.sort_unstable();
                agents.dedup();
                let mut raises = false;
                for agent in agents {
                    let mdd = self.mdd(id, agent);
                    let Some(mdd) = mdd.as_ref() else { continue };
                    let constraints = self.constraints(Some(id), agent, &branch);
                    if !mdd.has_path(self.domain, agent, &constraints) {
                        raises = true;
                        break;
                    }
                }
                if raises {
                    raised += 1;
                }
            }
            let class = if raised == n_branches {
                2
            } else {
                usize::from(raised > 0)
            };
            if best.is_none_or(|(c, _)| class > c) {
                best = Some((class, ci));
            }
            if class == 2 {
                break;
            }
        }
        Ok(conflicts[best.map_or(0, |(_, i)| i)].clone())
    }
}
