//! The cube-only `macc2020` profile through the independent validator: four-neighbour moves,
//! waits inside the world, handling a cube from any side, the outer ring kept free, and the
//! profile's sum of costs (grid steps counted, entering free).

mod common;

use common::*;
use macc_world::{
    Action, Block, BlockAction, Plan, Profile, Rule, ValidationReport, Violation, World,
    shortest_trip_in, validate, validate_in,
};

fn run(
    start: &World,
    goal: &[Block],
    robots: Vec<Vec<Action>>,
) -> Result<ValidationReport, Violation> {
    validate_in(Profile::Macc2020, start, goal, &Plan::new(robots))
}

/// Enter at the west edge, go east one cell, wait, place the cube east of it (a side RULES.md
/// would not allow for a robot driving along x), come back and leave.
fn sideways_delivery() -> Vec<Action> {
    vec![
        enter(0, 2, 0, 1, carry(1)),
        mv(1, 2, 0),
        Action::Wait,
        Action::Place(cube(2, 2, 0)),
        mv(0, 2, 0),
        Action::Exit,
    ]
}

#[test]
fn a_cube_plan_with_an_in_world_wait_is_valid_and_counted_in_the_profile_convention() {
    let w = world(dims(5, 5, 2), &[]);
    let report = run(&w, &[cube(2, 2, 0)], vec![sideways_delivery()]).expect("valid");
    // move, wait, place, move, exit; entering is free.
    assert_eq!(report.sum_of_costs, 5);
    assert_eq!(report.makespan, 6);
    assert_eq!(report.robots_used, 1);
    // The same plan breaks RULES.md (no waiting in the world).
    let v = validate(&w, &[cube(2, 2, 0)], &Plan::new(vec![sideways_delivery()]))
        .expect_err("invalid under RULES.md");
    assert_eq!(v.rule, Rule::WaitInsideWorld);
}

#[test]
fn cube_rotations_do_not_matter() {
    let w = world(dims(5, 5, 2), &[]);
    let goal = [block(1, 1, 2, 2, 0)];
    assert!(run(&w, &goal, vec![sideways_delivery()]).is_ok());
}

#[test]
fn turns_diagonal_moves_and_long_blocks_are_refused() {
    let w = world(dims(5, 5, 2), &[]);
    let turn = vec![enter(0, 2, 0, 0, None), Action::Turn, Action::Exit];
    assert_eq!(
        run(&w, &[], vec![turn]).unwrap_err().rule,
        Rule::TurnNotInProfile
    );
    let diagonal = vec![enter(0, 2, 0, 0, None), mv(1, 3, 0)];
    assert_eq!(
        run(&w, &[], vec![diagonal]).unwrap_err().rule,
        Rule::MoveNotToNeighbour
    );
    let long = vec![enter(0, 2, 0, 0, carry(3)), Action::Exit];
    assert_eq!(run(&w, &[], vec![long]).unwrap_err().rule, Rule::NotACube);
}

#[test]
fn the_outer_ring_stays_free() {
    let w = world(dims(5, 5, 2), &[]);
    let onto_ring = vec![
        enter(0, 2, 0, 0, carry(1)),
        mv(1, 2, 0),
        Action::Place(cube(1, 1, 0)),
        Action::Pickup(cube(1, 1, 0)),
        mv(0, 2, 0),
        Action::Exit,
    ];
    // (1, 1) is inside the ring of a 5x5 world; (0, 1) is in it.
    assert!(run(&w, &[], vec![onto_ring]).is_ok());
    let ring = vec![
        enter(0, 2, 0, 0, carry(1)),
        Action::Place(cube(0, 1, 0)),
        Action::Exit,
    ];
    assert_eq!(
        run(&w, &[], vec![ring]).unwrap_err().rule,
        Rule::OuterRingBlock
    );
    let v = run(&w, &[cube(4, 4, 0)], vec![]).unwrap_err();
    assert_eq!((v.step, v.rule), (0, Rule::OuterRingBlock));
}

#[test]
fn robots_still_collide_by_cells() {
    let w = world(dims(5, 5, 2), &[]);
    let a = vec![
        enter(0, 2, 0, 0, None),
        mv(1, 2, 0),
        mv(0, 2, 0),
        Action::Exit,
    ];
    // b follows into (1, 2) in the step a leaves it: RULES.md's swept cells forbid that.
    let b = vec![enter(0, 1, 0, 0, None), mv(1, 1, 0), mv(1, 2, 0)];
    assert_eq!(
        run(&w, &[], vec![a, b]).unwrap_err().rule,
        Rule::SweptCollision
    );
}

#[test]
fn cube_trips_use_the_four_sides() {
    let w = world(dims(5, 5, 2), &[]);
    let trip = shortest_trip_in(Profile::Macc2020, &w, BlockAction::Add(cube(2, 1, 0)))
        .expect("executable");
    // Enter at (2, 0) or a neighbour of (2, 1) on the ring, place, exit: no turn needed.
    assert!(trip.actions.iter().all(|a| *a != Action::Turn));
    assert_eq!(trip.cost(), 3);
    let ring = shortest_trip_in(Profile::Macc2020, &w, BlockAction::Add(cube(0, 1, 0)));
    assert!(ring.is_err());
}
