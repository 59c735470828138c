//! The cube pipeline end to end on small heightmaps: sequence, graph, schedule, and the
//! independent validator under `macc2020`.

use macc_cube::{
    CubeError, CubeProblem, Objective, ScheduleOptions, SequenceOptions, SequenceOutcome,
    plan_sequence, schedule,
};
use macc_world::{
    Action, Block, BlockLength, Cell, Dims, Plan, Profile, Rotation, World, validate_in,
};
use std::time::{Duration, Instant};

fn cubes(heights: &[&[u8]]) -> (Dims, Vec<Block>) {
    let dims = Dims::new(
        heights.len() as i64,
        heights[0].len() as i64,
        i64::from(*heights.iter().flat_map(|r| r.iter()).max().unwrap()) + 1,
    )
    .unwrap();
    let mut blocks = Vec::new();
    for (x, row) in heights.iter().enumerate() {
        for (y, &h) in row.iter().enumerate() {
            for z in 0..h {
                blocks.push(Block::new(
                    BlockLength::ONE,
                    Rotation::AlongX,
                    Cell::new(x as i32, y as i32, i32::from(z)),
                ));
            }
        }
    }
    (dims, blocks)
}

/// A tower of three cubes in the middle of a 7x7 world: it needs a staircase.
fn lone_tower_of_three() -> (Dims, Vec<Block>) {
    let mut rows = [[0u8; 7]; 7];
    rows[3][3] = 3;
    let rows: Vec<&[u8]> = rows.iter().map(|r| r.as_slice()).collect();
    cubes(&rows)
}

const BOTH: [Objective; 2] = [Objective::MakespanThenSumOfCosts, Objective::SumOfCosts];

fn solve(dims: Dims, goal: &[Block], options: ScheduleOptions) -> (usize, Plan, u64) {
    let problem = CubeProblem::new(dims, goal).expect("a cube goal");
    let SequenceOutcome::Solved(seq) =
        plan_sequence(&problem.columns, &problem.goal, &SequenceOptions::default())
    else {
        panic!("the high level should solve it");
    };
    let start = World::empty(dims);
    let graph = macc_cube::action_graph(&start, &seq.actions).expect("graph");
    let plan = schedule(
        &problem.columns,
        &graph,
        &options,
        Instant::now() + Duration::from_secs(30),
    )
    .expect("schedule");
    let report = validate_in(Profile::Macc2020, &start, goal, &plan).expect("a valid plan");
    assert!(report.sum_of_costs >= problem.soc_lower_bound());
    let bound = problem.makespan_lower_bound().expect("a feasible goal");
    assert!(
        report.makespan as u64 >= bound,
        "makespan {} below its bound {bound}",
        report.makespan
    );
    (seq.actions.len(), plan, report.sum_of_costs)
}

#[test]
fn a_tower_of_three_needs_and_clears_scaffolding() {
    let (dims, goal) = lone_tower_of_three();
    for objective in BOTH {
        let options = ScheduleOptions {
            robots: None,
            objective,
            lookahead: 1,
            visit_penalty: macc_cube::VISIT_PENALTY,
            parked_robots: 0,
            chained_pickups: 0,
        };
        let (actions, plan, _) = solve(dims, &goal, options);
        // Three goal cubes and at least one scaffold cube placed and removed.
        assert!(actions >= 5, "{actions} actions");
        assert!(plan.robots.len() >= 2);
    }
}

#[test]
fn a_small_pyramid_needs_no_scaffolding_and_meets_the_bound() {
    let (dims, goal) = cubes(&[
        &[0, 0, 0, 0, 0],
        &[0, 1, 1, 1, 0],
        &[0, 1, 2, 1, 0],
        &[0, 1, 1, 1, 0],
        &[0, 0, 0, 0, 0],
    ]);
    let options = ScheduleOptions {
        robots: None,
        objective: Objective::SumOfCosts,
        lookahead: 1,
        visit_penalty: macc_cube::VISIT_PENALTY,
        parked_robots: 0,
        chained_pickups: 0,
    };
    let (actions, _, soc) = solve(dims, &goal, options);
    assert_eq!(actions, 10);
    let bound = CubeProblem::new(dims, &goal).unwrap().soc_lower_bound();
    assert_eq!(soc, bound);
}

