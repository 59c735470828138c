//! Shared helpers of the integration tests.
#![allow(dead_code)]

use macc_lowlevel::{Fleet, LowLevelOptions, LowLevelPlan, PostOptimisation, plan};
use macc_world::{Block, BlockAction, BlockLength, Cell, Dims, Rotation, World};
use std::num::NonZeroUsize;

pub fn block(len: i64, rot: u8, x: i32, y: i32, z: i32) -> Block {
    Block::new(
        BlockLength::new(len).expect("odd length"),
        Rotation::from_code(rot).expect("rotation"),
        Cell::new(x, y, z),
    )
}

pub fn options(fleet: Fleet) -> LowLevelOptions {
    LowLevelOptions {
        fleet,
        ..LowLevelOptions::default()
    }
}

/// The default options with the post-optimisation changed by `change`.
pub fn with_post(fleet: Fleet, change: impl FnOnce(&mut PostOptimisation)) -> LowLevelOptions {
    let mut opts = options(fleet);
    change(opts.post.as_mut().expect("post-optimisation on by default"));
    opts
}

pub fn limited(n: usize) -> Fleet {
    Fleet::Limited(NonZeroUsize::new(n).expect("positive"))
}

/// Builds the ADG of `actions` from the empty world, plans it, validates the plan
/// independently and returns it.
pub fn plan_and_validate(
    dims: Dims,
    actions: &[BlockAction],
    opts: &LowLevelOptions,
) -> (macc_adg::ActionGraph, LowLevelPlan) {
    let start = World::empty(dims);
    let graph = macc_adg::build(&start, actions, &macc_adg::AdgOptions::default())
        .expect("executable sequence");
    let p = plan(&start, &graph, opts).unwrap_or_else(|e| panic!("not solved: {e}"));
    let goal: Vec<Block> = graph.final_world().blocks().copied().collect();
    let report = macc_world::validate(&start, &goal, &p.plan)
        .unwrap_or_else(|v| panic!("invalid plan: {v}\n{}", p.plan.to_json()));
    assert_eq!(
        p.stats.invalid_first_plan, None,
        "the safety net was needed"
    );
    assert_eq!(report.makespan, p.makespan);
    assert_eq!(report.sum_of_costs, p.sum_of_costs);
    assert_eq!(report.robots_used, p.robots_used);
    (graph, p)
}

/// The makespan of doing the graph's trips one after another.
pub fn sequential_makespan(graph: &macc_adg::ActionGraph) -> usize {
    graph.trips().iter().map(|t| t.actions.len()).sum()
}
