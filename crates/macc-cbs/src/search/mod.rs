//! The high level: the constraint tree searched best-first (optimal) or with focal lists
//! (bounded-suboptimal), with bypassing, conflict classification and admissible heuristics.
//!
//! `config` holds the typed configuration and outcome; `tree` the constraint tree with its
//! parent-sharing storage; `classify` the MDDs and conflict classes; `heuristic` CG/DG/WDG;
//! `optimal` and `bounded` the two search loops over the engine defined here.

mod bounded;
mod classify;
pub(crate) mod config;
mod heuristic;
mod optimal;
mod tree;

use std::rc::Rc;
use std::time::Instant;

use crate::domain::{AgentId, ConflictDetection, Cost, Domain, Path, Time};
use crate::lowlevel::{LowLevelOutcome, LowLevelQuery, plan_agent};
use crate::{Objective, Solution, Stats};

use classify::MddCache;
use config::{Bound, Exhausted, SearchConfig, SearchOutcome, SearchResult, Suboptimality};
use heuristic::PairCache;
use tree::{JointPlan, Node, ROOT_PARENT, Replanned, Tree};

/// Runs Conflict-Based Search on `domain` under `config`.
///
/// Returns [`SearchOutcome::Solved`] with a conflict-free joint plan (per
/// [`Domain::conflicts`]) that is optimal for `config.objective` under [`Bound::Optimal`], or
/// whose sum of costs is at most `w` × [`SearchResult::lower_bound`] under a bounded search;
/// [`SearchOutcome::Infeasible`] if some agent has no path at the root or the constraint tree
/// is exhausted; or [`SearchOutcome::LimitReached`] naming the budget that ran out. The result
/// is deterministic: it depends only on the domain's answers, never on hash or timing order
/// (except for which limit, if any, is hit).
pub fn search<D: Domain>(domain: &D, config: &SearchConfig) -> SearchResult<D::State> {
    let started = Instant::now();
    let mut engine = Engine {
        domain,
        config: *config,
        deadline: config.limits.time.map(|d| started + d),
        tree: Tree::new(),
        mdds: MddCache::default(),
        pairs: PairCache::default(),
        stats: Stats::default(),
        lower_bound: 0,
    };
    let outcome = if config.objective == Objective::SumOfCosts && config.bound != Bound::Optimal {
        bounded::run(&mut engine)
    } else {
        optimal::run(&mut engine)
    };
    let mut stats = engine.stats;
    stats.peak_memory_bytes = stats.peak_memory_bytes.max(engine.bytes());
    let lower_bound = engine.lower_bound;
    // Freeing the tree is part of the run's time.
    drop(engine);
    stats.elapsed = started.elapsed();
    SearchResult {
        outcome,
        lower_bound,
        stats,
    }
}

/// The state shared by both search loops.
pub(crate) struct Engine<'d, D: Domain> {
    pub(crate) domain: &'d D,
    pub(crate) config: SearchConfig,
    pub(crate) deadline: Option<Instant>,
    pub(crate) tree: Tree<D>,
    pub(crate) mdds: MddCache<D::State>,
    pub(crate) pairs: PairCache,
    pub(crate) stats: Stats,
    /// The best proven lower bound so far.
    pub(crate) lower_bound: Cost,
}

/// A replanned path and its lower bound, or why there is none.
pub(crate) enum Replan<S> {
    Ok(Rc<Path<S>>, Cost),
    NoPath,
    Limit(Exhausted),
}

/// The node being expanded: its joint plan and its conflicts.
pub(crate) struct Expansion<D: Domain> {
    pub(crate) id: u32,
    pub(crate) plan: JointPlan<D::State>,
    pub(crate) conflicts: Vec<D::Conflict>,
    /// The two agents of each conflict under [`ConflictDetection::Pairwise`] (else empty).
    pub(crate) pairs: Vec<[AgentId; 2]>,
}

/// A node's conflicts and the two agents of each (see [`Engine::detect`]).
pub(crate) type Found<'a, D> = (&'a [<D as Domain>::Conflict], &'a [[AgentId; 2]]);

/// A child before it joins the tree.
pub(crate) struct Child<D: Domain> {
    pub(crate) added: Vec<(AgentId, D::Constraint)>,
    pub(crate) replanned: Vec<Replanned<D::State>>,
    pub(crate) plan: JointPlan<D::State>,
    pub(crate) conflicts: Vec<D::Conflict>,
    pub(crate) pairs: Vec<[AgentId; 2]>,
    pub(crate) g: Cost,
    pub(crate) lower_bound: Cost,
    pub(crate) makespan: Time,
}

