//! RULES.md §4 through the independent validator: multi-robot conflicts, the end conditions and
//! the plan's figures.

mod common;

use common::*;
use macc_world::{Action, Block, Plan, Rule, ValidationReport, Violation, World, validate};

fn run(
    start: &World,
    goal: &[Block],
    robots: Vec<Vec<Action>>,
) -> Result<ValidationReport, Violation> {
    validate(start, goal, &Plan::new(robots))
}

fn rule_at(result: Result<ValidationReport, Violation>) -> (usize, Rule) {
    let v = result.expect_err("the plan must be invalid");
    (v.step, v.rule)
}

#[test]
fn two_robots_swapping_cells_collide() {
    let w = world(dims(5, 5, 3), &[]);
    let a = vec![
        enter(1, 0, 0, 1, None),
        mv(2, 0, 0),
        mv(1, 0, 0),
        Action::Exit,
    ];
    let b = vec![
        enter(2, 0, 0, 1, None),
        mv(1, 0, 0),
        mv(2, 0, 0),
        Action::Exit,
    ];
    assert_eq!(
        rule_at(run(&w, &[], vec![a.clone(), b])),
        (1, Rule::SweptCollision)
    );
    // Alone, either robot's plan is fine.
    assert!(run(&w, &[], vec![a]).is_ok());
}

#[test]
fn following_into_a_cell_being_left_collides() {
    let w = world(dims(5, 5, 3), &[]);
    let a = vec![
        enter(1, 0, 0, 1, None),
        mv(2, 0, 0),
        mv(1, 0, 0),
        Action::Exit,
    ];
    let b = vec![
        enter(2, 0, 0, 1, None),
        mv(3, 0, 0),
        mv(2, 0, 0),
        mv(3, 0, 0),
    ];
    let v = run(&w, &[], vec![a.clone(), b]).unwrap_err();
    assert_eq!(
        (v.step, v.rule, v.robot, v.other_robot),
        (1, Rule::SweptCollision, Some(0), Some(1))
    );
    // One step later the cell is free.
    let b = vec![
        enter(2, 0, 0, 1, None),
        mv(3, 0, 0),
        mv(4, 0, 0),
        Action::Exit,
    ];
    let a = vec![
        Action::Wait,
        enter(1, 0, 0, 1, None),
        mv(2, 0, 0),
        mv(1, 0, 0),
        Action::Exit,
    ];
    assert!(run(&w, &[], vec![a, b]).is_ok());
}

#[test]
fn two_robots_on_one_cell_collide() {
    let w = world(dims(5, 5, 3), &[]);
    let a = vec![enter(0, 0, 0, 0, None), Action::Exit];
    let b = vec![enter(0, 0, 0, 1, None), Action::Exit];
    let v = run(&w, &[], vec![a, b]).unwrap_err();
    assert_eq!((v.step, v.rule), (0, Rule::RobotCollision));
    assert!(v.to_string().contains("robot 0 and robot 1"), "{v}");
}

#[test]
fn a_carried_block_over_anothers_robot_is_no_collision() {
    // A carries a length 3 along x one level up; B drives beneath its ends.
    let w = world(dims(5, 5, 3), &[]);
    let a = vec![
        enter(2, 0, 0, 0, carry(3)),
        mv(2, 1, 0),
        mv(2, 0, 0),
        Action::Exit,
    ];
    let b = vec![enter(1, 0, 0, 0, None), Action::Exit];
    let r = run(&w, &[], vec![a, b]).unwrap();
    assert_eq!((r.makespan, r.sum_of_costs, r.robots_used), (4, 6, 2));
}