#[test]
fn one_cube_meets_the_makespan_bound() {
    let mut rows = [[0u8; 7]; 7];
    rows[3][3] = 1;
    let rows: Vec<&[u8]> = rows.iter().map(|r| r.as_slice()).collect();
    let (dims, goal) = cubes(&rows);
    for objective in BOTH {
        let options = ScheduleOptions {
            robots: None,
            objective,
            lookahead: 1,
            visit_penalty: macc_cube::VISIT_PENALTY,
            parked_robots: 0,
            chained_pickups: 0,
        };
        let (_, plan, _) = solve(dims, &goal, options);
        assert_eq!(plan.makespan(), 7);
    }
    assert_eq!(
        CubeProblem::new(dims, &goal)
            .unwrap()
            .makespan_lower_bound(),
        Some(7)
    );
}

#[test]
fn a_limited_fleet_reuses_its_robots() {
    let (dims, goal) = cubes(&[
        &[0, 0, 0, 0, 0, 0],
        &[0, 1, 2, 0, 0, 0],
        &[0, 0, 2, 1, 0, 0],
        &[0, 0, 1, 0, 0, 0],
        &[0, 0, 0, 0, 0, 0],
    ]);
    for objective in BOTH {
        let options = ScheduleOptions {
            robots: Some(2),
            objective,
            lookahead: 1,
            visit_penalty: macc_cube::VISIT_PENALTY,
            parked_robots: 0,
            chained_pickups: 0,
        };
        let (_, plan, _) = solve(dims, &goal, options);
        assert!(plan.robots.len() <= 2);
    }
}

#[test]
fn the_same_input_gives_the_same_plan() {
    let (dims, goal) = cubes(&[
        &[0, 0, 0, 0, 0, 0],
        &[0, 2, 0, 0, 1, 0],
        &[0, 0, 0, 0, 0, 0],
        &[0, 0, 0, 2, 0, 0],
        &[0, 0, 0, 0, 0, 0],
    ]);
    for objective in BOTH {
        let options = ScheduleOptions {
            robots: None,
            objective,
            lookahead: 1,
            visit_penalty: macc_cube::VISIT_PENALTY,
            parked_robots: 0,
            chained_pickups: 0,
        };
        let (_, a, _) = solve(dims, &goal, options);
        let (_, b, _) = solve(dims, &goal, options);
        assert_eq!(a.to_json(), b.to_json());
    }
}

#[test]
fn goals_outside_the_profile_are_refused() {
    let (dims, goal) = cubes(&[&[1, 0, 0], &[0, 0, 0], &[0, 0, 0]]);
    assert!(matches!(
        CubeProblem::new(dims, &goal),
        Err(CubeError::NotAllowed { index: 0, .. })
    ));
    let long = Block::new(BlockLength::THREE, Rotation::AlongX, Cell::new(2, 2, 0));
    let dims = Dims::new(6, 6, 2).unwrap();
    assert!(CubeProblem::new(dims, &[long]).is_err());
}

#[test]
fn a_cube_without_any_possible_parking_place_is_infeasible() {
    // In a 3x3 world the only interior column is surrounded by the ring, which stays empty:
    // nothing can ever stand at level 1 beside it.
    let (dims, goal) = cubes(&[&[0, 0, 0], &[0, 2, 0], &[0, 0, 0]]);
    let problem = CubeProblem::new(dims, &goal).unwrap();
    let outcome = plan_sequence(&problem.columns, &problem.goal, &SequenceOptions::default());
    assert!(
        matches!(outcome, SequenceOutcome::Infeasible { .. }),
        "{outcome:?}"
    );
}

