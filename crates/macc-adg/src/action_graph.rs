//! The action dependency graph of a sequence ([`ActionGraph`]) and what is computed on it:
//! its conflicts, transitive reduction, rounds, longest paths, summary and Graphviz text;
//! `assemble` makes it from the trips chosen for the sequence.

use crate::footprint::Footprint;
use crate::trips::TripSet;
use macc_world::{BlockAction, Cell, Rotation, Trip, World};
use petgraph::graph::{DiGraph, NodeIndex};
use serde::Serialize;
use std::fmt::Write as _;
use std::rc::Rc;

/// The numbers the `macc` JSON reports about a graph (RULES.md §7).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct AdgSummary {
    /// Number of abstract actions (nodes).
    pub actions: usize,
    /// Edges after transitive reduction.
    pub edges: usize,
    /// Edges before transitive reduction (all pairwise conflicts).
    pub conflict_edges: usize,
    /// Number of rounds (source layers).
    pub rounds: usize,
    /// Size of the largest round.
    pub largest_round: usize,
    /// Longest path, counted in actions (equal to `rounds`).
    pub critical_path: usize,
    /// Longest path, weighted by each action's trip cost (primitive actions).
    pub critical_path_steps: u64,
}

/// The action dependency graph of a sequence. See the crate documentation for the edge rule
/// and its guarantee.
#[derive(Clone, Debug)]
pub struct ActionGraph {
    start: World,
    end: World,
    actions: Vec<BlockAction>,
    trips: Vec<Trip>,
    footprints: Vec<Footprint>,
    /// Transitively reduced; node `i` has weight `i`, edges go from lower to higher indices.
    graph: DiGraph<usize, ()>,
    /// All pairwise conflicts `i → j`, as sorted predecessor lists.
    conflict_preds: Vec<Vec<usize>>,
    /// Round (source layer) of each action.
    round_of: Vec<usize>,
    /// Step-weighted longest path ending at each action, and the predecessor it comes from.
    longest_steps: Vec<(u64, Option<usize>)>,
}

/// The graph of a sequence whose trips are chosen: conflicts, reduction, rounds, longest paths.
pub(crate) fn assemble(
    start: &World,
    end: World,
    actions: &[BlockAction],
    set: TripSet,
) -> ActionGraph {
    let trips: Vec<Trip> = set.trips.into_iter().map(Rc::unwrap_or_clone).collect();
    let footprints: Vec<Footprint> = set
        .footprints
        .into_iter()
        .map(Rc::unwrap_or_clone)
        .collect();
    let n = actions.len();
    let mut conflict_preds = vec![Vec::new(); n];
    let mut conflict_succs = vec![Vec::new(); n];
    for j in 0..n {
        for i in 0..j {
            if footprints[i].conflicts_with(&footprints[j]) {
                conflict_preds[j].push(i);
                conflict_succs[i].push(j);
            }
        }
    }

    let reduced = transitive_reduction(&conflict_succs);
    let mut graph = DiGraph::with_capacity(n, reduced.iter().map(Vec::len).sum());
    for i in 0..n {
        graph.add_node(i);
    }
    for (i, succs) in reduced.iter().enumerate() {
        for &j in succs {
            graph.add_edge(NodeIndex::new(i), NodeIndex::new(j), ());
        }
    }

    // Indices are a topological order, so one forward pass gives layers and longest paths.
    let mut round_of = vec![0usize; n];
    let mut longest_steps: Vec<(u64, Option<usize>)> = Vec::with_capacity(n);
    for j in 0..n {
        let mut best: (u64, Option<usize>) = (0, None);
        for &i in &conflict_preds[j] {
            round_of[j] = round_of[j].max(round_of[i] + 1);
            if best.1.is_none() || longest_steps[i].0 > best.0 {
                best = (longest_steps[i].0, Some(i));
            }
        }
        longest_steps.push((best.0 + trips[j].cost(), best.1));
    }

    ActionGraph {
        start: start.clone(),
        end,
        actions: actions.to_vec(),
        trips,
        footprints,
        graph,
        conflict_preds,
        round_of,
        longest_steps,
    }
}

