//! End to end through the driver library: the project's scenarios solve and validate, the report
//! has the fields of RULES.md §7 with `null` where a failed stage could not fill them, and the
//! tree high level works on a small heightmap.

use macc_driver::{
    HighLevel, LowLevelEffort, RefinementStop, Robots, SolveOptions, SolveReport, Stage, Status,
    solve,
};
use macc_world::{Scenario, World, validate};
use std::num::NonZeroUsize;
use std::path::{Path, PathBuf};
use std::time::Duration;

fn root() -> PathBuf {
    macc_suite::repo_root()
}

fn project_scenarios() -> Vec<Scenario> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(root().join("scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    paths.sort();
    assert!(paths.len() >= 3, "the project has its scenarios");
    paths
        .iter()
        .map(|p| Scenario::load(p, None).unwrap())
        .collect()
}

fn options(robots: Robots) -> SolveOptions {
    SolveOptions {
        robots,
        time_limit: Duration::from_secs(30),
        ..SolveOptions::default()
    }
}

/// The report agrees with an independent replay of its plan.
fn check_solved(s: &Scenario, r: &SolveReport) {
    assert_eq!(r.status, Status::Solved, "{}: {:?}", s.name, r.reason);
    assert_eq!(r.valid, Some(true));
    assert_eq!(r.stage, None);
    assert_eq!(r.reason, None);
    let plan = r.plan.as_ref().expect("a solved report keeps its plan");
    let v = validate(&World::empty(s.dims), &s.goal, plan).expect("the plan is valid");
    assert_eq!(r.sum_of_costs, Some(v.sum_of_costs));
    assert_eq!(r.makespan, Some(v.makespan));
    assert_eq!(r.robots_used, Some(v.robots_used));
    assert!(r.sum_of_costs.unwrap() >= r.soc_lower_bound.unwrap());
    assert!(r.abstract_actions.unwrap() >= s.goal.len());
    assert_eq!(
        r.abstract_actions.unwrap(),
        s.goal.len() + 2 * r.scaffold_blocks.unwrap(),
        "every scaffold is added and removed again"
    );
    let t = r.time_s;
    let stages = t.high_level.unwrap() + t.interface.unwrap() + t.low_level.unwrap();
    assert!(stages <= t.total + 1e-9);
}

#[test]
fn project_scenarios_solve_with_one_robot() {
    for s in project_scenarios() {
        let r = solve(&s, &options(Robots::ONE));
        check_solved(&s, &r);
        assert_eq!(r.robots_used, Some(1));
        // One robot: the plan is the trips in sequence, so makespan = sum of costs.
        assert_eq!(r.makespan.map(|m| m as u64), r.sum_of_costs);
    }
}

#[test]
fn project_scenarios_solve_with_the_low_level() {
    for s in project_scenarios() {
        for robots in [
            Robots::Auto,
            Robots::Limited(NonZeroUsize::new(4).unwrap()),
            Robots::Limited(NonZeroUsize::new(2).unwrap()),
        ] {
            let r = solve(&s, &options(robots));
            check_solved(&s, &r);
            if let Robots::Limited(n) = robots {
                assert!(r.robots_used.unwrap() <= n.get(), "{}: fleet {n}", s.name);
            }
            let one = solve(&s, &options(Robots::ONE));
            assert!(
                r.makespan.unwrap() <= one.makespan.unwrap(),
                "{} with {robots}: the multi-robot makespan is no worse than one robot's",
                s.name
            );
        }
    }
}

/// Every stage on the repository's generated suites: each structure of the 8x8x4 suite and the
/// first of the 10x10x5 one is solved with the whole pipeline, auto and with four robots, and
/// the independent validator agrees with the report.
#[test]
fn generated_suites_solve_with_the_low_level() {
    let suite = |dir: &str| -> Vec<Scenario> {
        let mut paths: Vec<PathBuf> = std::fs::read_dir(root().join(dir))
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        paths.sort();
        paths
            .iter()
            .map(|p| Scenario::load(p, None).unwrap())
            .collect()
    };
    let mut structures = suite("scenarios/suites/random-8x8x4-10");
    assert_eq!(structures.len(), 10);
    structures.extend(
        suite("scenarios/suites/random-10x10x5-15")
            .into_iter()
            .take(5),
    );
    let mut parallel = 0;
    for s in &structures {
        for robots in [Robots::Auto, Robots::Limited(NonZeroUsize::new(4).unwrap())] {
            let r = solve(s, &options(robots));
            check_solved(s, &r);
            parallel += usize::from(r.robots_used.unwrap() > 1);
        }
    }
    assert!(parallel > 0, "no plan uses more than one robot");
}

const RULES_FIELDS: [&str; 17] = [
    "scenario",
    "status",
    "stage",
    "reason",
    "world",
    "goal_blocks",
    "robots_used",
    "abstract_actions",
    "scaffold_blocks",
    "sum_of_costs",
    "makespan",
    "soc_lower_bound",
    "valid",
    "time_s",
    "rounds",
    "largest_round",
    "critical_path",
];

fn json(r: &SolveReport) -> serde_json::Map<String, serde_json::Value> {
    match serde_json::from_str(&r.to_json_line()).unwrap() {
        serde_json::Value::Object(m) => m,
        other => panic!("not an object: {other}"),
    }
}

#[test]
fn solved_json_has_every_field_filled() {
    let s = &project_scenarios()[0];
    let m = json(&solve(s, &options(Robots::ONE)));
    for key in RULES_FIELDS {
        assert!(m.contains_key(key), "missing {key}");
    }
    for key in ["stage", "reason"] {
        assert!(m[key].is_null(), "{key} is null when solved");
    }
    for key in RULES_FIELDS
        .iter()
        .filter(|k| !["stage", "reason"].contains(k))
    {
        assert!(!m[*key].is_null(), "{key} is filled when solved");
    }
    assert_eq!(m["status"], "solved");
    assert_eq!(m["valid"], true);
    let times = m["time_s"].as_object().unwrap();
    for key in ["high_level", "interface", "low_level", "total"] {
        assert!(times[key].as_f64().unwrap() >= 0.0, "time_s.{key}");
    }
    // The plan is kept for --plan-out but is not part of the object.
    assert!(!m.contains_key("plan"));
}

#[test]
fn high_level_timeout_leaves_later_fields_null() {
    let s = project_scenarios()
        .into_iter()
        .find(|s| s.name.starts_with("cantilever"))
        .unwrap();
    let opts = SolveOptions {
        robots: Robots::ONE,
        high_level: HighLevel::AStar {
            heuristic: macc_highlevel::HeuristicKind::Staircase,
            mode: Some(macc_highlevel::SearchMode::AStar),
            max_nodes: 1,
        },
        ..SolveOptions::default()
    };
    let r = solve(&s, &opts);
    assert_eq!(r.status, Status::Timeout, "{:?}", r.reason);
    assert_eq!(r.stage, Some(Stage::HighLevel));
    assert!(
        r.reason
            .as_deref()
            .is_some_and(|t| !t.is_empty() && !t.contains('\n'))
    );
    assert!(r.plan.is_none());
    let m = json(&r);
    for key in RULES_FIELDS {
        assert!(m.contains_key(key), "missing {key}");
    }
    for key in [
        "robots_used",
        "abstract_actions",
        "scaffold_blocks",
        "sum_of_costs",
        "makespan",
        "valid",
        "rounds",
        "largest_round",
        "critical_path",
    ] {
        assert!(m[key].is_null(), "{key} is null after a high-level failure");
    }
    for key in ["world", "goal_blocks", "soc_lower_bound"] {
        assert!(!m[key].is_null(), "{key} is known before any stage runs");
    }
    let times = m["time_s"].as_object().unwrap();
    assert!(times["high_level"].is_number());
    assert!(times["interface"].is_null() && times["low_level"].is_null());
}

#[test]
fn zero_time_limit_is_a_timeout_not_a_failure_to_report() {
    let s = project_scenarios()
        .into_iter()
        .find(|s| s.name.starts_with("cantilever"))
        .unwrap();
    let r = solve(
        &s,
        &SolveOptions {
            time_limit: Duration::ZERO,
            ..options(Robots::Auto)
        },
    );
    assert_eq!(r.status, Status::Timeout, "{:?}", r.reason);
    assert!(r.valid.is_none());
}

fn heightmap(text: &str) -> Scenario {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("solve-tests");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("two_towers.txt");
    std::fs::write(&path, text).unwrap();
    Scenario::load(Path::new(&path), None).unwrap()
}

#[test]
fn tree_high_level_solves_a_small_heightmap() {
    // Towers 3, 1 and 2 high with room around them for the tree planner's ramps.
    let s = heightmap(
        "0 0 0 0 0 0 0\n0 0 0 0 0 0 0\n0 0 3 0 1 0 0\n0 0 0 0 2 0 0\n0 0 0 0 0 0 0\n0 0 0 0 0 0 0\n",
    );
    for robots in [Robots::ONE, Robots::Auto] {
        let r = solve(
            &s,
            &SolveOptions {
                high_level: HighLevel::Tree(macc_tree::TreeMethod::Rmst),
                ..options(robots)
            },
        );
        check_solved(&s, &r);
        assert_eq!(r.high_level, "tree");
        let tree = macc_tree::plan(
            &macc_driver::tree::heightmap_of(&s).unwrap(),
            macc_tree::TreeMethod::Rmst,
            &macc_tree::SearchOptions::default(),
        )
        .unwrap();
        assert_eq!(
            r.abstract_actions,
            Some(tree.total()),
            "one abstract action per operation"
        );
        assert_eq!(r.scaffold_blocks, Some(tree.removals));
    }
}

#[test]
fn tree_high_level_enlarges_the_world_for_a_ramp_outside_it() {
    let s = heightmap("2 0\n0 0\n");
    let r = solve(
        &s,
        &SolveOptions {
            high_level: HighLevel::Tree(macc_tree::TreeMethod::Rmst),
            ..options(Robots::ONE)
        },
    );
    assert_eq!(r.status, Status::Solved, "{:?}", r.reason);
    assert_eq!(r.valid, Some(true));
    assert_eq!(
        r.world_enlarged_from,
        Some([s.dims.x(), s.dims.y(), s.dims.z()])
    );
    let world = r.world.unwrap();
    assert!(world[0] > s.dims.x() || world[1] > s.dims.y());
    assert!(r.note.unwrap().contains("enlarged"));
    // The plan is valid in the reported (enlarged) scenario, not in the input's world.
    let solved = r.solved_scenario.as_ref().unwrap();
    let plan = r.plan.as_ref().unwrap();
    assert!(validate(&World::empty(solved.dims), &solved.goal, plan).is_ok());
    assert!(validate(&World::empty(s.dims), &s.goal, plan).is_err());
}

#[test]
fn more_heuristics_report_the_best_validated_candidate() {
    use macc_highlevel::HeuristicKind;
    for s in project_scenarios() {
        let r = solve(
            &s,
            &SolveOptions {
                // The repeated ones do not run again.
                also_heuristics: vec![
                    HeuristicKind::Paper,
                    HeuristicKind::Staircase,
                    HeuristicKind::Zero,
                    HeuristicKind::Paper,
                ],
                ..options(Robots::Auto)
            },
        );
        check_solved(&s, &r);
        let candidates = r.candidates.as_ref().expect("the candidates are reported");
        let names: Vec<&str> = candidates.iter().map(|c| c.heuristic.as_str()).collect();
        assert_eq!(names, ["staircase", "paper", "zero"], "{}", s.name);
        let chosen: Vec<_> = candidates.iter().filter(|c| c.chosen).collect();
        assert_eq!(chosen.len(), 1, "{}: one candidate is reported", s.name);
        let chosen = chosen[0];
        assert_eq!(r.heuristic.as_deref(), Some(chosen.heuristic.as_str()));
        assert_eq!(
            (
                chosen.makespan,
                chosen.sum_of_costs,
                chosen.abstract_actions
            ),
            (r.makespan, r.sum_of_costs, r.abstract_actions)
        );
        // The lowest (makespan, sum of costs) of the solved ones, the first such on ties.
        let key = |c: &macc_driver::Candidate| (c.makespan.unwrap(), c.sum_of_costs.unwrap());
        let solved: Vec<_> = candidates
            .iter()
            .filter(|c| c.status == Status::Solved)
            .collect();
        let best = solved.iter().map(|c| key(c)).min().unwrap();
        assert_eq!(key(chosen), best, "{}", s.name);
        let first_best = solved.iter().find(|c| key(c) == best).unwrap();
        assert_eq!(
            first_best.heuristic, chosen.heuristic,
            "{}: ties go to the earlier",
            s.name
        );
        // The stage times are the candidates' sums.
        let sum: f64 = candidates.iter().filter_map(|c| c.time_s.low_level).sum();
        assert!((r.time_s.low_level.unwrap() - sum).abs() < 1e-9);
        // Without more heuristics the first candidate's plan is the plain run's.
        let plain = solve(&s, &options(Robots::Auto));
        assert_eq!(plain.candidates, None);
        assert_eq!(
            (plain.makespan, plain.sum_of_costs),
            (candidates[0].makespan, candidates[0].sum_of_costs),
            "{}",
            s.name
        );
    }
}

#[test]
fn refinement_keeps_only_better_validated_plans() {
    // The project's hand-built scenarios (no move helps them within this budget) and a
    // generated structure on which one action moved lowers the sum of costs (without the
    // interface's climb, which finds that structure's better sequence itself).
    let base = || SolveOptions {
        climb: 0,
        ..options(Robots::Auto)
    };
    let mut scenarios = project_scenarios();
    let improvable = root().join("scenarios/suites/random-8x8x4-10/random_8x8x4_10block_s2_n3.ron");
    scenarios.push(Scenario::load(&improvable, None).unwrap());
    let budget = 30;
    let mut improved = 0;
    let mut screened = 0;
    for s in &scenarios {
        let plain = solve(s, &base());
        check_solved(s, &plain);
        assert_eq!(plain.refinement, None);
        let r = solve(
            s,
            &SolveOptions {
                refine: budget,
                ..base()
            },
        );
        check_solved(s, &r);
        let f = r.refinement.as_ref().expect("the refinement is reported");
        let before = (plain.makespan.unwrap(), plain.sum_of_costs.unwrap());
        assert_eq!(
            (f.makespan_before, f.sum_of_costs_before),
            before,
            "{}",
            s.name
        );
        let after = (r.makespan.unwrap(), r.sum_of_costs.unwrap());
        assert!(f.evaluated <= budget);
        match f.stopped {
            RefinementStop::Budget => assert_eq!(f.evaluated, budget),
            // A climb by makespan first, then at least one by sum of costs first.
            RefinementStop::LocalOptimum => {
                assert!(f.evaluated < budget);
                assert!(f.climbs >= 2, "{}: {} climbs", s.name, f.climbs);
            }
            RefinementStop::Time => panic!("{}: stopped by the time limit", s.name),
        }
        if f.kept.is_empty() {
            assert_eq!(after, before, "{}", s.name);
            assert_eq!(
                r.plan, plain.plan,
                "{}: nothing kept, the first plan",
                s.name
            );
        } else {
            assert!(after < before, "{}: {after:?} after {before:?}", s.name);
            improved += 1;
        }
        // Same actions, moved: as many, as many scaffolds.
        assert_eq!(r.abstract_actions, plain.abstract_actions);
        assert_eq!(r.scaffold_blocks, plain.scaffold_blocks);
        screened += f.screened_out;
    }
    assert!(improved >= 1, "the generated structure is improved");
    // The quick plans screen candidates out: fewer full low-level runs than candidates.
    assert!(screened > 0, "no candidate was screened out");
    // Deterministic.
    let last = scenarios.last().unwrap();
    let again = |_| {
        solve(
            last,
            &SolveOptions {
                refine: budget,
                ..base()
            },
        )
        .plan
    };
    assert_eq!(again(0), again(1));
}

#[test]
fn the_interface_climb_gives_fewer_rounds_and_a_valid_plan() {
    // Generated structures whose high-level sequences have a same-length neighbour with fewer
    // rounds within the default budget of the climb.
    for name in [
        "random-10x10x5-15/random_10x10x5_15block_s1_n3.ron",
        "random-8x8x4-10/random_8x8x4_10block_s2_n4.ron",
    ] {
        let s = Scenario::load(&root().join("scenarios/suites").join(name), None).unwrap();
        let plain = solve(
            &s,
            &SolveOptions {
                climb: 0,
                ..options(Robots::Auto)
            },
        );
        check_solved(&s, &plain);
        assert_eq!(plain.climb, None);
        let climbed = solve(&s, &options(Robots::Auto));
        check_solved(&s, &climbed);
        let stats = climbed.climb.expect("the climb is reported");
        assert!(stats.kept >= 1 && stats.builds <= macc_adg::CLIMB_BUILDS);
        assert!(climbed.rounds.unwrap() < plain.rounds.unwrap(), "{name}");
        // One robot does every trip in order: no climb.
        let one = solve(&s, &options(Robots::ONE));
        assert_eq!(one.climb, None);
    }
}

#[test]
fn the_thorough_low_level_is_no_worse() {
    for s in project_scenarios() {
        let plain = solve(&s, &options(Robots::Auto));
        let r = solve(
            &s,
            &SolveOptions {
                low_level_effort: LowLevelEffort::Thorough,
                ..options(Robots::Auto)
            },
        );
        check_solved(&s, &r);
        let key = |r: &SolveReport| (r.makespan.unwrap(), r.sum_of_costs.unwrap());
        assert!(key(&r) <= key(&plain), "{}", s.name);
    }
}

/// The goal does not fix a cube's rotation (RULES.md §4.4): a cube one cell in from the edge,
/// given a rotation that is handled from the cells one step further in, is placed from the
/// boundary cell beside it instead (enter, place, exit), by one robot and by a fleet, and the
/// independent validator accepts the plan. The sum-of-costs bound takes the near side too.
#[test]
fn a_cube_is_placed_from_its_near_side_whatever_its_given_rotation() {
    let s = Scenario::from_ron(
        "Scenario(name: \"near-side\", world: (5, 5, 2), blocks: [(length: 1, rotation: 0, at: (1, 2, 0))])",
        None,
    )
    .unwrap();
    for robots in [Robots::ONE, Robots::Auto] {
        let r = solve(&s, &options(robots));
        check_solved(&s, &r);
        assert_eq!(r.sum_of_costs, Some(3), "with {robots}");
        assert_eq!(r.soc_lower_bound, Some(3));
    }
}
