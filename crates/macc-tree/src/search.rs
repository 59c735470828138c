//! Local search over spanning trees (the paper's stated future work).
//!
//! The state is a spanning tree of `G` rooted at `S`; its cost is the number of block operations
//! of the plan the inner loop would generate from it, i.e. the sum over nodes of the total
//! variation of their marker lists (the plan is only generated for the final tree). A move
//! re-parents one cell: it detaches the cell with its subtree and hangs it from another neighbour in
//! `G` that is not inside that subtree — the edge swap that removes the cell's parent edge and adds
//! the new one. Every spanning tree is reachable by such moves. Marker lists depend only on a
//! node's subtree, so after a move only the ancestors of the old and the new parent are rebuilt,
//! and a rebuild stops early where a list comes out unchanged.
//!
//! Acceptance is simulated annealing with a geometric temperature schedule over the iteration
//! budget and a seeded ChaCha8 generator, so the result is a function of the goal, the start tree
//! and the options — unless a time limit stops the search first. The best tree seen is returned.

use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::SearchOptions;
use crate::markers::{Tree, construct_list, variation};
use crate::trees::usefulness;
use crate::workspace::{NONE, Workspace};

/// What the search did, reported with the plan.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct SearchStats {
    /// Operations of the start tree's plan (RMST).
    pub start_operations: u64,
    /// Operations of the best tree's plan (the plan returned).
    pub best_operations: u64,
    /// Iterations run (moves proposed).
    pub iterations: u64,
    /// Moves accepted.
    pub accepted: u64,
    /// Times a new best tree was found.
    pub improvements: u64,
    /// Whether the time limit stopped the search before its iteration budget.
    pub timed_out: bool,
}

struct State<'a> {
    ws: &'a Workspace,
    parent: Vec<u32>,
    children: Vec<Vec<u32>>,
    lists: Vec<Vec<u32>>,
    cost: Vec<u64>,
    total: u64,
    /// Undo log of the current move: (node, previous list, previous cost).
    undo: Vec<(u32, Vec<u32>, u64)>,
    scratch: Vec<u32>,
}

impl<'a> State<'a> {
    fn new(ws: &'a Workspace, tree: &Tree) -> Self {
        let lists = crate::markers::build_all_lists(tree, &ws.heights);
        let cost: Vec<u64> = lists.iter().map(|l| variation(l)).collect();
        let total = cost.iter().sum();
        Self {
            ws,
            parent: tree.parent.clone(),
            children: tree.children.clone(),
            lists,
            cost,
            total,
            undo: Vec::new(),
            scratch: Vec::new(),
        }
    }

    /// Whether `candidate` lies in the subtree of `node`.
    fn in_subtree(&self, node: u32, mut candidate: u32) -> bool {
        while candidate != NONE {
            if candidate == node {
                return true;
            }
            candidate = self.parent[candidate as usize];
        }
        false
    }

    /// Rebuilds the lists from `start` up to the root, stopping where nothing changes.
    fn refresh_upwards(&mut self, start: u32) {
        let mut n = start;
        while n != NONE {
            let i = n as usize;
            let kids = self.children[i]
                .iter()
                .map(|&c| self.lists[c as usize].as_slice());
            construct_list(self.ws.heights[i], kids, &mut self.scratch);
            if self.scratch == self.lists[i] {
                return;
            }
            let new_cost = variation(&self.scratch);
            let old = std::mem::replace(&mut self.lists[i], self.scratch.clone());
            self.undo.push((n, old, self.cost[i]));
            self.total = self.total - self.cost[i] + new_cost;
            self.cost[i] = new_cost;
            n = self.parent[i];
        }
    }

    fn reparent(&mut self, node: u32, to: u32) {
        let from = self.parent[node as usize];
        let kids = &mut self.children[from as usize];
        let at = kids.iter().position(|&c| c == node).unwrap_or(kids.len());
        if at < kids.len() {
            kids.remove(at);
        }
        self.children[to as usize].push(node);
        self.parent[node as usize] = to;
    }

    /// Applies a move and returns the previous parent.
    fn apply(&mut self, node: u32, to: u32) -> u32 {
        self.undo.clear();
        let from = self.parent[node as usize];
        self.reparent(node, to);
        self.refresh_upwards(from);
        self.refresh_upwards(to);
        from
    }

