//! Scenario and plan loading (RULES.md §5–6): good files load, and every malformed file gives an
//! error naming the file and, for a bad block, its index and coordinates.

mod common;

use common::*;
use macc_world::{Dims, Plan, Scenario};
use std::path::PathBuf;

/// Writes `bytes` to a fresh file under the test's scratch directory.
fn file(name: &str, bytes: &[u8]) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("macc-world-loaders");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

fn load_err(name: &str, bytes: &[u8], world: Option<Dims>) -> String {
    let path = file(name, bytes);
    let err = Scenario::load(&path, world).expect_err("the file must be rejected");
    let text = err.to_string();
    assert!(text.contains(name), "the error must name the file: {text}");
    text
}

fn ron_with(blocks: &str) -> String {
    format!("Scenario(name: \"t\", world: (5, 5, 3), blocks: [{blocks}])")
}

/// A version 1.0 `.npy` file: magic, version, u16 LE header length, the header dict padded
/// with spaces to a multiple of 64 bytes ending in a newline, then the raw data.
fn npy(descr: &str, shape: &str, data: &[u8]) -> Vec<u8> {
    let mut header = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend((header.len() as u16).to_le_bytes());
    out.extend(header.as_bytes());
    out.extend(data);
    out
}

fn i64s(rows: &[[i64; 6]]) -> Vec<u8> {
    rows.iter()
        .flatten()
        .flat_map(|v| v.to_le_bytes())
        .collect()
}

// ---- RON ----

#[test]
fn a_good_ron_scenario_loads() {
    let text =
        "Scenario(name: \"arch\", world: (5, 5, 3), description: Some(\"d\"), robots: Some(2),
        blocks: [(length: 1, rotation: 0, at: (1, 2, 0)), (length: 1, rotation: 1, at: (3, 2, 0)),
                 (length: 3, rotation: 0, at: (2, 2, 1))])";
    let s = Scenario::load(&file("arch.ron", text.as_bytes()), None).unwrap();
    assert_eq!(
        (s.name.as_str(), s.dims, s.robots),
        ("arch", dims(5, 5, 3), Some(2))
    );
    assert_eq!(
        s.goal,
        vec![cube(1, 2, 0), block(1, 1, 3, 2, 0), block(3, 0, 2, 2, 1)]
    );
    // A matching --world is accepted, a different one is not.
    assert!(Scenario::load(&file("arch.ron", text.as_bytes()), Some(dims(5, 5, 3))).is_ok());
    let e = load_err("arch2.ron", text.as_bytes(), Some(dims(6, 5, 3)));
    assert!(e.contains("6x5x3"), "{e}");
}

#[test]
fn malformed_ron_is_rejected() {
    let e = load_err(
        "unknown.ron",
        ron_with("")
            .replace("blocks", "colour: 1, blocks")
            .as_bytes(),
        None,
    );
    assert!(e.contains("colour"), "{e}");
    let e = load_err(
        "unknown_block_field.ron",
        ron_with("(length: 1, rotation: 0, at: (1, 1, 0), weight: 3)").as_bytes(),
        None,
    );
    assert!(e.contains("weight"), "{e}");
    let e = load_err(
        "syntax.ron",
        b"Scenario(name: \"t\", world: (5, 5, 3), blocks: [",
        None,
    );
    assert!(e.contains("not a valid RON scenario"), "{e}");
    let e = load_err("empty.ron", ron_with("").as_bytes(), None);
    assert!(e.contains("no blocks"), "{e}");
    let e = load_err(
        "zero_world.ron",
        ron_with("").replace("(5, 5, 3)", "(5, 0, 3)").as_bytes(),
        None,
    );
    assert!(e.contains("at least 1"), "{e}");
}

