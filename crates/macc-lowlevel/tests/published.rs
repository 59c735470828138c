//! The full chain on published random structures: high level → ADG → low level, every plan
//! checked by the independent validator, with `--robots auto` and `--robots 4`.
#![cfg(feature = "published-data")]

mod common;
use common::*;
use macc_lowlevel::Fleet;
use macc_world::{BlockAction, Dims, Scenario, World};
use std::path::PathBuf;
use std::time::Duration;

/// Structures the high level has been seen to solve in well under a second (release build).
const STRUCTURES: &[&str] = &[
    "random_10x10x4_15block_n0",
    "random_10x10x4_15block_n4",
    "random_10x10x4_15block_n14",
    "random_10x10x4_15block_n39",
    "random_10x10x4_15block_n54",
    "random_10x10x4_15block_n56",
    "random_10x10x4_15block_n102",
    "random_10x10x4_15block_n105",
    "random_10x10x4_15block_n109",
    "random_10x10x4_15block_n113",
    "random_10x10x4_15block_n131",
    "random_10x10x4_15block_n153",
];

/// The published suite: under `MACC_SHARED`, else under `shared/` beside the repository; a
/// panic when it is absent.
fn suite_dir() -> PathBuf {
    let shared = std::env::var_os("MACC_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared")));
    let dir = shared.join("suites/dars24-random-200");
    assert!(
        dir.is_dir(),
        "the published suite is missing: expected {} (MACC_SHARED, else the shared data \
         directory next to the repository; see docs/data.md)",
        dir.display()
    );
    dir
}

/// The high level's sequence for structure `name` of the suite, within 3 s (`None` if not).
fn sequence(dir: &std::path::Path, dims: Dims, name: &str) -> Option<Vec<BlockAction>> {
    let path = dir.join(format!("{name}.npy"));
    let scenario = Scenario::load(&path, Some(dims))
        .unwrap_or_else(|e| panic!("cannot load {}: {e}", path.display()));
    let mut hl = macc_highlevel::SearchOptions::default();
    hl.budget.time_limit = Duration::from_secs(3);
    match macc_highlevel::plan(dims, &scenario.goal, &hl).0 {
        macc_highlevel::Outcome::Solved(actions) => Some(actions),
        _ => None,
    }
}

#[test]
fn published_structures_get_valid_plans() {
    let dir = suite_dir();
    let dims = Dims::new(10, 10, 5).expect("dims");
    let mut planned = 0;
    let mut world_conflicts = 0;
    let mut skipped = Vec::new();
    for name in STRUCTURES {
        let Some(actions) = sequence(&dir, dims, name) else {
            skipped.push(*name);
            continue;
        };
        let start = World::empty(dims);
        let graph = macc_adg::build(&start, &actions, &macc_adg::AdgOptions::default())
            .expect("the high level's sequence is executable");
        let single =
            macc_highlevel::single_robot_plan(&start, &actions).expect("single-robot plan");
        let single_makespan = single.makespan();
        for fleet in [Fleet::Auto, limited(4)] {
            let (_, p) = plan_and_validate(dims, &actions, &options(fleet));
            let c = p.stats.conflicts;
            world_conflicts += c.robot_world + c.action_world + c.edge_world;
            // plan_and_validate already checked the plan with the independent validator.
            assert!(
                p.makespan <= single_makespan,
                "{name} {fleet:?}: makespan {} worse than one robot's {single_makespan}",
                p.makespan
            );
            if let Fleet::Limited(n) = fleet {
                assert!(p.robots_used <= n.get());
            }
            println!(
                "{name:<32} {:<12} actions {:>3} rounds {:>3} robots {:>3} makespan {:>4} soc {:>5} (one robot: {single_makespan}) methods cbs/prio/seq {}/{}/{}",
                format!("{fleet:?}"),
                actions.len(),
                graph.round_count(),
                p.robots_used,
                p.makespan,
                p.sum_of_costs,
                p.stats.rounds_cbs,
                p.stats.rounds_prioritized,
                p.stats.rounds_sequential,
            );
        }
        planned += 1;
    }
    println!(
        "planned {planned}, skipped {} (high level not quick enough): {skipped:?}",
        skipped.len()
    );
    assert!(
        planned > 0,
        "the high level solved none of the structures quickly"
    );
    println!("world conflicts split on: {world_conflicts}");
    assert!(
        planned < 3 || world_conflicts > 0,
        "world conflicts are exercised"
    );
}

