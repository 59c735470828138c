//! The `macc2020` cube pipeline on the six MACC structures: the heightmap high level, the ADG
//! under the profile, and the prioritized low level with tours (the sum-of-costs objective).
//!
//! Run with `cargo bench -p macc-suite --bench cube`. The structures are read from
//! `../shared/suites/macc-six` (or `MACC_SHARED`); without them nothing runs and a line says so.

use macc_cube::{
    CubeProblem, Objective, ScheduleOptions, SequenceOptions, SequenceOutcome, plan_sequence,
    schedule,
};
use macc_world::{BlockAction, Scenario, World};
use std::sync::LazyLock;
use std::time::{Duration, Instant};

const SIX: [&str; 6] = [
    "s1-castle",
    "s2-four-towers",
    "s3-pyramid",
    "s4-cube",
    "s5-cross-wall",
    "s6-column",
];

static PROBLEMS: LazyLock<Vec<(Scenario, CubeProblem, Vec<BlockAction>)>> = LazyLock::new(|| {
    let Some(shared) = macc_suite::shared_dir() else {
        eprintln!("../shared (or MACC_SHARED) is absent: the cube benches have nothing to run");
        return Vec::new();
    };
    SIX.iter()
        .map(|n| {
            let path = shared.join("suites/macc-six").join(format!("{n}.txt"));
            let scenario = Scenario::load(&path, None).expect("a macc-six heightmap");
            let problem = CubeProblem::new(scenario.dims, &scenario.goal).expect("cubes");
            let SequenceOutcome::Solved(seq) =
                plan_sequence(&problem.columns, &problem.goal, &SequenceOptions::default())
            else {
                panic!("{n}: the cube high level solves it");
            };
            (scenario, problem, seq.actions)
        })
        .collect()
});

fn names() -> Vec<&'static str> {
    if PROBLEMS.is_empty() {
        Vec::new()
    } else {
        SIX.to_vec()
    }
}

fn find(name: &str) -> &'static (Scenario, CubeProblem, Vec<BlockAction>) {
    PROBLEMS
        .iter()
        .find(|(s, _, _)| s.name == name)
        .expect("a loaded structure")
}

#[divan::bench(args = names(), sample_count = 3, sample_size = 1)]
fn high_level(name: &str) -> usize {
    let (_, problem, _) = find(name);
    match plan_sequence(&problem.columns, &problem.goal, &SequenceOptions::default()) {
        SequenceOutcome::Solved(s) => s.actions.len(),
        other => panic!("{name}: {other:?}"),
    }
}

#[divan::bench(args = names(), sample_count = 10)]
fn interface_and_low_level(name: &str) -> usize {
    let (scenario, problem, actions) = find(name);
    let start = World::empty(scenario.dims);
    let graph = macc_cube::action_graph(&start, actions).expect("graph");
    let plan = schedule(
        &problem.columns,
        &graph,
        &ScheduleOptions {
            robots: None,
            objective: Objective::SumOfCosts,
            lookahead: 1,
            visit_penalty: macc_cube::VISIT_PENALTY,
            parked_robots: 0,
            chained_pickups: 0,
        },
        Instant::now() + Duration::from_secs(60),
    )
    .expect("a schedule");
    plan.robots.len()
}

fn main() {
    divan::main();
}