impl<'d, D: Domain> Engine<'d, D> {
    pub(crate) fn time_first(&self) -> bool {
        self.config.objective == Objective::MakespanThenSumOfCosts
    }

    /// The factor of the low level's focal search (1 in optimal search).
    fn low_level_factor(&self) -> Suboptimality {
        if self.time_first() {
            Suboptimality::OPTIMAL
        } else {
            self.config.bound.suboptimality()
        }
    }

    /// The bytes held by the tree and the caches.
    pub(crate) fn bytes(&self) -> u64 {
        self.tree.bytes + self.mdds.bytes + self.pairs.bytes()
    }

    /// Records the memory in use; `Err` once it passes the budget.
    pub(crate) fn check_memory(&mut self) -> Result<(), Exhausted> {
        let bytes = self.bytes();
        self.stats.peak_memory_bytes = self.stats.peak_memory_bytes.max(bytes);
        match self.config.limits.memory_bytes {
            Some(m) if bytes > m => Err(Exhausted::Memory),
            _ => Ok(()),
        }
    }

    pub(crate) fn past_deadline(&self) -> bool {
        self.deadline.is_some_and(|d| Instant::now() >= d)
    }

    pub(crate) fn node_budget_left(&self) -> bool {
        self.config
            .limits
            .max_nodes
            .is_none_or(|m| self.stats.high_level_generated < m)
    }

    /// Plans `agent` under `constraints` against the other agents' `paths` (for tie-breaking)
    /// with the low level of the search's bound.
    pub(crate) fn replan(
        &mut self,
        agent: AgentId,
        constraints: &[D::Constraint],
        paths: &[Rc<Path<D::State>>],
        makespan_lb: Time,
        factor: Suboptimality,
    ) -> Replan<D::State> {
        let others: Vec<&Path<D::State>> = paths.iter().map(|p| &**p).collect();
        let query = LowLevelQuery {
            objective: self.config.objective,
            makespan_lb,
            max_expansions: self.config.limits.low_level_expansions,
            deadline: self.deadline,
            others: &others,
            suboptimality: factor,
        };
        let result = plan_agent(self.domain, agent, constraints, &query);
        self.stats.low_level_calls += 1;
        self.stats.low_level_expansions += result.expansions;
        match result.outcome {
            LowLevelOutcome::Found(p) => Replan::Ok(Rc::new(p), result.lower_bound),
            LowLevelOutcome::NoPath => Replan::NoPath,
            LowLevelOutcome::LimitReached(l) => Replan::Limit(l.into()),
        }
    }

    pub(crate) fn conflicts_of(&self, paths: &[Rc<Path<D::State>>]) -> Vec<D::Conflict> {
        let refs: Vec<&Path<D::State>> = paths.iter().map(|p| &**p).collect();
        let mut conflicts = Vec::new();
        self.domain.conflicts(&refs, &mut conflicts);
        conflicts
    }

    /// The conflicts of the joint plan `paths` and, under [`ConflictDetection::Pairwise`],
    /// the pair of each: those of `parent` (conflicts and pairs) not involving an agent of
    /// `changed`, plus the pairwise conflicts of the agents of `changed`; without a parent or
    /// pairwise detection, a scan of the whole plan (and no pairs without pairwise detection).
    pub(crate) fn detect(
        &self,
        paths: &[Rc<Path<D::State>>],
        parent: Option<Found<'_, D>>,
        changed: &[AgentId],
    ) -> (Vec<D::Conflict>, Vec<[AgentId; 2]>) {
        if self.domain.conflict_detection() != ConflictDetection::Pairwise {
            return (self.conflicts_of(paths), Vec::new());
        }
        let n = paths.len();
        let mut conflicts = Vec::new();
        let mut pairs = Vec::new();
        let mut is_changed = vec![false; n];
        match parent {
            Some((found, found_pairs)) if found.len() == found_pairs.len() => {
                for &a in changed {
                    is_changed[a] = true;
                }
                for (c, &[a, b]) in found.iter().zip(found_pairs) {
                    if !is_changed[a] && !is_changed[b] {
                        conflicts.push(c.clone());
                        pairs.push([a, b]);
                    }
                }
            }
            _ => {
                // The whole plan: one joint scan, each conflict's pair from its branches.
                let conflicts = self.conflicts_of(paths);
                let mut pairs = Vec::with_capacity(conflicts.len());
                for c in &conflicts {
                    match classify::conflict_agents(self.domain, c)[..] {
                        [a, b] => pairs.push([a, b]),
                        _ => return (conflicts, Vec::new()),
                    }
                }
                return (conflicts, pairs);
            }
        }
        let mut out = Vec::new();
        for a in 0..n {
            if !is_changed[a] {
                continue;
            }
            for (b, &b_changed) in is_changed.iter().enumerate() {
                // A pair of two changed agents is scanned once, from its lower agent.
                if b == a || (b_changed && b < a) {
                    continue;
                }
                let (x, y) = (a.min(b), a.max(b));
                out.clear();
                if self
                    .domain
                    .pair_conflicts(x, &paths[x], y, &paths[y], &mut out)
                    .is_err()
                {
                    return (self.conflicts_of(paths), Vec::new());
                }
                pairs.extend(std::iter::repeat_n([x, y], out.len()));
                conflicts.append(&mut out);
            }
        }
        (conflicts, pairs)
    }