    fn revert(&mut self, node: u32, from: u32) {
        while let Some((n, list, cost)) = self.undo.pop() {
            let i = n as usize;
            self.total = self.total - self.cost[i] + cost;
            self.cost[i] = cost;
            self.lists[i] = list;
        }
        self.reparent(node, from);
    }
}

/// Runs the local search from `start` and returns the best tree found with its statistics.
pub(crate) fn local_search(
    ws: &Workspace,
    start: &Tree,
    options: &SearchOptions,
) -> (Tree, SearchStats) {
    let began = Instant::now();
    let mut state = State::new(ws, start);
    let mut stats = SearchStats {
        start_operations: state.total,
        best_operations: state.total,
        iterations: 0,
        accepted: 0,
        improvements: 0,
        timed_out: false,
    };
    let mut best_parent = state.parent.clone();
    if ws.cells() == 0 || options.iterations == 0 {
        return (Tree::from_parents(ws.reservoir(), best_parent), stats);
    }
    // Moves are drawn mostly among the cells some tower's shadow reaches (and their neighbours),
    // where re-parenting can change the plan; one in ten among all cells.
    let shadow = usefulness(ws);
    let mut near: Vec<u32> = Vec::new();
    let mut adjacency = Vec::new();
    for n in 0..ws.cells() as u32 {
        ws.neighbors(n, &mut adjacency);
        let lit = shadow[n as usize] > 0.0
            || adjacency
                .iter()
                .any(|&m| m != ws.reservoir() && shadow[m as usize] > 0.0);
        if lit {
            near.push(n);
        }
    }
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    let t0 = options.initial_temperature.max(1e-9);
    let t1 = options.final_temperature.clamp(1e-9, t0);
    let ratio = t1 / t0;
    let iterations = options.iterations;
    for it in 0..iterations {
        if it % 256 == 0
            && let Some(limit) = options.time_limit
            && began.elapsed() >= limit
        {
            stats.timed_out = true;
            break;
        }
        stats.iterations += 1;
        let node = if near.is_empty() || rng.random_range(0..10) == 0 {
            rng.random_range(0..ws.cells() as u32)
        } else {
            near[rng.random_range(0..near.len())]
        };
        ws.neighbors(node, &mut adjacency);
        let current = state.parent[node as usize];
        adjacency.retain(|&m| m != current);
        if adjacency.is_empty() {
            continue;
        }
        let to = adjacency[rng.random_range(0..adjacency.len())];
        if state.in_subtree(node, to) {
            continue;
        }
        let before = state.total;
        let from = state.apply(node, to);
        let after = state.total;
        let accept = after <= before || {
            let temperature = t0 * ratio.powf(it as f64 / iterations as f64);
            let delta = (after - before) as f64;
            rng.random::<f64>() < (-delta / temperature).exp()
        };
        if accept {
            stats.accepted += 1;
            if after < stats.best_operations {
                stats.best_operations = after;
                stats.improvements += 1;
                best_parent.clone_from(&state.parent);
            }
        } else {
            state.revert(node, from);
        }
    }
    (Tree::from_parents(ws.reservoir(), best_parent), stats)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Heightmap;
    use crate::markers::build_all_lists;
    use crate::trees::reweighted_minimum_spanning_tree;

    #[test]
    fn incremental_cost_matches_full_rebuild() {
        let goal = Heightmap::parse("3 0 2\n0 0 4\n1 5 0\n").unwrap();
        let ws = Workspace::new(&goal).unwrap();
        let tree = reweighted_minimum_spanning_tree(&ws);
        let mut state = State::new(&ws, &tree);
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut adjacency = Vec::new();
        let mut moves = 0;
        for _ in 0..400 {
            let node = rng.random_range(0..ws.cells() as u32);
            ws.neighbors(node, &mut adjacency);
            let to = adjacency[rng.random_range(0..adjacency.len())];
            if to == state.parent[node as usize] || state.in_subtree(node, to) {
                continue;
            }
            let before = state.total;
            let from = state.apply(node, to);
            let rebuilt = Tree::from_parents(ws.reservoir(), state.parent.clone());
            assert_eq!(rebuilt.top_down().len(), ws.nodes(), "still spanning");
            let full: u64 = build_all_lists(&rebuilt, &ws.heights)
                .iter()
                .map(|l| variation(l))
                .sum();
            assert_eq!(state.total, full);
            if rng.random_range(0..2) == 0 {
                state.revert(node, from);
                assert_eq!(state.total, before);
            }
            moves += 1;
        }
        assert!(moves > 100);
    }
}
