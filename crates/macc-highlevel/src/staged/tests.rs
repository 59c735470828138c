//! Tests of the staged plan as a whole: stages planned one after another, and a level whose
//! last block needs a climb built first.

use super::parts::Split;
use super::*;
use crate::single_robot_plan;
use macc_world::{Block, BlockLength, Dims, Rotation, World, validate};

fn cube(x: i32, y: i32, z: i32) -> Block {
    Block::new(BlockLength::ONE, Rotation::AlongX, Cell::new(x, y, z))
}

#[test]
fn a_staged_plan_builds_the_goal_and_removes_its_scaffolding() {
    let dims = Dims::new(7, 7, 3).unwrap();
    // Two separate two-cube towers: each top cube needs a step.
    let goal = [cube(2, 2, 0), cube(2, 2, 1), cube(4, 4, 0), cube(4, 4, 1)];
    let problem = Problem::new(dims, &goal);
    let options = SearchOptions::default();
    let stages = stage_goals(&goal, dims, Split::Touching);
    assert_eq!(stages.len(), 6);
    let mut stats = SearchStats::default();
    let actions = plan_staged(&problem, &options, &stages, Instant::now(), &mut stats)
        .expect("both towers are easy");
    let start = World::empty(dims);
    let plan = single_robot_plan(&start, &actions).expect("every action is executable");
    validate(&start, &goal, &plan).expect("the plan builds the goal");
    // Four goal cubes and one step per tower, each added and removed.
    assert_eq!(actions.len(), 8, "{actions:?}");
}
/// Three three-blocks side by side along y on a bar along x, one level up on a cube: the
/// middle one's access locations lie in the outer two, so one of those comes last, and then
/// its only access location is outside, two levels up, where the estimates (which let each
/// block be placed from the others' cells, one cube up) see a climb of one cube only.
#[test]
fn a_level_whose_last_block_needs_a_climb_gets_it_built_first() {
    let dims = Dims::new(8, 6, 4).unwrap();
    let top = |x| Block::new(BlockLength::THREE, Rotation::AlongY, Cell::new(x, 2, 2));
    let bar = Block::new(BlockLength::THREE, Rotation::AlongX, Cell::new(3, 2, 1));
    let goal = [cube(3, 2, 0), bar, top(2), top(3), top(4)];
    let problem = Problem::new(dims, &goal);
    // The levels below, with a step to place the bar from.
    let done = vec![
        BlockAction::Add(goal[0]),
        BlockAction::Add(cube(3, 1, 0)),
        BlockAction::Add(bar),
        BlockAction::Remove(cube(3, 1, 0)),
    ];
    assert!(crate::polish::world_after(dims, &done, &[]).is_some());
    let (climb, last) =
        last_block_climb(&problem, &done, &[true; 5]).expect("the estimates miss the climb");
    // An outer block (the first in goal order among equals), on a climb of cubes outside.
    assert_eq!(last, 2);
    assert!(
        climb.len() >= 2 && climb.iter().all(|c| c.x <= 1),
        "{climb:?}"
    );
    // One block alone has no other blocks to come before it: nothing to build.
    let lone = [goal[0], bar, top(3)];
    assert_eq!(
        last_block_climb(&Problem::new(dims, &lone), &done, &[true; 3]),
        None
    );
    // The level is planned with the climb first and the outer block last.
    let g = StageGoal {
        active: vec![true; 5],
        clean: false,
    };
    let mut planned = done.clone();
    let mut stats = SearchStats::default();
    let options = SearchOptions::default();
    let mut planner = Planner {
        problem: &problem,
        options: &options,
        start: Instant::now(),
        stats: &mut stats,
        left: STAGED_EXPANSIONS,
        scale: Scale::Small,
        burying: Burying::AsMade,
    };
    let ok = planner
        .plan_level(&g, &[], &mut planned)
        .expect("no time or memory limit");
    assert!(ok);
    assert!(crate::polish::world_after(dims, &planned, &[]).is_some());
    // Here the stage's first pass finds the level by itself; the climb's own steps: a
    // stage that ends with the climb's cubes, then the other blocks keeping it, then the
    // outer block.
    let earlier = vec![true, true, false, false, false];
    let build = Stage::after(&problem, &done, earlier, false)
        .requiring(&problem, &climb)
        .expect("the climb's cells are scaffold candidates");
    let passes = stage_passes(&options, Scale::Small);
    planner.start = Instant::now();
    let (built, _, _) = planner
        .solve_stage(&passes, &build)
        .expect("no time or memory limit")
        .expect("the climb is built");
    let mut with = done.clone();
    with.extend(built);
    let world = crate::polish::world_after(dims, &with, &[]).expect("executable");
    assert!(climb.iter().all(|&c| world.is_filled(c)));
    let mut rest = g.clone();
    rest.active[last] = false;
    for (goal_of, keep) in [(&rest, &climb[..]), (&g, &[][..])] {
        planner.start = Instant::now();
        let ok = planner
            .plan_stage(goal_of, keep, StagePasses::All, &mut with)
            .expect("no time or memory limit");
        assert!(ok);
    }
    let last_add = (with.iter())
        .rposition(|a| matches!(a, BlockAction::Add(b) if b.length == BlockLength::THREE))
        .unwrap();
    assert_eq!(with[last_add], BlockAction::Add(goal[2]), "{with:?}");
    assert!(crate::polish::world_after(dims, &with, &[]).is_some());
    // The whole staged plan builds the goal and is executable.
    let stages = stage_goals(&goal, dims, Split::Touching);
    let mut stats = SearchStats::default();
    let actions = plan_staged(&problem, &options, &stages, Instant::now(), &mut stats)
        .expect("the levels are solved");
    let start = World::empty(dims);
    let plan = single_robot_plan(&start, &actions).expect("every action is executable");
    validate(&start, &goal, &plan).expect("the plan builds the goal");
}
