//! Maximum bipartite matching by Hopcroft–Karp.
//!
//! The public entry point is [`hopcroft_karp`]; the crate-internal [`HkState`] runs the same
//! algorithm over any [`Bipartite`] view and can be warm-started from an existing matching, which
//! the min-max allocator uses between bisection steps.

/// Sentinel for "unmatched" in the internal `u32` pair arrays.
const NONE: u32 = u32::MAX;
/// Sentinel for "not reached" in the BFS layering.
const INF: u32 = u32::MAX;

/// A matching in a bipartite graph with `n_left` left and `n_right` right vertices.
///
/// Invariant (upheld by every constructor in this crate): `left(u) == Some(v)` if and only if
/// `right(v) == Some(u)`, so no vertex is matched twice.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Matching {
    left: Vec<Option<usize>>,
    right: Vec<Option<usize>>,
    size: usize,
}

impl Matching {
    /// Number of matched pairs.
    #[must_use]
    pub fn size(&self) -> usize {
        self.size
    }

    /// The right vertex matched to left vertex `u`, if any. Panics if `u >= n_left`.
    #[must_use]
    pub fn left(&self, u: usize) -> Option<usize> {
        self.left[u]
    }

    /// The left vertex matched to right vertex `v`, if any. Panics if `v >= n_right`.
    #[must_use]
    pub fn right(&self, v: usize) -> Option<usize> {
        self.right[v]
    }

    /// Partner of every left vertex (index = left vertex).
    #[must_use]
    pub fn left_pairs(&self) -> &[Option<usize>] {
        &self.left
    }

    /// Partner of every right vertex (index = right vertex).
    #[must_use]
    pub fn right_pairs(&self) -> &[Option<usize>] {
        &self.right
    }

    /// Matched pairs `(left, right)` in increasing left order.
    pub fn pairs(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        self.left
            .iter()
            .enumerate()
            .filter_map(|(u, v)| v.map(|v| (u, v)))
    }
}

/// Maximum-cardinality matching of a bipartite graph, by Hopcroft–Karp.
///
/// `adjacency[u]` lists the right neighbours of left vertex `u` (`0 <= u < n_left`); right
/// vertices are `0..n_right`. Duplicate edges are allowed and harmless.
///
/// Runs in `O(E·√V)` time and `O(V + E)` extra memory (`V = n_left + n_right`, `E` = total
/// adjacency length). Deterministic: the result depends only on the adjacency lists *and their
/// order*. Neighbours are tried in list order, both by the greedy initial matching (each left
/// vertex, in increasing index, takes its first free neighbour) and by the augmenting-path search,
/// so putting preferred neighbours first biases the matching towards them.
///
/// # Panics
/// If `adjacency.len() != n_left`, if a neighbour is `>= n_right`, or if `n_left` or `n_right`
/// does not fit in a `u32` (minus one sentinel value).
#[must_use]
pub fn hopcroft_karp<A: AsRef<[usize]>>(
    n_left: usize,
    n_right: usize,
    adjacency: &[A],
) -> Matching {
    assert_eq!(
        adjacency.len(),
        n_left,
        "hopcroft_karp: adjacency has {} lists but n_left = {n_left}",
        adjacency.len()
    );
    assert!(
        n_left < NONE as usize && n_right < NONE as usize,
        "hopcroft_karp: graph too large for u32 vertex indices"
    );
    let mut offsets = Vec::with_capacity(n_left + 1);
    offsets.push(0usize);
    let total: usize = adjacency.iter().map(|a| a.as_ref().len()).sum();
    let mut targets = Vec::with_capacity(total);
    for (u, list) in adjacency.iter().enumerate() {
        for &v in list.as_ref() {
            assert!(
                v < n_right,
                "hopcroft_karp: edge ({u}, {v}) but n_right = {n_right}"
            );
            // Lossless: v < n_right < u32::MAX was checked above.
            targets.push(v as u32);
        }
        offsets.push(targets.len());
    }
    let graph = Csr {
        n_right,
        offsets: &offsets,
        targets: &targets,
    };
    let mut state = HkState::new(n_left, n_right);
    state.greedy_init(&graph);
    state.run(&graph);
    state.to_matching()
}

