//! Unit tests of trip re-planning: detours, turned cubes and merges.

use super::passes::turned_placement;
use super::*;
use macc_world::{BlockLength, Cell, Dims};

/// [`replan_passes`] for lower (makespan, sum of costs) on action lists.
fn replan(
    start: &World,
    goal: &[Block],
    robots: Vec<Vec<Action>>,
    budget: Budget,
    max_passes: usize,
    spare: SpareCore,
) -> (Vec<Vec<Action>>, ReplanStats) {
    let pass = Pass {
        start,
        goal,
        budget,
        spare,
    };
    let (plan, stats) = replan_passes(&pass, Plan::new(robots), Aim::LowerKey, max_passes);
    (action_lists(plan), stats)
}

/// [`merge_trips`] on action lists; whether a merge was kept.
fn merge(
    start: &World,
    goal: &[Block],
    robots: &mut Vec<Vec<Action>>,
    budget: Budget,
    steps: ActionSteps,
) -> bool {
    let pass = Pass {
        start,
        goal,
        budget,
        spare: SpareCore(None),
    };
    let (plan, stats) = merge_trips(&pass, Plan::new(robots.clone()), steps);
    *robots = action_lists(plan);
    stats.changes > 0
}

/// A robot that dithers before placing its block gets a shortest trip, and the plan stays
/// valid; a plan that is already shortest is left alone.
#[test]
fn detour_is_removed() {
    let dims = Dims::new(7, 7, 1).expect("dims");
    let start = World::empty(dims);
    let block = Block::new(BlockLength::ONE, Rotation::AlongX, Cell::new(3, 3, 0));
    let at = |y| Cell::new(3, y, 0);
    let mv = |y| Action::Move { to: at(y) };
    let detour = vec![
        Action::Enter {
            at: at(0),
            rotation: Rotation::AlongX,
            carry: Some(BlockLength::ONE),
        },
        mv(1),
        mv(2),
        mv(1),
        mv(2),
        Action::Place(block),
        mv(1),
        mv(0),
        Action::Exit,
    ];
    let goal = [block];
    let before = Plan::new(vec![detour.clone()]);
    assert!(macc_world::validate(&start, &goal, &before).is_ok());
    let deadline = Budget {
        deadline: Instant::now() + std::time::Duration::from_secs(10),
        validation: std::time::Duration::ZERO,
        cancel: None,
    };
    let (robots, stats) = replan(&start, &goal, vec![detour], deadline, 4, SpareCore(None));
    let after = Plan::new(robots.clone());
    assert!(macc_world::validate(&start, &goal, &after).is_ok());
    assert_eq!(after.sum_of_costs(), 7, "{robots:?}");
    assert!(after.makespan() <= before.makespan());
    assert!(stats.changes >= 1);
    let core = std::sync::atomic::AtomicBool::new(true);
    let (again, stats) = replan(
        &start,
        &goal,
        robots.clone(),
        deadline,
        4,
        SpareCore(Some(&core)),
    );
    assert_eq!(again, robots);
    assert_eq!(stats.changes, 0);
}

/// A cube placed for good may be placed with the other rotation: from the boundary cell
/// beside it (enter, place, exit) instead of from a cell one step in on the other axis.
/// A cube that is picked up again keeps its rotation.
#[test]
fn a_cube_placed_for_good_is_turned_for_a_shorter_trip() {
    let dims = Dims::new(5, 5, 1).expect("dims");
    let start = World::empty(dims);
    // Rotation 0: access (1, 1, 0) and (1, 3, 0); rotation 1 has (0, 2, 0) on the boundary.
    let block = Block::new(BlockLength::ONE, Rotation::AlongX, Cell::new(1, 2, 0));
    let along_y = |x, y| Action::Move {
        to: Cell::new(x, y, 0),
    };
    let long_way = vec![
        Action::Enter {
            at: Cell::new(1, 0, 0),
            rotation: Rotation::AlongX,
            carry: Some(BlockLength::ONE),
        },
        along_y(1, 1),
        Action::Place(block),
        along_y(1, 0),
        Action::Exit,
    ];
    let goal = [block];
    assert!(macc_world::validate(&start, &goal, &Plan::new(vec![long_way.clone()])).is_ok());
    let budget = Budget {
        deadline: Instant::now() + std::time::Duration::from_secs(10),
        validation: std::time::Duration::ZERO,
        cancel: None,
    };
    let (robots, _) = replan(
        &start,
        &goal,
        vec![long_way.clone()],
        budget,
        4,
        SpareCore(None),
    );
    let after = Plan::new(robots.clone());
    assert!(macc_world::validate(&start, &goal, &after).is_ok());
    assert_eq!(after.sum_of_costs(), 3, "{robots:?}");
    let turned = Block {
        rotation: Rotation::AlongY,
        ..block
    };
    assert!(robots[0].contains(&Action::Place(turned)), "{robots:?}");

    // The same cube picked up again by a second trip: its rotation must stay.
    let pickup = vec![
        Action::Wait,
        Action::Wait,
        Action::Wait,
        Action::Wait,
        Action::Wait,
        Action::Enter {
            at: Cell::new(1, 4, 0),
            rotation: Rotation::AlongX,
            carry: None,
        },
        along_y(1, 3),
        Action::Pickup(block),
        along_y(1, 4),
        Action::Exit,
    ];
    let plan = vec![long_way, pickup];
    assert!(macc_world::validate(&start, &[], &Plan::new(plan.clone())).is_ok());
    assert!(turned_placement(&plan, TripRef { robot: 0, trip: 0 }).is_none());
    let (robots, _) = replan(&start, &[], plan, budget, 4, SpareCore(None));
    assert!(macc_world::validate(&start, &[], &Plan::new(robots.clone())).is_ok());
    assert!(!robots.iter().flatten().any(|a| *a == Action::Place(turned)));
}

