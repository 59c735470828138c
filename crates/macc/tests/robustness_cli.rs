//! Inputs that are easy to mishandle: each is bad input (exit 2 with one line naming the file or
//! option), a negative answer whose reason names the file, or a warning on stderr for what would
//! otherwise pass unnoticed.

use std::path::{Path, PathBuf};
use std::process::Output;

mod common;
use common::{expect, macc, scratch_dir, stdout};

/// A fresh, empty directory for one test.
fn scratch(name: &str) -> PathBuf {
    scratch_dir("robustness-cli", name)
}

fn write(path: &Path, bytes: impl AsRef<[u8]>) -> String {
    std::fs::write(path, bytes).unwrap();
    path.to_string_lossy().into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn json(o: &Output) -> serde_json::Value {
    serde_json::from_str(stdout(o).trim()).expect("one JSON object on stdout")
}

/// The cantilever of `scenarios/`, with a `robots` field when `fleet` is given (under auto, its
/// plan uses more than one robot).
fn cantilever(fleet: Option<&str>) -> String {
    let robots = fleet.map_or_else(String::new, |f| format!("robots: {f},"));
    format!(
        "Scenario(name: \"c\", world: (9, 7, 4), {robots} blocks: [
            (length: 1, rotation: 0, at: (4, 3, 0)),
            (length: 1, rotation: 0, at: (4, 3, 1)),
            (length: 5, rotation: 0, at: (4, 3, 2))])"
    )
}

#[test]
fn generate_needs_a_count_and_blocks_that_fit() {
    let dir = scratch("generate");
    let out = dir.to_string_lossy().into_owned();
    let generate = |count: &str, world: &str, blocks: &str| {
        macc(&[
            "generate", "--count", count, "--world", world, "--blocks", blocks, "--out", &out,
        ])
    };
    let err = expect(&generate("0", "10x10x5", "5"), 2);
    assert!(err.contains("--count must be at least 1"), "{err}");
    // Four billion blocks must not abort on allocating room for them.
    let err = expect(&generate("1", "10x10x5", "4000000000"), 2);
    assert!(
        err.contains("--blocks 4000000000 is more than the 500 cells of the 10x10x5 world"),
        "{err}"
    );
    let err = expect(&generate("1", "2x2x1", "5"), 2);
    assert!(err.contains("more than the 4 cells"), "{err}");
    // A count that fits is still fine.
    expect(&generate("1", "2x2x1", "1"), 0);
}

#[test]
fn mapf_needs_at_least_one_agent() {
    let dir = scratch("mapf");
    let map = write(
        &dir.join("m.map"),
        "type octile\nheight 2\nwidth 5\nmap\n.....\n@@.@@\n",
    );
    let scen = write(
        &dir.join("m.scen"),
        "version 1\n0\tm.map\t5\t2\t0\t0\t4\t0\t4\n0\tm.map\t5\t2\t1\t0\t3\t0\t2\n",
    );
    let err = expect(&macc(&["mapf", &map, &scen, "--agents", "0"]), 2);
    assert!(err.contains("--agents must be at least 1"), "{err}");
    expect(&macc(&["mapf", &map, &scen, "--agents", "1"]), 0);
}

#[test]
fn solve_uses_the_scenario_fleet_unless_robots_is_given() {
    let dir = scratch("fleet-solve");
    let one = write(&dir.join("one.ron"), cantilever(Some("Some(1)")));
    let v = json(&macc(&["solve", &one, "--json"]));
    assert_eq!(
        (v["status"].as_str(), v["robots"].as_str()),
        (Some("solved"), Some("1"))
    );
    assert_eq!(v["robots_used"], 1);
    // An explicit --robots wins over the file.
    let v = json(&macc(&["solve", &one, "--robots", "auto", "--json"]));
    assert_eq!(v["robots"], "auto");
    // Without either: auto.
    let plain = write(&dir.join("plain.ron"), cantilever(None));
    let v = json(&macc(&["solve", &plain, "--json"]));
    assert_eq!(v["robots"], "auto");
    // `adg` plans its sequence with the same fleet (one robot: the one-robot planner).
    expect(&macc(&["adg", &one]), 0);
    // A fleet of no robots is bad input, named after the file.
    let none = write(&dir.join("no_robots.ron"), cantilever(Some("Some(0)")));
    for command in ["solve", "show", "adg"] {
        let err = expect(&macc(&[command, &none]), 2);
        assert!(
            err.contains("no_robots.ron") && err.contains("robots: Some(0)"),
            "{err}"
        );
    }
}

