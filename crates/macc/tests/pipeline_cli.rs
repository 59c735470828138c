//! The planning subcommands end to end: solve, batch, generate, adg, view, tree, mapf — exit
//! codes 0 / 1 / 2, one-line reasons, outputs that other subcommands accept.

use std::path::PathBuf;
use std::process::Output;

mod common;
use common::{expect, macc, root, scratch_dir, stdout};

/// A fresh, empty directory for one test.
fn scratch(name: &str) -> PathBuf {
    scratch_dir("pipeline-cli", name)
}

fn s(p: &std::path::Path) -> String {
    p.to_string_lossy().into_owned()
}

fn json(o: &Output) -> serde_json::Value {
    serde_json::from_str(stdout(o).trim()).expect("one JSON object on stdout")
}

#[test]
fn solve_json_plan_out_and_view() {
    let dir = scratch("solve");
    let plan = dir.join("tower.json");
    let html = dir.join("tower.html");
    for robots in ["1", "auto", "3"] {
        let o = macc(&[
            "solve",
            "scenarios/tower_5x5x4.ron",
            "--robots",
            robots,
            "--json",
            "--plan-out",
            &s(&plan),
            "--view",
            &s(&html),
        ]);
        expect(&o, 0);
        let v = json(&o);
        assert_eq!(v["scenario"], "tower_5x5x4");
        assert_eq!(v["status"], "solved");
        assert_eq!(v["valid"], true);
        assert_eq!(v["world"], serde_json::json!([5, 5, 4]));
        assert!(v["stage"].is_null() && v["reason"].is_null());
        // The saved plan passes the validator subcommand with the same figures.
        let check = macc(&["validate", "scenarios/tower_5x5x4.ron", &s(&plan), "--json"]);
        expect(&check, 0);
        let c = json(&check);
        assert_eq!(c["makespan"], v["makespan"]);
        assert_eq!(c["sum_of_costs"], v["sum_of_costs"]);
        let page = std::fs::read_to_string(&html).unwrap();
        assert!(page.contains("<html") && page.contains("tower_5x5x4"));
    }
}

#[test]
fn solve_human_summary() {
    let o = macc(&["solve", "scenarios/bridge_7x5x3.ron", "--robots", "1"]);
    expect(&o, 0);
    let out = stdout(&o);
    assert!(out.starts_with("bridge_7x5x3: solved\n"), "{out}");
    assert!(out.contains("valid true"), "{out}");
}

#[test]
fn solve_not_solved_exits_one_with_the_json_still_printed() {
    let o = macc(&[
        "solve",
        "scenarios/cantilever_9x7x4.ron",
        "--time-limit",
        "0",
        "--json",
    ]);
    let err = expect(&o, 1);
    assert!(err.contains("timeout"), "{err}");
    let v = json(&o);
    assert_eq!(v["status"], "timeout");
    assert!(v["sum_of_costs"].is_null() && v["valid"].is_null());
}

#[test]
fn solve_bad_input_exits_two() {
    for args in [
        vec!["solve", "scenarios/missing.ron"],
        vec!["solve", "scenarios/tower_5x5x4.ron", "--robots", "0"],
        vec!["solve", "scenarios/tower_5x5x4.ron", "--robots", "many"],
        vec!["solve", "scenarios/tower_5x5x4.ron", "--time-limit", "-3"],
        vec!["solve", "scenarios/tower_5x5x4.ron", "--weight", "0.5"],
        vec![
            "solve",
            "scenarios/tower_5x5x4.ron",
            "--high-level",
            "magic",
        ],
        vec!["solve", "scenarios/tower_5x5x4.ron", "--world", "3x3"],
        vec!["solve", "scenarios/plans/tower_5x5x4.json"],
        vec![
            "solve",
            "scenarios/tower_5x5x4.ron",
            "--trace",
            "/nonexistent/dir/t.json",
        ],
    ] {
        expect(&macc(&args), 2);
    }
}