/// Transitive reduction of a DAG whose edges go from lower to higher indices, given as sorted
/// successor lists. Successors of `i` are visited in increasing order, so every path
/// `i → k → … → j` has its `k < j` visited first: `j` is then already in `reach(i)` and the
/// edge `i → j` is redundant; otherwise it is kept.
fn transitive_reduction(succs: &[Vec<usize>]) -> Vec<Vec<usize>> {
    let n = succs.len();
    let words = n.div_ceil(64);
    let mut reach = vec![vec![0u64; words]; n];
    let mut kept = vec![Vec::new(); n];
    for i in (0..n).rev() {
        let (lo, hi) = reach.split_at_mut(i + 1);
        let ri = &mut lo[i];
        for &j in &succs[i] {
            if ri[j >> 6] >> (j & 63) & 1 == 1 {
                continue;
            }
            kept[i].push(j);
            ri[j >> 6] |= 1 << (j & 63);
            for (a, b) in ri.iter_mut().zip(&hi[j - i - 1]) {
                *a |= b;
            }
        }
    }
    kept
}

impl ActionGraph {
    /// The world the sequence starts from.
    pub fn start_world(&self) -> &World {
        &self.start
    }

    /// The world after the whole sequence (the same for every topological order).
    pub fn final_world(&self) -> &World {
        &self.end
    }

    /// The abstract actions, in sequence order (node `i` is `actions()[i]`).
    pub fn actions(&self) -> &[BlockAction] {
        &self.actions
    }

    /// Number of actions (nodes).
    pub fn len(&self) -> usize {
        self.actions.len()
    }

    /// Whether the graph has no actions.
    pub fn is_empty(&self) -> bool {
        self.actions.is_empty()
    }

    /// For each action, its single-robot trip in the world after the actions before it in
    /// sequence (the shortest, or one a few actions longer chosen for parallelism; crate
    /// documentation, "Choosing the trips"). Each stays valid in every topological order.
    pub fn trips(&self) -> &[Trip] {
        &self.trips
    }

    /// The transitively reduced graph: node `i` (weight `i`) is action `i`, and every edge
    /// `i → j` has `i < j`.
    pub fn graph(&self) -> &DiGraph<usize, ()> {
        &self.graph
    }

    /// The direct parents of action `i` in the reduced graph, ascending. Every action that must
    /// precede `i` is an ancestor through these.
    pub fn predecessors(&self, i: usize) -> Vec<usize> {
        self.neighbours(i, petgraph::Direction::Incoming)
    }

    /// The direct children of action `i` in the reduced graph, ascending.
    pub fn successors(&self, i: usize) -> Vec<usize> {
        self.neighbours(i, petgraph::Direction::Outgoing)
    }

    fn neighbours(&self, i: usize, dir: petgraph::Direction) -> Vec<usize> {
        let mut v: Vec<usize> = self
            .graph
            .neighbors_directed(NodeIndex::new(i), dir)
            .map(NodeIndex::index)
            .collect();
        v.sort_unstable();
        v
    }

    /// Every earlier action that conflicts with action `i` (the unreduced edges), ascending.
    pub fn conflict_predecessors(&self, i: usize) -> &[usize] {
        &self.conflict_preds[i]
    }

    /// Number of edges of the reduced graph.
    pub fn edge_count(&self) -> usize {
        self.graph.edge_count()
    }

    /// Number of unreduced conflict edges.
    pub fn conflict_edge_count(&self) -> usize {
        self.conflict_preds.iter().map(Vec::len).sum()
    }

    /// The cells action `i` changes (`C_i`), in dense index order.
    pub fn changed_cells(&self, i: usize) -> Vec<Cell> {
        self.footprints[i].changed.cells()
    }

    /// The in-world cells whose state action `i`'s trip and block action read (`D_i`).
    pub fn dependency_cells(&self, i: usize) -> Vec<Cell> {
        self.footprints[i].depends.cells()
    }

    /// The round (source layer) of action `i`: 0 without parents, else one more than its
    /// latest parent.
    pub fn round_of(&self, i: usize) -> usize {
        self.round_of[i]
    }

    /// The source layers: round 0 = the actions without parents; remove them and repeat. Each
    /// round is ascending.
    pub fn rounds(&self) -> Vec<Vec<usize>> {
        let mut rounds: Vec<Vec<usize>> = vec![Vec::new(); self.round_count()];
        for (i, &r) in self.round_of.iter().enumerate() {
            rounds[r].push(i);
        }
        rounds
    }

