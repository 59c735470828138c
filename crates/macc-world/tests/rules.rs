//! RULES.md §1–3, one worked example per rule, allowed and forbidden, through the public rule
//! functions and `apply_action`.

mod common;

use common::*;
use macc_world::{
    Action, Block, Carry, Cell, Occupancy, RobotState, Rule, World, apply_action, can_stand,
    is_legal, is_supported, legality, placeability, turn_is_clear,
};

/// `apply_action` in a world, with the world's own block lookup.
fn act(w: &World, state: RobotState, action: Action) -> Result<RobotState, Rule> {
    apply_action(w.occupancy(), |b| w.contains(b), state, &action)
}

fn at(x: i32, y: i32, z: i32, r: u8, c: Carry) -> RobotState {
    RobotState::at(pose(x, y, z, r), c)
}

fn supported(below: &[Block], b: Block) -> bool {
    is_supported(&occ(dims(9, 9, 4), below), &b)
}

// ---- §1 support ----

#[test]
fn support_on_the_floor_and_under_the_centre() {
    assert!(supported(&[], block(5, 0, 4, 4, 0)));
    assert!(supported(&[cube(4, 4, 0)], block(5, 0, 4, 4, 1)));
    assert!(supported(&[cube(4, 4, 0)], cube(4, 4, 1)));
    assert!(!supported(&[], cube(4, 4, 1)), "floating cube");
    assert!(!supported(&[cube(3, 4, 0)], cube(4, 4, 1)), "cube beside");
}

#[test]
fn two_sided_support_at_one_and_two_for_length_five() {
    let l5 = block(5, 0, 4, 4, 1);
    assert!(supported(&[cube(3, 4, 0), cube(5, 4, 0)], l5), "±1");
    assert!(supported(&[cube(2, 4, 0), cube(6, 4, 0)], l5), "±2");
    let l5y = block(5, 1, 4, 4, 1);
    assert!(
        supported(&[cube(4, 2, 0), cube(4, 6, 0)], l5y),
        "±2 along y"
    );
    assert!(
        !supported(&[cube(2, 4, 0), cube(6, 4, 0)], l5y),
        "the x axis is not its axis"
    );
}

#[test]
fn one_sided_and_asymmetric_support_are_rejected() {
    let l5 = block(5, 0, 4, 4, 1);
    assert!(!supported(&[cube(5, 4, 0)], l5), "one side at +1");
    assert!(!supported(&[cube(5, 4, 0), cube(6, 4, 0)], l5), "+1 and +2");
    assert!(!supported(&[cube(3, 4, 0), cube(6, 4, 0)], l5), "-1 and +2");
    let l3 = block(3, 0, 4, 4, 1);
    assert!(supported(&[cube(3, 4, 0), cube(5, 4, 0)], l3));
    assert!(
        !supported(&[cube(2, 4, 0), cube(6, 4, 0)], l3),
        "±2 is beyond a length 3"
    );
}

// ---- §2 can stand and legality ----

#[test]
fn can_stand_on_the_floor_or_on_a_block() {
    let o = occ(dims(5, 5, 3), &[cube(2, 2, 0)]);
    assert!(can_stand(&o, Cell::new(0, 0, 0)));
    assert!(can_stand(&o, Cell::new(2, 2, 1)));
    assert!(!can_stand(&o, Cell::new(1, 2, 1)), "nothing below");
    assert!(!can_stand(&o, Cell::new(-1, 0, 0)), "outside");
    assert!(!can_stand(&o, Cell::new(2, 2, 3)), "above the top layer");
}

#[test]
fn carried_cells_outside_the_world_never_collide() {
    let d = dims(5, 5, 2);
    let o = occ(d, &[cube(2, 2, 0)]);
    // At x = 0 a length 5 along x sticks out two cells past the side.
    assert!(is_legal(&o, pose(0, 0, 0, 0), carry(5)));
    // On top of the cube at the top layer, the carried block is above the world.
    assert!(is_legal(&o, pose(2, 2, 1, 0), carry(3)));
}

