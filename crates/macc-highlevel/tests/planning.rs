//! The high level's sequences are executable and build the goal; budgets end searches.

use macc_highlevel::{Budget, Limit, Outcome, SearchOptions, plan, single_robot_plan};
use macc_world::{Block, BlockAction, Rotation, Scenario, World, validate};
use std::path::PathBuf;
use std::time::Duration;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The published data (`published-data` tier): `MACC_SHARED`, else `shared/` beside the
/// repository; a panic when they are absent.
#[cfg(feature = "published-data")]
fn shared() -> PathBuf {
    let dir = std::env::var_os("MACC_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo().join("../shared"));
    assert!(
        dir.join("suites").is_dir(),
        "the published data are absent: expected {} (or MACC_SHARED; see docs/data.md)",
        dir.display()
    );
    dir
}

/// Structure `n` of the repository's generated 15-block suite in 10x10x5.
fn generated(n: usize) -> Scenario {
    let path = repo().join(format!(
        "scenarios/suites/random-10x10x5-15/random_10x10x5_15block_s1_n{n}.ron"
    ));
    Scenario::load(&path, None).unwrap()
}

fn solve(s: &Scenario) -> Vec<BlockAction> {
    let (outcome, stats) = plan(s.dims, &s.goal, &SearchOptions::default());
    match outcome {
        Outcome::Solved(actions) => actions,
        other => panic!("{}: {other:?} after {stats:?}", s.name),
    }
}

fn check(s: &Scenario, actions: &[BlockAction]) {
    let start = World::empty(s.dims);
    let plan = single_robot_plan(&start, actions).unwrap_or_else(|e| panic!("{}: {e:?}", s.name));
    let report = validate(&start, &s.goal, &plan).unwrap_or_else(|v| panic!("{}: {v}", s.name));
    assert_eq!(report.robots_used, 1);
    let adds = actions
        .iter()
        .filter(|a| matches!(a, BlockAction::Add(_)))
        .count();
    let removes = actions.len() - adds;
    assert_eq!(
        adds - removes,
        s.goal.len(),
        "{}: every scaffold is removed",
        s.name
    );
}

#[test]
fn project_scenarios_are_solved_with_scaffolding_where_needed() {
    for name in ["tower_5x5x4", "bridge_7x5x3", "cantilever_9x7x4"] {
        let s = Scenario::load(&repo().join(format!("scenarios/{name}.ron")), None).unwrap();
        let actions = solve(&s);
        check(&s, &actions);
        if name == "tower_5x5x4" {
            // Three cubes, the top one at z = 2: at least a two-step staircase.
            assert!(actions.len() >= 3 + 2 * 2, "{actions:?}");
        }
    }
}

#[test]
fn generated_structures_give_valid_sequences() {
    for n in [0, 4, 7, 11] {
        let s = generated(n);
        let actions = solve(&s);
        check(&s, &actions);
    }
}

#[cfg(feature = "published-data")]
#[test]
fn published_structures_give_valid_sequences() {
    let dims = macc_world::Dims::new(10, 10, 5).unwrap();
    let dir = shared().join("suites/dars24-random-200");
    for name in [
        "random_10x10x4_15block_n0",
        "random_10x10x4_15block_n4",
        "struct_10x10x4_n0",
        "struct_10x10x4_n3",
    ] {
        let s = Scenario::load(&dir.join(format!("{name}.npy")), Some(dims)).unwrap();
        let actions = solve(&s);
        check(&s, &actions);
    }
}

#[test]
fn the_search_is_deterministic() {
    let s = generated(2);
    assert_eq!(solve(&s), solve(&s));
}

#[test]
fn budgets_end_the_search_with_an_explicit_outcome() {
    // One plain A* pass (no portfolio to fall back on), on the first generated structure whose
    // pass expands a few hundred states: the memory check runs every 64 expansions, so a search
    // that ends sooner never meets a memory budget.
    let tiny = |budget: Budget| SearchOptions {
        budget,
        strategy: macc_highlevel::Strategy::SinglePass(macc_highlevel::SearchMode::AStar),
        improvement_expansions: 0,
        ..SearchOptions::default()
    };
    let s = (0..50)
        .map(generated)
        .find(|s| {
            let probe = Budget {
                max_nodes: 20_000,
                ..Budget::default()
            };
            plan(s.dims, &s.goal, &tiny(probe)).1.expanded > 300
        })
        .expect("a generated structure whose search expands more than 300 states");
    let (outcome, _) = plan(
        s.dims,
        &s.goal,
        // Fewer states than the goal has blocks: no sequence fits, whatever the search order.
        &tiny(Budget {
            max_nodes: 5,
            ..Budget::default()
        }),
    );
    assert_eq!(outcome, Outcome::OutOfBudget(Limit::Nodes));
    let (outcome, _) = plan(
        s.dims,
        &s.goal,
        &tiny(Budget {
            time_limit: Duration::ZERO,
            ..Budget::default()
        }),
    );
    assert_eq!(outcome, Outcome::OutOfBudget(Limit::Time));
    let (outcome, _) = plan(
        s.dims,
        &s.goal,
        &tiny(Budget {
            max_memory_bytes: 1,
            ..Budget::default()
        }),
    );
    assert_eq!(outcome, Outcome::OutOfBudget(Limit::Memory));
}

#[test]
fn an_unreachable_goal_is_infeasible() {
    // A cube whose access locations (of either rotation) all lie outside the world: a 1x1x1
    // world. (In a 3x1x1 world rotation 1 would reach it from (0, 0, 0).)
    let s = Scenario::from_ron(
        "Scenario(name: \"boxed\", world: (1, 1, 1), blocks: [(length: 1, rotation: 0, at: (0, 0, 0))])",
        None,
    )
    .unwrap();
    let (outcome, _) = plan(s.dims, &s.goal, &SearchOptions::default());
    assert_eq!(outcome, Outcome::Infeasible);
}

#[test]
fn a_cube_is_placed_with_the_rotation_that_reaches_it() {
    // Along x the cube at (1, 0, 0) is handled from (1, -1, 0) or (1, 1, 0), outside a 3x1x1
    // world; along y from (0, 0, 0) or (2, 0, 0). The goal does not fix a cube's rotation.
    let s = Scenario::from_ron(
        "Scenario(name: \"corridor\", world: (3, 1, 1), blocks: [(length: 1, rotation: 0, at: (1, 0, 0))])",
        None,
    )
    .unwrap();
    let (outcome, _) = plan(s.dims, &s.goal, &SearchOptions::default());
    let turned = Block {
        rotation: Rotation::AlongY,
        ..s.goal[0]
    };
    assert_eq!(outcome, Outcome::Solved(vec![BlockAction::Add(turned)]));
}

/// A goal of 40 blocks is large: it is planned in stages first, part by part and level by
/// level, and the sequence still builds it without scaffolding left.
#[test]
fn a_large_structure_is_planned_in_stages() {
    let path = repo().join("scenarios/suites/scale-40-16x16x6/random_16x16x6_40block_s28_n0.ron");
    let s = Scenario::load(&path, None).unwrap();
    assert_eq!(s.goal.len(), 40);
    let (outcome, stats) = plan(s.dims, &s.goal, &SearchOptions::default());
    let Outcome::Solved(actions) = outcome else {
        panic!("{}: {outcome:?} after {stats:?}", s.name);
    };
    assert!(stats.staged, "{stats:?}");
    check(&s, &actions);
}