#[test]
fn batch_uses_each_scenario_fleet_unless_robots_is_given() {
    let dir = scratch("fleet-batch");
    let suite = dir.join("suite");
    std::fs::create_dir_all(&suite).unwrap();
    write(&suite.join("a_plain.ron"), cantilever(None));
    write(&suite.join("b_one.ron"), cantilever(Some("Some(1)")));
    write(&suite.join("c_two.ron"), cantilever(Some("Some(2)")));
    write(&suite.join("d_plain.txt"), "0 1 0\n0 0 0\n");
    let out = dir.join("out.jsonl");
    let csv = dir.join("out.csv");
    let fleets = |args: &[&str]| {
        let mut all = vec![
            "batch",
            suite.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        all.extend(args);
        let o = macc(&all);
        expect(&o, 0);
        let mut fleets: Vec<(String, String)> = std::fs::read_to_string(&out)
            .unwrap()
            .lines()
            .map(|l| {
                let v: serde_json::Value = serde_json::from_str(l).unwrap();
                assert_eq!(v["status"], "solved", "{v}");
                (v["scenario"].to_string(), v["robots"].to_string())
            })
            .collect();
        fleets.sort();
        (fleets, stdout(&o))
    };
    let (got, summary) = fleets(&["--csv", csv.to_str().unwrap()]);
    let want = |a: &str, b: &str, c: &str, d: &str| {
        [("a_plain", a), ("b_one", b), ("c_two", c), ("d_plain", d)]
            .map(|(s, r)| (format!("\"{s}\""), format!("\"{r}\"")))
            .to_vec()
    };
    assert_eq!(got, want("auto", "1", "2", "auto"));
    // One summary and one CSV over the whole suite, whatever the fleets.
    assert!(summary.starts_with("structures: 4 (solved 4,"), "{summary}");
    let rows = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(rows.lines().count(), 5, "{rows}");
    assert_eq!(rows.matches("scenario,status").count(), 1, "{rows}");
    let (got, _) = fleets(&["--robots", "3"]);
    assert_eq!(got, want("3", "3", "3", "3"));
}

#[test]
fn npy_with_more_data_than_its_shape_is_bad_input() {
    let dir = scratch("npy");
    // Header shape (1, 6), two rows of data.
    let mut header = "{'descr': '<i8', 'fortran_order': False, 'shape': (1, 6), }".to_string();
    while !(10 + header.len() + 1).is_multiple_of(64) {
        header.push(' ');
    }
    header.push('\n');
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    bytes.extend((header.len() as u16).to_le_bytes());
    bytes.extend(header.as_bytes());
    for v in [1i64, 1, 0, 2, 2, 0, 1, 1, 0, 3, 3, 0] {
        bytes.extend(v.to_le_bytes());
    }
    let npy = write(&dir.join("extra.npy"), bytes);
    for command in ["show", "solve"] {
        let err = expect(&macc(&[command, &npy, "--world", "5x5x3"]), 2);
        assert!(
            err.contains("extra.npy") && err.contains("48 bytes of data after the 1 x 6 array"),
            "{err}"
        );
    }
}

#[test]
fn coordinates_far_outside_the_world_are_reported_as_given() {
    let dir = scratch("far");
    let ron = write(
        &dir.join("far.ron"),
        "Scenario(name: \"f\", world: (5, 5, 3), blocks: [(length: 1, rotation: 0, at: (1099511627776, 2, 0))])",
    );
    let err = expect(&macc(&["show", &ron]), 2);
    assert!(
        err.contains(
            "far.ron: block 0 (centre (1099511627776, 2, 0)): cell (1099511627776, 2, 0) is outside"
        ),
        "{err}"
    );
}

#[test]
fn tree_and_adg_failures_name_the_file() {
    let dir = scratch("names");
    // A tower of a million blocks: its workspace is more than the tree planner accepts.
    let tall = write(&dir.join("tall_tower.txt"), "0 0 0\n0 1000000 0\n0 0 0\n");
    let err = expect(&macc(&["tree", &tall, "--method", "rmst"]), 1);
    assert!(
        err.contains("tall_tower.txt: the workspace would have"),
        "{err}"
    );
    // Towers in the corners: the tree plan's ramps leave the world, which `adg` does not enlarge.
    let corners = write(&dir.join("corners.txt"), "3 0 0 1\n0 0 0 0\n1 0 0 3\n");
    let err = expect(&macc(&["adg", &corners, "--high-level", "tree"]), 1);
    assert!(
        err.starts_with("macc: corners: high level: error: the tree plan uses cells outside"),
        "{err}"
    );
}

#[test]
fn tree_on_an_empty_heightmap_is_bad_input_like_show() {
    let dir = scratch("empty-tree");
    let flat = write(&dir.join("flat.txt"), "0 0 0\n0 0 0\n");
    let err = expect(&macc(&["tree", &flat, "--method", "rmst"]), 2);
    assert_eq!(err, format!("macc: {flat}: the structure has no blocks\n"));
    let shown = expect(&macc(&["show", &flat]), 2);
    assert_eq!(shown, err);
}

#[test]
fn the_tree_high_level_on_a_goal_that_is_no_heightmap_is_bad_input() {
    for command in ["solve", "adg"] {
        let err = expect(
            &macc(&[
                command,
                "scenarios/bridge_7x5x3.ron",
                "--high-level",
                "tree",
            ]),
            2,
        );
        assert!(
            err.contains("bridge_7x5x3.ron: the tree high level needs a heightmap goal"),
            "{err}"
        );
    }
    // In a batch it stays one structure's error, and the batch goes on (RULES.md §7).
    let o = macc(&[
        "batch",
        "scenarios/bridge_7x5x3.ron",
        "--high-level",
        "tree",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stdout(&o).contains("high_level error: 1"), "{}", stdout(&o));
}

#[test]
fn a_zero_memory_limit_is_a_usage_error() {
    for command in ["solve", "batch", "adg"] {
        let err = expect(
            &macc(&[command, "scenarios/tower_5x5x4.ron", "--memory-limit", "0"]),
            2,
        );
        assert!(
            err.contains("--memory-limit") && err.contains("at least 1 MiB"),
            "{err}"
        );
    }
}

#[test]
fn batch_says_on_stderr_which_files_fail_to_load() {
    let dir = scratch("batch-load");
    let suite = dir.join("suite");
    std::fs::create_dir_all(&suite).unwrap();
    write(
        &suite.join("floating.ron"),
        "Scenario(name: \"f\", world: (5, 5, 3), blocks: [(length: 1, rotation: 0, at: (2, 2, 1))])",
    );
    write(&suite.join("garbage.ron"), "garbage");
    write(&suite.join("good.txt"), "0 1 0\n");
    let out = dir.join("out.jsonl");
    let o = macc(&[
        "batch",
        suite.to_str().unwrap(),
        "--jobs",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    // The batch ran through the suite: exit 0, the failures in its summary and lines.
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stdout(&o).starts_with("structures: 3 (solved 1,"),
        "{}",
        stdout(&o)
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap().lines().count(), 3);
    let err = stderr(&o);
    let mut lines: Vec<&str> = err.lines().collect();
    lines.sort();
    assert_eq!(lines.len(), 2, "{err}");
    assert!(
        lines[0].starts_with("macc: ")
            && lines[0].contains("floating.ron: block 0 (centre (2, 2, 1)): not supported"),
        "{err}"
    );
    assert!(
        lines[1].contains("garbage.ron: not a valid RON scenario"),
        "{err}"
    );
}

#[test]
fn batch_resume_warns_about_the_lines_it_drops() {
    let dir = scratch("resume");
    let out = dir.join("out.jsonl");
    let tower = "scenarios/tower_5x5x4.ron";
    let bridge = "scenarios/bridge_7x5x3.ron";
    expect(&macc(&["batch", tower, "--out", out.to_str().unwrap()]), 0);
    let good = std::fs::read(&out).unwrap();
    // A corrupt line, a blank one and one that is not UTF-8 after the good one.
    let mut text = good.clone();
    text.extend(b"{broken\n\n\xff\xfe binary\n");
    std::fs::write(&out, &text).unwrap();
    let o = macc(&[
        "batch",
        tower,
        bridge,
        "--resume",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let err = stderr(&o);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with(&format!(
            "macc: warning: {}: dropping lines 2 (not a report: ",
            out.display()
        )),
        "{err}"
    );
    assert!(
        err.contains(", 4 (not UTF-8 text); their structures are solved again"),
        "{err}"
    );
    // The tower was kept, the bridge solved; the dropped lines are gone.
    let lines = std::fs::read_to_string(&out).unwrap();
    let names: Vec<String> = lines
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap()["scenario"].to_string())
        .collect();
    assert_eq!(names, ["\"tower_5x5x4\"", "\"bridge_7x5x3\""]);
    assert!(
        stdout(&o).starts_with("structures: 2 (solved 2,"),
        "{}",
        stdout(&o)
    );
    // A clean file gives no warning.
    expect(
        &macc(&[
            "batch",
            tower,
            bridge,
            "--resume",
            "--out",
            out.to_str().unwrap(),
        ]),
        0,
    );
}
