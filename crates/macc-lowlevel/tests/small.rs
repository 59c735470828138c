//! Small hand-made cases: parallel rounds, scaffolding, robot-robot and world conflicts, fleets.

mod common;
use common::*;
use macc_lowlevel::{Fleet, RoundMethod};
use macc_world::{BlockAction, Dims};

fn dims(x: i64, y: i64, z: i64) -> Dims {
    Dims::new(x, y, z).expect("dims")
}

#[test]
fn two_independent_blocks_run_in_parallel() {
    let actions = [
        BlockAction::Add(block(1, 0, 1, 1, 0)),
        BlockAction::Add(block(1, 0, 5, 5, 0)),
    ];
    let (graph, p) = plan_and_validate(dims(7, 7, 3), &actions, &options(Fleet::Auto));
    assert_eq!(graph.rounds().len(), 1);
    assert_eq!(p.robots_used, 2);
    assert!(
        p.makespan < sequential_makespan(&graph),
        "{} vs {}",
        p.makespan,
        sequential_makespan(&graph)
    );
    assert_eq!(p.rounds.len(), 1);
    assert_eq!(p.rounds[0].method, RoundMethod::OptimalCbs);
}

/// A wall-less world without a second level: carried blocks are above the top and never collide.
fn flat(x: i64, y: i64) -> Dims {
    dims(x, y, 1)
}

#[test]
fn scaffold_is_placed_used_and_removed_in_three_rounds() {
    // Two pillars and a length-3 beam on them at z = 1; the beam's access locations are at
    // z = 1, so the robot needs a scaffold at (3, 2, 0) to stand on, removed at the end.
    let scaffold = block(1, 0, 3, 2, 0);
    let actions = [
        BlockAction::Add(block(1, 0, 2, 3, 0)),
        BlockAction::Add(block(1, 0, 4, 3, 0)),
        BlockAction::Add(scaffold),
        BlockAction::Add(block(3, 0, 3, 3, 1)),
        BlockAction::Remove(scaffold),
    ];
    let (graph, p) = plan_and_validate(dims(7, 7, 3), &actions, &options(Fleet::Auto));
    let rounds = graph.rounds();
    assert_eq!(rounds.len(), 3, "rounds {rounds:?}");
    assert_eq!(rounds[1], vec![3]);
    assert_eq!(rounds[2], vec![4]);
    assert_eq!(p.rounds.len(), 3);
    assert!(p.makespan < sequential_makespan(&graph));
}

/// Both tasks are reached only through a one-cell corridor from (3, 0): their shortest paths
/// meet at the entry, and CBS must separate them.
#[test]
fn robots_sharing_a_corridor_are_separated() {
    let d = flat(7, 6);
    let mut walls = Vec::new();
    for y in 1..6 {
        for x in 0..7 {
            let room = (3..=4).contains(&y) && (1..=5).contains(&x);
            let corridor = x == 3 && (1..=2).contains(&y);
            if !room && !corridor {
                walls.push(block(1, 0, x, y, 0));
            }
        }
    }
    let start = macc_world::World::with_blocks(d, walls).expect("walls");
    let actions = [
        BlockAction::Add(block(1, 0, 1, 4, 0)),
        BlockAction::Add(block(1, 0, 5, 4, 0)),
    ];
    let graph =
        macc_adg::build(&start, &actions, &macc_adg::AdgOptions::default()).expect("executable");
    assert_eq!(graph.rounds().len(), 1);
    // CBS needs more constraint-tree nodes here than the default cap (8), which otherwise
    // hands the round to prioritized planning.
    let mut opts = options(Fleet::Auto);
    opts.limits.cbs_nodes_per_round = 64;
    let p = macc_lowlevel::plan(&start, &graph, &opts).unwrap_or_else(|e| panic!("{e}"));
    let goal: Vec<_> = graph.final_world().blocks().copied().collect();
    macc_world::validate(&start, &goal, &p.plan).expect("valid");
    assert_eq!(p.stats.invalid_first_plan, None);
    assert_eq!(p.rounds[0].method, RoundMethod::OptimalCbs);
    assert!(p.rounds[0].cbs_nodes > 1, "a conflict had to be resolved");
    assert!(p.stats.conflicts.vertex + p.stats.conflicts.edge > 0);
    let longest = graph.trips().iter().map(|t| t.actions.len()).max().unwrap();
    assert!(
        p.makespan > longest,
        "both robots cannot use the corridor at once"
    );
    assert!(p.makespan < sequential_makespan(&graph));
}