#[test]
fn legality_rejects_filled_robot_or_carried_cells() {
    let o = occ(
        dims(5, 5, 3),
        &[cube(2, 2, 0), cube(3, 1, 1), cube(3, 0, 0)],
    );
    assert_eq!(
        legality(&o, pose(2, 2, 0, 0), None),
        Err(Rule::EndStateBlocked)
    );
    // The carried length 3 along x at (1..=3, 1, 1) hits the cube at (3, 1, 1).
    assert_eq!(
        legality(&o, pose(2, 1, 0, 0), carry(3)),
        Err(Rule::EndStateBlocked)
    );
    // Along y it lies at (2, 0..=2, 1): free.
    assert_eq!(legality(&o, pose(2, 1, 0, 1), carry(3)), Ok(()));
    assert_eq!(legality(&o, pose(1, 1, 1, 0), None), Err(Rule::CannotStand));
}

// ---- §3 moves ----

#[test]
fn moves_go_along_the_driving_axis_only() {
    let w = world(dims(5, 5, 3), &[cube(2, 3, 0)]);
    let s = at(2, 2, 0, 0, None);
    // Rotation 0 drives along y.
    assert_eq!(act(&w, s, mv(2, 1, 0)), Ok(at(2, 1, 0, 0, None)));
    assert_eq!(act(&w, s, mv(3, 2, 0)), Err(Rule::MoveNotAlongDrivingAxis));
    assert_eq!(act(&w, s, mv(3, 3, 0)), Err(Rule::MoveNotAlongDrivingAxis));
    assert_eq!(act(&w, s, mv(2, 2, 0)), Err(Rule::MoveNotAlongDrivingAxis));
    assert_eq!(act(&w, s, mv(2, 4, 0)), Err(Rule::MoveNotAlongDrivingAxis));
    // Rotation 1 drives along x.
    let s1 = at(2, 2, 0, 1, None);
    assert_eq!(act(&w, s1, mv(3, 2, 0)), Ok(at(3, 2, 0, 1, None)));
    assert_eq!(act(&w, s1, mv(2, 1, 0)), Err(Rule::MoveNotAlongDrivingAxis));
}

#[test]
fn moves_change_z_by_at_most_one() {
    let w = world(
        dims(5, 5, 4),
        &[cube(2, 3, 0), cube(2, 4, 0), cube(2, 4, 1)],
    );
    let s = at(2, 2, 0, 0, None);
    assert_eq!(act(&w, s, mv(2, 3, 1)), Ok(at(2, 3, 1, 0, None)), "climb");
    assert_eq!(
        act(&w, s, mv(2, 3, 0)),
        Err(Rule::EndStateBlocked),
        "into the cube"
    );
    let up = at(2, 3, 1, 0, None);
    assert_eq!(act(&w, up, mv(2, 4, 2)), Ok(at(2, 4, 2, 0, None)));
    assert_eq!(
        act(&w, up, mv(2, 2, 0)),
        Ok(at(2, 2, 0, 0, None)),
        "descend"
    );
    assert_eq!(
        act(&w, s, mv(2, 1, 1)),
        Err(Rule::CannotStand),
        "nothing to climb on"
    );
    let top = at(2, 4, 2, 0, None);
    assert_eq!(
        act(&w, top, mv(2, 3, 0)),
        Err(Rule::MoveNotAlongDrivingAxis),
        "dz = -2"
    );
    assert_eq!(
        act(&w, s, mv(2, 4, 2)),
        Err(Rule::MoveNotAlongDrivingAxis),
        "dz = +2"
    );
}

// ---- §3 turns ----

