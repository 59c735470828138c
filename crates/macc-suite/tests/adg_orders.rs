//! The ADG guarantee end to end: for every topological order of the graph built from a high-level
//! sequence (sampled at random), every action is executable in the world made by the actions
//! before it in that order, and the final world is the goal. On the repository's suites, and with
//! the `published-data` feature on the published random suite.

use macc_highlevel::{Outcome, SearchOptions, plan};
use macc_world::{Scenario, World, shortest_trip};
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

/// Samples 25 random topological orders of the graph of each structure's high-level sequence and
/// replays them; returns how many structures the high level solved within 3 s (the others are
/// skipped).
fn check_sampled_orders(structures: &[(String, Scenario)], rng: &mut ChaCha8Rng) -> usize {
    let mut checked = 0;
    for (name, scenario) in structures {
        let mut options = SearchOptions::default();
        options.budget.time_limit = std::time::Duration::from_secs(3);
        let (Outcome::Solved(actions), _) = plan(scenario.dims, &scenario.goal, &options) else {
            eprintln!("{name}: not solved by the high level within 3 s; skipped");
            continue;
        };
        let start = World::empty(scenario.dims);
        let graph = macc_adg::build(&start, &actions, &macc_adg::AdgOptions::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        for _ in 0..25 {
            let order = random_order(&graph, rng);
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
    checked
}

/// The `.ron` structures of a folder of the repository's `scenarios/`, sorted by name.
fn project_structures(folder: &str) -> Vec<(String, Scenario)> {
    let dir = macc_suite::repo_root().join("scenarios").join(folder);
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        .collect();
    files.sort();
    files
        .iter()
        .map(|p| {
            let name = p.file_stem().unwrap().to_string_lossy().into_owned();
            (name, Scenario::load(p, None).unwrap())
        })
        .collect()
}

#[test]
fn every_sampled_topological_order_is_executable_on_the_project_suites() {
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    let mut structures = project_structures("");
    structures.extend(
        project_structures("suites/random-10x10x5-15")
            .into_iter()
            .take(12),
    );
    let checked = check_sampled_orders(&structures, &mut rng);
    assert!(
        checked + 2 >= structures.len(),
        "only {checked} of {} structures were checked",
        structures.len()
    );
}

#[cfg(feature = "published-data")]
#[test]
fn every_sampled_topological_order_is_executable_on_the_published_suite() {
    let dir = macc_suite::require_shared_dir().join("suites/dars24-random-200");
    let dims = macc_world::Dims::new(10, 10, 5).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    let structures: Vec<(String, Scenario)> = (0..15)
        .map(|i| format!("struct_10x10x4_n{i}"))
        .chain((0..12).map(|i| format!("random_10x10x4_15block_n{i}")))
        .map(|name| {
            let s = Scenario::load(&dir.join(format!("{name}.npy")), Some(dims)).unwrap();
            (name, s)
        })
        .collect();
    let checked = check_sampled_orders(&structures, &mut rng);
    assert!(checked >= 20, "only {checked} structures were checked");
}