/// Robot 1's quickest way to (3, 3) passes (3, 1), which robot 0 fills in the same round (the
/// ADG trip of robot 1 avoids it because it is computed after robot 0's block). The pending
/// block must be respected in time: the validator rejects walking into a placed block.
#[test]
fn same_round_block_in_a_path_is_resolved() {
    let actions = [
        BlockAction::Add(block(1, 0, 3, 1, 0)),
        BlockAction::Add(block(1, 0, 3, 3, 0)),
    ];
    let (graph, p) = plan_and_validate(flat(7, 7), &actions, &options(Fleet::Auto));
    assert_eq!(graph.rounds().len(), 1, "independent actions");
    // The ADG trip of action 1 avoids the cell (3, 1, 0) and is longer than the straight one.
    assert!(graph.trips()[1].actions.len() > 5);
    assert_eq!(p.rounds[0].method, RoundMethod::OptimalCbs);
    // The optimum lets robot 1 detour rather than delay robot 0; what matters here is that the
    // pending block was planned around in time and the validator accepted the result. The
    // world-conflict branches themselves are unit-tested in `domain/` and exercised on the
    // published structures (tests/published.rs).
    assert!(p.makespan < sequential_makespan(&graph));
}

#[test]
fn one_robot_fleet_gives_a_single_robot_plan() {
    let actions = [
        BlockAction::Add(block(1, 0, 1, 1, 0)),
        BlockAction::Add(block(1, 0, 5, 5, 0)),
        BlockAction::Add(block(3, 1, 3, 3, 0)),
    ];
    let (graph, p) = plan_and_validate(dims(7, 7, 3), &actions, &options(limited(1)));
    assert_eq!(p.robots_used, 1);
    assert_eq!(p.plan.robots.len(), 1);
    assert_eq!(p.rounds.len(), 3, "one sub-round per task");
    assert!(p.makespan <= sequential_makespan(&graph));
}

/// A fleet far larger than the tasks (here the largest number there is) plans like a fleet of
/// one robot per task: it is neither allocated nor walked through robot by robot.
#[test]
fn huge_fleet_plans_like_one_robot_per_task() {
    let actions = [
        BlockAction::Add(block(1, 0, 1, 1, 0)),
        BlockAction::Add(block(1, 0, 5, 5, 0)),
        BlockAction::Add(block(3, 1, 3, 3, 0)),
    ];
    let huge = Fleet::Limited(std::num::NonZeroUsize::MAX);
    let (_, p) = plan_and_validate(dims(7, 7, 3), &actions, &options(huge));
    let (_, q) = plan_and_validate(dims(7, 7, 3), &actions, &options(limited(actions.len())));
    assert_eq!(p.plan, q.plan);
    assert!(p.plan.robots.len() <= actions.len());
}

#[test]
fn two_robot_fleet_splits_a_four_task_round() {
    let actions = [
        BlockAction::Add(block(1, 0, 1, 1, 0)),
        BlockAction::Add(block(1, 0, 5, 5, 0)),
        BlockAction::Add(block(1, 0, 1, 5, 0)),
        BlockAction::Add(block(1, 0, 5, 1, 0)),
    ];
    let (graph, p) = plan_and_validate(dims(7, 7, 3), &actions, &options(limited(2)));
    assert_eq!(graph.rounds().len(), 1);
    assert_eq!(p.plan.robots.len(), 2);
    assert_eq!(p.robots_used, 2);
    assert_eq!(p.rounds.len(), 2);
    for r in &p.rounds {
        assert_eq!(r.tasks.len(), 2);
    }
    let (_, auto) = plan_and_validate(dims(7, 7, 3), &actions, &options(Fleet::Auto));
    assert_eq!(auto.robots_used, 4);
    assert!(auto.makespan <= p.makespan);
    assert!(p.makespan < sequential_makespan(&graph));
}