    /// Plans the root; `Err` with the outcome if the search ends there.
    pub(crate) fn plan_root(&mut self) -> Result<u32, SearchOutcome<D::State>> {
        let n = self.domain.num_agents();
        let factor = self.low_level_factor();
        let mut paths: Vec<Rc<Path<D::State>>> = Vec::with_capacity(n);
        let mut lower_bounds = Vec::with_capacity(n);
        for agent in 0..n {
            match self.replan(agent, &[], &paths, 0, factor) {
                Replan::Ok(p, lb) => {
                    paths.push(p);
                    lower_bounds.push(lb);
                }
                Replan::NoPath => return Err(SearchOutcome::Infeasible),
                Replan::Limit(which) => return Err(SearchOutcome::LimitReached { which }),
            }
        }
        if self.time_first() {
            let makespan = paths.iter().map(|p| p.end_time()).max().unwrap_or(0);
            self.relax_to_makespan(None, &[], &mut paths, makespan)
                .map_err(|which| SearchOutcome::LimitReached { which })?;
        }
        let conflicts = self.conflicts_of(&paths);
        let node = Node {
            parent: ROOT_PARENT,
            added: Vec::new(),
            g: paths.iter().map(|p| p.cost).sum(),
            lower_bound: lower_bounds.iter().sum(),
            makespan: paths.iter().map(|p| p.end_time()).max().unwrap_or(0),
            replanned: paths
                .into_iter()
                .zip(lower_bounds)
                .enumerate()
                .map(|(agent, (path, lower_bound))| Replanned {
                    agent,
                    path,
                    lower_bound,
                })
                .collect(),
            h: 0,
            h_computed: false,
            conflicts: conflicts.len() as u32,
        };
        self.stats.high_level_generated = 1;
        let id = self.tree.push(node);
        self.check_memory()
            .map_err(|which| SearchOutcome::LimitReached { which })?;
        Ok(id)
    }

    /// The joint plan and conflicts of node `id`.
    pub(crate) fn expansion(&self, id: u32) -> Expansion<D> {
        let plan = self.tree.joint_plan(id, self.domain.num_agents());
        let (conflicts, pairs) = self.detect(&plan.paths, None, &[]);
        Expansion {
            id,
            plan,
            conflicts,
            pairs,
        }
    }

    /// Under the makespan objective: replans every agent that arrives before `makespan` to the
    /// cheapest path arriving by `makespan`, so that the node cost is the best
    /// (makespan, sum of costs) for its constraints (those of node `id` plus `extra`). Returns
    /// the agents replanned.
    fn relax_to_makespan(
        &mut self,
        id: Option<u32>,
        extra: &[(AgentId, D::Constraint)],
        paths: &mut [Rc<Path<D::State>>],
        makespan: Time,
    ) -> Result<Vec<AgentId>, Exhausted> {
        let mut changed = Vec::new();
        for agent in 0..paths.len() {
            if paths[agent].end_time() >= makespan {
                continue;
            }
            let constraints = self.tree.constraints(id, agent, extra);
            match self.replan(agent, &constraints, paths, makespan, Suboptimality::OPTIMAL) {
                Replan::Ok(p, _) => {
                    if p != paths[agent] {
                        paths[agent] = p;
                        changed.push(agent);
                    }
                }
                // A path arriving by the makespan exists (the current one), so this cannot
                // happen unless the domain breaks its contract; keep the current path.
                Replan::NoPath => {}
                Replan::Limit(l) => return Err(l),
            }
        }
        Ok(changed)
    }