#[test]
fn a_robot_leaving_the_cell_a_block_is_placed_into_collides() {
    let w = world(dims(5, 5, 3), &[]);
    let goal = [cube(2, 2, 0)];
    let a = vec![
        Action::Wait,
        enter(2, 0, 0, 0, carry(1)),
        mv(2, 1, 0),
        Action::Place(cube(2, 2, 0)),
        mv(2, 0, 0),
        Action::Exit,
    ];
    let b = vec![
        enter(2, 4, 0, 0, None),
        mv(2, 3, 0),
        mv(2, 2, 0),
        mv(2, 3, 0),
        mv(2, 4, 0),
    ];
    // B leaves (2, 2, 0) in step 3, the step in which A places into it.
    assert_eq!(
        rule_at(run(&w, &goal, vec![a.clone(), b])),
        (3, Rule::SweptCollision)
    );
    let b = vec![
        enter(2, 4, 0, 0, None),
        mv(2, 3, 0),
        mv(2, 4, 0),
        Action::Exit,
    ];
    assert!(
        run(&w, &goal, vec![a, b]).is_ok(),
        "B stays clear of the target"
    );
}

#[test]
fn a_robot_under_a_block_being_placed_collides() {
    // A bridge gap at (3, 2, 0) under the deck (2..=4, 2, 1). B stands in the gap with a cube
    // held up in the deck's centre cell and drives out in the very step A places the deck:
    // both end states are legal, only the swept cells meet.
    let d = dims(7, 5, 3);
    let start = world(d, &[cube(2, 2, 0), cube(4, 2, 0), cube(3, 1, 0)]);
    let mut goal: Vec<Block> = start.blocks().copied().collect();
    goal.push(block(3, 0, 3, 2, 1));
    let a = vec![
        Action::Wait,
        enter(3, 0, 0, 0, carry(3)),
        mv(3, 1, 1),
        Action::Place(block(3, 0, 3, 2, 1)),
        mv(3, 0, 0),
        Action::Exit,
    ];
    let b = vec![
        enter(3, 4, 0, 0, carry(1)),
        mv(3, 3, 0),
        mv(3, 2, 0),
        mv(3, 3, 0),
    ];
    let v = run(&start, &goal, vec![a.clone(), b]).unwrap_err();
    assert_eq!((v.step, v.rule), (3, Rule::SweptCollision), "{v}");
    assert_eq!(v.detail, "cell (3, 2, 1)");
    let b = vec![
        enter(3, 4, 0, 0, carry(1)),
        mv(3, 3, 0),
        mv(3, 4, 0),
        Action::Exit,
    ];
    assert!(run(&start, &goal, vec![a, b]).is_ok());
}

#[test]
fn two_robots_placing_into_the_same_cells_conflict() {
    let w = world(dims(5, 5, 3), &[]);
    let goal = [cube(2, 2, 0)];
    let a = vec![
        enter(2, 0, 0, 0, carry(1)),
        mv(2, 1, 0),
        Action::Place(cube(2, 2, 0)),
    ];
    let b = vec![
        enter(2, 4, 0, 0, carry(1)),
        mv(2, 3, 0),
        Action::Place(cube(2, 2, 0)),
    ];
    let v = run(&w, &goal, vec![a, b]).unwrap_err();
    assert_eq!(
        (v.step, v.rule, v.robot),
        (2, Rule::SimultaneousBlockConflict, Some(1))
    );
}

#[test]
fn a_pickup_removing_the_support_of_a_block_placed_in_the_same_step_fails() {
    let d = dims(5, 5, 3);
    let start = world(d, &[cube(2, 2, 0), cube(2, 3, 0)]);
    let a = vec![
        enter(2, 0, 0, 0, None),
        mv(2, 1, 0),
        Action::Pickup(cube(2, 2, 0)),
        mv(2, 0, 0),
        Action::Exit,
    ];
    let b = vec![
        enter(2, 4, 0, 0, carry(1)),
        mv(2, 3, 1),
        Action::Place(cube(2, 2, 1)),
        mv(2, 4, 0),
        Action::Exit,
    ];
    let goal = [cube(2, 3, 0), cube(2, 2, 1)];
    assert_eq!(
        rule_at(run(&start, &goal, vec![a, b.clone()])),
        (2, Rule::UnsupportedAfterStep)
    );
    // Without the pick-up, B's plan is fine.
    let goal = [cube(2, 2, 0), cube(2, 3, 0), cube(2, 2, 1)];
    assert!(run(&start, &goal, vec![b]).is_ok());
}

