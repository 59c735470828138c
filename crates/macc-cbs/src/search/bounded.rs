//! Bounded-suboptimal search under the sum of costs: ECBS and EECBS at the high level.
//!
//! Every open node is in three ordered sets: `cleanup` by its lower bound (the sum of its
//! agents' low-level lower bounds), `open` by its estimate f̂ (its cost under ECBS; its cost
//! plus the learnt cost still to pay for its conflicts under EECBS), and, once f̂ is within `w`
//! of the least f̂ seen, `focal` by fewer conflicts. A node is taken from focal if its cost is
//! within `w` of the least lower bound, else the best of `open` if it is, else the best of
//! `cleanup`. A conflict-free node is returned only if its cost is within `w` of the least lower
//! bound; otherwise its agents are replanned optimally, which makes its bound tight, and it goes
//! back. So the sum of costs returned is at most `w` times a proven lower bound.

use std::collections::BTreeSet;

use super::config::{Bound, Bypass, Exhausted, SearchOutcome, Suboptimality};
use super::tree::Replanned;
use super::{Engine, Expansion, Replan};
use crate::domain::{Cost, Domain};

/// f̂ is kept in fixed point with this many units per unit of cost.
const FIXED: f64 = 1024.0;

/// The three ordered sets of open nodes.
#[derive(Default)]
struct Lists {
    cleanup: BTreeSet<(Cost, u32)>,
    open: BTreeSet<(u64, u32)>,
    focal: BTreeSet<(u32, u64, Cost, u32)>,
    /// f̂ of each node (fixed point), by id.
    f_hat: Vec<u64>,
    /// The focal threshold reached so far (fixed point).
    threshold: u64,
}

/// The online estimate of the cost still to pay per conflict (EECBS).
#[derive(Default)]
struct Estimate {
    /// Σ over expansions of the cost increase of the best child.
    cost_error: f64,
    /// Σ over expansions of the conflicts its best child has beyond one fewer than its parent.
    distance_error: f64,
    samples: u64,
}

impl Estimate {
    /// The estimated cost still to pay for a node with `conflicts` conflicts.
    fn cost_to_go(&self, conflicts: u32) -> f64 {
        if self.samples == 0 {
            return 0.0;
        }
        let per_step = self.cost_error / self.samples as f64;
        let distance = self.distance_error / self.samples as f64;
        let d = f64::from(conflicts);
        if distance < 1.0 {
            d * per_step / (1.0 - distance)
        } else {
            d * per_step
        }
    }
}

impl Lists {
    fn insert(&mut self, id: u32, lower_bound: Cost, g: Cost, f_hat: u64, conflicts: u32) {
        if self.f_hat.len() <= id as usize {
            self.f_hat.resize(id as usize + 1, 0);
        }
        self.f_hat[id as usize] = f_hat;
        self.cleanup.insert((lower_bound, id));
        self.open.insert((f_hat, id));
        if f_hat <= self.threshold {
            self.focal.insert((conflicts, f_hat, g, id));
        }
    }

    fn remove(&mut self, id: u32, lower_bound: Cost, g: Cost, conflicts: u32) {
        let f_hat = self.f_hat[id as usize];
        self.cleanup.remove(&(lower_bound, id));
        self.open.remove(&(f_hat, id));
        self.focal.remove(&(conflicts, f_hat, g, id));
    }
}

/// Runs ECBS or EECBS (per `engine.config.bound`).
pub(crate) fn run<D: Domain>(engine: &mut Engine<'_, D>) -> SearchOutcome<D::State> {
    let root = match engine.plan_root() {
        Ok(id) => id,
        Err(outcome) => return outcome,
    };
    let mut lists = Lists::default();
    let mut estimate = Estimate::default();
    insert(engine, &mut lists, &estimate, root);
    match search(engine, &mut lists, &mut estimate) {
        Ok(outcome) => outcome,
        Err(which) => {
            if let Some(&(lb, _)) = lists.cleanup.first() {
                engine.lower_bound = engine.lower_bound.max(lb);
            }
            SearchOutcome::LimitReached { which }
        }
    }
}