#[test]
fn bad_blocks_are_named_by_index_and_centre() {
    let ok = "(length: 1, rotation: 0, at: (1, 1, 0))";
    let cases = [
        (
            "outside.ron",
            "(length: 3, rotation: 0, at: (4, 1, 0))",
            "block 1 (centre (4, 1, 0))",
            "cell (5, 1, 0) is outside the 5x5x3 world",
        ),
        (
            "negative.ron",
            "(length: 1, rotation: 0, at: (-1, 1, 0))",
            "block 1 (centre (-1, 1, 0))",
            "outside",
        ),
        (
            "overlap.ron",
            "(length: 3, rotation: 1, at: (1, 2, 0))",
            "block 1 (centre (1, 2, 0))",
            "cell (1, 1, 0) overlaps block 0",
        ),
        (
            "floating.ron",
            "(length: 1, rotation: 0, at: (3, 3, 1))",
            "block 1 (centre (3, 3, 1))",
            "not supported",
        ),
        (
            "one_sided.ron",
            "(length: 3, rotation: 0, at: (2, 1, 1))",
            "block 1 (centre (2, 1, 1))",
            "not supported",
        ),
        (
            "even.ron",
            "(length: 2, rotation: 0, at: (3, 3, 0))",
            "block 1 (centre (3, 3, 0))",
            "length 2",
        ),
        (
            "long.ron",
            "(length: 17, rotation: 0, at: (3, 3, 0))",
            "block 1",
            "length 17",
        ),
        (
            "rotation.ron",
            "(length: 1, rotation: 2, at: (3, 3, 0))",
            "block 1 (centre (3, 3, 0))",
            "rotation 2",
        ),
    ];
    for (name, bad, at, rule) in cases {
        let e = load_err(name, ron_with(&format!("{ok}, {bad}")).as_bytes(), None);
        assert!(e.contains(at) && e.contains(rule), "{name}: {e}");
    }
}

#[test]
fn a_default_fleet_of_no_robots_is_rejected() {
    let fleet = |robots: &str| {
        ron_with("(length: 1, rotation: 0, at: (1, 1, 0))")
            .replace("blocks", &format!("robots: {robots}, blocks"))
    };
    let e = load_err("no_robots.ron", fleet("Some(0)").as_bytes(), None);
    assert!(e.contains("robots: Some(0)"), "{e}");
    let s = Scenario::load(&file("one_robot.ron", fleet("Some(1)").as_bytes()), None).unwrap();
    assert_eq!(s.robots, Some(1));
    let s = Scenario::load(&file("no_fleet.ron", fleet("None").as_bytes()), None).unwrap();
    assert_eq!(s.robots, None);
}

#[test]
fn coordinates_far_outside_the_world_are_reported_as_given() {
    // 2^40 and -2^40 do not fit an i32: the message has the file's values, not clamped ones.
    let e = load_err(
        "far_x.ron",
        ron_with("(length: 1, rotation: 0, at: (1099511627776, 2, 0))").as_bytes(),
        None,
    );
    assert!(
        e.contains("block 0 (centre (1099511627776, 2, 0)): cell (1099511627776, 2, 0) is outside the 5x5x3 world"),
        "{e}"
    );
    let w = Some(dims(5, 5, 3));
    let rows = [[1, 1, 0, 2, 2, 0], [1, 3, 1, 2, -1099511627776, 0]];
    let e = load_err("far_y.npy", &npy("<i8", "(2, 6)", &i64s(&rows)), w);
    assert!(
        e.contains(
            "block 1 (centre (2, -1099511627776, 0)): cell (2, -1099511627776, 0) is outside"
        ),
        "{e}"
    );
    let rows = [[1, 5, 0, 2, 2, i64::MIN]];
    let e = load_err("far_z.npy", &npy("<i8", "(1, 6)", &i64s(&rows)), w);
    assert!(
        e.contains(&format!("cell (2, 2, {}) is outside", i64::MIN)),
        "{e}"
    );
    // Other rules broken far away report the real centre too.
    let rows = [[1, 2, 0, 4294967296, 0, 0]];
    let e = load_err("far_len.npy", &npy("<i8", "(1, 6)", &i64s(&rows)), w);
    assert!(
        e.contains("block 0 (centre (4294967296, 0, 0)): length 2"),
        "{e}"
    );
}

// ---- npy ----

#[test]
fn npy_data_must_match_the_header_shape() {
    let w = Some(dims(5, 5, 3));
    let rows = [[1, 1, 0, 2, 2, 0], [1, 1, 0, 3, 3, 0]];
    // The header says one row; the file holds two.
    let e = load_err("extra.npy", &npy("<i8", "(1, 6)", &i64s(&rows)), w);
    assert!(
        e.contains("not a valid .npy") && e.contains("48 bytes of data after the 1 x 6 array"),
        "{e}"
    );
    let mut data = i64s(&rows[..1]);
    data.push(0);
    let e = load_err("one_byte_more.npy", &npy("<i8", "(1, 6)", &data), w);
    assert!(e.contains("1 byte of data after the 1 x 6 array"), "{e}");
    // Too little data is still an error, by a whole row or by one byte.
    let e = load_err("short_row.npy", &npy("<i8", "(2, 6)", &i64s(&rows[..1])), w);
    assert!(
        e.contains("not a valid .npy") && e.contains("needs more data than the 48 bytes"),
        "{e}"
    );
    let data = i64s(&rows);
    let e = load_err("short_byte.npy", &npy("<i8", "(2, 6)", &data[..95]), w);
    assert!(e.contains("needs more data than the 95 bytes"), "{e}");
    // The exact size loads.
    let s = Scenario::load(&file("exact.npy", &npy("<i8", "(2, 6)", &data)), w).unwrap();
    assert_eq!(s.goal.len(), 2);
}

