//! `macc report --against` the published planner's measured figures
//! (`anchors/published-planner-measured.csv` of the published data) over three structures of
//! `suites/dars24-random-200` that it solved. Needs the published data beside the repository
//! (`../shared`, or `MACC_SHARED`): run with `--features published-data`; without the data the
//! test fails, naming where it looked.
#![cfg(feature = "published-data")]

mod common;

use common::{expect, macc, root, scratch_dir, stdout};
use std::path::PathBuf;

fn shared() -> PathBuf {
    let dir = std::env::var_os("MACC_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("../shared"));
    assert!(
        dir.join("anchors/published-planner-measured.csv").is_file(),
        "the published data are absent: no anchors/published-planner-measured.csv in {} \
         (put shared/ beside the repository or set MACC_SHARED)",
        dir.display()
    );
    dir
}

#[test]
fn report_against_the_published_planner() {
    let shared = shared();
    let dir = scratch_dir("published-report", "against");
    let suite = shared.join("suites/dars24-random-200");
    let out = dir.join("out.jsonl");
    let mut args: Vec<String> = vec!["batch".into()];
    for n in [0, 1, 3] {
        args.push(
            suite
                .join(format!("struct_10x10x4_n{n}.npy"))
                .to_string_lossy()
                .into_owned(),
        );
    }
    args.extend(["--time-limit", "120", "--out"].map(String::from));
    args.push(out.to_string_lossy().into_owned());
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    expect(&macc(&args), 0);
    let anchors = shared.join("anchors/published-planner-measured.csv");
    let html = dir.join("report.html");
    let o = macc(&[
        "report",
        out.to_str().unwrap(),
        "--against",
        anchors.to_str().unwrap(),
        "--html",
        html.to_str().unwrap(),
    ]);
    expect(&o, 0);
    let text = stdout(&o);
    // The published planner solved all three (its CSV says SUCCESS for n0, n1 and n3).
    assert!(
        text.contains("against the published planner: 3 structures in both; solved: ours ")
            && text.contains(", theirs 3, "),
        "{text}"
    );
    let page = std::fs::read_to_string(&html).unwrap();
    for plot in ["plot-vs-time", "plot-vs-makespan", "plot-vs-soc"] {
        assert!(page.contains(plot), "{plot}");
    }
}