fn w<D: Domain>(engine: &Engine<'_, D>) -> Suboptimality {
    engine.config.bound.suboptimality()
}

fn insert<D: Domain>(engine: &Engine<'_, D>, lists: &mut Lists, estimate: &Estimate, id: u32) {
    let node = &engine.tree.nodes[id as usize];
    let f_hat = match engine.config.bound {
        Bound::Eecbs(_) => node.g as f64 + estimate.cost_to_go(node.conflicts),
        Bound::Optimal | Bound::Ecbs(_) => node.g as f64,
    };
    let f_hat = (f_hat * FIXED).round() as u64;
    if lists.open.is_empty() && lists.threshold == 0 {
        lists.threshold = focal_threshold(engine, f_hat);
    }
    lists.insert(id, node.lower_bound, node.g, f_hat, node.conflicts);
}

fn focal_threshold<D: Domain>(engine: &Engine<'_, D>, f_hat_min: u64) -> u64 {
    ((f_hat_min as f64) * w(engine).factor()).floor() as u64
}

/// Raises the focal threshold to `w` × the least f̂ of open, admitting the nodes it reaches.
fn update_focal<D: Domain>(engine: &Engine<'_, D>, lists: &mut Lists) {
    let Some(&(f_min, _)) = lists.open.first() else {
        return;
    };
    let threshold = focal_threshold(engine, f_min);
    if threshold <= lists.threshold {
        return;
    }
    let admitted: Vec<(u64, u32)> = lists
        .open
        .range((lists.threshold + 1, 0)..=(threshold, u32::MAX))
        .copied()
        .collect();
    for (f_hat, id) in admitted {
        let node = &engine.tree.nodes[id as usize];
        lists.focal.insert((node.conflicts, f_hat, node.g, id));
    }
    lists.threshold = threshold;
}

/// The node to expand next, per the EECBS rule; `None` when nothing is open.
fn select<D: Domain>(engine: &mut Engine<'_, D>, lists: &mut Lists) -> Option<u32> {
    update_focal(engine, lists);
    let &(lb_min, best_lb) = lists.cleanup.first()?;
    engine.lower_bound = engine.lower_bound.max(lb_min);
    let bound = w(engine).bound(lb_min);
    let g = |id: u32| engine.tree.nodes[id as usize].g;
    let chosen = match (lists.focal.first(), lists.open.first()) {
        (Some(&(_, _, cost, id)), _) if cost <= bound => id,
        (_, Some(&(_, id))) if g(id) <= bound => id,
        _ => best_lb,
    };
    let node = &engine.tree.nodes[chosen as usize];
    let (lb, cost, conflicts) = (node.lower_bound, node.g, node.conflicts);
    lists.remove(chosen, lb, cost, conflicts);
    Some(chosen)
}

fn search<D: Domain>(
    engine: &mut Engine<'_, D>,
    lists: &mut Lists,
    estimate: &mut Estimate,
) -> Result<SearchOutcome<D::State>, Exhausted> {
    while let Some(id) = select(engine, lists) {
        if engine.past_deadline() {
            let node = &engine.tree.nodes[id as usize];
            lists.cleanup.insert((node.lower_bound, id));
            return Err(Exhausted::Time);
        }
        let mut node = engine.expansion(id);
        if node.conflicts.is_empty() {
            let lb_min = lists
                .cleanup
                .first()
                .map_or(Cost::MAX, |&(lb, _)| lb)
                .min(engine.tree.nodes[id as usize].lower_bound);
            if engine.tree.nodes[id as usize].g <= w(engine).bound(lb_min) {
                engine.lower_bound = engine.lower_bound.max(lb_min);
                return Ok(SearchOutcome::Solved(engine.solution(&node)));
            }
            tighten(engine, &node)?;
            insert(engine, lists, estimate, id);
            continue;
        }
        engine.stats.high_level_expanded += 1;
        expand(engine, &mut node, lists, estimate)?;
    }
    Ok(SearchOutcome::Infeasible)
}