/// Trip boosts never make a plan worse, and on these structures (where they were seen to
/// help) at least one plan gets a lower (makespan, sum of costs).
#[test]
fn trip_boosts_are_no_worse_and_help() {
    let dir = suite_dir();
    let dims = Dims::new(10, 10, 5).expect("dims");
    let mut helped = 0;
    let mut planned = 0;
    for name in [
        "random_10x10x4_15block_n30",
        "random_10x10x4_15block_n4",
        "struct_10x10x4_n0",
    ] {
        let Some(actions) = sequence(&dir, dims, name) else {
            continue;
        };
        planned += 1;
        let on = with_post(Fleet::Auto, |post| {
            post.boosts = Some(macc_lowlevel::TripBoosts {
                early_from_makespan: 0,
                late_from_makespan: 0,
            });
        });
        let off = with_post(Fleet::Auto, |post| post.boosts = None);
        let (graph, with) = plan_and_validate(dims, &actions, &on);
        let (_, without) = plan_and_validate(dims, &actions, &off);
        let (a, b) = (
            (with.makespan, with.sum_of_costs),
            (without.makespan, without.sum_of_costs),
        );
        println!(
            "{name}: with boosts {a:?}, without {b:?}, chain estimate {}",
            macc_lowlevel::chain_estimate(&graph)
        );
        assert!(a <= b, "{name}: boosts gave {a:?}, worse than {b:?}");
        helped += usize::from(a < b);
    }
    assert!(planned > 0, "the high level solved none of them quickly");
    assert!(helped > 0, "boosts improved none of the {planned} plans");
}

/// Re-planning groups of trips together never makes a plan worse, and on these structures
/// (where it was seen to help) at least one plan gets a lower sum of costs from it.
#[test]
fn trip_groups_are_no_worse_and_help() {
    let dir = suite_dir();
    let dims = Dims::new(10, 10, 5).expect("dims");
    let mut helped = 0;
    let mut planned = 0;
    for name in [
        "random_10x10x4_15block_n58",
        "random_10x10x4_15block_n62",
        "random_10x10x4_15block_n92",
    ] {
        let Some(actions) = sequence(&dir, dims, name) else {
            continue;
        };
        planned += 1;
        let on = options(Fleet::Auto);
        let groups_on = on
            .post
            .as_ref()
            .is_some_and(|p| p.last_steps.trip_groups > 0);
        assert!(groups_on, "groups are on by default");
        let off = with_post(Fleet::Auto, |post| post.last_steps.trip_groups = 0);
        let (_, with) = plan_and_validate(dims, &actions, &on);
        let (_, without) = plan_and_validate(dims, &actions, &off);
        let (a, b) = (
            (with.makespan, with.sum_of_costs),
            (without.makespan, without.sum_of_costs),
        );
        println!(
            "{name}: with groups {a:?} ({} looked at, {} kept), without {b:?}",
            with.stats.post.trip_groups, with.stats.post.trip_groups_kept
        );
        assert!(a <= b, "{name}: groups gave {a:?}, worse than {b:?}");
        assert_eq!(
            without.stats.post.trip_groups, 0,
            "{name}: groups ran while off"
        );
        if a < b {
            helped += 1;
            assert!(
                with.stats.post.trip_groups_kept > 0,
                "{name}: better, yet no group kept"
            );
        }
    }
    assert!(planned > 0, "the high level solved none of them quickly");
    assert!(helped > 0, "groups improved none of the {planned} plans");
}
