//! Optimal search: best-first on f = g + h (or on (makespan, sum of costs)), then fewer
//! conflicts, then creation order. A node's heuristic is computed when it is first taken from
//! the open list; if its f grows, it goes back and the next best is taken.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use super::config::{Bypass, ConflictSelection, Exhausted, SearchOutcome};
use super::{Child, Engine, Expansion};
use crate::domain::{Cost, Domain};

/// Open list entry: (cost key, number of conflicts, node id), smallest first.
type OpenEntry = ((Cost, Cost), u32, u32);

impl<D: Domain> Engine<'_, D> {
    fn key(&self, id: u32) -> (Cost, Cost) {
        let node = &self.tree.nodes[id as usize];
        if self.time_first() {
            (node.makespan, node.g)
        } else {
            (node.g.saturating_add(node.h), 0)
        }
    }

    fn entry(&self, id: u32) -> Reverse<OpenEntry> {
        Reverse((self.key(id), self.tree.nodes[id as usize].conflicts, id))
    }

    /// Whether the heuristic and conflict classification apply.
    fn reasons(&self) -> bool {
        !self.time_first()
    }
}

/// Runs the optimal search.
pub(crate) fn run<D: Domain>(engine: &mut Engine<'_, D>) -> SearchOutcome<D::State> {
    let root = match engine.plan_root() {
        Ok(id) => id,
        Err(outcome) => return outcome,
    };
    let mut open: BinaryHeap<Reverse<OpenEntry>> = BinaryHeap::new();
    open.push(engine.entry(root));
    engine.lower_bound = engine.key(root).0;
    match search(engine, &mut open) {
        Ok(outcome) => outcome,
        Err(which) => {
            // Every node left open bounds the optimum from below.
            if let Some(Reverse(((f, _), _, _))) = open.peek() {
                engine.lower_bound = engine.lower_bound.max(*f);
            }
            SearchOutcome::LimitReached { which }
        }
    }
}

fn search<D: Domain>(
    engine: &mut Engine<'_, D>,
    open: &mut BinaryHeap<Reverse<OpenEntry>>,
) -> Result<SearchOutcome<D::State>, Exhausted> {
    while let Some(Reverse((key, _, id))) = open.pop() {
        if engine.past_deadline() {
            open.push(Reverse((key, engine.tree.nodes[id as usize].conflicts, id)));
            return Err(Exhausted::Time);
        }
        engine.lower_bound = engine.lower_bound.max(key.0);
        let mut node = engine.expansion(id);
        if engine.reasons() && !engine.tree.nodes[id as usize].h_computed {
            let h = engine.heuristic(&node);
            let n = &mut engine.tree.nodes[id as usize];
            n.h = n.h.max(h);
            n.h_computed = true;
            engine.check_memory()?;
            let entry = engine.entry(id);
            if entry.0.0 > key && open.peek().is_some_and(|top| top.0.0 <= entry.0.0) {
                open.push(entry);
                continue;
            }
            engine.lower_bound = engine.lower_bound.max(entry.0.0.0);
        }
        engine.stats.high_level_expanded += 1;
        if let Some(outcome) = expand(engine, &mut node, open)? {
            return Ok(outcome);
        }
    }
    Ok(SearchOutcome::Infeasible)
}

/// Expands the node (bypassing as long as it can); `Some` when it is a solution.
fn expand<D: Domain>(
    engine: &mut Engine<'_, D>,
    node: &mut Expansion<D>,
    open: &mut BinaryHeap<Reverse<OpenEntry>>,
) -> Result<Option<SearchOutcome<D::State>>, Exhausted> {
    'node: loop {
        if node.conflicts.is_empty() {
            return Ok(Some(SearchOutcome::Solved(engine.solution(node))));
        }
        let classify = engine.reasons()
            && engine.config.conflict_selection == ConflictSelection::CardinalFirst;
        let conflict = engine.choose_conflict(node, classify);
        if engine.past_deadline() {
            return Err(Exhausted::Time);
        }
        let mut children: Vec<Child<D>> = Vec::new();
        for branch in engine.domain.branches(&conflict) {
            if !engine.node_budget_left() {
                return Err(Exhausted::HighLevelNodes);
            }
            let Some(child) = engine.make_child(node, branch)? else {
                continue;
            };
            engine.stats.high_level_generated += 1;
            let parent = &engine.tree.nodes[node.id as usize];
            let same_cost = if engine.time_first() {
                (child.makespan, child.g) == (parent.makespan, parent.g)
            } else {
                child.g == parent.g
            };
            if engine.config.bypass == Bypass::On
                && same_cost
                && child.conflicts.len() < node.conflicts.len()
            {
                engine.bypass(node, child);
                continue 'node;
            }
            children.push(child);
        }
        let parent = &engine.tree.nodes[node.id as usize];
        let parent_f = parent.g.saturating_add(parent.h);
        for child in children {
            // Path-max: the child's f is at least its parent's.
            let h = parent_f.saturating_sub(child.g);
            let cid = engine.add_child(node.id, child, h);
            open.push(engine.entry(cid));
        }
        engine.check_memory()?;
        return Ok(None);
    }
}