/// A bipartite graph seen from its left side, with `u32` right-vertex indices.
pub(crate) trait Bipartite {
    fn n_left(&self) -> usize;
    fn n_right(&self) -> usize;
    fn neighbors(&self, u: usize) -> &[u32];
}

/// Compressed adjacency: the neighbours of `u` are `targets[offsets[u]..offsets[u + 1]]`.
struct Csr<'a> {
    n_right: usize,
    offsets: &'a [usize],
    targets: &'a [u32],
}

impl Bipartite for Csr<'_> {
    fn n_left(&self) -> usize {
        self.offsets.len() - 1
    }
    fn n_right(&self) -> usize {
        self.n_right
    }
    fn neighbors(&self, u: usize) -> &[u32] {
        &self.targets[self.offsets[u]..self.offsets[u + 1]]
    }
}

/// Hopcroft–Karp working state: the current matching plus reusable scratch buffers.
#[derive(Debug, Clone)]
pub(crate) struct HkState {
    pair_left: Vec<u32>,
    pair_right: Vec<u32>,
    size: usize,
    dist: Vec<u32>,
    queue: Vec<u32>,
    next_edge: Vec<usize>,
    stack: Vec<u32>,
}

impl HkState {
    pub(crate) fn new(n_left: usize, n_right: usize) -> Self {
        Self {
            pair_left: vec![NONE; n_left],
            pair_right: vec![NONE; n_right],
            size: 0,
            dist: vec![INF; n_left],
            queue: Vec::with_capacity(n_left),
            next_edge: vec![0; n_left],
            stack: Vec::new(),
        }
    }

    /// Partner of left vertex `u`, if any.
    pub(crate) fn partner_of_left(&self, u: usize) -> Option<usize> {
        let v = self.pair_left[u];
        (v != NONE).then_some(v as usize)
    }

    /// Removes every matched pair for which `keep(left, right)` is false.
    pub(crate) fn retain(&mut self, mut keep: impl FnMut(usize, usize) -> bool) {
        for u in 0..self.pair_left.len() {
            let v = self.pair_left[u];
            if v != NONE && !keep(u, v as usize) {
                self.pair_left[u] = NONE;
                self.pair_right[v as usize] = NONE;
                self.size -= 1;
            }
        }
    }

    /// Greedy maximal extension: each free left vertex, in index order, takes its first free
    /// neighbour in adjacency order.
    pub(crate) fn greedy_init<G: Bipartite>(&mut self, g: &G) {
        for u in 0..g.n_left() {
            if self.pair_left[u] != NONE {
                continue;
            }
            if let Some(&v) = g
                .neighbors(u)
                .iter()
                .find(|&&v| self.pair_right[v as usize] == NONE)
            {
                self.pair_left[u] = v;
                self.pair_right[v as usize] = u as u32;
                self.size += 1;
            }
        }
    }

    /// Augments the current matching (which must only use edges of `g`) to a maximum one.
    /// Returns the final matching size.
    pub(crate) fn run<G: Bipartite>(&mut self, g: &G) -> usize {
        debug_assert_eq!(g.n_left(), self.pair_left.len());
        debug_assert_eq!(g.n_right(), self.pair_right.len());
        while let Some(last_layer) = self.bfs(g) {
            self.next_edge.fill(0);
            for root in 0..g.n_left() {
                if self.pair_left[root] == NONE
                    && self.dist[root] == 0
                    && self.dfs(g, root, last_layer)
                {
                    self.size += 1;
                }
            }
        }
        self.size
    }

