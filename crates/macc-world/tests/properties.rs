//! Property tests (bounded): the validator never panics on arbitrary action sequences, and
//! single-robot plans built from `shortest_trip` always validate on random supported structures.

mod common;

use common::*;
use macc_world::{
    Action, Block, BlockAction, BlockLength, Carry, Cell, Occupancy, Plan, Pose, Rotation, World,
    placeability, robot_cells, robot_cells_clear, shortest_trip, turn_is_clear, turn_square,
    validate,
};
use proptest::prelude::*;

fn any_cell() -> impl Strategy<Value = Cell> {
    (-2..8i32, -2..8i32, -2..5i32).prop_map(|(x, y, z)| Cell::new(x, y, z))
}

fn any_block() -> impl Strategy<Value = Block> {
    (prop::sample::select(vec![1i64, 3, 5]), 0..2u8, any_cell())
        .prop_map(|(l, r, c)| Block::new(len(l), rot(r), c))
}

fn any_carry() -> impl Strategy<Value = Carry> {
    prop::option::of(prop::sample::select(vec![1i64, 3, 5]))
        .prop_map(|l| l.and_then(BlockLength::new))
}

fn any_action() -> impl Strategy<Value = Action> {
    prop_oneof![
        Just(Action::Wait),
        Just(Action::Turn),
        Just(Action::Exit),
        (any_cell(), 0..2u8, any_carry()).prop_map(|(at, r, carry)| Action::Enter {
            at,
            rotation: rot(r),
            carry
        }),
        any_cell().prop_map(|to| Action::Move { to }),
        any_block().prop_map(Action::Place),
        any_block().prop_map(Action::Pickup),
    ]
}

/// Grows a structure in a 6x6x3 world from candidate blocks, keeping each one that can be
/// placed and reached; returns the blocks in build order with their trips.
fn build(candidates: &[Block]) -> (World, Vec<Block>, Vec<Vec<Action>>) {
    let mut w = World::empty(dims(6, 6, 3));
    let mut order = Vec::new();
    let mut trips = Vec::new();
    for &b in candidates {
        if placeability(w.occupancy(), &b).is_err() {
            continue;
        }
        if let Ok(trip) = shortest_trip(&w, BlockAction::Add(b)) {
            w.add(b).unwrap();
            order.push(b);
            trips.push(trip.actions);
        }
    }
    (w, order, trips)
}

fn small_block() -> impl Strategy<Value = Block> {
    (
        prop::sample::select(vec![1i64, 1, 3, 5]),
        0..2u8,
        0..6i32,
        0..6i32,
        0..3i32,
    )
        .prop_map(|(l, r, x, y, z)| Block::new(len(l), rot(r), Cell::new(x, y, z)))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// The plain-loop tests of the search's inner loop agree with the cell iterators that
    /// define them, in and at the edge of a randomly filled world.
    #[test]
    fn robot_cells_and_turn_tests_match_their_cells(
        filled in prop::collection::vec(any_cell(), 0..60),
        cell in any_cell(),
        r in 0..2u8,
        carry in any_carry(),
    ) {
        let mut occ = Occupancy::empty(dims(6, 6, 3));
        for c in filled {
            occ.set(c, true);
        }
        let pose = Pose::new(cell, rot(r));
        prop_assert_eq!(
            robot_cells_clear(&occ, pose, carry),
            robot_cells(pose, carry).all(|c| !occ.is_filled(c))
        );
        prop_assert_eq!(
            turn_is_clear(&occ, pose, carry),
            turn_square(pose, carry).all(|c| !occ.is_filled(c))
        );
    }

    #[test]
    fn the_validator_never_panics(
        start in prop::collection::vec(any_block(), 0..5),
        goal in prop::collection::vec(any_block(), 0..3),
        robots in prop::collection::vec(prop::collection::vec(any_action(), 0..10), 0..4),
    ) {
        let d = dims(6, 6, 3);
        let mut w = World::empty(d);
        for b in start {
            let _ = w.add(b);
        }
        let plan = Plan::new(robots);
        if let Ok(report) = validate(&w, &goal, &plan) {
            let longest = plan.robots.iter().map(|r| r.actions.len()).max().unwrap_or(0);
            prop_assert!(report.makespan <= longest);
            prop_assert!(report.robots_used <= plan.robots.len());
            let moves = plan.robots.iter().flatten_actions().filter(|a| **a != Action::Wait).count();
            prop_assert_eq!(report.sum_of_costs, moves as u64);
        }
    }

    #[test]
    fn shortest_trips_validate(candidates in prop::collection::vec(small_block(), 1..12)) {
        let (w, order, trips) = build(&candidates);
        prop_assume!(!order.is_empty());
        let total: usize = trips.iter().map(Vec::len).sum();
        // One robot doing every trip in turn.
        let plan = Plan::new(vec![trips.concat()]);
        let report = validate(&World::empty(w.dims()), &order, &plan);
        prop_assert!(report.is_ok(), "{:?}", report);
        let report = report.unwrap();
        prop_assert_eq!((report.makespan, report.sum_of_costs as usize, report.robots_used), (total, total, 1));
        // One robot per trip, each starting when the previous one is back: the same world.
        let mut start = 0;
        let staggered: Vec<Vec<Action>> = trips.iter().map(|t| {
            let mut r = vec![Action::Wait; start];
            r.extend(t);
            start += t.len();
            r
        }).collect();
        let report = validate(&World::empty(w.dims()), &order, &Plan::new(staggered)).unwrap();
        prop_assert_eq!(report.robots_used, order.len());
        // Taking the structure down again in reverse order with trips also validates.
        let mut down = w.clone();
        let mut removal = Vec::new();
        for b in order.iter().rev() {
            let trip = shortest_trip(&down, BlockAction::Remove(*b));
            prop_assert!(trip.is_ok(), "{:?}", trip);
            down.remove(b).unwrap();
            removal.extend(trip.unwrap().actions);
        }
        prop_assert!(validate(&w, &[], &Plan::new(vec![removal])).is_ok());
    }
}

/// `Iterator::flatten` over the robots' action lists.
trait FlattenActions<'a> {
    fn flatten_actions(self) -> impl Iterator<Item = &'a Action>;
}

impl<'a, I: Iterator<Item = &'a macc_world::RobotPlan>> FlattenActions<'a> for I {
    fn flatten_actions(self) -> impl Iterator<Item = &'a Action> {
        self.flat_map(|r| r.actions.iter())
    }
}

#[test]
fn rotations_round_trip() {
    for r in Rotation::BOTH {
        assert_eq!(Rotation::from_code(r.code()), Some(r));
        assert_eq!(r.flipped().flipped(), r);
    }
}
