//! Minimum (edge-weighted) vertex covers: values `x_v ≥ 0` on the vertices with
//! `x_u + x_v ≥ w(u, v)` on every edge, of least total. Small components are covered exactly by
//! depth-first search; larger ones get the weight of a greedy matching (a lower bound on their
//! cover, so the heuristic stays admissible).

use std::collections::BTreeMap;

use crate::domain::{AgentId, Cost};

/// The largest search space (product over the vertices of their value counts) covered exactly.
const EXACT_SPACE: u64 = 1 << 14;

/// The minimum cover of `edges` (`(a, b, weight)`, `a < b`, each pair once), or a lower bound
/// on it for large components.
pub(crate) fn min_cover(edges: &[(AgentId, AgentId, Cost)]) -> Cost {
    // Connected components by union-find over the vertices' positions.
    let mut index: BTreeMap<AgentId, usize> = BTreeMap::new();
    for &(a, b, _) in edges {
        let n = index.len();
        index.entry(a).or_insert(n);
        let n = index.len();
        index.entry(b).or_insert(n);
    }
    let mut parent: Vec<usize> = (0..index.len()).collect();
    fn root(parent: &mut [usize], mut v: usize) -> usize {
        while parent[v] != v {
            parent[v] = parent[parent[v]];
            v = parent[v];
        }
        v
    }
    for &(a, b, _) in edges {
        let (ra, rb) = (root(&mut parent, index[&a]), root(&mut parent, index[&b]));
        parent[ra.max(rb)] = ra.min(rb);
    }
    let mut components: BTreeMap<usize, Vec<(usize, usize, Cost)>> = BTreeMap::new();
    for &(a, b, w) in edges {
        let (ia, ib) = (index[&a], index[&b]);
        let r = root(&mut parent, ia);
        components.entry(r).or_default().push((ia, ib, w));
    }
    components.values().map(|c| component_cover(c)).sum()
}

fn component_cover(edges: &[(usize, usize, Cost)]) -> Cost {
    if let [(_, _, w)] = edges {
        return *w;
    }
    let mut vertices: Vec<usize> = edges.iter().flat_map(|&(a, b, _)| [a, b]).collect();
    vertices.sort_unstable();
    vertices.dedup();
    let pos = |v: usize| vertices.binary_search(&v).unwrap_or(0);
    let k = vertices.len();
    let mut max_w = vec![0; k];
    let mut adj: Vec<Vec<(usize, Cost)>> = vec![Vec::new(); k];
    for &(a, b, w) in edges {
        let (pa, pb) = (pos(a), pos(b));
        max_w[pa] = max_w[pa].max(w);
        max_w[pb] = max_w[pb].max(w);
        adj[pa].push((pb, w));
        adj[pb].push((pa, w));
    }
    let space = max_w.iter().try_fold(1u64, |acc, &m| {
        acc.checked_mul(m + 1).filter(|&s| s <= EXACT_SPACE)
    });
    if space.is_none() {
        return greedy_matching(edges);
    }
    let mut x = vec![0; k];
    let mut best = max_w
        .iter()
        .sum::<Cost>()
        .min(edges.iter().map(|e| e.2).sum());
    exact(0, 0, &adj, &max_w, &mut x, &mut best);
    best
}

/// Assigns `x[v..]` (vertices before `v` are fixed) and lowers `best`.
fn exact(
    v: usize,
    sum: Cost,
    adj: &[Vec<(usize, Cost)>],
    max_w: &[Cost],
    x: &mut [Cost],
    best: &mut Cost,
) {
    if sum >= *best {
        return;
    }
    if v == x.len() {
        *best = sum;
        return;
    }
    // The least value that covers the edges to the vertices already fixed.
    let need = adj[v]
        .iter()
        .filter(|&&(u, _)| u < v)
        .map(|&(u, w)| w.saturating_sub(x[u]))
        .max()
        .unwrap_or(0);
    for value in need..=max_w[v].max(need) {
        x[v] = value;
        exact(v + 1, sum + value, adj, max_w, x, best);
    }
    x[v] = 0;
}

/// The weight of a greedy matching, heaviest edges first: each matched edge needs its weight
/// from its own two vertices, so the sum bounds the cover from below.
fn greedy_matching(edges: &[(usize, usize, Cost)]) -> Cost {
    let mut sorted = edges.to_vec();
    sorted.sort_by_key(|&(a, b, w)| (std::cmp::Reverse(w), a, b));
    let mut used = hashbrown::HashSet::new();
    let mut total = 0;
    for (a, b, w) in sorted {
        if !used.contains(&a) && !used.contains(&b) {
            used.insert(a);
            used.insert(b);
            total += w;
        }
    }
    total
}

#[cfg(test)]
mod tests {
    use super::min_cover;

    #[test]
    fn covers_of_small_graphs() {
        assert_eq!(min_cover(&[]), 0);
        assert_eq!(min_cover(&[(0, 1, 2)]), 2);
        // A triangle of unit weights needs two vertices.
        assert_eq!(min_cover(&[(0, 1, 1), (0, 2, 1), (1, 2, 1)]), 2);
        // A star: the centre covers all.
        assert_eq!(min_cover(&[(0, 1, 1), (0, 2, 1), (0, 3, 1)]), 1);
        // A path a-b-c with weights 2 and 1: x_b = 2 covers both.
        assert_eq!(min_cover(&[(0, 1, 2), (1, 2, 1)]), 2);
        // Two components add up.
        assert_eq!(min_cover(&[(0, 1, 1), (5, 6, 3)]), 4);
        // A weighted triangle 1, 2, 3: x = (0, 1, 2) covers w01 = 1, w02 = 2, w12 = 3.
        assert_eq!(min_cover(&[(0, 1, 1), (0, 2, 2), (1, 2, 3)]), 3);
    }
}