    /// Builds the BFS layering from all free left vertices. Returns the layer of the left
    /// vertices adjacent to a free right vertex (the last layer of shortest augmenting paths), or
    /// `None` if there is no augmenting path.
    fn bfs<G: Bipartite>(&mut self, g: &G) -> Option<u32> {
        self.queue.clear();
        for u in 0..self.pair_left.len() {
            if self.pair_left[u] == NONE {
                self.dist[u] = 0;
                self.queue.push(u as u32);
            } else {
                self.dist[u] = INF;
            }
        }
        let mut last_layer = INF;
        let mut head = 0;
        while head < self.queue.len() {
            let u = self.queue[head] as usize;
            head += 1;
            let du = self.dist[u];
            if du >= last_layer {
                // The queue is ordered by layer, so nothing later can be on a shortest path.
                break;
            }
            for &v in g.neighbors(u) {
                let w = self.pair_right[v as usize];
                if w == NONE {
                    last_layer = du;
                } else if self.dist[w as usize] == INF {
                    self.dist[w as usize] = du + 1;
                    self.queue.push(w);
                }
            }
        }
        (last_layer != INF).then_some(last_layer)
    }

    /// Iterative DFS along the layering from free left vertex `root`; augments and returns true
    /// if it reaches a free right vertex. Dead ends are removed from the layering (`dist = INF`)
    /// and each left vertex's edge cursor only moves forward, so a phase costs `O(E)`.
    fn dfs<G: Bipartite>(&mut self, g: &G, root: usize, last_layer: u32) -> bool {
        self.stack.clear();
        self.stack.push(root as u32);
        while let Some(&top) = self.stack.last() {
            let top = top as usize;
            let adj = g.neighbors(top);
            let i = self.next_edge[top];
            if i == adj.len() {
                self.dist[top] = INF;
                self.stack.pop();
                if let Some(&parent) = self.stack.last() {
                    self.next_edge[parent as usize] += 1;
                }
                continue;
            }
            let v = adj[i] as usize;
            let w = self.pair_right[v];
            if w == NONE {
                if self.dist[top] == last_layer {
                    // Augment along the stack: every stacked vertex takes its current edge.
                    for &x in &self.stack {
                        let x = x as usize;
                        let vx = g.neighbors(x)[self.next_edge[x]];
                        self.pair_left[x] = vx;
                        self.pair_right[vx as usize] = x as u32;
                    }
                    return true;
                }
                self.next_edge[top] += 1;
            } else if self.dist[w as usize] == self.dist[top] + 1 && self.dist[top] < last_layer {
                self.stack.push(w);
            } else {
                self.next_edge[top] += 1;
            }
        }
        false
    }

    pub(crate) fn to_matching(&self) -> Matching {
        let conv = |x: &u32| (*x != NONE).then_some(*x as usize);
        Matching {
            left: self.pair_left.iter().map(conv).collect(),
            right: self.pair_right.iter().map(conv).collect(),
            size: self.size,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_graphs() {
        let m = hopcroft_karp::<Vec<usize>>(0, 0, &[]);
        assert_eq!(m.size(), 0);
        let m = hopcroft_karp(3, 0, &[vec![], vec![], vec![]]);
        assert_eq!(m.size(), 0);
        assert_eq!(m.left_pairs(), &[None, None, None]);
    }

    #[test]
    fn needs_augmenting_path() {
        // Greedy takes 0-0, then 1 must reroute 0 to 1 and 2 must reroute along a longer path.
        let adj = vec![vec![0, 1], vec![0], vec![1, 2], vec![2]];
        let m = hopcroft_karp(4, 3, &adj);
        assert_eq!(m.size(), 3);
        for (u, v) in m.pairs() {
            assert!(adj[u].contains(&v));
            assert_eq!(m.right(v), Some(u));
        }
    }

    #[test]
    fn perfect_matching_on_a_chain() {
        // Left i is adjacent to right i and i+1, listed so greedy picks i+1 first (worst case).
        let n = 50;
        let adj: Vec<Vec<usize>> = (0..n)
            .map(|i| if i + 1 < n { vec![i + 1, i] } else { vec![i] })
            .collect();
        let m = hopcroft_karp(n, n, &adj);
        assert_eq!(m.size(), n);
        for u in 0..n {
            assert_eq!(m.left(u), Some(u));
        }
    }

    #[test]
    #[should_panic(expected = "n_right")]
    fn rejects_out_of_range_edge() {
        let _ = hopcroft_karp(1, 1, &[vec![1]]);
    }
}
