//! Hand-checkable MAPF cases, infeasible instances, limits and loader errors.

mod common;

use std::time::{Duration, Instant};

use common::{grid, validate};
use macc_cbs::mapf::{
    Cell, InstanceError, MapfDomain, MapfError, MapfInstance, MapfStatus, load_instance,
    solve_mapf, solve_mapf_files,
};
use macc_cbs::{CbsConfig, Exhausted, Limit, Limits, Objective, Outcome, SearchConfig, cbs};

fn c(x: u32, y: u32) -> Cell {
    Cell::new(x, y)
}

fn solve(rows: &[&str], agents: &[(Cell, Cell)], config: &CbsConfig) -> macc_cbs::mapf::MapfReport {
    let inst = MapfInstance::new(grid(rows), agents).unwrap();
    let report = solve_mapf(&inst, config);
    if report.status == MapfStatus::Solved {
        assert_eq!(Some(validate(&inst, &report.paths)), report.sum_of_costs);
    }
    report
}

#[test]
fn corridor_with_a_bay_costs_8() {
    let agents = [(c(0, 0), c(4, 0)), (c(1, 0), c(3, 0))];
    for bypass in [false, true] {
        for prioritize_conflicts in [false, true] {
            let config = CbsConfig {
                bypass,
                prioritize_conflicts,
                ..CbsConfig::default()
            };
            let r = solve(&[".....", "@@.@@"], &agents, &config);
            assert_eq!(r.status, MapfStatus::Solved);
            assert_eq!(
                r.sum_of_costs,
                Some(8),
                "bypass {bypass} prio {prioritize_conflicts}"
            );
        }
    }
}

#[test]
fn rotation_around_a_square_costs_4() {
    // (0,0) → (1,0) → (1,1) → (0,1) → (0,0): all four move at once.
    let agents = [
        (c(0, 0), c(1, 0)),
        (c(1, 0), c(1, 1)),
        (c(1, 1), c(0, 1)),
        (c(0, 1), c(0, 0)),
    ];
    let r = solve(&["..", ".."], &agents, &CbsConfig::default());
    assert_eq!(r.sum_of_costs, Some(4));
    assert_eq!(r.makespan, Some(1));
}

#[test]
fn agent_at_goal_blocks_later_passers() {
    // Agent 1 sits on its goal in the middle of a corridor agent 0 must cross: agent 1 has to step
    // into the bay, wait for agent 0 to pass and come back behind it (last arrival at time 3),
    // agent 0 goes straight (cost 4).
    let agents = [(c(0, 0), c(4, 0)), (c(2, 0), c(2, 0))];
    let r = solve(&[".....", "@@.@@"], &agents, &CbsConfig::default());
    assert_eq!(r.sum_of_costs, Some(7));
    assert_eq!(
        r.paths[1].len(),
        3 + 1,
        "agent 1 leaves, waits a step, returns: {:?}",
        r.paths[1]
    );
}

#[test]
fn makespan_objective_trades_cost_for_time() {
    // Makespan first: both finish by the makespan, and the sum of costs is minimal among those.
    let agents = [(c(0, 0), c(4, 0)), (c(1, 0), c(3, 0))];
    let config = CbsConfig {
        objective: Objective::MakespanThenSumOfCosts,
        ..CbsConfig::default()
    };
    let r = solve(&[".....", "@@.@@"], &agents, &config);
    assert_eq!(r.status, MapfStatus::Solved);
    let soc = solve(&[".....", "@@.@@"], &agents, &CbsConfig::default());
    assert!(r.makespan <= soc.makespan);
    // Agent 0 walks straight (4 steps); agent 1 dodges into the bay and follows it (4 steps).
    assert_eq!(r.makespan, Some(4));
    assert_eq!(r.sum_of_costs, Some(8));
}

