//! The hand-made scenarios of `scenarios/` and their plans: each structure needs what it claims
//! to need, and each committed plan validates.

mod common;

use common::*;
use macc_world::{
    BlockAction, Cell, Plan, Profile, Rule, Scenario, TripError, World, shortest_trip,
    shortest_trip_avoiding, validate,
};
use std::path::PathBuf;

fn scenarios() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

fn load(name: &str) -> Scenario {
    Scenario::load(&scenarios().join(format!("{name}.ron")), None).unwrap()
}

fn plan(name: &str) -> Plan {
    Plan::load(&scenarios().join("plans").join(format!("{name}.json"))).unwrap()
}

#[test]
fn every_scenario_has_a_valid_plan() {
    let mut names: Vec<String> = std::fs::read_dir(scenarios())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["bridge_7x5x3", "cantilever_9x7x4", "tower_5x5x4"]);
    for name in names {
        let s = load(&name);
        assert_eq!(s.name, name);
        let report = validate(&World::empty(s.dims), &s.goal, &plan(&name))
            .unwrap_or_else(|v| panic!("{name}: {v}"));
        assert!(
            report.robots_used >= 2,
            "{name}: the committed plans are multi-robot"
        );
    }
}

#[test]
fn the_tower_top_needs_a_scaffold_staircase() {
    let s = load("tower_5x5x4");
    let top = cube(2, 2, 2);
    // With only the two lower cubes built, no robot can reach the top cube's level.
    let lower = world(s.dims, &[cube(2, 2, 0), cube(2, 2, 1)]);
    assert_eq!(
        shortest_trip(&lower, BlockAction::Add(top)),
        Err(TripError::Unreachable {
            action: BlockAction::Add(top)
        })
    );
    // A one-high step beside the tower is not enough either: z = 2 needs a filled z = 1.
    let step = world(s.dims, &[cube(2, 2, 0), cube(2, 2, 1), cube(2, 1, 0)]);
    assert!(shortest_trip(&step, BlockAction::Add(top)).is_err());
    // The staircase of the committed plan: a column (2, 1, 0..=1) and a step (1, 1, 0).
    let stairs = world(
        s.dims,
        &[
            cube(2, 2, 0),
            cube(2, 2, 1),
            cube(2, 1, 0),
            cube(1, 1, 0),
            block(1, 1, 2, 1, 1),
        ],
    );
    let trip = shortest_trip(&stairs, BlockAction::Add(top)).unwrap();
    assert_eq!(trip.access, pose(2, 1, 2, 0));
    // Avoiding nothing is the shortest trip; a trip may not avoid the staircase it climbs.
    let all = shortest_trip_avoiding(Profile::Cuboid, &stairs, BlockAction::Add(top), &|_| false);
    assert_eq!(all, Ok(trip.clone()));
    let off_step = |c: Cell| c == Cell::new(1, 1, 0);
    assert_eq!(
        shortest_trip_avoiding(Profile::Cuboid, &stairs, BlockAction::Add(top), &off_step),
        Err(TripError::Unreachable {
            action: BlockAction::Add(top)
        })
    );
    let p = plan("tower_5x5x4");
    let single = plan("tower_5x5x4_one_robot");
    let multi = validate(&World::empty(s.dims), &s.goal, &p).unwrap();
    let one = validate(&World::empty(s.dims), &s.goal, &single).unwrap();
    assert_eq!(one.robots_used, 1);
    assert!(multi.makespan < one.makespan);
    assert_eq!(multi.sum_of_costs, one.sum_of_costs);
}

#[test]
fn the_bridge_deck_spans_a_gap() {
    let s = load("bridge_7x5x3");
    let occ = s.goal_occupancy();
    let deck = block(3, 0, 3, 2, 1);
    assert!(s.goal.contains(&deck));
    assert!(
        !occ.is_filled(deck.centre.below()),
        "the gap under the deck"
    );
    // Placing the deck from the floor is impossible: it needs a robot at z = 1.
    let pillars = world(s.dims, &[cube(2, 2, 0), cube(4, 2, 0)]);
    assert!(shortest_trip(&pillars, BlockAction::Add(deck)).is_err());
}

#[test]
fn the_cantilever_is_held_at_its_centre_only() {
    let s = load("cantilever_9x7x4");
    let occ = s.goal_occupancy();
    let beam = block(5, 0, 4, 3, 2);
    assert!(s.goal.contains(&beam));
    for dx in [-2, -1, 1, 2] {
        assert!(
            !occ.is_filled(beam.centre.offset(dx, 0, -1)),
            "overhang at {dx}"
        );
    }
    // Without the column cube under its centre the beam would not be supported.
    let mut without = World::with_blocks(s.dims, [cube(4, 3, 0)]).unwrap();
    assert_eq!(
        macc_world::placeability(without.occupancy(), &beam),
        Err(Rule::Unsupported)
    );
    without.add(cube(4, 3, 1)).unwrap();
    assert_eq!(macc_world::placeability(without.occupancy(), &beam), Ok(()));
}

#[test]
fn an_avoiding_trip_goes_around_the_cells_it_must_not_read() {
    // On the empty floor the shortest trip to a cube stands on one side of it; forbidding that
    // cell gives the trip from the other side, which reads none of the forbidden cells.
    let s = load("tower_5x5x4");
    let empty = World::empty(s.dims);
    let add = BlockAction::Add(cube(2, 2, 0));
    let shortest = shortest_trip(&empty, add).unwrap();
    let banned = shortest.access.cell;
    let other = shortest_trip_avoiding(Profile::Cuboid, &empty, add, &|c| c == banned).unwrap();
    assert_ne!(other.access.cell, banned);
    assert!(other.cost() >= shortest.cost());
    let plan = Plan::new(vec![other.actions.clone()]);
    validate(&empty, &[cube(2, 2, 0)], &plan).unwrap();
}