#[test]
fn a_turn_into_a_block_placed_in_the_same_step_fails() {
    // A turns carrying a length 3 while B places a cube in the corner of A's turning square:
    // the square is clear in W_t but not in W_{t+1}.
    let d = dims(6, 6, 3);
    let start = world(d, &[cube(3, 3, 0), cube(3, 4, 0)]);
    let a = vec![
        enter(2, 0, 0, 0, carry(3)),
        mv(2, 1, 0),
        mv(2, 2, 0),
        Action::Turn,
    ];
    let b = vec![
        Action::Wait,
        enter(3, 5, 0, 0, carry(1)),
        mv(3, 4, 1),
        Action::Place(cube(3, 3, 1)),
    ];
    let v = run(&start, &[], vec![a.clone(), b]).unwrap_err();
    assert_eq!(
        (v.step, v.rule, v.robot),
        (3, Rule::TurnSquareBlocked, Some(0)),
        "{v}"
    );
    // A cube already there one step earlier is caught against W_t by the rule itself.
    let b = vec![
        enter(3, 5, 0, 0, carry(1)),
        mv(3, 4, 1),
        Action::Place(cube(3, 3, 1)),
    ];
    let v = run(&start, &[], vec![a, b]).unwrap_err();
    assert_eq!(
        (v.step, v.rule, v.robot),
        (3, Rule::TurnSquareBlocked, Some(0)),
        "{v}"
    );
}

#[test]
fn a_plan_that_leaves_scaffolding_is_invalid() {
    let w = world(dims(5, 5, 3), &[]);
    let goal = [cube(2, 2, 0)];
    let a = vec![
        enter(2, 0, 0, 0, carry(1)),
        mv(2, 1, 0),
        Action::Place(cube(2, 2, 0)),
        mv(2, 0, 0),
        Action::Exit,
        enter(1, 0, 0, 0, carry(1)),
        Action::Place(cube(1, 1, 0)),
        Action::Exit,
    ];
    let v = run(&w, &goal, vec![a]).unwrap_err();
    assert_eq!((v.step, v.rule), (8, Rule::GoalMismatch));
    assert!(
        v.detail.contains("(1, 1, 0) is not part of the goal"),
        "{}",
        v.detail
    );
}

#[test]
fn a_plan_missing_a_goal_block_is_invalid() {
    let w = world(dims(5, 5, 3), &[]);
    let v = run(
        &w,
        &[cube(2, 2, 0)],
        vec![vec![enter(0, 0, 0, 0, None), Action::Exit]],
    )
    .unwrap_err();
    assert_eq!(v.rule, Rule::GoalMismatch);
    assert!(v.detail.contains("(2, 2, 0) is missing"), "{}", v.detail);
}

#[test]
fn a_robot_not_back_at_the_depot_is_invalid() {
    let w = world(dims(5, 5, 3), &[]);
    let goal = [cube(2, 2, 0)];
    let a = vec![
        enter(2, 0, 0, 0, carry(1)),
        mv(2, 1, 0),
        Action::Place(cube(2, 2, 0)),
    ];
    let v = run(&w, &goal, vec![vec![Action::Wait], a]).unwrap_err();
    assert_eq!(
        (v.step, v.rule, v.robot),
        (3, Rule::NotBackAtDepot, Some(1))
    );
}

