//! The `macc` binary end to end: exit codes 0 / 1 / 2, one-line reasons on stderr, and output.

use std::path::PathBuf;

mod common;
use common::{expect, macc, root, stdout};

fn scratch(name: &str, text: &[u8]) -> String {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("macc-cli");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.to_string_lossy().into_owned()
}

#[test]
fn valid_plans_exit_zero_with_their_figures() {
    for (name, figures) in [
        ("tower_5x5x4", "makespan 30, sum of costs 41, robots used 3"),
        (
            "bridge_7x5x3",
            "makespan 11, sum of costs 21, robots used 3",
        ),
        (
            "cantilever_9x7x4",
            "makespan 37, sum of costs 55, robots used 2",
        ),
    ] {
        let o = macc(&[
            "validate",
            &format!("scenarios/{name}.ron"),
            &format!("scenarios/plans/{name}.json"),
        ]);
        expect(&o, 0);
        assert_eq!(stdout(&o), format!("valid: {figures}\n"));
    }
    let o = macc(&[
        "validate",
        "scenarios/tower_5x5x4.ron",
        "scenarios/plans/tower_5x5x4_one_robot.json",
        "--json",
    ]);
    expect(&o, 0);
    assert_eq!(
        stdout(&o),
        "{\"valid\":true,\"makespan\":41,\"sum_of_costs\":41,\"robots_used\":1}\n"
    );
    let o = macc(&[
        "validate",
        "scenarios/bridge_7x5x3.ron",
        "scenarios/plans/bridge_7x5x3.json",
        "--world",
        "7x5x3",
    ]);
    expect(&o, 0);
}

#[test]
fn an_invalid_plan_exits_one_with_the_first_violation() {
    // The bridge plan does not build the tower.
    let o = macc(&[
        "validate",
        "scenarios/tower_5x5x4.ron",
        "scenarios/plans/bridge_7x5x3.json",
    ]);
    let err = expect(&o, 1);
    assert!(
        err.contains("the final world is not the goal structure"),
        "{err}"
    );
    // A plan with a robot waiting inside the world.
    let plan = r#"{"format": "macc-plan/1", "robots": [{"actions": [
        {"enter": {"at": [0, 0, 0], "rotation": 0, "carry": null}}, "wait", "exit"]}]}"#;
    let p = scratch("waits_inside.json", plan.as_bytes());
    let o = macc(&["validate", "scenarios/bridge_7x5x3.ron", &p]);
    let err = expect(&o, 1);
    assert_eq!(
        err,
        "macc: invalid: step 1, robot 0, action `wait`: wait is only allowed at the depot\n"
    );
    let o = macc(&["validate", "scenarios/bridge_7x5x3.ron", &p, "--json"]);
    expect(&o, 1);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["valid"], false);
    assert_eq!(v["violation"]["rule"], "wait_inside_world");
    assert_eq!(v["violation"]["step"], 1);
}

#[test]
fn bad_input_exits_two() {
    let tower = "scenarios/tower_5x5x4.ron";
    let plan = "scenarios/plans/tower_5x5x4.json";
    let bad_ron = scratch(
        "bad.ron",
        b"Scenario(name: \"x\", world: (5, 5, 3), blocks: [\n(length: 1,",
    );
    let err = expect(&macc(&["show", &bad_ron]), 2);
    assert!(
        err.contains("bad.ron") && err.contains("not a valid RON scenario"),
        "{err}"
    );
    let bad_json = scratch(
        "bad.json",
        b"{ \"format\": \"macc-plan/1\", \n \"robots\": [ ",
    );
    let err = expect(&macc(&["validate", tower, &bad_json]), 2);
    assert!(err.contains("bad.json"), "{err}");
    let err = expect(&macc(&["validate", "scenarios/missing.ron", plan]), 2);
    assert!(err.contains("missing.ron"), "{err}");
    let err = expect(&macc(&["validate", tower, "scenarios/missing.json"]), 2);
    assert!(err.contains("missing.json"), "{err}");
    let csv = scratch("s.csv", b"1,1,0,0,0,0");
    let err = expect(&macc(&["show", &csv]), 2);
    assert!(err.contains("extension"), "{err}");
    let err = expect(&macc(&["validate", tower, "scenarios/tower_5x5x4.ron"]), 2);
    assert!(err.contains("not a valid RON plan"), "{err}");
    let err = expect(&macc(&["show", tower, "--world", "5x5"]), 2);
    assert!(err.contains("XxYxZ"), "{err}");
    let err = expect(&macc(&["show", tower, "--world", "0x5x5"]), 2);
    assert!(err.contains("at least 1"), "{err}");
    let err = expect(&macc(&["show", tower, "--world", "6x5x4"]), 2);
    assert!(err.contains("6x5x4"), "{err}");
    let npy = scratch("garbage.npy", b"\x93NUMPY\x01\x00\xff\xff{'descr'");
    expect(&macc(&["show", &npy, "--world", "5x5x5"]), 2);
    let far = scratch("far.json", br#"{"format": "macc-plan/1", "robots": [{"actions": [{"move": {"to": [-2147483648, 0, 0]}}]}]}"#);
    expect(&macc(&["validate", tower, &far]), 2);
    let binary = scratch("binary.ron", &[0xff, 0xfe, 0x00, 0x9f]);
    expect(&macc(&["show", &binary]), 2);
    let dir = root().join("scenarios").to_string_lossy().into_owned();
    expect(&macc(&["validate", tower, &dir]), 2);
}

#[test]
fn usage_errors_exit_two_and_help_exits_zero() {
    let err = expect(&macc(&[]), 2);
    assert!(err.contains("subcommand"), "{err}");
    let err = expect(&macc(&["frobnicate"]), 2);
    assert!(err.contains("frobnicate"), "{err}");
    let err = expect(&macc(&["validate", "scenarios/tower_5x5x4.ron"]), 2);
    assert!(err.contains("<PLAN>"), "{err}");
    let err = expect(&macc(&["show", "scenarios/tower_5x5x4.ron", "--colour"]), 2);
    assert!(err.contains("--colour"), "{err}");
    let o = macc(&["--help"]);
    expect(&o, 0);
    assert!(stdout(&o).contains("validate") && stdout(&o).contains("show"));
    let o = macc(&["validate", "--help"]);
    expect(&o, 0);
    assert!(stdout(&o).contains("--world"));
}

#[test]
fn show_prints_the_layers() {
    let o = macc(&["show", "scenarios/bridge_7x5x3.ron"]);
    expect(&o, 0);
    let expected = "\
bridge_7x5x3: world 7x5x3, 3 blocks (x to the right, y downwards)
z = 0
.......
.......
..o.o..
.......
.......
z = 1
.......
.......
..<=>..
.......
.......
z = 2
.......
.......
.......
.......
.......
";
    assert_eq!(stdout(&o), expected);
    // A heightmap and a published-style npy load too.
    let hm = scratch("hm.txt", b"0 1 0\n0 2 0\n");
    let o = macc(&["show", &hm]);
    expect(&o, 0);
    assert!(
        stdout(&o).starts_with("hm: world 2x3x3, 3 blocks"),
        "{}",
        stdout(&o)
    );
    assert!(stdout(&o).contains("z = 1\n..\n.o\n..\n"), "{}", stdout(&o));
}