/// Replans optimally every agent of a conflict-free node whose path costs more than its lower
/// bound, so that its lower bound becomes its cost (the paths may then conflict).
fn tighten<D: Domain>(engine: &mut Engine<'_, D>, node: &Expansion<D>) -> Result<(), Exhausted> {
    let mut replanned = Vec::new();
    for (agent, path) in node.plan.paths.iter().enumerate() {
        if path.cost <= node.plan.lower_bounds[agent] {
            continue;
        }
        let constraints = engine.tree.constraints(Some(node.id), agent, &[]);
        match engine.replan(
            agent,
            &constraints,
            &node.plan.paths,
            0,
            Suboptimality::OPTIMAL,
        ) {
            Replan::Ok(p, lb) => replanned.push(Replanned {
                agent,
                path: p,
                lower_bound: lb,
            }),
            // The current path satisfies the constraints, so a path exists.
            Replan::NoPath => {}
            Replan::Limit(l) => return Err(l),
        }
    }
    let mut paths = node.plan.paths.clone();
    for r in &replanned {
        paths[r.agent] = r.path.clone();
    }
    let changed: Vec<_> = replanned.iter().map(|r| r.agent).collect();
    let (found, _) = engine.detect(&paths, Some((&node.conflicts, &node.pairs)), &changed);
    let conflicts = found.len() as u32;
    let n = &mut engine.tree.nodes[node.id as usize];
    for r in &replanned {
        n.g = n.g - node.plan.paths[r.agent].cost + r.path.cost;
        n.lower_bound = n.lower_bound - node.plan.lower_bounds[r.agent] + r.lower_bound;
    }
    n.conflicts = conflicts;
    engine.tree.adopt(node.id, replanned);
    engine.check_memory()
}

fn expand<D: Domain>(
    engine: &mut Engine<'_, D>,
    node: &mut Expansion<D>,
    lists: &mut Lists,
    estimate: &mut Estimate,
) -> Result<(), Exhausted> {
    'node: loop {
        if node.conflicts.is_empty() {
            // Bypassing made it conflict-free: it goes back to be checked against the bound.
            insert(engine, lists, estimate, node.id);
            return Ok(());
        }
        let conflict = engine.choose_conflict(node, false);
        let mut children = Vec::new();
        for branch in engine.domain.branches(&conflict) {
            if !engine.node_budget_left() {
                return Err(Exhausted::HighLevelNodes);
            }
            let Some(child) = engine.make_child(node, branch)? else {
                continue;
            };
            engine.stats.high_level_generated += 1;
            let parent_g = engine.tree.nodes[node.id as usize].g;
            if engine.config.bypass == Bypass::On
                && child.g <= parent_g
                && child.conflicts.len() < node.conflicts.len()
            {
                engine.bypass(node, child);
                continue 'node;
            }
            children.push(child);
        }
        // Online learning (EECBS): the best child's cost increase and conflicts left.
        let parent = &engine.tree.nodes[node.id as usize];
        let (parent_g, parent_d) = (parent.g, parent.conflicts);
        if let Some(best) = children.iter().min_by_key(|c| (c.g, c.conflicts.len())) {
            estimate.samples += 1;
            estimate.cost_error += best.g.saturating_sub(parent_g) as f64;
            estimate.distance_error +=
                best.conflicts.len() as f64 - (f64::from(parent_d) - 1.0).max(0.0);
        }
        for child in children {
            let cid = engine.add_child(node.id, child, 0);
            insert(engine, lists, estimate, cid);
        }
        return engine.check_memory();
    }
}