#[test]
fn solve_trace_is_a_chrome_trace_with_the_stages() {
    let dir = scratch("trace");
    let trace = dir.join("trace.json");
    let o = macc(&[
        "solve",
        "scenarios/bridge_7x5x3.ron",
        "--robots",
        "auto",
        "--trace",
        &s(&trace),
    ]);
    expect(&o, 0);
    let text = std::fs::read_to_string(&trace).unwrap();
    let events: serde_json::Value = serde_json::from_str(&text).expect("the trace is JSON");
    let names: Vec<&str> = events
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|e| e["name"].as_str())
        .collect();
    for stage in [
        "solve",
        "high_level",
        "interface",
        "low_level",
        "validation",
    ] {
        assert!(names.contains(&stage), "span {stage} in {names:?}");
    }
}

#[test]
fn batch_writes_lines_csv_and_a_summary() {
    let dir = scratch("batch");
    let out = dir.join("out.jsonl");
    let csv = dir.join("out.csv");
    let o = macc(&[
        "batch",
        "scenarios",
        "--robots",
        "1",
        "--jobs",
        "2",
        "--out",
        &s(&out),
        "--csv",
        &s(&csv),
    ]);
    expect(&o, 0);
    let summary = stdout(&o);
    assert!(summary.starts_with("structures: 3 (solved 3,"), "{summary}");
    assert!(summary.contains("| high level (s) |"), "{summary}");
    let lines = std::fs::read_to_string(&out).unwrap();
    assert_eq!(lines.lines().count(), 3);
    for l in lines.lines() {
        let v: serde_json::Value = serde_json::from_str(l).unwrap();
        assert_eq!(v["status"], "solved");
    }
    assert_eq!(std::fs::read_to_string(&csv).unwrap().lines().count(), 4);
    // A second run with --resume has nothing left to do.
    let again = macc(&[
        "batch",
        "scenarios",
        "--robots",
        "1",
        "--out",
        &s(&out),
        "--resume",
    ]);
    expect(&again, 0);
    assert_eq!(std::fs::read_to_string(&out).unwrap().lines().count(), 3);
}

#[test]
fn batch_bad_input_exits_two() {
    for args in [
        vec!["batch", "no/such/folder"],
        vec!["batch", "scenarios", "--jobs", "0"],
        vec!["batch", "scenarios", "--shard", "2/2"],
        vec!["batch", "scenarios", "--resume"],
        vec!["batch"],
    ] {
        expect(&macc(&args), 2);
    }
}

#[test]
fn generate_then_solve() {
    let dir = scratch("generate");
    let o = macc(&[
        "generate",
        "--count",
        "2",
        "--seed",
        "3",
        "--world",
        "6x6x3",
        "--blocks",
        "4",
        "--out",
        &s(&dir),
    ]);
    expect(&o, 0);
    let paths: Vec<String> = stdout(&o).lines().map(str::to_string).collect();
    assert_eq!(paths.len(), 2);
    assert!(paths[0].ends_with("random_6x6x3_4block_s3_n0.ron"));
    for p in &paths {
        expect(&macc(&["show", p]), 0);
    }
    let bad = macc(&[
        "generate",
        "--count",
        "1",
        "--world",
        "2x2x1",
        "--blocks",
        "9",
        "--out",
        &s(&dir),
    ]);
    expect(&bad, 2);
    expect(
        &macc(&[
            "generate",
            "--count",
            "1",
            "--world",
            "0x2x1",
            "--blocks",
            "1",
            "--out",
            &s(&dir),
        ]),
        2,
    );
}

#[test]
fn adg_summary_json_and_dot() {
    let o = macc(&["adg", "scenarios/cantilever_9x7x4.ron", "--json"]);
    expect(&o, 0);
    let v = json(&o);
    assert!(v["rounds"].as_u64().unwrap() >= 1);
    assert!(v["critical_path"].as_u64().unwrap() >= 1);
    let dot = macc(&["adg", "scenarios/cantilever_9x7x4.ron", "--dot"]);
    expect(&dot, 0);
    assert!(stdout(&dot).trim_start().starts_with("digraph"));
}

