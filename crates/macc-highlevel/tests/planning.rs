//! The high level's sequences are executable and build the goal; budgets end searches.

use macc_highlevel::{Budget, Limit, Outcome, SearchOptions, plan, single_robot_plan};
use macc_world::{Block, BlockAction, Dims, Rotation, Scenario, World, validate};
use std::path::PathBuf;
use std::time::Duration;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn shared() -> PathBuf {
    let dir = repo().join("../shared");
    assert!(
        dir.join("suites").is_dir(),
        "../shared (the public benchmark data) is absent: expected {}",
        dir.display()
    );
    dir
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
fn published_structures_give_valid_sequences() {
    let dims = Dims::new(10, 10, 5).unwrap();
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
    let dims = Dims::new(10, 10, 5).unwrap();
    let path = shared().join("suites/dars24-random-200/struct_10x10x4_n0.npy");
    let s = Scenario::load(&path, Some(dims)).unwrap();
    assert_eq!(solve(&s), solve(&s));
}

#[test]
fn budgets_end_the_search_with_an_explicit_outcome() {
    let dims = Dims::new(10, 10, 5).unwrap();
    let path = shared().join("suites/dars24-random-200/random_10x10x4_15block_n3.npy");
    let s = Scenario::load(&path, Some(dims)).unwrap();
    let tiny = |budget: Budget| SearchOptions {
        budget,
        ..SearchOptions::default()
    };
    let (outcome, _) = plan(
        s.dims,
        &s.goal,
        &tiny(Budget {
            max_nodes: 50,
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
