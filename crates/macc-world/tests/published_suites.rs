//! Every published structure loads and validates as a goal; the RULES.md §6 example plan is valid.

use macc_world::{Block, BlockLength, Cell, Dims, Plan, Rotation, Scenario, World, validate};
use std::path::PathBuf;

fn shared() -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared");
    assert!(
        dir.join("suites").is_dir(),
        "../shared (the public benchmark data) is absent: expected {}",
        dir.display()
    );
    dir
}

fn world_for(name: &str) -> Dims {
    // Custom structures carry their world in the file name; the random suites run in 10x10x5
    // (the 7x7x3 set in 7x7x4).
    let last = name.rsplit('_').next().unwrap_or("");
    if let Ok(d) = Dims::parse(last) {
        return d;
    }
    if name.starts_with("struct_7x7x3") {
        Dims::new(7, 7, 4).unwrap()
    } else {
        Dims::new(10, 10, 5).unwrap()
    }
}

#[test]
fn every_published_structure_loads() {
    let mut count = 0;
    for suite in ["dars24-random-200", "dars24-random-7x7x3", "dars24-custom"] {
        let dir = shared().join("suites").join(suite);
        let mut files: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        files.sort();
        for path in files {
            let name = path.file_stem().unwrap().to_string_lossy().into_owned();
            let result = Scenario::load(&path, Some(world_for(&name)));
            if name.starts_with("manual-solution") {
                // A plan with REMOVE rows (first column -1), not a structure.
                let err = result
                    .expect_err("the manual solution is not a structure")
                    .to_string();
                assert!(err.contains("first column is -1"), "{err}");
                continue;
            }
            let s = result.unwrap_or_else(|e| panic!("{e}"));
            assert!(!s.goal.is_empty());
            count += 1;
        }
    }
    assert_eq!(count, 200 + 10 + 5);
}

#[test]
fn npy_needs_a_world() {
    let path = shared().join("suites/dars24-custom/bridge_7x7x4.npy");
    let err = Scenario::load(&path, None).unwrap_err().to_string();
    assert!(
        err.contains("bridge_7x7x4.npy") && err.contains("--world"),
        "{err}"
    );
}

#[test]
fn the_rules_example_plan_is_valid() {
    let json = r#"{ "format": "macc-plan/1",
      "robots": [
        { "actions": [
            "wait",
            { "enter": { "at": [2, 0, 0], "rotation": 0, "carry": 3 } },
            { "move":  { "to": [2, 1, 0] } },
            { "place": { "length": 3, "rotation": 0, "at": [2, 2, 0] } },
            { "move":  { "to": [2, 0, 0] } },
            "exit" ] },
        { "actions": [
            { "enter": { "at": [0, 4, 0], "rotation": 0, "carry": null } },
            "turn",
            { "move":  { "to": [1, 4, 0] } },
            { "move":  { "to": [0, 4, 0] } },
            "exit" ] } ] }"#;
    let plan: Plan = serde_json::from_str(json).unwrap();
    let dims = Dims::new(5, 5, 3).unwrap();
    let goal = [Block::new(
        BlockLength::THREE,
        Rotation::AlongX,
        Cell::new(2, 2, 0),
    )];
    let report = validate(&World::empty(dims), &goal, &plan).unwrap();
    assert_eq!(
        (report.makespan, report.sum_of_costs, report.robots_used),
        (6, 10, 2)
    );
    // Round trip through JSON and RON.
    let again: Plan = serde_json::from_str(&plan.to_json()).unwrap();
    assert_eq!(again, plan);
    let again: Plan = ron::from_str(&plan.to_ron()).unwrap();
    assert_eq!(again, plan);
}