#[test]
fn a_search_over_budget_says_so() {
    let (dims, goal) = lone_tower_of_three();
    let problem = CubeProblem::new(dims, &goal).unwrap();
    let options = SequenceOptions {
        passes: vec![macc_cube::SequencePass {
            weight_tenths: 10,
            max_expansions: 3,
        }],
        ..SequenceOptions::default()
    };
    let outcome = plan_sequence(&problem.columns, &problem.goal, &options);
    assert!(
        matches!(outcome, SequenceOutcome::OutOfBudget { .. }),
        "{outcome:?}"
    );
}

/// `scenarios/cube/two-towers-8x8.txt`: towers of 2 and 3 with a cube beside each.
fn two_towers() -> (Dims, Vec<Block>) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/cube/two-towers-8x8.txt");
    let scenario = macc_world::Scenario::load(&path, None).expect("the scenario loads");
    (scenario.dims, scenario.goal)
}

#[test]
fn the_sum_of_costs_objective_keeps_its_plan() {
    // The sum-of-costs planner's figures on this structure (tours in sequence order, cheapest
    // paths): makespan 26, sum of costs 49, 13 robots.
    let (dims, goal) = two_towers();
    let options = ScheduleOptions {
        robots: None,
        objective: Objective::SumOfCosts,
        lookahead: 1,
        visit_penalty: macc_cube::VISIT_PENALTY,
        parked_robots: 0,
        chained_pickups: 0,
    };
    let (_, plan, soc) = solve(dims, &goal, options);
    assert_eq!((plan.makespan(), soc, plan.robots_used()), (26, 49, 13));
}

#[test]
fn the_makespan_objective_is_no_slower_than_the_sum_of_costs_one() {
    let (dims, goal) = two_towers();
    let [makespan, soc] = BOTH.map(|objective| {
        let options = ScheduleOptions {
            robots: None,
            objective,
            lookahead: 1,
            visit_penalty: macc_cube::VISIT_PENALTY,
            parked_robots: 0,
            chained_pickups: 0,
        };
        solve(dims, &goal, options).1.makespan()
    });
    assert!(makespan <= soc, "{makespan} > {soc}");
}

#[test]
fn the_makespan_portfolio_plans_validly_above_its_bound() {
    for (dims, goal) in [lone_tower_of_three(), two_towers()] {
        let problem = CubeProblem::new(dims, &goal).unwrap();
        let options = macc_cube::PortfolioOptions {
            search: Some(SequenceOptions {
                time_limit: Duration::from_secs(2),
                ..SequenceOptions::default()
            }),
            ..macc_cube::PortfolioOptions::default()
        };
        let chosen = macc_cube::plan_makespan_first(
            &problem,
            &options,
            Instant::now() + Duration::from_secs(30),
        )
        .expect("a plan");
        let report = validate_in(Profile::Macc2020, &World::empty(dims), &goal, &chosen.plan)
            .expect("a valid plan");
        assert_eq!(report.makespan, chosen.makespan);
        assert!(report.makespan as u64 >= problem.makespan_lower_bound().unwrap());
        // Every candidate that planned is no better than the chosen one.
        for c in &chosen.candidates {
            if let Ok(figures) = c.result {
                assert!(figures >= (chosen.makespan, chosen.sum_of_costs), "{c:?}");
            }
        }
    }
}

/// A 2x2 column three high in the middle of an 8x8 world.
fn column_of_four() -> (Dims, Vec<Block>) {
    let mut rows = [[0u8; 8]; 8];
    for row in rows.iter_mut().skip(3).take(2) {
        row[3] = 3;
        row[4] = 3;
    }
    let rows: Vec<&[u8]> = rows.iter().map(|r| r.as_slice()).collect();
    cubes(&rows)
}

