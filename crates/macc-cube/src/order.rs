//! Critical-first orders of a sequence: the order in which the prioritized low level plans the
//! actions decides which robots wait for which, so the actions with the longest chain of
//! dependants after them go first.
//!
//! The order is a list schedule over the action dependency graph: among the actions whose
//! parents are all placed, the one with the longest remaining chain (counted in actions, the
//! action itself included; ties: trip steps, then the earlier place in the sequence) comes
//! next, as long as one robot could do it next (its block's level and a parking column before
//! and after, as the high level checks); otherwise the next such candidate. The result is a
//! topological order of the graph that one robot can execute in order, or `None` when the
//! greedy choice runs out of candidates.

use crate::heights::Columns;
use macc_adg::ActionGraph;
use macc_world::BlockAction;

/// The critical-first order of `graph`'s actions (module docs), or `None`.
pub(crate) fn critical_first(cols: &Columns, graph: &ActionGraph) -> Option<Vec<BlockAction>> {
    let actions = graph.actions();
    let n = actions.len();
    let successors: Vec<Vec<usize>> = (0..n).map(|i| graph.successors(i)).collect();
    // Remaining chain per action, from the last one back (edges go forwards in the sequence).
    let steps: Vec<u64> = graph.trips().iter().map(|t| t.cost()).collect();
    let mut chain = vec![(0usize, 0u64); n];
    for i in (0..n).rev() {
        let (mut a, mut s) = (0, 0);
        for &j in &successors[i] {
            let (ja, js) = chain[j];
            a = a.max(ja);
            s = s.max(js);
        }
        chain[i] = (a + 1, s + steps[i]);
    }
    let mut waiting: Vec<usize> = (0..n).map(|i| graph.predecessors(i).len()).collect();
    let mut ready: Vec<usize> = (0..n).filter(|&i| waiting[i] == 0).collect();
    let mut heights = vec![0u8; cols.len()];
    let mut order = Vec::with_capacity(n);
    while !ready.is_empty() {
        ready.sort_by_key(|&i| (std::cmp::Reverse(chain[i]), i));
        let pick = ready
            .iter()
            .position(|&i| fits(cols, &heights, &actions[i]))?;
        let i = ready.remove(pick);
        let (c, z, deliver) = parts(cols, &actions[i]);
        heights[c] = if deliver { z + 1 } else { z };
        order.push(actions[i]);
        for &j in &successors[i] {
            waiting[j] -= 1;
            if waiting[j] == 0 {
                ready.push(j);
            }
        }
    }
    (order.len() == n).then_some(order)
}

/// The column, level and kind (delivery or not) of a cube action.
fn parts(cols: &Columns, action: &BlockAction) -> (usize, u8, bool) {
    let b = action.block();
    (
        cols.index(b.centre.x, b.centre.y),
        b.centre.z as u8,
        matches!(action, BlockAction::Add(_)),
    )
}

/// Whether one robot could do `action` next in the world of `heights`.
fn fits(cols: &Columns, heights: &[u8], action: &BlockAction) -> bool {
    let (c, z, deliver) = parts(cols, action);
    let level_ok = if deliver {
        heights[c] == z
    } else {
        heights[c] == z + 1
    };
    level_ok && cols.is_executable(heights, c, deliver)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{LayerOptions, LayerOutcome, StairTiming, plan_layers};
    use macc_world::{Dims, World};

    #[test]
    fn the_critical_first_order_is_a_topological_order_one_robot_can_do() {
        // A tower of three and a tower of two in a 7x7 world: staircases and removals.
        let cols = Columns::new(Dims::new(7, 7, 4).unwrap());
        let mut goal = vec![0u8; cols.len()];
        goal[cols.index(2, 2)] = 3;
        goal[cols.index(4, 4)] = 2;
        let options = LayerOptions {
            roots: 2,
            stairs: StairTiming::PerLayer,
        };
        let LayerOutcome::Solved(actions) = plan_layers(&cols, &goal, options) else {
            panic!("a layered sequence");
        };
        let graph = crate::action_graph(&World::empty(cols.dims()), &actions).unwrap();
        let order = critical_first(&cols, &graph).expect("an order");
        assert!(crate::layers::is_executable_in_order(&cols, &order));
        let positions: Vec<usize> = order
            .iter()
            .map(|a| {
                actions
                    .iter()
                    .position(|b| b == a)
                    .expect("the same actions")
            })
            .collect();
        assert!(graph.is_topological_order(&positions));
        // The first action starts a longest chain.
        let longest = (0..actions.len())
            .filter(|&i| graph.predecessors(i).is_empty())
            .map(|i| chain_length(&graph, i))
            .max()
            .unwrap();
        assert_eq!(chain_length(&graph, positions[0]), longest);
    }

    /// The longest chain of dependants from action `i`, `i` included.
    fn chain_length(graph: &ActionGraph, i: usize) -> usize {
        1 + graph
            .successors(i)
            .iter()
            .map(|&j| chain_length(graph, j))
            .max()
            .unwrap_or(0)
    }
}
