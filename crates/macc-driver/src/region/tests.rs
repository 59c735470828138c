//! The expansion on hand-made region plans: valid in the real world where the walks must give
//! way to each other, and clear errors for malformed plans and too small a fleet.

use super::{Region, expand};
use macc_world::{Action, Block, BlockLength, Cell, Dims, Plan, Rotation, World, validate};
use std::num::NonZeroUsize;

/// One cube at `(15, 15, 0)` of a 30×30×6 world, its region, and a region plan in which a
/// second robot enters through the border cell the first one has just left by.
fn case() -> (Dims, Vec<Block>, Region, Plan) {
    let world = Dims::new(30, 30, 6).unwrap();
    let goal = vec![Block::new(
        BlockLength::ONE,
        Rotation::AlongX,
        Cell::new(15, 15, 0),
    )];
    let region = Region::around(world, &goal).expect("a region");
    assert_eq!(region.origin, Cell::new(13, 13, 0));
    assert_eq!(
        (region.dims.x(), region.dims.y(), region.dims.z()),
        (5, 5, 5)
    );
    let gate = Cell::new(2, 0, 0);
    let first = vec![
        Action::Enter {
            at: gate,
            rotation: Rotation::AlongX,
            carry: Some(BlockLength::ONE),
        },
        Action::Move {
            to: Cell::new(2, 1, 0),
        },
        Action::Place(Block::new(
            BlockLength::ONE,
            Rotation::AlongX,
            Cell::new(2, 2, 0),
        )),
        Action::Move { to: gate },
        Action::Exit,
    ];
    let mut second = vec![Action::Wait; 5];
    second.extend([
        Action::Enter {
            at: gate,
            rotation: Rotation::AlongX,
            carry: None,
        },
        Action::Exit,
    ]);
    let plan = Plan::new(vec![first, second]);
    let in_region: Vec<Block> = goal
        .iter()
        .map(|b| Block::new(b.length, b.rotation, region.to_region(b.centre)))
        .collect();
    validate(&World::empty(region.dims), &in_region, &plan).expect("valid in the region");
    (world, goal, region, plan)
}

#[test]
fn walks_give_way_and_the_expanded_plan_validates() {
    let (world, goal, region, plan) = case();
    let expanded = expand(&region, &plan, None).expect("expanded");
    let v = validate(&World::empty(world), &goal, &expanded.plan).expect("valid in the world");
    // Both trips walk in from and out to the world's boundary, 13 cells from the region.
    assert!(v.makespan >= 2 * 13, "{v:?}");
    assert_eq!(v.robots_used, 2);
}

#[test]
fn too_small_a_fleet_is_an_error() {
    let (_, _, region, plan) = case();
    let one = NonZeroUsize::new(1).unwrap();
    let e = expand(&region, &plan, Some(one))
        .err()
        .expect("two robots are needed");
    assert_eq!(
        e.to_string(),
        "the walks make 2 trips overlap in time, more than the 1 robots allowed"
    );
}

#[test]
fn malformed_region_plans_are_errors() {
    let (_, _, region, _) = case();
    let exit_first = Plan::new(vec![vec![Action::Exit]]);
    let e = expand(&region, &exit_first, None).err().expect("malformed");
    assert_eq!(
        e.to_string(),
        "robot 0 of the region plan: an action that does not fit the robot's state at step 0"
    );
    let stays = Plan::new(vec![vec![
        Action::Wait,
        Action::Enter {
            at: Cell::new(0, 1, 0),
            rotation: Rotation::AlongY,
            carry: None,
        },
    ]]);
    let e = expand(&region, &stays, None).err().expect("malformed");
    assert_eq!(
        e.to_string(),
        "robot 0 of the region plan: a robot that does not end at the depot at step 2"
    );
}
