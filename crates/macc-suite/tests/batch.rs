//! Batch runs through the driver library: thread-count independence, `--resume`, `--shard`,
//! failures that do not stop the batch, the CSV, and the generator.

use macc_driver::batch::{self, BatchOptions, Shard, Summary};
use macc_driver::{Robots, SolveOptions, SolveReport, Status};
use macc_world::{Dims, Scenario};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Duration;

fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("batch-tests")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A small suite: generated structures, the project's scenarios and one file that cannot load.
fn suite(name: &str) -> PathBuf {
    let dir = scratch(name).join("suite");
    macc_driver::generate::write_suite(&dir, Dims::new(6, 6, 3).unwrap(), 5, 11, 5, None).unwrap();
    for f in ["tower_5x5x4.ron", "bridge_7x5x3.ron"] {
        std::fs::copy(
            macc_suite::repo_root().join("scenarios").join(f),
            dir.join(f),
        )
        .unwrap();
    }
    std::fs::write(
        dir.join("floating.ron"),
        "Scenario(name: \"floating\", world: (4, 4, 3), blocks: [(length: 1, rotation: 0, at: (1, 1, 1))])",
    )
    .unwrap();
    // Not a structure extension: ignored when the folder is expanded.
    std::fs::write(dir.join("notes.md"), "not a structure").unwrap();
    dir
}

fn options(suite: &Path, out_dir: &Path, jobs: usize) -> BatchOptions {
    BatchOptions {
        solve: SolveOptions {
            robots: Robots::Auto,
            time_limit: Duration::from_secs(30),
            ..SolveOptions::default()
        },
        jobs,
        out: Some(out_dir.join("out.jsonl")),
        csv: Some(out_dir.join("out.csv")),
        plans_dir: Some(out_dir.join("plans")),
        ..BatchOptions::new(vec![suite.to_path_buf()])
    }
}

/// The JSON lines of a file, keyed by scenario, with the times removed.
fn lines_without_times(path: &Path) -> BTreeMap<String, serde_json::Value> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| {
            let mut v: serde_json::Value = serde_json::from_str(l).unwrap();
            let m = v.as_object_mut().unwrap();
            m.remove("time_s");
            (m["scenario"].as_str().unwrap().to_string(), v)
        })
        .collect()
}

fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let p = e.unwrap().path();
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect()
}

#[test]
fn plans_do_not_depend_on_the_thread_count() {
    let suite = suite("determinism");
    let one = scratch("determinism-j1");
    let two = scratch("determinism-j2");
    let r1 = batch::run(&options(&suite, &one, 1)).unwrap();
    let r2 = batch::run(&options(&suite, &two, 2)).unwrap();
    assert_eq!(
        r1.len(),
        8,
        "5 generated + 2 scenarios + 1 unloadable, notes.md ignored"
    );
    assert_eq!(r2.len(), 8);
    let solved = r1.iter().filter(|r| r.is_solved()).count();
    assert!(solved >= 6, "most of the small suite solves: {solved}");
    let p1 = files(&one.join("plans"));
    assert_eq!(p1.len(), solved, "one plan file per solved structure");
    assert_eq!(p1, files(&two.join("plans")), "byte-identical plans");
    assert_eq!(
        lines_without_times(&one.join("out.jsonl")),
        lines_without_times(&two.join("out.jsonl"))
    );
}

#[test]
fn a_bad_file_and_a_zero_time_limit_do_not_stop_the_batch() {
    let suite = suite("failures");
    let out = scratch("failures-out");
    let mut opts = options(&suite, &out, 2);
    opts.solve.time_limit = Duration::ZERO;
    let reports = batch::run(&opts).unwrap();
    assert_eq!(reports.len(), 8);
    let lines = lines_without_times(&out.join("out.jsonl"));
    assert_eq!(lines.len(), 8, "one line per structure");
    let floating = &lines["floating"];
    assert_eq!(floating["status"], "error");
    assert_eq!(floating["stage"], "load");
    assert!(
        floating["reason"]
            .as_str()
            .unwrap()
            .contains("not supported")
    );
    for r in reports.iter().filter(|r| r.scenario != "floating") {
        assert_eq!(r.status, Status::Timeout, "{}: {:?}", r.scenario, r.reason);
        assert!(r.sum_of_costs.is_none() && r.valid.is_none());
    }
    let csv = std::fs::read_to_string(out.join("out.csv")).unwrap();
    let mut rows = csv.lines();
    assert_eq!(rows.next(), Some(batch::CSV_HEADER));
    assert_eq!(rows.count(), 8);
    let summary = Summary::of(&reports).to_string();
    assert!(
        summary.contains(
            "structures: 8 (solved 0, infeasible 0, timeout 7, out_of_memory 0, error 1)"
        ),
        "{summary}"
    );
}

