//! Event trees and plan generation (Algorithms 4, 5 and 6).

use crate::markers::Tree;
use crate::{OpKind, TreeError};

/// The k-th interval of a list (1-based k) as `(low, high)`, if the list has one.
fn interval(list: &[u32], k: usize) -> Option<(u32, u32)> {
    let (a, b) = (*list.get(k - 1)?, *list.get(k)?);
    Some((a.min(b), a.max(b)))
}

/// Algorithm 4: traverses the event trees of `tree` annotated with `lists` in order and calls
/// `emit(node, kind, z)` for each block operation, `z` being the level of the block added or
/// removed (the tower's height before an addition, its height minus one before a removal).
///
/// Within one event tree the nodes of a super-node `N` are its interval's values; the node of value
/// `v` hangs from its supporting node in the parent super-node `P`: in a positive (odd) tree the
/// lowest value of `P` that is `>= v - 1`, in a negative (even) tree the highest value `<= v`. The
/// depth-first traversal visits lower values first (higher in negative trees), and a node adds
/// (removes) a block unless its value is the first one of its interval.
pub(crate) fn generate_plan(
    tree: &Tree,
    lists: &[Vec<u32>],
    mut emit: impl FnMut(u32, OpKind, u32),
) -> Result<(), TreeError> {
    let root = tree.root as usize;
    let intervals = lists[root].len().saturating_sub(1);
    let order = tree.top_down();
    let mut stack: Vec<(u32, u32)> = Vec::new();
    let mut kids: Vec<(u32, u32)> = Vec::new();
    for k in 1..=intervals {
        let positive = k % 2 == 1;
        // The reservoir never holds blocks: its interval must be {0} (Lemma 1).
        if interval(&lists[root], k) != Some((0, 0)) {
            return Err(TreeError::Internal(format!(
                "the reservoir's marker list {:?} is not all zero",
                lists[root]
            )));
        }
        // Every value of every super-node must have a supporting node (Lemmas 2-5).
        for &n in &order[1..] {
            let Some((lo, hi)) = interval(&lists[n as usize], k) else {
                continue;
            };
            let p = tree.parent[n as usize] as usize;
            let Some((plo, phi)) = interval(&lists[p], k) else {
                return Err(TreeError::Internal(format!(
                    "node {n} has interval {k} but its parent {p} has none"
                )));
            };
            let supported = if positive {
                hi.saturating_sub(1) <= phi
            } else {
                plo <= lo
            };
            if !supported {
                return Err(TreeError::Internal(format!(
                    "node {n} interval {k} ({lo}..{hi}) lacks support in {p} ({plo}..{phi})"
                )));
            }
        }
        stack.clear();
        stack.push((tree.root, 0));
        while let Some((n, v)) = stack.pop() {
            let (lo, hi) = interval(&lists[n as usize], k).unwrap_or((v, v));
            let first = if positive { lo } else { hi };
            if n != tree.root && v != first {
                if positive {
                    emit(n, OpKind::Add, v - 1);
                } else {
                    emit(n, OpKind::Remove, v);
                }
            }
            kids.clear();
            for &c in &tree.children[n as usize] {
                let Some((clo, chi)) = interval(&lists[c as usize], k) else {
                    continue;
                };
                // Values w of c whose supporting node in n is v.
                let (from, to) = if positive {
                    // support(w) = max(w - 1, lo)
                    if v == lo {
                        (clo, chi.min(v.saturating_add(1)))
                    } else {
                        (clo.max(v + 1), chi.min(v + 1))
                    }
                } else if v == hi {
                    // support(w) = min(w, hi)
                    (clo.max(v), chi)
                } else {
                    (clo.max(v), chi.min(v))
                };
                if from <= to {
                    kids.extend((from..=to).map(|w| (w, c)));
                }
            }
            // Stack order: the first child to visit is pushed last.
            if positive {
                kids.sort_unstable_by(|a, b| b.cmp(a));
            } else {
                kids.sort_unstable_by(|a, b| a.0.cmp(&b.0).then(b.1.cmp(&a.1)));
            }
            stack.extend(kids.iter().map(|&(w, c)| (c, w)));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::markers::build_all_lists;
    use crate::workspace::NONE;

    #[test]
    fn path_plan_builds_ramp_then_tower_then_removes_ramp() {
        // S(3) - a(0) - b(1) - t(2), t of height 3.
        let tree = Tree::from_parents(3, vec![3, 0, 1, NONE]);
        let lists = build_all_lists(&tree, &[0, 0, 3, 0]);
        let mut ops = Vec::new();
        generate_plan(&tree, &lists, |n, k, z| ops.push((n, k, z))).unwrap();
        use OpKind::{Add, Remove};
        assert_eq!(
            ops,
            vec![
                (2, Add, 0),
                (1, Add, 0),
                (2, Add, 1),
                (0, Add, 0),
                (1, Add, 1),
                (2, Add, 2),
                (1, Remove, 1),
                (0, Remove, 0),
                (1, Remove, 0),
            ]
        );
    }
}