#[test]
fn a_turn_is_blocked_by_a_block_in_its_square() {
    // The corner (3, 3, 1) of the 3 x 3 square above (2, 2, 0) is in neither rotation's
    // carried cells, so only the turn itself collides.
    let w = world(dims(5, 5, 3), &[cube(3, 3, 0), cube(3, 3, 1)]);
    let s = at(2, 2, 0, 0, carry(3));
    assert!(is_legal(w.occupancy(), pose(2, 2, 0, 0), carry(3)));
    assert!(is_legal(w.occupancy(), pose(2, 2, 0, 1), carry(3)));
    assert!(!turn_is_clear(w.occupancy(), pose(2, 2, 0, 0), carry(3)));
    assert_eq!(act(&w, s, Action::Turn), Err(Rule::TurnSquareBlocked));
    // A cube carried turns in its own cell: the corner does not matter.
    assert_eq!(
        act(&w, at(2, 2, 0, 0, carry(1)), Action::Turn),
        Ok(at(2, 2, 0, 1, carry(1)))
    );
}

#[test]
fn an_empty_handed_robot_turns_under_a_low_ceiling() {
    // A length 3 bridge deck right above the robot.
    let w = world(
        dims(5, 5, 3),
        &[cube(1, 2, 0), cube(3, 2, 0), block(3, 0, 2, 2, 1)],
    );
    let s = at(2, 2, 0, 0, None);
    assert_eq!(act(&w, s, Action::Turn), Ok(at(2, 2, 0, 1, None)));
    assert_eq!(act(&w, at(2, 2, 0, 1, None), Action::Turn), Ok(s));
}

// ---- §3 enter, exit, wait ----

#[test]
fn enter_only_at_boundary_cells_at_the_floor() {
    let w = world(dims(5, 5, 3), &[cube(0, 2, 0)]);
    let d = RobotState::Depot;
    assert_eq!(
        act(&w, d, enter(0, 0, 0, 1, carry(5))),
        Ok(at(0, 0, 0, 1, carry(5)))
    );
    assert_eq!(
        act(&w, d, enter(4, 3, 0, 0, None)),
        Ok(at(4, 3, 0, 0, None))
    );
    assert_eq!(
        act(&w, d, enter(2, 2, 0, 0, None)),
        Err(Rule::EnterNotBoundary),
        "interior"
    );
    assert_eq!(
        act(&w, d, enter(0, 2, 1, 0, None)),
        Err(Rule::EnterNotBoundary),
        "z = 1"
    );
    assert_eq!(
        act(&w, d, enter(-1, 0, 0, 0, None)),
        Err(Rule::EnterNotBoundary)
    );
    assert_eq!(
        act(&w, d, enter(0, 2, 0, 0, None)),
        Err(Rule::EndStateBlocked),
        "filled"
    );
    let s = at(0, 0, 0, 0, None);
    assert_eq!(
        act(&w, s, enter(0, 1, 0, 0, None)),
        Err(Rule::EnterFromWorld)
    );
}

#[test]
fn exit_only_from_the_boundary() {
    let w = world(dims(5, 5, 3), &[cube(0, 2, 0)]);
    assert_eq!(
        act(&w, at(4, 1, 0, 0, carry(3)), Action::Exit),
        Ok(RobotState::Depot)
    );
    assert_eq!(
        act(&w, at(1, 1, 0, 0, None), Action::Exit),
        Err(Rule::ExitNotBoundary)
    );
    // Standing on the edge cube at z = 1 is not a boundary cell.
    assert_eq!(
        act(&w, at(0, 2, 1, 0, None), Action::Exit),
        Err(Rule::ExitNotBoundary)
    );
    assert_eq!(
        act(&w, RobotState::Depot, Action::Exit),
        Err(Rule::ActionAtDepot)
    );
}