#[test]
fn resume_skips_what_is_done_and_repairs_a_cut_line() {
    let suite = suite("resume");
    let out = scratch("resume-out");
    let mut opts = options(&suite, &out, 2);
    opts.plans_dir = None;
    let full = batch::run(&opts).unwrap();
    let jsonl = out.join("out.jsonl");
    let text = std::fs::read_to_string(&jsonl).unwrap();
    let kept: Vec<&str> = text.lines().take(3).collect();
    let cut = &text.lines().nth(3).unwrap()[..20];
    std::fs::write(&jsonl, format!("{}\n{cut}", kept.join("\n"))).unwrap();

    opts.resume = true;
    let prepared = batch::prepare(&opts).unwrap();
    assert_eq!(prepared.previous.len(), 3);
    assert_eq!(prepared.pending.len(), full.len() - 3);
    let all = batch::execute(&opts, prepared, &|_| {}).unwrap();
    assert_eq!(all.len(), full.len());
    let after = std::fs::read_to_string(&jsonl).unwrap();
    assert!(
        after.starts_with(&format!("{}\n", kept.join("\n"))),
        "earlier lines are kept"
    );
    let lines = lines_without_times(&jsonl);
    assert_eq!(lines.len(), full.len(), "each structure exactly once");
    assert_eq!(after.lines().count(), full.len());

    // Nothing left: a second resume solves nothing.
    let again = batch::prepare(&opts).unwrap();
    assert!(again.pending.is_empty());
}

#[test]
fn shards_partition_the_sorted_list() {
    let suite = suite("shards");
    let all = batch::collect_inputs(std::slice::from_ref(&suite)).unwrap();
    let mut sorted = all.clone();
    sorted.sort();
    assert_eq!(all, sorted, "a folder expands sorted");
    let mut union = Vec::new();
    for index in 0..3 {
        let opts = BatchOptions {
            shard: Some(Shard { index, count: 3 }),
            ..BatchOptions::new(vec![suite.clone()])
        };
        let pending = batch::prepare(&opts).unwrap().pending;
        let expected: Vec<PathBuf> = all.iter().skip(index).step_by(3).cloned().collect();
        assert_eq!(pending, expected);
        union.extend(pending);
    }
    union.sort();
    assert_eq!(union, all);
}

#[test]
fn missing_input_is_an_error_before_anything_runs() {
    let err = batch::run(&BatchOptions::new(vec![PathBuf::from(
        "/nonexistent/suite",
    )]))
    .unwrap_err();
    assert!(err.to_string().contains("no such file or folder"));
    let empty = scratch("empty");
    assert!(batch::run(&BatchOptions::new(vec![empty])).is_err());
}

#[test]
fn generate_is_deterministic_and_its_structures_load() {
    let dims = Dims::new(8, 8, 4).unwrap();
    let a = scratch("gen-a");
    let b = scratch("gen-b");
    let pa = macc_driver::generate::write_suite(&a, dims, 10, 5, 4, None).unwrap();
    macc_driver::generate::write_suite(&b, dims, 10, 5, 4, None).unwrap();
    assert_eq!(files(&a), files(&b));
    let c = scratch("gen-c");
    macc_driver::generate::write_suite(&c, dims, 10, 6, 4, None).unwrap();
    assert_ne!(files(&a), files(&c), "another seed, other structures");
    for (i, p) in pa.iter().enumerate() {
        assert_eq!(
            p.file_name().unwrap().to_string_lossy(),
            format!("random_8x8x4_10block_s5_n{i}.ron")
        );
        let s = Scenario::load(p, None).unwrap();
        assert_eq!(s.goal.len(), 10);
        assert_eq!(s.dims, dims);
    }
}

#[test]
fn reports_read_back_from_json_lines() {
    let suite = suite("readback");
    let out = scratch("readback-out");
    let mut opts = options(&suite, &out, 2);
    opts.plans_dir = None;
    let reports = batch::run(&opts).unwrap();
    let back: Vec<SolveReport> = batch::read_reports(&out.join("out.jsonl")).unwrap();
    let key = |r: &SolveReport| r.scenario.clone();
    let mut a: Vec<_> = reports.iter().map(|r| (key(r), r.to_json_line())).collect();
    let mut b: Vec<_> = back.iter().map(|r| (key(r), r.to_json_line())).collect();
    a.sort();
    b.sort();
    assert_eq!(a, b);
}