#[test]
fn a_good_npy_structure_loads_in_c_and_fortran_order() {
    let rows = [[1, 1, 0, 2, 2, 0], [1, 3, 1, 2, 2, 1]];
    let s = Scenario::load(
        &file("good.npy", &npy("<i8", "(2, 6)", &i64s(&rows))),
        Some(dims(5, 5, 3)),
    )
    .unwrap();
    assert_eq!(s.name, "good");
    assert_eq!(s.goal, vec![cube(2, 2, 0), block(3, 1, 2, 2, 1)]);
    // The same array stored column by column.
    let cols: Vec<u8> = (0..6)
        .flat_map(|j| rows.iter().map(move |r| r[j]))
        .flat_map(|v: i64| v.to_le_bytes())
        .collect();
    let mut f = npy("<i8", "(2, 6)", &cols);
    let at = f.windows(5).position(|w| w == b"False").unwrap();
    f.splice(at..at + 5, *b"True ");
    let s2 = Scenario::load(&file("fortran.npy", &f), Some(dims(5, 5, 3))).unwrap();
    assert_eq!(s2.goal, s.goal);
}

#[test]
fn malformed_npy_is_rejected() {
    let w = Some(dims(5, 5, 3));
    let e = load_err("shape.npy", &npy("<i8", "(2, 5)", &[0; 80]), w);
    assert!(e.contains("shape [2, 5]"), "{e}");
    let e = load_err("flat.npy", &npy("<i8", "(6,)", &[0; 48]), w);
    assert!(e.contains("shape [6]"), "{e}");
    let e = load_err("dtype.npy", &npy("<i4", "(1, 6)", &[0; 24]), w);
    assert!(e.contains("dtype") && e.contains("i4"), "{e}");
    let e = load_err(
        "short.npy",
        &npy("<i8", "(3, 6)", &i64s(&[[1, 1, 0, 0, 0, 0]])),
        w,
    );
    assert!(e.contains("not a valid .npy"), "{e}");
    let e = load_err(
        "huge.npy",
        &npy("<i8", "(4000000000000000000, 6)", &[0; 48]),
        w,
    );
    assert!(e.contains("too large"), "{e}");
    let e = load_err("magic.npy", b"PK\x03\x04 not numpy at all", w);
    assert!(e.contains("not a valid .npy"), "{e}");
    let e = load_err(
        "noworld.npy",
        &npy("<i8", "(1, 6)", &i64s(&[[1, 1, 0, 0, 0, 0]])),
        None,
    );
    assert!(e.contains("--world"), "{e}");
}

#[test]
fn npy_rows_are_checked() {
    let w = Some(dims(5, 5, 3));
    let rows = [[1, 1, 0, 2, 2, 0], [-1, 1, 0, 3, 3, 0]];
    let e = load_err("remove_row.npy", &npy("<i8", "(2, 6)", &i64s(&rows)), w);
    assert!(
        e.contains("row 1") && e.contains("first column is -1"),
        "{e}"
    );
    let rows = [[1, 1, 0, 2, 2, 0], [1, 1, 0, 9, 3, 0]];
    let e = load_err("oob_row.npy", &npy("<i8", "(2, 6)", &i64s(&rows)), w);
    assert!(
        e.contains("block 1 (centre (9, 3, 0))") && e.contains("outside"),
        "{e}"
    );
    let rows = [[1, 4, 0, 2, 2, 0]];
    let e = load_err("len_row.npy", &npy("<i8", "(1, 6)", &i64s(&rows)), w);
    assert!(
        e.contains("block 0 (centre (2, 2, 0))") && e.contains("length 4"),
        "{e}"
    );
    let rows = [[1, 1, 0, 2, 2, i64::MAX]];
    let e = load_err("far_row.npy", &npy("<i8", "(1, 6)", &i64s(&rows)), w);
    assert!(e.contains("block 0") && e.contains("outside"), "{e}");
}

// ---- heightmaps ----

