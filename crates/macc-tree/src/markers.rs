//! Rooted trees over the nodes of `G` and their marker lists (Algorithms 2 and 3).

use crate::workspace::NONE;

/// A tree rooted at the reservoir `S`, given by parent pointers over all nodes of `G`.
///
/// A node whose parent is [`NONE`] and which is not the root is outside the tree (used for the
/// partial path trees of tower-by-tower construction).
#[derive(Clone, Debug)]
pub(crate) struct Tree {
    pub root: u32,
    pub parent: Vec<u32>,
    pub children: Vec<Vec<u32>>,
}

impl Tree {
    /// Builds the children lists from parent pointers (children in increasing id order).
    pub fn from_parents(root: u32, parent: Vec<u32>) -> Self {
        let mut children = vec![Vec::new(); parent.len()];
        for (node, &p) in parent.iter().enumerate() {
            if p != NONE {
                children[p as usize].push(node as u32);
            }
        }
        Self {
            root,
            parent,
            children,
        }
    }

    /// Nodes reachable from the root, parents before children (breadth-first).
    pub fn top_down(&self) -> Vec<u32> {
        let mut order = vec![self.root];
        let mut i = 0;
        while i < order.len() {
            let n = order[i] as usize;
            order.extend_from_slice(&self.children[n]);
            i += 1;
        }
        order
    }
}

/// Algorithm 3 for one node: its marker list from its own goal height `h` and its children's
/// lists (all already built), written to `out`.
pub(crate) fn construct_list<'a>(
    h: u32,
    children: impl Iterator<Item = &'a [u32]> + Clone,
    out: &mut Vec<u32>,
) {
    out.clear();
    out.push(0);
    let len = children.clone().map(<[u32]>::len).max().unwrap_or(0);
    if len == 0 {
        // Step (1): a leaf gets its height appended to the initial 0.
        out.push(h);
        return;
    }
    // Step (4), with 1-based i as in the paper: index i - 1 here.
    for i in 2..=len {
        let at = children.clone().filter_map(|l| l.get(i - 1).copied());
        let previous = out[i - 2];
        let marker = if i % 2 == 0 {
            // g = (max of the children's i-th markers) - 1, then max with L(i-1).
            let g = at.max().unwrap_or(0);
            previous.max(g.saturating_sub(1))
        } else {
            let g = at.min().unwrap_or(previous);
            previous.min(g)
        };
        out.push(marker);
    }
    // Step (5): the last marker becomes (or is followed by) the goal height.
    let last = out[len - 1];
    let fits = if len % 2 == 0 { last <= h } else { last >= h };
    if fits {
        out[len - 1] = h;
    } else {
        out.push(h);
    }
}

/// Number of block operations a marker list stands for: its total variation.
pub(crate) fn variation(list: &[u32]) -> u64 {
    list.windows(2)
        .map(|w| u64::from(w[0].abs_diff(w[1])))
        .sum()
}

/// Algorithm 2: the marker lists of every node of the tree (empty for nodes outside it).
pub(crate) fn build_all_lists(tree: &Tree, heights: &[u32]) -> Vec<Vec<u32>> {
    let mut lists: Vec<Vec<u32>> = vec![Vec::new(); tree.parent.len()];
    let mut scratch = Vec::new();
    for &n in tree.top_down().iter().rev() {
        let n = n as usize;
        let kids = tree.children[n]
            .iter()
            .map(|&c| lists[c as usize].as_slice());
        construct_list(heights[n], kids, &mut scratch);
        lists[n].clone_from(&scratch);
    }
    lists
}

#[cfg(test)]
mod tests {
    use super::*;

    fn list(h: u32, children: &[&[u32]]) -> Vec<u32> {
        let mut out = Vec::new();
        construct_list(h, children.iter().copied(), &mut out);
        out
    }

    #[test]
    fn leaf_lists() {
        assert_eq!(list(4, &[]), vec![0, 4]);
        assert_eq!(list(0, &[]), vec![0, 0]);
    }

    #[test]
    fn ramp_below_a_tower() {
        // Parent of a tower of height 3, itself of height 0: up to 2, then back down to 0.
        assert_eq!(list(0, &[&[0, 3]]), vec![0, 2, 0]);
        // Parent of that: up to 1, down to 0.
        assert_eq!(list(0, &[&[0, 2, 0]]), vec![0, 1, 0]);
        // A parent taller than the ramp it needs just rises to its height.
        assert_eq!(list(5, &[&[0, 3]]), vec![0, 5]);
        assert_eq!(variation(&[0, 2, 0]), 4);
    }

    #[test]
    fn alternating_children() {
        // Child must go 0 -> 4 -> 1 -> 3: the parent follows one lower on the way up and the
        // same on the way down (min), and ends at its own height.
        assert_eq!(list(0, &[&[0, 4, 1, 3]]), vec![0, 3, 1, 2, 0]);
        // A second child that ends early forces the min at odd positions only when present.
        assert_eq!(list(2, &[&[0, 4, 1, 3], &[0, 2]]), vec![0, 3, 1, 2]);
        // A child [0, 0, 0] pulls the third marker of the parent to 0.
        assert_eq!(list(2, &[&[0, 4, 2], &[0, 0, 0]]), vec![0, 3, 0, 2]);
    }

    #[test]
    fn lists_on_a_path() {
        // S - a - b - t with t of height 3: t [0,3], b [0,2,0], a [0,1,0], S [0,0,0].
        let parent = vec![3, 0, 1, NONE];
        let tree = Tree::from_parents(3, parent);
        let lists = build_all_lists(&tree, &[0, 0, 3, 0]);
        assert_eq!(lists[2], vec![0, 3]);
        assert_eq!(lists[1], vec![0, 2, 0]);
        assert_eq!(lists[0], vec![0, 1, 0]);
        assert_eq!(lists[3], vec![0, 0, 0]);
        let total: u64 = lists.iter().map(|l| variation(l)).sum();
        assert_eq!(total, 9);
    }
}