#[test]
fn a_valid_plan_reports_makespan_cost_and_robots_used() {
    // Robot 0 waits three steps, then places a cube; robot 1 passes by; robot 2 never enters.
    // Waits cost nothing, and trailing waits do not lengthen the makespan.
    let w = world(dims(5, 5, 3), &[]);
    let goal = [block(1, 1, 2, 2, 0)];
    let a = vec![
        Action::Wait,
        Action::Wait,
        Action::Wait,
        enter(0, 2, 0, 1, carry(1)),
        mv(1, 2, 0),
        Action::Place(block(1, 1, 2, 2, 0)),
        mv(0, 2, 0),
        Action::Exit,
        Action::Wait,
        Action::Wait,
    ];
    let b = vec![
        enter(4, 4, 0, 1, None),
        mv(3, 4, 0),
        mv(4, 4, 0),
        Action::Exit,
    ];
    let c = vec![Action::Wait; 12];
    let r = run(&w, &goal, vec![a, b, c]).unwrap();
    assert_eq!((r.makespan, r.sum_of_costs, r.robots_used), (8, 9, 2));
    // A length 1 block matches the goal whatever its rotation.
    let goal_r0 = [cube(2, 2, 0)];
    let plan = Plan::new(vec![vec![
        enter(0, 2, 0, 1, carry(1)),
        mv(1, 2, 0),
        Action::Place(block(1, 1, 2, 2, 0)),
        mv(0, 2, 0),
        Action::Exit,
    ]]);
    assert!(validate(&w, &goal_r0, &plan).is_ok());
}

#[test]
fn a_length_three_in_the_wrong_rotation_does_not_match_the_goal() {
    let w = world(dims(5, 5, 3), &[]);
    let goal = [block(3, 0, 2, 2, 0)];
    let a = vec![
        enter(0, 2, 0, 1, carry(3)),
        mv(1, 2, 0),
        Action::Place(block(3, 1, 2, 2, 0)),
        mv(0, 2, 0),
        Action::Exit,
    ];
    assert_eq!(rule_at(run(&w, &goal, vec![a])).1, Rule::GoalMismatch);
}

#[test]
fn the_violation_names_step_robot_action_and_rule() {
    let w = world(dims(5, 5, 3), &[]);
    let v = run(
        &w,
        &[],
        vec![vec![Action::Wait], vec![enter(2, 2, 0, 0, None)]],
    )
    .unwrap_err();
    assert_eq!(
        v.to_string(),
        "step 0, robot 1, action `enter at (2, 2, 0) rotation 0 empty-handed`: \
         enter must go to a boundary cell at z = 0"
    );
}

/// The plan format's example: in a 5x5x3 world, one robot brings a length-3 block in and places
/// it, another enters, turns and leaves (makespan 6, sum of costs 10: the wait costs nothing).
#[test]
fn the_two_robot_example_plan_is_valid() {
    let json = r#"{ "format": "macc-plan/1",
      "robots": [
        { "actions": [
            "wait",
            { "enter": { "at": [2, 0, 0], "rotation": 0, "carry": 3 } },
            { "move":  { "to": [2, 1, 0] } },
            { "place": { "length": 3, "rotation": 0, "at": [2, 2, 0] } },
            { "move":  { "to": [2, 0, 0] } },
            "exit" ] },
        { "actions": [
            { "enter": { "at": [0, 4, 0], "rotation": 0, "carry": null } },
            "turn",
            { "move":  { "to": [1, 4, 0] } },
            { "move":  { "to": [0, 4, 0] } },
            "exit" ] } ] }"#;
    let plan: macc_world::Plan = serde_json::from_str(json).unwrap();
    let dims = macc_world::Dims::new(5, 5, 3).unwrap();
    let goal = [Block::new(
        macc_world::BlockLength::THREE,
        macc_world::Rotation::AlongX,
        macc_world::Cell::new(2, 2, 0),
    )];
    let report = validate(&World::empty(dims), &goal, &plan).unwrap();
    assert_eq!(
        (report.makespan, report.sum_of_costs, report.robots_used),
        (6, 10, 2)
    );
    // Round trip through JSON and RON.
    let again: macc_world::Plan = serde_json::from_str(&plan.to_json()).unwrap();
    assert_eq!(again, plan);
    let again: macc_world::Plan = ron::from_str(&plan.to_ron()).unwrap();
    assert_eq!(again, plan);
}