    /// Number of rounds (0 for an empty sequence).
    pub fn round_count(&self) -> usize {
        self.round_of.iter().max().map_or(0, |&r| r + 1)
    }

    /// Size of the largest round (0 for an empty sequence).
    pub fn largest_round(&self) -> usize {
        self.rounds().iter().map(Vec::len).max().unwrap_or(0)
    }

    /// Longest path counted in actions (0 for an empty sequence); equals the number of rounds.
    pub fn critical_path_actions(&self) -> usize {
        self.round_count()
    }

    /// Longest path weighted by each action's trip cost (its number of primitive actions).
    pub fn critical_path_steps(&self) -> u64 {
        self.longest_steps
            .iter()
            .map(|&(s, _)| s)
            .max()
            .unwrap_or(0)
    }

    /// A path of the graph achieving [`ActionGraph::critical_path_steps`], first action first
    /// (the lowest-indexed end when there are ties). Trip costs are positive, so a redundant
    /// edge never lies on a longest path: consecutive actions are joined by reduced edges.
    pub fn critical_path(&self) -> Vec<usize> {
        let best = self.critical_path_steps();
        let Some(mut at) = self.longest_steps.iter().position(|&(s, _)| s == best) else {
            return Vec::new();
        };
        let mut path = vec![at];
        while let Some(p) = self.longest_steps[at].1 {
            path.push(p);
            at = p;
        }
        path.reverse();
        path
    }

    /// Whether `order` is a permutation of the actions that respects every edge.
    pub fn is_topological_order(&self, order: &[usize]) -> bool {
        let n = self.len();
        let mut position = vec![usize::MAX; n];
        for (p, &a) in order.iter().enumerate() {
            if a >= n || position[a] != usize::MAX {
                return false;
            }
            position[a] = p;
        }
        order.len() == n
            && self
                .graph
                .edge_indices()
                .filter_map(|e| self.graph.edge_endpoints(e))
                .all(|(a, b)| position[a.index()] < position[b.index()])
    }

    /// The numbers reported with a plan.
    pub fn summary(&self) -> AdgSummary {
        AdgSummary {
            actions: self.len(),
            edges: self.edge_count(),
            conflict_edges: self.conflict_edge_count(),
            rounds: self.round_count(),
            largest_round: self.largest_round(),
            critical_path: self.critical_path_actions(),
            critical_path_steps: self.critical_path_steps(),
        }
    }

    /// The reduced graph in Graphviz DOT: one node per action labelled with its index, ADD or
    /// REMOVE, length, rotation, centre and trip cost; the nodes of a round share a rank.
    pub fn to_dot(&self) -> String {
        let mut out = String::from("digraph adg {\n  rankdir=TB;\n  node [shape=box];\n");
        for (i, (action, trip)) in self.actions.iter().zip(&self.trips).enumerate() {
            let (kind, b) = match action {
                BlockAction::Add(b) => ("ADD", b),
                BlockAction::Remove(b) => ("REMOVE", b),
            };
            let r = match b.rotation {
                Rotation::AlongX => 0,
                Rotation::AlongY => 1,
            };
            let c = b.centre;
            let _ = writeln!(
                out,
                "  a{i} [label=\"{i}: {kind} L{} r{r} ({}, {}, {})\\ntrip {} steps\"];",
                b.length,
                c.x,
                c.y,
                c.z,
                trip.cost()
            );
        }
        for (r, round) in self.rounds().iter().enumerate() {
            let names: Vec<String> = round.iter().map(|i| format!("a{i};")).collect();
            let _ = writeln!(
                out,
                "  {{ rank=same; /* round {r} */ {} }}",
                names.join(" ")
            );
        }
        let mut edges: Vec<(usize, usize)> = self
            .graph
            .edge_indices()
            .filter_map(|e| self.graph.edge_endpoints(e))
            .map(|(a, b)| (a.index(), b.index()))
            .collect();
        edges.sort_unstable();
        for (a, b) in edges {
            let _ = writeln!(out, "  a{a} -> a{b};");
        }
        out.push_str("}\n");
        out
    }
}