#[test]
fn parked_robots_plan_validly_and_wait_in_the_world() {
    let mut waited_after_acting = false;
    let mut differs = false;
    for (dims, goal) in [lone_tower_of_three(), two_towers(), column_of_four()] {
        let problem = CubeProblem::new(dims, &goal).unwrap();
        let macc_cube::LayerOutcome::Solved(actions) = macc_cube::plan_layers(
            &problem.columns,
            &problem.goal,
            macc_cube::LayerOptions {
                roots: 1,
                stairs: macc_cube::StairTiming::PerLayer,
            },
        ) else {
            panic!("a layered sequence");
        };
        let start = World::empty(dims);
        let graph = macc_cube::action_graph(&start, &actions).expect("graph");
        let mut whole_trips = None;
        for parked_robots in [0, 1, 4, 8] {
            let options = ScheduleOptions {
                robots: None,
                objective: Objective::MakespanThenSumOfCosts,
                lookahead: 1,
                visit_penalty: macc_cube::VISIT_PENALTY,
                parked_robots,
                chained_pickups: 0,
            };
            let plan = schedule(
                &problem.columns,
                &graph,
                &options,
                Instant::now() + Duration::from_secs(30),
            )
            .expect("schedule");
            let report = validate_in(Profile::Macc2020, &start, &goal, &plan).expect("valid");
            assert!(report.makespan as u64 >= problem.makespan_lower_bound().unwrap());
            if parked_robots == 0 {
                whole_trips = Some(plan);
                continue;
            }
            differs |= whole_trips.as_ref() != Some(&plan);
            // One trip per robot; a parked robot waits in the world between its block action
            // and its exit.
            for robot in &plan.robots {
                let acted = robot
                    .actions
                    .iter()
                    .position(|a| matches!(a, Action::Place(_) | Action::Pickup(_)))
                    .expect("every robot handles a cube");
                waited_after_acting |= robot.actions[acted..].contains(&Action::Wait);
            }
        }
    }
    assert!(waited_after_acting && differs, "no robot was ever parked");
}

#[test]
fn a_delivering_robot_picks_up_a_scaffold_cube_on_its_way_out() {
    let (dims, goal) = lone_tower_of_three();
    let problem = CubeProblem::new(dims, &goal).unwrap();
    let macc_cube::LayerOutcome::Solved(actions) = macc_cube::plan_layers(
        &problem.columns,
        &problem.goal,
        macc_cube::LayerOptions {
            roots: 1,
            stairs: macc_cube::StairTiming::PerLayer,
        },
    ) else {
        panic!("a layered sequence");
    };
    let start = World::empty(dims);
    let graph = macc_cube::action_graph(&start, &actions).expect("graph");
    let plan_with = |chained_pickups| {
        let options = ScheduleOptions {
            robots: None,
            objective: Objective::MakespanThenSumOfCosts,
            lookahead: 1,
            visit_penalty: macc_cube::VISIT_PENALTY,
            parked_robots: 0,
            chained_pickups,
        };
        let plan = schedule(
            &problem.columns,
            &graph,
            &options,
            Instant::now() + Duration::from_secs(30),
        )
        .expect("schedule");
        let report = validate_in(Profile::Macc2020, &start, &goal, &plan).expect("valid");
        (plan, report.makespan, report.sum_of_costs)
    };
    let (single, single_makespan, single_soc) = plan_with(0);
    let (chained, makespan, soc) = plan_with(3);
    let handles = |robot: &macc_world::RobotPlan| {
        robot
            .actions
            .iter()
            .filter(|a| matches!(a, Action::Place(_) | Action::Pickup(_)))
            .count()
    };
    assert!(single.robots.iter().all(|r| handles(r) == 1));
    // Some robot places a cube, then picks one up before it leaves; fewer robots, no later.
    assert!(chained.robots.iter().any(|r| {
        let first = r.actions.iter().position(|a| matches!(a, Action::Place(_)));
        let pick = r
            .actions
            .iter()
            .position(|a| matches!(a, Action::Pickup(_)));
        matches!((first, pick), (Some(p), Some(q)) if p < q)
    }));
    assert!(chained.robots.len() < single.robots.len());
    assert!((makespan, soc) <= (single_makespan, single_soc));
}
