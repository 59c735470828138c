//! Planning in a region of a large world: the expanded plans replay in the real world, the
//! region is not used where the world is barely larger than the structure, and the options and
//! fleets that rule it out plan in the whole world.

use macc_driver::generate::{centred_in, structure};
use macc_driver::region::{Region, RegionPolicy};
use macc_driver::{Robots, SolveOptions, SolveReport, Status, solve};
use macc_world::{Dims, Scenario, World, validate};
use std::num::NonZeroUsize;
use std::path::PathBuf;
use std::time::Duration;

fn scenarios() -> Vec<Scenario> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    paths.sort();
    paths
        .iter()
        .map(|p| Scenario::load(p, None).unwrap())
        .collect()
}

fn options(robots: Robots) -> SolveOptions {
    SolveOptions {
        robots,
        time_limit: Duration::from_secs(60),
        ..SolveOptions::default()
    }
}

/// Solved, and the plan replays in the scenario's own (real) world with the report's figures.
fn check_valid(s: &Scenario, r: &SolveReport) {
    assert_eq!(r.status, Status::Solved, "{}: {:?}", s.name, r.reason);
    assert_eq!(r.valid, Some(true));
    assert_eq!(r.world, Some([s.dims.x(), s.dims.y(), s.dims.z()]));
    let plan = r.plan.as_ref().expect("a solved report keeps its plan");
    let v = validate(&World::empty(s.dims), &s.goal, plan).expect("the plan is valid");
    assert_eq!(r.sum_of_costs, Some(v.sum_of_costs));
    assert_eq!(r.makespan, Some(v.makespan));
    assert_eq!(r.robots_used, Some(v.robots_used));
}

#[test]
fn region_plans_expanded_into_a_big_world_validate() {
    let big = Dims::new(40, 36, 12).unwrap();
    for small in scenarios() {
        let s = centred_in(&small, big).unwrap();
        let r = solve(&s, &options(Robots::Auto));
        check_valid(&s, &r);
        let region = r.region.as_ref().expect("a region is used");
        assert_eq!(region.fallback, None, "{}", s.name);
        let expected = Region::around(big, &s.goal).unwrap();
        assert_eq!(
            region.dims,
            [expected.dims.x(), expected.dims.y(), expected.dims.z()]
        );
        // Every robot walks at least to the region and back: the plan is longer than in the
        // structure's own world.
        let own = solve(&small, &options(Robots::Auto));
        check_valid(&small, &own);
        assert!(r.makespan > own.makespan, "{}", s.name);
    }
}

#[test]
fn a_random_structure_off_centre_in_a_big_world() {
    let dims = Dims::new(10, 10, 5).unwrap();
    let small = structure(dims, 15, 1, 0).unwrap();
    // Near a corner: two sides of the region are the world's.
    let s = Scenario {
        name: "corner".to_string(),
        dims: Dims::new(60, 50, 8).unwrap(),
        ..small.clone()
    };
    let r = solve(&s, &options(Robots::Auto));
    check_valid(&s, &r);
    assert_eq!(r.region.as_ref().and_then(|g| g.fallback.clone()), None);
    // Centred, with a fleet of three robots.
    let s = centred_in(&small, Dims::new(50, 50, 10).unwrap()).unwrap();
    let three = Robots::Limited(NonZeroUsize::new(3).unwrap());
    let r = solve(&s, &options(three));
    check_valid(&s, &r);
    assert!(r.robots_used.unwrap() <= 3);
    assert!(r.region.is_some());
}

#[test]
fn no_region_where_the_world_is_barely_larger() {
    for s in scenarios() {
        assert_eq!(Region::around(s.dims, &s.goal), None, "{}", s.name);
        assert!(solve(&s, &options(Robots::Auto)).region.is_none());
    }
    let dims = Dims::new(10, 10, 5).unwrap();
    for i in 0..10 {
        let s = structure(dims, 15, 1, i).unwrap();
        assert_eq!(Region::around(s.dims, &s.goal), None, "{}", s.name);
    }
    assert_eq!(Region::around(dims, &[]), None);
}

#[test]
fn whole_world_and_one_robot_plan_without_a_region() {
    let small = &scenarios()[0];
    let s = centred_in(small, Dims::new(30, 30, 8).unwrap()).unwrap();
    let whole = SolveOptions {
        region: RegionPolicy::WholeWorld,
        ..options(Robots::Auto)
    };
    let r = solve(&s, &whole);
    check_valid(&s, &r);
    assert!(r.region.is_none());
    let r = solve(&s, &options(Robots::ONE));
    check_valid(&s, &r);
    assert!(r.region.is_none());
}

#[test]
fn region_policy_parses_and_names_bad_input() {
    assert_eq!("auto".parse::<RegionPolicy>(), Ok(RegionPolicy::Auto));
    assert_eq!(
        "world".parse::<RegionPolicy>(),
        Ok(RegionPolicy::WholeWorld)
    );
    assert_eq!(RegionPolicy::WholeWorld.to_string(), "world");
    let e = "big".parse::<RegionPolicy>().unwrap_err();
    assert!(e.contains("`big`"), "{e}");
}