    /// The child of the node being expanded that adds `branch`; `Ok(None)` if some agent has
    /// no path under it.
    pub(crate) fn make_child(
        &mut self,
        parent: &Expansion<D>,
        branch: Vec<(AgentId, D::Constraint)>,
    ) -> Result<Option<Child<D>>, Exhausted> {
        let mut paths = parent.plan.paths.clone();
        let mut lower_bounds = parent.plan.lower_bounds.clone();
        let mut agents: Vec<AgentId> = branch.iter().map(|(a, _)| *a).collect();
        agents.sort_unstable();
        agents.dedup();
        let old_makespan = self.tree.nodes[parent.id as usize].makespan;
        let factor = self.low_level_factor();
        let mut changed = Vec::new();
        for &agent in &agents {
            let constraints = self.tree.constraints(Some(parent.id), agent, &branch);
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
            match self.replan(agent, &constraints, &paths, lb, factor) {
                Replan::Ok(p, lower) => {
                    paths[agent] = p;
                    lower_bounds[agent] = lower;
                    changed.push(agent);
                }
                Replan::NoPath => return Ok(None),
                Replan::Limit(l) => return Err(l),
            }
        }
        let makespan = paths.iter().map(|p| p.end_time()).max().unwrap_or(0);
        if self.time_first() && makespan > old_makespan {
            // The other agents may now arrive later for less: give the node its true cost.
            for agent in self.relax_to_makespan(Some(parent.id), &branch, &mut paths, makespan)? {
                lower_bounds[agent] = paths[agent].cost;
                changed.push(agent);
            }
        }
        changed.sort_unstable();
        changed.dedup();
        let replanned = changed
            .into_iter()
            .map(|agent| Replanned {
                agent,
                path: Rc::clone(&paths[agent]),
                lower_bound: lower_bounds[agent],
            })
            .collect::<Vec<_>>();
        let (conflicts, pairs) = self.detect(
            &paths,
            Some((&parent.conflicts, &parent.pairs)),
            &replanned
                .iter()
                .map(|r: &Replanned<D::State>| r.agent)
                .collect::<Vec<_>>(),
        );
        Ok(Some(Child {
            added: branch,
            replanned,
            g: paths.iter().map(|p| p.cost).sum(),
            lower_bound: lower_bounds.iter().sum(),
            makespan,
            plan: JointPlan {
                paths,
                lower_bounds,
            },
            conflicts,
            pairs,
        }))
    }

    /// Adds `child` (of `parent`) to the tree with heuristic `h`; returns its id.
    pub(crate) fn add_child(&mut self, parent: u32, child: Child<D>, h: Cost) -> u32 {
        self.tree.push(Node {
            parent,
            added: child.added,
            replanned: child.replanned,
            g: child.g,
            lower_bound: child.lower_bound,
            makespan: child.makespan,
            h,
            h_computed: false,
            conflicts: child.conflicts.len() as u32,
        })
    }

    /// Gives the node being expanded the paths of `child` (bypassing): the node keeps its
    /// constraints, and its heuristic stays admissible (its cost is unchanged or lower).
    pub(crate) fn bypass(&mut self, parent: &mut Expansion<D>, child: Child<D>) {
        self.stats.bypasses += 1;
        let node = &mut self.tree.nodes[parent.id as usize];
        node.g = child.g;
        node.makespan = child.makespan;
        node.conflicts = child.conflicts.len() as u32;
        // The parent's lower bounds stay: they bound its own (weaker) constraints.
        let replanned = child
            .replanned
            .into_iter()
            .map(|r| Replanned {
                lower_bound: parent.plan.lower_bounds[r.agent],
                ..r
            })
            .collect();
        self.tree.adopt(parent.id, replanned);
        parent.plan.paths = child.plan.paths;
        parent.conflicts = child.conflicts;
        parent.pairs = child.pairs;
    }

    /// The solution of the node being expanded (conflict-free).
    pub(crate) fn solution(&self, parent: &Expansion<D>) -> Solution<D::State> {
        let node = &self.tree.nodes[parent.id as usize];
        Solution {
            paths: parent.plan.paths.iter().map(|p| (**p).clone()).collect(),
            sum_of_costs: node.g,
            makespan: node.makespan,
        }
    }
}
