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
    assert!(p.makespan < sequential_makespan(&graph), "{} vs {}", p.makespan, sequential_makespan(&graph));
    assert_eq!(p.rounds.len(), 1);
    assert_eq!(p.rounds[0].method, RoundMethod::Cbs);
}