#[test]
fn view_of_a_plan_file_and_of_an_invalid_plan() {
    let dir = scratch("view");
    let html = dir.join("bridge.html");
    let o = macc(&[
        "view",
        "scenarios/bridge_7x5x3.ron",
        "scenarios/plans/bridge_7x5x3.json",
        "-o",
        &s(&html),
    ]);
    expect(&o, 0);
    assert!(
        std::fs::read_to_string(&html)
            .unwrap()
            .contains("bridge_7x5x3")
    );
    // The tower's plan does not build the bridge.
    let wrong = macc(&[
        "view",
        "scenarios/bridge_7x5x3.ron",
        "scenarios/plans/tower_5x5x4.json",
        "-o",
        &s(&html),
    ]);
    let err = expect(&wrong, 1);
    assert!(err.contains("invalid"), "{err}");
}

#[test]
fn tree_subcommand_and_tree_high_level() {
    let dir = scratch("tree");
    let map = dir.join("towers.txt");
    std::fs::write(
        &map,
        "0 0 0 0 0 0\n0 0 0 0 0 0\n0 0 2 1 0 0\n0 0 0 0 0 0\n0 0 0 0 0 0\n",
    )
    .unwrap();
    let o = macc(&["tree", &s(&map), "--method", "rmst", "--json"]);
    expect(&o, 0);
    let v = json(&o);
    assert_eq!(v["method"], "rmst");
    assert_eq!(v["valid"], true);
    assert_eq!(
        v["operations"].as_u64(),
        Some(v["additions"].as_u64().unwrap() + v["removals"].as_u64().unwrap())
    );
    let solved = macc(&[
        "solve",
        &s(&map),
        "--high-level",
        "tree",
        "--robots",
        "1",
        "--json",
    ]);
    expect(&solved, 0);
    let sv = json(&solved);
    assert_eq!(sv["high_level"], "tree");
    assert_eq!(sv["abstract_actions"], v["operations"]);
    expect(&macc(&["tree", &s(&map), "--method", "nope"]), 2);
    expect(&macc(&["tree", "no/such.txt", "--method", "mst"]), 2);
}

/// The hand-checked corridor of `scenarios/mapf` (its README proves the optima 6 and 15).
#[test]
fn mapf_finds_the_proven_optima_of_the_pocket_corridor() {
    let map = root().join("scenarios/mapf/pocket-7x3.map");
    let scen = root().join("scenarios/mapf/pocket-7x3.scen");
    for (agents, optimum) in [("1", 6), ("2", 15)] {
        let o = macc(&["mapf", &s(&map), &s(&scen), "--agents", agents, "--json"]);
        expect(&o, 0);
        let v = json(&o);
        assert_eq!(v["status"], "solved");
        assert_eq!(v["sum_of_costs"], optimum, "{agents} agents");
    }
    let human = macc(&["mapf", &s(&map), &s(&scen), "--agents", "2"]);
    expect(&human, 0);
    assert!(stdout(&human).contains("sum of costs"));
    // More agents than the scenario has, and files that are not MovingAI files: bad input.
    expect(&macc(&["mapf", &s(&map), &s(&scen), "--agents", "3"]), 2);
    expect(&macc(&["mapf", &s(&scen), &s(&map), "--agents", "1"]), 2);
}

#[cfg(feature = "published-data")]
#[test]
fn mapf_on_the_published_grid() {
    let shared = std::env::var_os("MACC_SHARED")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| root().join("../shared"))
        .join("mapf");
    assert!(
        shared.is_dir(),
        "the published data are absent: expected {} (or MACC_SHARED; see docs/data.md)",
        shared.display()
    );
    let map = shared.join("random-32-32-20.map");
    let scen = shared.join("random-32-32-20-random-1.scen");
    let o = macc(&["mapf", &s(&map), &s(&scen), "--agents", "5", "--json"]);
    expect(&o, 0);
    let v = json(&o);
    assert_eq!(v["status"], "solved");
    assert_eq!(v["sum_of_costs"], 132, "the published optimum of 5 agents");
    expect(
        &macc(&["mapf", &s(&map), &s(&scen), "--agents", "100000"]),
        2,
    );
}

