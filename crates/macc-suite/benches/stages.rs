//! Each stage of the pipeline on fixed structures: the high level, the ADG (interface: the plain
//! build and the fleet's climb), the low level (auto fleet), the one-robot planner and the
//! independent validation.
//!
//! Run with `cargo bench -p macc-suite --bench stages`. The structures are the project's
//! scenarios and a few published random structures that solve quickly (read from `../shared`,
//! or `MACC_SHARED`; without it only the project's scenarios run).

use macc_adg::ActionGraph;
use macc_highlevel::{Outcome, SearchOptions};
use macc_lowlevel::{LowLevelError, LowLevelOptions, LowLevelPlan};
use macc_world::{BlockAction, Dims, Plan, Scenario, World, validate};
use std::sync::LazyLock;

/// A structure with the output of every stage, computed once.
struct Fixture {
    scenario: Scenario,
    actions: Vec<BlockAction>,
    graph: ActionGraph,
    plan: Plan,
}

const PUBLISHED: [&str; 3] = [
    "random_10x10x4_15block_n0",
    "random_10x10x4_15block_n2",
    "struct_10x10x4_n0",
];

const PROJECT: [&str; 3] = ["bridge_7x5x3", "cantilever_9x7x4", "tower_5x5x4"];

fn load_all() -> Vec<(String, Scenario)> {
    let root = macc_suite::repo_root();
    let mut out: Vec<(String, Scenario)> = PROJECT
        .iter()
        .map(|n| {
            let p = root.join("scenarios").join(format!("{n}.ron"));
            (
                n.to_string(),
                Scenario::load(&p, None).expect("project scenario"),
            )
        })
        .collect();
    if let Some(shared) = macc_suite::shared_dir() {
        let dims = Dims::new(10, 10, 5).expect("10x10x5");
        for n in PUBLISHED {
            let p = shared
                .join("suites/dars24-random-200")
                .join(format!("{n}.npy"));
            out.push((
                n.to_string(),
                Scenario::load(&p, Some(dims)).expect("published structure"),
            ));
        }
    }
    out
}

static FIXTURES: LazyLock<Vec<(String, Fixture)>> = LazyLock::new(|| {
    load_all()
        .into_iter()
        .filter_map(|(name, scenario)| {
            let (outcome, _) =
                macc_highlevel::plan(scenario.dims, &scenario.goal, &SearchOptions::default());
            let Outcome::Solved(actions) = outcome else {
                eprintln!("{name}: the high level did not solve it; left out");
                return None;
            };
            let start = World::empty(scenario.dims);
            let graph = macc_adg::build(&start, &actions, &macc_adg::AdgOptions::default())
                .expect("the ADG of a high-level plan");
            let Ok(ll) = macc_lowlevel::plan(&start, &graph, &LowLevelOptions::default()) else {
                eprintln!("{name}: the low level did not solve it; left out");
                return None;
            };
            Some((
                name,
                Fixture {
                    scenario,
                    actions,
                    graph,
                    plan: ll.plan,
                },
            ))
        })
        .collect()
});

fn names() -> Vec<&'static str> {
    let mut v: Vec<&'static str> = PROJECT.to_vec();
    if macc_suite::shared_dir().is_some() {
        v.extend(PUBLISHED);
    }
    v
}

fn fixture(name: &str) -> &'static Fixture {
    &FIXTURES
        .iter()
        .find(|(n, _)| n == name)
        .unwrap_or_else(|| panic!("{name}: no fixture (see the message above)"))
        .1
}

#[divan::bench(args = names(), sample_count = 10)]
fn high_level(name: &str) -> Outcome {
    let f = fixture(name);
    macc_highlevel::plan(f.scenario.dims, &f.scenario.goal, &SearchOptions::default()).0
}

#[divan::bench(args = names())]
fn interface(name: &str) -> ActionGraph {
    let f = fixture(name);
    macc_adg::build(
        &World::empty(f.scenario.dims),
        &f.actions,
        &macc_adg::AdgOptions::default(),
    )
    .expect("ADG")
}

/// The interface as `macc solve` runs it for a fleet: the climb over sequences judged by their
/// graphs, with its default budget ([`macc_adg::CLIMB_BUILDS`] candidate graphs).
#[divan::bench(args = names(), sample_count = 10)]
fn interface_climb(name: &str) -> ActionGraph {
    let f = fixture(name);
    let (graph, _) = macc_driver::interface_graph(
        &World::empty(f.scenario.dims),
        &f.scenario.goal,
        &f.actions,
        macc_driver::Robots::Auto,
        macc_adg::CLIMB_BUILDS,
        None,
    )
    .expect("climbed ADG");
    graph
}

#[divan::bench(args = names(), sample_count = 10)]
fn low_level(name: &str) -> Result<LowLevelPlan, LowLevelError> {
    let f = fixture(name);
    macc_lowlevel::plan(
        &World::empty(f.scenario.dims),
        &f.graph,
        &LowLevelOptions::default(),
    )
}

#[divan::bench(args = names())]
fn one_robot(name: &str) -> Plan {
    let f = fixture(name);
    macc_highlevel::single_robot_plan(&World::empty(f.scenario.dims), &f.actions)
        .expect("one-robot plan")
}

#[divan::bench(args = names())]
fn validation(name: &str) -> usize {
    let f = fixture(name);
    validate(&World::empty(f.scenario.dims), &f.scenario.goal, &f.plan)
        .expect("valid")
        .makespan
}

fn main() {
    divan::main();
}