#[test]
fn same_input_same_plan() {
    let actions = [
        BlockAction::Add(block(1, 0, 3, 1, 0)),
        BlockAction::Add(block(1, 0, 3, 3, 0)),
        BlockAction::Add(block(3, 0, 3, 5, 0)),
    ];
    let (_, a) = plan_and_validate(flat(7, 7), &actions, &options(Fleet::Auto));
    let (_, b) = plan_and_validate(flat(7, 7), &actions, &options(Fleet::Auto));
    assert_eq!(a.plan, b.plan);
}

#[test]
fn empty_graph_gives_an_empty_plan() {
    let (_, p) = plan_and_validate(dims(5, 5, 2), &[], &options(Fleet::Auto));
    assert_eq!((p.makespan, p.sum_of_costs, p.robots_used), (0, 0, 0));
}

/// With no time at all the low level gives up with an explicit out-of-budget outcome (it never
/// overruns its limit to finish a plan); with time it solves the same graph.
#[test]
fn zero_time_limit_is_out_of_budget() {
    let actions = [
        BlockAction::Add(block(1, 0, 1, 1, 0)),
        BlockAction::Add(block(1, 0, 5, 5, 0)),
        BlockAction::Add(block(1, 0, 3, 5, 0)),
    ];
    let start = macc_world::World::empty(dims(7, 7, 3));
    let graph = macc_adg::build(&start, &actions, &macc_adg::AdgOptions::default())
        .expect("executable sequence");
    let mut opts = options(Fleet::Auto);
    opts.limits.time = std::time::Duration::ZERO;
    let result = macc_lowlevel::plan(&start, &graph, &opts);
    let Err(error @ macc_lowlevel::LowLevelError::OutOfTime { .. }) = result else {
        panic!("expected out of time: {result:?}");
    };
    assert!(error.to_string().contains("time limit"), "{error}");
    let (_, p) = plan_and_validate(dims(7, 7, 3), &actions, &options(Fleet::Auto));
    assert!(!p.stats.time_limit_reached);
}

/// Post-optimising the best two plans, or more rounds of it, is never worse than one round
/// on the best plan alone.
#[test]
fn two_post_optimised_plans_are_no_worse() {
    let actions = [
        BlockAction::Add(block(1, 0, 2, 3, 0)),
        BlockAction::Add(block(1, 0, 4, 3, 0)),
        BlockAction::Add(block(1, 0, 3, 2, 0)),
        BlockAction::Add(block(3, 0, 3, 3, 1)),
        BlockAction::Remove(block(1, 0, 3, 2, 0)),
    ];
    let one = options(Fleet::Auto);
    let two = with_post(Fleet::Auto, |post| {
        post.plans = std::num::NonZeroUsize::new(2).expect("positive");
    });
    let rounds = with_post(Fleet::Auto, |post| {
        post.rounds = std::num::NonZeroUsize::new(3).expect("positive");
    });
    let (_, p1) = plan_and_validate(dims(7, 7, 3), &actions, &one);
    for opts in [two, rounds] {
        let (_, p2) = plan_and_validate(dims(7, 7, 3), &actions, &opts);
        assert!(
            (p2.makespan, p2.sum_of_costs) <= (p1.makespan, p1.sum_of_costs),
            "{:?} vs {:?}",
            (p2.makespan, p2.sum_of_costs),
            (p1.makespan, p1.sum_of_costs)
        );
    }
}

/// The critical-chain estimate lies between the longest trip and doing the trips one after
/// another, and the plan is no shorter than the longest trip.
#[test]
fn chain_estimate_is_between_longest_trip_and_sequential() {
    let actions = [
        BlockAction::Add(block(1, 0, 2, 3, 0)),
        BlockAction::Add(block(1, 0, 4, 3, 0)),
        BlockAction::Add(block(1, 0, 3, 2, 0)),
        BlockAction::Add(block(3, 0, 3, 3, 1)),
        BlockAction::Remove(block(1, 0, 3, 2, 0)),
    ];
    let (graph, p) = plan_and_validate(dims(7, 7, 3), &actions, &options(Fleet::Auto));
    let est = macc_lowlevel::chain_estimate(&graph) as usize;
    let longest = graph
        .trips()
        .iter()
        .map(|t| t.actions.len())
        .max()
        .unwrap_or(0);
    assert!(longest < est, "{longest} vs {est}");
    assert!(est < sequential_makespan(&graph), "{est}");
    assert!(p.makespan >= longest);
}