fn assert_infeasible_fast(rows: &[&str], agents: &[(Cell, Cell)]) {
    let started = Instant::now();
    let r = solve(rows, agents, &CbsConfig::default());
    assert_eq!(r.status, MapfStatus::Infeasible, "{rows:?} {agents:?}");
    assert!(started.elapsed() < Duration::from_secs(2));
}

#[test]
fn boxed_in_agent_is_infeasible() {
    assert_infeasible_fast(
        &[".@...", "@@...", "....."],
        &[(c(0, 0), c(4, 2)), (c(2, 0), c(3, 0))],
    );
}

#[test]
fn walled_off_goal_is_infeasible() {
    assert_infeasible_fast(&["..@..", "..@..", "..@.."], &[(c(0, 0), c(4, 0))]);
}

#[test]
fn swap_in_dead_end_corridor_is_infeasible() {
    assert_infeasible_fast(&["......"], &[(c(0, 0), c(5, 0)), (c(5, 0), c(0, 0))]);
    // Each agent reaches its goal alone; together they cannot pass in the corridor.
    assert_infeasible_fast(
        &["....", "@.@@"],
        &[(c(0, 0), c(3, 0)), (c(2, 0), c(0, 0)), (c(1, 1), c(1, 0))],
    );
}

#[test]
fn shared_goal_is_infeasible() {
    assert_infeasible_fast(&["...", "..."], &[(c(0, 0), c(2, 1)), (c(2, 0), c(2, 1))]);
}

#[test]
fn engine_alone_reports_infeasible_when_the_root_has_no_path() {
    // Without the up-front check: CBS itself finds no root path within the horizon.
    let inst = MapfInstance::new(grid(&["..@.."]), &[(c(0, 0), c(4, 0))]).unwrap();
    let r = cbs(&MapfDomain::new(inst), &CbsConfig::default());
    assert_eq!(r.outcome, Outcome::Infeasible);
}

#[test]
fn tiny_node_limit_is_reported() {
    let agents = [(c(0, 0), c(4, 0)), (c(1, 0), c(3, 0))];
    let inst = MapfInstance::new(grid(&[".....", "@@.@@"]), &agents).unwrap();
    let config = CbsConfig {
        limits: Limits {
            max_nodes: Some(1),
            ..Limits::default()
        },
        ..CbsConfig::default()
    };
    let r = cbs(&MapfDomain::new(inst.clone()), &config);
    assert_eq!(
        r.outcome,
        Outcome::LimitReached {
            which: Limit::HighLevelNodes
        }
    );
    assert_eq!(r.stats.high_level_generated, 1);
    let report = solve_mapf(&inst, &config);
    assert_eq!(report.status, MapfStatus::LimitReached);
    assert_eq!(report.limit, Some(Exhausted::HighLevelNodes));
    // A zero time limit and a tiny expansion limit are honoured too.
    let config = CbsConfig {
        limits: Limits {
            low_level_expansions: Some(2),
            ..Limits::default()
        },
        ..CbsConfig::default()
    };
    let r = cbs(&MapfDomain::new(inst.clone()), &config);
    assert_eq!(
        r.outcome,
        Outcome::LimitReached {
            which: Limit::LowLevelExpansions
        }
    );
    let config = CbsConfig {
        limits: Limits {
            time: Some(Duration::ZERO),
            ..Limits::default()
        },
        ..CbsConfig::default()
    };
    let r = cbs(&MapfDomain::new(inst), &config);
    assert_eq!(r.outcome, Outcome::LimitReached { which: Limit::Time });
}

#[test]
fn invalid_instances_are_errors() {
    let g = grid(&["..", ".@"]);
    assert!(matches!(
        MapfInstance::new(g.clone(), &[(c(0, 0), c(1, 1))]),
        Err(InstanceError::OnObstacle { agent: 0, .. })
    ));
    assert!(matches!(
        MapfInstance::new(g.clone(), &[(c(0, 0), c(0, 1)), (c(5, 0), c(0, 0))]),
        Err(InstanceError::OutOfGrid { agent: 1, .. })
    ));
    assert!(matches!(
        MapfInstance::new(g, &[(c(0, 0), c(0, 1)), (c(0, 0), c(1, 0))]),
        Err(InstanceError::SharedStart {
            first: 0,
            second: 1,
            ..
        })
    ));
}

