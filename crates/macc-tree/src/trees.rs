//! The outer loop's spanning trees: row by row, minimum spanning tree and reweighted minimum
//! spanning tree (Algorithm 7), all rooted at the reservoir `S`.

use crate::markers::Tree;
use crate::workspace::{NONE, Workspace};

/// Row by row: every workspace row is a path, its first cell (column 0) hangs from `S`.
pub(crate) fn row_by_row(ws: &Workspace) -> Tree {
    let mut parent = vec![NONE; ws.nodes()];
    for r in 0..ws.rows {
        for c in 0..ws.cols {
            parent[ws.node(r, c) as usize] = if c == 0 {
                ws.reservoir()
            } else {
                ws.node(r, c - 1)
            };
        }
    }
    Tree::from_parents(ws.reservoir(), parent)
}

/// Minimum spanning tree of `G` for edge weights `|w(u) − w(v)|`, edges to `S` weighing 0.
/// Kruskal; ties keep the order of [`Workspace::edges`].
pub(crate) fn minimum_spanning_tree(ws: &Workspace) -> Tree {
    let s = ws.reservoir();
    let weights: Vec<u32> = ws
        .edges()
        .iter()
        .map(|&(u, v)| {
            if u == s || v == s {
                0
            } else {
                ws.heights[u as usize].abs_diff(ws.heights[v as usize])
            }
        })
        .collect();
    kruskal(ws, |a, b| weights[a].cmp(&weights[b]))
}

/// Usefulness factor of every workspace cell (step 1 of Algorithm 7): the sum over the goal's
/// towers of height `h` casting a shadow of size `s = h − manhattan > 0` on the cell of `s / h`.
pub(crate) fn usefulness(ws: &Workspace) -> Vec<f64> {
    let mut u = vec![0.0; ws.cells()];
    for tower in 0..ws.cells() as u32 {
        let h = ws.heights[tower as usize];
        if h == 0 {
            continue;
        }
        let (tr, tc) = ws.row_col(tower);
        let reach = h as usize - 1;
        for r in tr.saturating_sub(reach)..=(tr + reach).min(ws.rows - 1) {
            let dr = r.abs_diff(tr);
            let rest = reach - dr;
            for c in tc.saturating_sub(rest)..=(tc + rest).min(ws.cols - 1) {
                let d = (dr + c.abs_diff(tc)) as u32;
                u[ws.node(r, c) as usize] += f64::from(h - d) / f64::from(h);
            }
        }
    }
    u
}

/// Reweighted minimum spanning tree (Algorithm 7): an edge weighs
/// `(1 + |w(u) − w(v)|) / (1 + u(u) + u(v))`; edges to `S` weigh 0 as in the minimum spanning
/// tree. Kruskal; ties keep the order of [`Workspace::edges`].
pub(crate) fn reweighted_minimum_spanning_tree(ws: &Workspace) -> Tree {
    let s = ws.reservoir();
    let u = usefulness(ws);
    let weights: Vec<f64> = ws
        .edges()
        .iter()
        .map(|&(a, b)| {
            if a == s || b == s {
                return 0.0;
            }
            let (a, b) = (a as usize, b as usize);
            let nmr = 1.0 + f64::from(ws.heights[a].abs_diff(ws.heights[b]));
            let dnr = 1.0 + u[a] + u[b];
            nmr / dnr
        })
        .collect();
    kruskal(ws, |a, b| weights[a].total_cmp(&weights[b]))
}

/// Kruskal over `ws.edges()` sorted stably by `cmp` on edge indices, then rooted at `S`.
fn kruskal(ws: &Workspace, cmp: impl Fn(usize, usize) -> std::cmp::Ordering) -> Tree {
    let edges = ws.edges();
    let mut order: Vec<usize> = (0..edges.len()).collect();
    order.sort_by(|&a, &b| cmp(a, b));
    let mut sets = DisjointSets::new(ws.nodes());
    let mut adjacency = vec![Vec::new(); ws.nodes()];
    for i in order {
        let (a, b) = edges[i];
        if sets.union(a as usize, b as usize) {
            adjacency[a as usize].push(b);
            adjacency[b as usize].push(a);
        }
    }
    root_at_reservoir(ws, &adjacency)
}