/// A robot that places a block next to one that another robot picks up a few steps later
/// walks over and does the pick-up itself: one trip instead of two, same steps.
/// The block that [`place_then_pickup`]'s second robot picks up.
const PICKED_UP: Block = Block::new(BlockLength::ONE, Rotation::AlongX, Cell::new(3, 3, 0));

/// A 7x7x1 world with one cube at (3, 3): one robot places a cube at (1, 3) from the
/// depot and back (steps 0–6), another, after `waits` steps at the depot, picks up the
/// cube at (3, 3) and goes back. Returns the start world, the goal and the two lists.
fn place_then_pickup(waits: usize) -> (World, [Block; 1], Vec<Action>, Vec<Action>) {
    let dims = Dims::new(7, 7, 1).expect("dims");
    let b1 = Block::new(BlockLength::ONE, Rotation::AlongX, Cell::new(1, 3, 0));
    let b2 = PICKED_UP;
    let start = World::with_blocks(dims, [b2]).expect("world");
    let c = |x, y| Cell::new(x, y, 0);
    let mv = |x, y| Action::Move { to: c(x, y) };
    let r0 = vec![
        Action::Enter {
            at: c(1, 0),
            rotation: Rotation::AlongX,
            carry: Some(BlockLength::ONE),
        },
        mv(1, 1),
        mv(1, 2),
        Action::Place(b1),
        mv(1, 1),
        mv(1, 0),
        Action::Exit,
    ];
    let mut r1 = vec![Action::Wait; waits];
    r1.extend([
        Action::Enter {
            at: c(3, 0),
            rotation: Rotation::AlongX,
            carry: None,
        },
        mv(3, 1),
        mv(3, 2),
        Action::Pickup(b2),
        mv(3, 1),
        mv(3, 0),
        Action::Exit,
    ]);
    (start, [b1], r0, r1)
}

/// A pick-up planned long after a nearby placement: merged with its step kept, the robot
/// would have to pace in the world until then (no gain, so no merge); with the pick-up
/// moved to just after the placement, one short trip does both.
#[test]
fn a_late_pickup_is_moved_to_merge() {
    let (start, goal, r0, r1) = place_then_pickup(20);
    let b2 = PICKED_UP;
    let before = Plan::new(vec![r0.clone(), r1.clone()]);
    assert!(macc_world::validate(&start, &goal, &before).is_ok());
    let budget = Budget {
        deadline: Instant::now() + std::time::Duration::from_secs(10),
        validation: std::time::Duration::ZERO,
        cancel: None,
    };
    let mut fixed = vec![r0.clone(), r1.clone()];
    assert!(!merge(
        &start,
        &goal,
        &mut fixed,
        budget,
        ActionSteps::Fixed
    ));
    let mut robots = vec![r0, r1];
    assert!(merge(
        &start,
        &goal,
        &mut robots,
        budget,
        ActionSteps::Movable
    ));
    let after = Plan::new(robots.clone());
    assert!(macc_world::validate(&start, &goal, &after).is_ok());
    assert!(after.sum_of_costs() < before.sum_of_costs(), "{robots:?}");
    assert!(after.makespan() < before.makespan(), "{robots:?}");
    assert!(robots[1].is_empty(), "{robots:?}");
    let pickup = robots[0].iter().position(|a| *a == Action::Pickup(b2));
    assert!(pickup.is_some_and(|t| t < 23), "{robots:?}");
}

#[test]
fn place_then_pickup_trips_merge() {
    let (start, goal, r0, r1) = place_then_pickup(5);
    let before = Plan::new(vec![r0.clone(), r1.clone()]);
    assert!(macc_world::validate(&start, &goal, &before).is_ok());
    let mut robots = vec![r0, r1];
    let deadline = Budget {
        deadline: Instant::now() + std::time::Duration::from_secs(10),
        validation: std::time::Duration::ZERO,
        cancel: None,
    };
    assert!(merge(
        &start,
        &goal,
        &mut robots,
        deadline,
        ActionSteps::Fixed
    ));
    let after = Plan::new(robots.clone());
    assert!(macc_world::validate(&start, &goal, &after).is_ok());
    assert_eq!(after.sum_of_costs(), 12, "{robots:?}");
    assert_eq!(after.makespan(), before.makespan());
    assert!(robots[1].is_empty(), "{robots:?}");
}