#[test]
fn macc2020_rules_solve_validate_and_refuse() {
    let dir = scratch("macc2020");
    let map = dir.join("steps.txt");
    std::fs::write(
        &map,
        "0 0 0 0 0 0 0\n0 0 0 0 0 0 0\n0 0 1 2 0 0 0\n0 0 0 2 0 0 0\n0 0 0 0 0 0 0\n0 0 0 0 0 0 0\n",
    )
    .unwrap();
    let plan = dir.join("steps.json");
    for robots in ["auto", "2"] {
        let o = macc(&[
            "solve",
            &s(&map),
            "--rules",
            "macc2020",
            "--robots",
            robots,
            "--json",
            "--plan-out",
            &s(&plan),
        ]);
        expect(&o, 0);
        let v = json(&o);
        assert_eq!(v["status"], "solved");
        assert_eq!(v["rules"], "macc2020");
        assert_eq!(v["high_level"], "cube");
        assert_eq!(v["valid"], true);
        assert!(v["sum_of_costs"].as_u64().unwrap() >= v["soc_lower_bound"].as_u64().unwrap());
    }
    // The plan is valid under its profile and not under RULES.md's (it moves sideways).
    expect(
        &macc(&["validate", &s(&map), &s(&plan), "--rules", "macc2020"]),
        0,
    );
    expect(&macc(&["validate", &s(&map), &s(&plan)]), 1);
    let html = dir.join("steps.html");
    let o = macc(&[
        "view",
        &s(&map),
        &s(&plan),
        "--rules",
        "macc2020",
        "-o",
        &s(&html),
    ]);
    expect(&o, 0);
    assert!(std::fs::read_to_string(&html).unwrap().contains("<html"));
    // Structures the profile forbids are bad input.
    let err = expect(
        &macc(&["solve", "scenarios/bridge_7x5x3.ron", "--rules", "macc2020"]),
        2,
    );
    assert!(err.contains("only cubes"), "{err}");
    let ring = dir.join("ring.txt");
    std::fs::write(&ring, "1 0 0\n0 0 0\n0 0 0\n").unwrap();
    let err = expect(&macc(&["solve", &s(&ring), "--rules", "macc2020"]), 2);
    assert!(err.contains("outer ring"), "{err}");
    expect(&macc(&["solve", &s(&map), "--rules", "termes"]), 2);
}

#[test]
fn tree_high_level_enlarges_the_world_and_says_so() {
    let dir = scratch("tree-enlarged");
    // Towers of height 3 in two corners of a 3x4 world: the ramps leave it.
    let map = dir.join("corners.txt");
    std::fs::write(&map, "3 0 0 1\n0 0 0 0\n1 0 0 3\n").unwrap();
    let plan = dir.join("corners.json");
    let moved = dir.join("corners.ron");
    let o = macc(&[
        "solve",
        &s(&map),
        "--high-level",
        "tree",
        "--json",
        "--plan-out",
        &s(&plan),
        "--scenario-out",
        &s(&moved),
    ]);
    expect(&o, 0);
    let v = json(&o);
    assert_eq!(v["status"], "solved");
    assert_eq!(v["world_enlarged_from"], serde_json::json!([3, 4, 4]));
    assert!(v["goal_shift"].is_array());
    assert!(v["note"].as_str().unwrap().contains("enlarged"));
    // The plan is for the written (enlarged) scenario, not for the input.
    expect(&macc(&["validate", &s(&moved), &s(&plan)]), 0);
    expect(&macc(&["validate", &s(&map), &s(&plan)]), 1);
    let human = macc(&["solve", &s(&map), "--high-level", "tree"]);
    assert!(stdout(expect_ok(&human)).contains("note: "));
}

fn expect_ok(o: &Output) -> &Output {
    expect(o, 0);
    o
}

