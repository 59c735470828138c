//! The six MACC structures of the published data (`$MACC_SHARED/suites/macc-six`) under both
//! objectives: every plan valid under `macc2020`, never below the lower bounds, and the
//! sum-of-costs objective at or below the 2023 planner's sums of costs.
#![cfg(feature = "published-data")]

use macc_cube::{
    CubeProblem, Objective, PortfolioOptions, ScheduleOptions, SequenceOptions, SequenceOutcome,
    plan_makespan_first, plan_sequence, schedule,
};
use macc_world::{Profile, Scenario, World, validate_in};
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// The 2023 hierarchical planner's sums of costs (suite README, Table I of its paper).
const SUMS_2023: [(&str, u64); 6] = [
    ("s1-castle", 181),
    ("s2-four-towers", 139),
    ("s3-pyramid", 336),
    ("s4-cube", 273),
    ("s5-cross-wall", 395),
    ("s6-column", 162),
];

fn scenario(name: &str) -> Scenario {
    let shared = std::env::var("MACC_SHARED").unwrap_or_else(|_| "../../../shared".to_string());
    let path = PathBuf::from(shared).join(format!("suites/macc-six/{name}.txt"));
    Scenario::load(&path, None).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn both_objectives_plan_the_six_validly() {
    for (name, sum_2023) in SUMS_2023 {
        let s = scenario(name);
        let problem = CubeProblem::new(s.dims, &s.goal).expect("a cube goal");
        let start = World::empty(s.dims);
        let makespan_bound = problem.makespan_lower_bound().expect("feasible") as usize;
        let chosen = plan_makespan_first(
            &problem,
            &PortfolioOptions::default(),
            Instant::now() + Duration::from_secs(60),
        )
        .expect("a makespan-first plan");
        let r = validate_in(Profile::Macc2020, &start, &s.goal, &chosen.plan).expect("valid");
        assert!(r.makespan >= makespan_bound, "{name}");
        assert!(r.sum_of_costs >= problem.soc_lower_bound(), "{name}");

        let SequenceOutcome::Solved(seq) =
            plan_sequence(&problem.columns, &problem.goal, &SequenceOptions::default())
        else {
            panic!("{name}: no sequence");
        };
        let graph = macc_cube::action_graph(&start, &seq.actions).expect("graph");
        let options = ScheduleOptions {
            robots: None,
            objective: Objective::SumOfCosts,
            lookahead: 1,
            visit_penalty: macc_cube::VISIT_PENALTY,
            parked_robots: 0,
            chained_pickups: 0,
        };
        let plan = schedule(
            &problem.columns,
            &graph,
            &options,
            Instant::now() + Duration::from_secs(60),
        )
        .expect("a plan");
        let r = validate_in(Profile::Macc2020, &start, &s.goal, &plan).expect("valid");
        assert!(r.makespan >= makespan_bound, "{name}");
        assert!(r.sum_of_costs <= sum_2023, "{name}: {}", r.sum_of_costs);
    }
}