#[test]
fn a_good_heightmap_loads() {
    let s = Scenario::load(&file("hm.txt", b"0 1\n2 0\n\n"), None).unwrap();
    assert_eq!(s.dims, dims(2, 2, 3));
    assert_eq!(s.goal, vec![cube(0, 1, 0), cube(1, 0, 0), cube(1, 0, 1)]);
    let s = Scenario::load(&file("hm2.txt", b"0 1\n2 0\n"), Some(dims(4, 4, 4))).unwrap();
    assert_eq!((s.dims, s.goal.len()), (dims(4, 4, 4), 3));
}

#[test]
fn malformed_heightmaps_are_rejected() {
    let e = load_err("ragged.txt", b"1 1 1\n1 1\n", None);
    assert!(e.contains("line 2") && e.contains("2 heights"), "{e}");
    let e = load_err("negative.txt", b"1 -1\n", None);
    assert!(
        e.contains("line 1, column 2") && e.contains("negative"),
        "{e}"
    );
    let e = load_err("fraction.txt", b"1 1.5\n", None);
    assert!(e.contains("column 2") && e.contains("`1.5`"), "{e}");
    let e = load_err("zeros.txt", b"0 0\n0 0\n", None);
    assert!(e.contains("no blocks"), "{e}");
    let e = load_err("tall.txt", b"9223372036854775807\n", None);
    assert!(e.contains("cells"), "{e}");
    let e = load_err(
        "too_tall.txt",
        b"0 9223372036854775807\n",
        Some(dims(2, 2, 3)),
    );
    assert!(
        e.contains("block 3 (centre (0, 1, 3))") && e.contains("outside"),
        "{e}"
    );
}

#[test]
fn unknown_extensions_and_missing_files_are_rejected() {
    let e = load_err("structure.csv", b"1,1,0,0,0,0", None);
    assert!(e.contains("unknown scenario extension"), "{e}");
    let missing = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("no_such_file.ron");
    let e = Scenario::load(&missing, None).unwrap_err().to_string();
    assert!(
        e.contains("no_such_file.ron") && e.contains("cannot read"),
        "{e}"
    );
}

// ---- plans ----

fn plan_err(name: &str, text: &str) -> String {
    let e = Plan::load(&file(name, text.as_bytes()))
        .expect_err("the plan must be rejected")
        .to_string();
    assert!(e.contains(name), "the error must name the file: {e}");
    e
}

#[test]
fn plans_load_from_json_and_ron() {
    let plan = Plan::new(vec![vec![
        enter(0, 0, 0, 0, carry(3)),
        macc_world::Action::Exit,
    ]]);
    let p = Plan::load(&file("p.json", plan.to_json().as_bytes())).unwrap();
    assert_eq!(p, plan);
    let p = Plan::load(&file("p.ron", plan.to_ron().as_bytes())).unwrap();
    assert_eq!(p, plan);
    let with_stats = r#"{"format": "macc-plan/1", "robots": [], "stats": {"time": 1.5}}"#;
    assert!(Plan::load(&file("stats.json", with_stats.as_bytes())).is_ok());
}

#[test]
fn malformed_plans_are_rejected() {
    let e = plan_err("bad.json", r#"{"format": "macc-plan/1", "robots": [ "#);
    assert!(e.contains("not a valid JSON plan"), "{e}");
    let e = plan_err("format.json", r#"{"format": "macc-plan/2", "robots": []}"#);
    assert!(
        e.contains("macc-plan/2") && e.contains("expected `macc-plan/1`"),
        "{e}"
    );
    let e = plan_err(
        "action.json",
        r#"{"format": "macc-plan/1", "robots": [{"actions": ["jump"]}]}"#,
    );
    assert!(e.contains("jump"), "{e}");
    let e = plan_err(
        "extra.json",
        r#"{"format": "macc-plan/1", "robots": [], "speed": 3}"#,
    );
    assert!(e.contains("speed"), "{e}");
    let far = r#"{"format": "macc-plan/1", "robots": [{"actions": [{"move": {"to": [2147483647, 0, 0]}}]}]}"#;
    let e = plan_err("far.json", far);
    assert!(e.contains("coordinates must lie within"), "{e}");
    let e = plan_err(
        "length.json",
        r#"{"format": "macc-plan/1", "robots": [{"actions": [{"enter": {"at": [0,0,0], "rotation": 0, "carry": 4}}]}]}"#,
    );
    assert!(e.contains("length"), "{e}");
    let e = plan_err("plan.txt", "{}");
    assert!(e.contains(".json or .ron"), "{e}");
    let e = plan_err(
        "bad.ron",
        "(format: \"macc-plan/1\", robots: [(actions: [Teleport])])",
    );
    assert!(e.contains("not a valid RON plan"), "{e}");
}
