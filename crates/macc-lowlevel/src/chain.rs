//! The critical chain of an action dependency graph: an estimate of the makespan its
//! dependencies and ADG trips allow.

use macc_adg::ActionGraph;

/// The critical chain of the graph in steps: each task's block action no earlier than its ADG
/// trip reaches it from `t = 0` and one step after its parents' block actions, and the plan's end
/// no earlier than any task's action plus its ADG trip's way back. Not a strict lower bound (a
/// trip in the world the plan actually has at that time may be shorter than the ADG trip, made
/// in the world after every earlier action of the sequence), but a good estimate of what the
/// schedule of the block actions allows.
pub fn chain_estimate(graph: &ActionGraph) -> u64 {
    let mut step = vec![0u64; graph.len()];
    let mut end = 0;
    // Task indices are a topological order (the high level's sequence).
    for k in 0..graph.len() {
        let trip = &graph.trips()[k];
        let to = trip.action_step() as u64;
        let s = graph
            .predecessors(k)
            .iter()
            .map(|&p| step[p] + 1)
            .max()
            .unwrap_or(0)
            .max(to);
        step[k] = s;
        end = end.max(s + trip.cost() - to);
    }
    end
}
