//! The ADG guarantee on the published suite: for every topological order of the graph built from
//! a high-level sequence (sampled at random), every action is executable in the world made by the
//! actions before it in that order, and the final world is the goal.

use macc_highlevel::{Outcome, SearchOptions, plan};
use macc_suite::require_shared_dir;
use macc_world::{Dims, Scenario, World, shortest_trip};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A random topological order: repeatedly take a random action whose predecessors are all done.
fn random_order(graph: &macc_adg::ActionGraph, rng: &mut ChaCha8Rng) -> Vec<usize> {
    let n = graph.len();
    let mut done = vec![false; n];
    let mut order = Vec::with_capacity(n);
    while order.len() < n {
        let ready: Vec<usize> = (0..n)
            .filter(|&i| !done[i] && graph.predecessors(i).iter().all(|&p| done[p]))
            .collect();
        let pick = ready[rng.random_range(0..ready.len())];
        done[pick] = true;
        order.push(pick);
    }
    order
}

#[test]
fn every_sampled_topological_order_is_executable() {
    let dir = require_shared_dir().join("suites/dars24-random-200");
    let dims = Dims::new(10, 10, 5).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    let mut checked = 0;
    let names: Vec<String> = (0..15)
        .map(|i| format!("struct_10x10x4_n{i}"))
        .chain((0..12).map(|i| format!("random_10x10x4_15block_n{i}")))
        .collect();
    for name in &names {
        let scenario = Scenario::load(&dir.join(format!("{name}.npy")), Some(dims)).unwrap();
        let mut options = SearchOptions::default();
        options.budget.time_limit = std::time::Duration::from_secs(3);
        let (Outcome::Solved(actions), _) = plan(scenario.dims, &scenario.goal, &options) else {
            eprintln!("{name}: not solved by the high level within 3 s; skipped");
            continue;
        };
        let start = World::empty(scenario.dims);
        let graph = macc_adg::build(&start, &actions).unwrap_or_else(|e| panic!("{name}: {e}"));
        for _ in 0..25 {
            let order = random_order(&graph, &mut rng);
            assert!(graph.is_topological_order(&order));
            let mut world = start.clone();
            for &i in &order {
                shortest_trip(&world, actions[i]).unwrap_or_else(|e| {
                    panic!(
                        "{name}: action {i} ({}) in order {order:?}: {e}",
                        actions[i]
                    )
                });
                world.apply(&actions[i]).unwrap();
            }
            assert!(
                world.same_structure(&scenario.goal),
                "{name}: order {order:?} ends elsewhere"
            );
        }
        checked += 1;
    }
    assert!(checked >= 20, "only {checked} structures were checked");
}