#[test]
fn also_heuristic_reports_its_candidates_and_needs_the_astar() {
    let o = macc(&[
        "solve",
        "scenarios/tower_5x5x4.ron",
        "--also-heuristic",
        "paper",
        "--json",
    ]);
    expect(&o, 0);
    let v = json(&o);
    assert_eq!(v["status"], "solved");
    let candidates = v["candidates"].as_array().expect("candidates");
    assert_eq!(candidates.len(), 2);
    assert_eq!(candidates[0]["heuristic"], "staircase");
    assert_eq!(candidates[1]["heuristic"], "paper");
    let chosen: Vec<_> = candidates.iter().filter(|c| c["chosen"] == true).collect();
    assert_eq!(chosen.len(), 1);
    assert_eq!(chosen[0]["heuristic"], v["heuristic"]);
    assert_eq!(chosen[0]["makespan"], v["makespan"]);
    assert_eq!(chosen[0]["sum_of_costs"], v["sum_of_costs"]);
    // Without the option the report has neither field.
    let plain = json(&macc(&["solve", "scenarios/tower_5x5x4.ron", "--json"]));
    assert!(plain.get("candidates").is_none() && plain.get("heuristic").is_none());
    // The human summary lists them.
    let o = macc(&[
        "solve",
        "scenarios/tower_5x5x4.ron",
        "--also-heuristic",
        "zero",
    ]);
    let out = stdout(&o);
    assert!(
        out.contains("heuristics (times above are their sums): staircase"),
        "{out}"
    );
    assert!(out.contains("zero"), "{out}");
    // Only the A* under RULES.md's rules has heuristics.
    for extra in [["--high-level", "tree"], ["--rules", "macc2020"]] {
        let mut args = vec![
            "solve",
            "scenarios/tower_5x5x4.ron",
            "--also-heuristic",
            "paper",
        ];
        args.extend(extra);
        let err = expect(&macc(&args), 2);
        assert!(err.contains("--also-heuristic"), "{err}");
    }
    // `adg` prints one sequence's graph.
    let err = expect(
        &macc(&[
            "adg",
            "scenarios/tower_5x5x4.ron",
            "--also-heuristic",
            "paper",
        ]),
        2,
    );
    assert!(err.contains("--also-heuristic"), "{err}");
}

#[test]
fn refine_reports_what_it_did_and_needs_the_cuboid_low_level() {
    // Without the interface's climb, which finds this structure's better sequence itself.
    let improvable = "scenarios/suites/random-8x8x4-10/random_8x8x4_10block_s2_n3.ron";
    let o = macc(&[
        "solve", improvable, "--climb", "0", "--refine", "30", "--json",
    ]);
    expect(&o, 0);
    let v = json(&o);
    assert_eq!(v["status"], "solved");
    assert_eq!(v["valid"], true);
    let f = &v["refinement"];
    assert!(f["evaluated"].as_u64().unwrap() <= 30, "{f}");
    assert!(
        f["not_executable"].is_u64() && f["same_order"].is_u64() && f["screened_out"].is_u64(),
        "{f}"
    );
    assert!(f["climbs"].as_u64().unwrap() >= 1, "{f}");
    let kept = f["kept"].as_array().expect("kept moves");
    assert!(!kept.is_empty(), "a move helps this structure: {f}");
    let key = |m: &serde_json::Value, s: &serde_json::Value| (m.as_u64(), s.as_u64());
    assert!(
        key(&v["makespan"], &v["sum_of_costs"])
            < key(&f["makespan_before"], &f["sum_of_costs_before"]),
        "{v}"
    );
    // The first plan is the plain run's.
    let plain = json(&macc(&["solve", improvable, "--climb", "0", "--json"]));
    assert!(plain.get("refinement").is_none());
    assert_eq!(
        key(&plain["makespan"], &plain["sum_of_costs"]),
        key(&f["makespan_before"], &f["sum_of_costs_before"])
    );
    // The human summary says it too, and --thorough goes with it.
    let out = stdout(&macc(&[
        "solve",
        improvable,
        "--climb",
        "0",
        "--refine",
        "30",
        "--thorough",
    ]));
    assert!(out.contains("refinement: "), "{out}");
    assert!(out.contains(" kept (shift"), "{out}");
    // Not for the cube planner, nor for `adg`.
    for flag in [&["--refine", "3"][..], &["--thorough"][..]] {
        let mut args = vec!["solve", "scenarios/tower_5x5x4.ron", "--rules", "macc2020"];
        args.extend(flag);
        let err = expect(&macc(&args), 2);
        assert!(err.contains("--refine and --thorough"), "{err}");
        let mut args = vec!["adg", "scenarios/tower_5x5x4.ron"];
        args.extend(flag);
        let err = expect(&macc(&args), 2);
        assert!(err.contains("--refine and --thorough"), "{err}");
    }
    let err = expect(&macc(&["solve", improvable, "--refine", "x"]), 2);
    assert!(err.contains("--refine"), "{err}");
}
