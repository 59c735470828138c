//! Every published structure loads and validates as a goal (the `published-data` tier).
#![cfg(feature = "published-data")]

use macc_world::{Dims, Scenario};
use std::path::PathBuf;

/// The published data: `MACC_SHARED`, else `shared/` beside the repository; a panic when they
/// are absent.
fn shared() -> PathBuf {
    let dir = std::env::var_os("MACC_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared"));
    assert!(
        dir.join("suites").is_dir(),
        "the published data are absent: expected {} (or MACC_SHARED; see docs/data.md)",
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