/// A directory of test files, removed when dropped (also when the test fails and unwinds).
struct TempDir(std::path::PathBuf);

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Writes `map` and `scen` into a fresh directory; the files live as long as the guard.
fn temp_files(
    name: &str,
    map: &str,
    scen: &str,
) -> (TempDir, std::path::PathBuf, std::path::PathBuf) {
    let dir = std::env::temp_dir().join(format!("macc-cbs-test-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let guard = TempDir(dir.clone());
    let (m, s) = (dir.join("a.map"), dir.join("a.scen"));
    std::fs::write(&m, map).unwrap();
    std::fs::write(&s, scen).unwrap();
    (guard, m, s)
}

#[test]
fn loader_errors_name_file_and_line() {
    let map = "type octile\nheight 2\nwidth 5\nmap\n.....\n@@.@@\n";
    let scen = "version 1\n0\ta.map\t5\t2\t0\t0\t4\t0\t4\n0\ta.map\t5\t2\t1\t0\t3\t0\t2\n";
    let (_dir, m, s) = temp_files("ok", map, scen);
    let r = solve_mapf_files(&m, &s, 2, &SearchConfig::default()).unwrap();
    assert_eq!(r.sum_of_costs, Some(8));
    let json = serde_json::to_value(&r).unwrap();
    assert_eq!(json["status"], "solved");
    assert_eq!(json["sum_of_costs"], 8);
    assert_eq!(json["paths"].as_array().unwrap().len(), 2);

    let err = load_instance(&m, &s, 3).unwrap_err();
    assert!(
        matches!(
            err,
            MapfError::NotEnoughAgents {
                requested: 3,
                available: 2,
                ..
            }
        ),
        "{err}"
    );

    let (_dir2, m2, s2) = temp_files(
        "obstacle",
        map,
        "version 1\n0\ta.map\t5\t2\t0\t0\t4\t0\t4\n0\ta.map\t5\t2\t0\t1\t3\t0\t2\n",
    );
    let err = load_instance(&m2, &s2, 2).unwrap_err().to_string();
    assert!(
        err.contains("a.scen:3:") && err.contains("obstacle"),
        "{err}"
    );

    let (_dir3, m3, s3) = temp_files("size", map, "version 1\n0\ta.map\t6\t2\t0\t0\t4\t0\t4\n");
    let err = load_instance(&m3, &s3, 1).unwrap_err().to_string();
    assert!(err.contains("a.scen:2:") && err.contains("6x2"), "{err}");

    let (_dir4, m4, s4) = temp_files(
        "badmap",
        "type octile\nheight 2\nwidth 5\nmap\n.....\n",
        scen,
    );
    let err = load_instance(&m4, &s4, 1).unwrap_err().to_string();
    assert!(
        err.contains("a.map") && err.contains("1 rows, expected 2"),
        "{err}"
    );

    let err = load_instance(&m.with_extension("missing"), &s, 1).unwrap_err();
    assert!(matches!(err, MapfError::Io { .. }), "{err}");
}

#[test]
fn out_of_range_agent_gets_no_path_not_a_panic() {
    use macc_cbs::{LowLevelOutcome, LowLevelQuery, plan_agent};
    let inst = MapfInstance::new(grid(&["..."]), &[(c(0, 0), c(2, 0))]).unwrap();
    let d = MapfDomain::new(inst);
    let r = plan_agent(&d, 5, &[], &LowLevelQuery::new(Objective::SumOfCosts));
    assert_eq!(r.outcome, LowLevelOutcome::NoPath);
    let r = plan_agent(&d, 0, &[], &LowLevelQuery::new(Objective::SumOfCosts));
    assert!(matches!(r.outcome, LowLevelOutcome::Found(p) if p.cost == 2));
}