#[test]
fn wait_only_at_the_depot() {
    let w = world(dims(5, 5, 3), &[]);
    assert_eq!(
        act(&w, RobotState::Depot, Action::Wait),
        Ok(RobotState::Depot)
    );
    assert_eq!(
        act(&w, at(0, 0, 0, 0, None), Action::Wait),
        Err(Rule::WaitInsideWorld)
    );
    assert_eq!(
        act(&w, RobotState::Depot, Action::Turn),
        Err(Rule::ActionAtDepot)
    );
    assert_eq!(
        act(&w, RobotState::Depot, mv(0, 0, 0)),
        Err(Rule::ActionAtDepot)
    );
}

// ---- §3 place ----

#[test]
fn place_from_an_access_location_with_the_block_rotation() {
    let w = world(dims(7, 7, 3), &[]);
    let b = block(3, 0, 3, 3, 0);
    let place = Action::Place(b);
    // Rotation 0: access at (3, 2, 0) and (3, 4, 0), the robot rotated 0.
    assert_eq!(
        act(&w, at(3, 2, 0, 0, carry(3)), place),
        Ok(at(3, 2, 0, 0, None))
    );
    assert_eq!(
        act(&w, at(3, 4, 0, 0, carry(3)), place),
        Ok(at(3, 4, 0, 0, None))
    );
    let wrong = Err(Rule::NotAtAccessLocation);
    assert_eq!(
        act(&w, at(3, 2, 0, 1, carry(3)), place),
        wrong,
        "wrong rotation"
    );
    assert_eq!(
        act(&w, at(2, 3, 0, 0, carry(3)), place),
        wrong,
        "beside, not in front"
    );
    assert_eq!(
        act(&w, at(3, 1, 0, 0, carry(3)), place),
        wrong,
        "two cells away"
    );
    // Rotation 1: access along x.
    let by = block(3, 1, 3, 3, 0);
    assert_eq!(
        act(&w, at(2, 3, 0, 1, carry(3)), Action::Place(by)),
        Ok(at(2, 3, 0, 1, None))
    );
    // The robot stands at the block's level.
    let high = block(1, 0, 3, 3, 1);
    let w2 = world(dims(7, 7, 3), &[cube(3, 3, 0)]);
    assert_eq!(
        act(&w2, at(3, 2, 0, 0, carry(1)), Action::Place(high)),
        wrong,
        "level"
    );
}

#[test]
fn place_needs_an_empty_supported_target_with_nothing_above() {
    let d = dims(7, 7, 3);
    let s = at(3, 2, 0, 0, carry(1));
    let target = cube(3, 3, 0);
    // A cube floating over the target (occupancy does not check support).
    let above = world(d, &[cube(3, 3, 1)]);
    assert_eq!(
        act(&above, s, Action::Place(target)),
        Err(Rule::BlockedAbove)
    );
    let filled = world(d, &[block(3, 1, 3, 4, 0)]);
    assert_eq!(
        act(&filled, s, Action::Place(target)),
        Err(Rule::TargetOccupied)
    );
    // Onto a level-1 access location over a cube: the target has nothing below.
    let step = world(d, &[cube(3, 2, 0)]);
    let high = at(3, 2, 1, 0, carry(1));
    assert_eq!(
        act(&step, high, Action::Place(cube(3, 3, 1))),
        Err(Rule::Unsupported)
    );
    // A length 5 along x centred at x = 1 sticks out of the world.
    let edge = world(d, &[]);
    let p = Action::Place(block(5, 0, 1, 3, 0));
    assert_eq!(
        act(&edge, at(1, 2, 0, 0, carry(5)), p),
        Err(Rule::BlockOutsideWorld)
    );
    assert_eq!(
        placeability(edge.occupancy(), &block(5, 0, 2, 3, 0)),
        Ok(()),
        "x = 0..=4 fits"
    );
}

#[test]
fn place_needs_the_right_carried_length() {
    let w = world(dims(7, 7, 3), &[]);
    let place = Action::Place(cube(3, 3, 0));
    assert_eq!(
        act(&w, at(3, 2, 0, 0, carry(3)), place),
        Err(Rule::PlaceWrongCarry)
    );
    assert_eq!(
        act(&w, at(3, 2, 0, 0, None), place),
        Err(Rule::PlaceWrongCarry)
    );
    assert_eq!(act(&w, RobotState::Depot, place), Err(Rule::ActionAtDepot));
}