/// Orients an undirected spanning tree away from `S` (breadth-first).
fn root_at_reservoir(ws: &Workspace, adjacency: &[Vec<u32>]) -> Tree {
    let s = ws.reservoir();
    let mut parent = vec![NONE; ws.nodes()];
    let mut seen = vec![false; ws.nodes()];
    seen[s as usize] = true;
    let mut queue = vec![s];
    let mut i = 0;
    while i < queue.len() {
        let n = queue[i];
        i += 1;
        for &m in &adjacency[n as usize] {
            if !seen[m as usize] {
                seen[m as usize] = true;
                parent[m as usize] = n;
                queue.push(m);
            }
        }
    }
    Tree::from_parents(s, parent)
}

struct DisjointSets {
    parent: Vec<usize>,
    rank: Vec<u8>,
}

impl DisjointSets {
    fn new(n: usize) -> Self {
        Self {
            parent: (0..n).collect(),
            rank: vec![0; n],
        }
    }

    fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] != x {
            self.parent[x] = self.parent[self.parent[x]];
            x = self.parent[x];
        }
        x
    }

    fn union(&mut self, a: usize, b: usize) -> bool {
        let (a, b) = (self.find(a), self.find(b));
        if a == b {
            return false;
        }
        match self.rank[a].cmp(&self.rank[b]) {
            std::cmp::Ordering::Less => self.parent[a] = b,
            std::cmp::Ordering::Greater => self.parent[b] = a,
            std::cmp::Ordering::Equal => {
                self.parent[b] = a;
                self.rank[a] += 1;
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Heightmap;

    fn assert_spanning(ws: &Workspace, tree: &Tree) {
        let order = tree.top_down();
        assert_eq!(order.len(), ws.nodes(), "every node reached from S");
        let mut adj = Vec::new();
        for n in 0..ws.cells() as u32 {
            let p = tree.parent[n as usize];
            ws.neighbors(n, &mut adj);
            assert!(adj.contains(&p), "tree edge {n}-{p} is an edge of G");
        }
    }

    #[test]
    fn trees_span_the_graph() {
        let goal = Heightmap::parse("0 3 0\n2 0 1\n0 0 4\n").unwrap();
        let ws = Workspace::new(&goal).unwrap();
        for tree in [
            row_by_row(&ws),
            minimum_spanning_tree(&ws),
            reweighted_minimum_spanning_tree(&ws),
        ] {
            assert_spanning(&ws, &tree);
        }
    }

    #[test]
    fn usefulness_counts_relative_shadows() {
        let goal = Heightmap::parse("0 0 0\n0 3 0\n0 0 0\n").unwrap();
        let ws = Workspace::new(&goal).unwrap();
        let u = usefulness(&ws);
        let centre = ws.node(2, 2);
        assert_eq!(ws.heights[centre as usize], 3);
        assert!((u[centre as usize] - 1.0).abs() < 1e-12);
        assert!((u[ws.node(1, 2) as usize] - 2.0 / 3.0).abs() < 1e-12);
        assert!((u[ws.node(1, 1) as usize] - 1.0 / 3.0).abs() < 1e-12);
        assert!((u[ws.node(0, 2) as usize] - 1.0 / 3.0).abs() < 1e-12);
        assert_eq!(u[ws.node(0, 0) as usize], 0.0);
    }

    #[test]
    fn mst_follows_equal_heights() {
        // A plateau of height 2 with one gap: the MST joins plateau cells to each other.
        let goal = Heightmap::parse("2 2 2\n2 0 2\n2 2 2\n").unwrap();
        let ws = Workspace::new(&goal).unwrap();
        let tree = minimum_spanning_tree(&ws);
        let plateau_edges = (0..ws.cells() as u32)
            .filter(|&n| {
                let p = tree.parent[n as usize];
                p != ws.reservoir() && ws.heights[n as usize] == 2 && ws.heights[p as usize] == 2
            })
            .count();
        // 8 plateau cells form one connected group: 7 internal edges.
        assert_eq!(plateau_edges, 7);
    }
}