// ---- §3 pickup ----

#[test]
fn pickup_needs_exactly_that_block() {
    let d = dims(7, 7, 3);
    let w = world(d, &[block(3, 0, 3, 3, 0), cube(5, 5, 0)]);
    let s = at(3, 2, 0, 0, None);
    let ok = act(&w, s, Action::Pickup(block(3, 0, 3, 3, 0)));
    assert_eq!(ok, Ok(at(3, 2, 0, 0, carry(3))));
    let none = Err(Rule::NoSuchBlock);
    assert_eq!(
        act(&w, s, Action::Pickup(cube(3, 3, 0))),
        none,
        "wrong length"
    );
    let empty = world(d, &[]);
    assert_eq!(
        act(&empty, s, Action::Pickup(block(3, 0, 3, 3, 0))),
        none,
        "nothing there"
    );
    // A cube of rotation 0 is handled from along y only: asking for it as rotation 1 from the
    // rotation-1 access location names a block that is not there.
    let as_r1 = Action::Pickup(block(1, 1, 5, 5, 0));
    assert_eq!(act(&w, at(4, 5, 0, 1, None), as_r1), none);
    let as_r0 = Action::Pickup(cube(5, 5, 0));
    assert_eq!(
        act(&w, at(4, 5, 0, 1, None), as_r0),
        Err(Rule::NotAtAccessLocation)
    );
    assert_eq!(
        act(&w, at(5, 4, 0, 0, None), as_r0),
        Ok(at(5, 4, 0, 0, carry(1)))
    );
}

#[test]
fn pickup_needs_empty_hands_and_nothing_above() {
    let d = dims(7, 7, 3);
    let w = world(d, &[cube(3, 3, 0), cube(3, 3, 1)]);
    let s = at(3, 2, 0, 0, None);
    assert_eq!(
        act(&w, s, Action::Pickup(cube(3, 3, 0))),
        Err(Rule::BlockedAbove)
    );
    let w = world(d, &[cube(3, 3, 0)]);
    let full = at(3, 2, 0, 0, carry(1));
    assert_eq!(
        act(&w, full, Action::Pickup(cube(3, 3, 0))),
        Err(Rule::PickupNotEmptyHanded)
    );
}

#[test]
fn occupancy_reads_cells_outside_as_empty() {
    let mut o = Occupancy::empty(dims(2, 2, 2));
    assert!(!o.set(Cell::new(2, 0, 0), true));
    assert!(o.set(Cell::new(1, 1, 1), true));
    assert!(o.is_filled(Cell::new(1, 1, 1)));
    assert!(!o.is_filled(Cell::new(-1, 1, 1)));
    assert_eq!(
        o.filled_cells().collect::<Vec<_>>(),
        vec![Cell::new(1, 1, 1)]
    );
}

#[test]
fn occupancy_intersection_and_union_work_cell_by_cell() {
    let d = dims(9, 9, 2); // 162 cells: more than two words
    let (mut a, mut b) = (Occupancy::empty(d), Occupancy::empty(d));
    for c in [Cell::new(0, 0, 0), Cell::new(8, 8, 1), Cell::new(3, 4, 1)] {
        a.set(c, true);
    }
    for c in [Cell::new(8, 8, 1), Cell::new(5, 5, 0)] {
        b.set(c, true);
    }
    let mut both = a.clone();
    both.intersect_with(&b);
    assert_eq!(
        both.filled_cells().collect::<Vec<_>>(),
        vec![Cell::new(8, 8, 1)]
    );
    let mut either = a.clone();
    either.union_with(&b);
    assert_eq!(either.count(), 4);
    assert!(either.is_filled(Cell::new(5, 5, 0)) && either.is_filled(Cell::new(3, 4, 1)));
}
