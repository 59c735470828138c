//! Reports of many runs, the library behind `macc report`: the JSON lines of one or more
//! `macc batch --out` files (the shards of a suite, a resumed run, runs on several machines)
//! read ([`read_run`]), merged into one result per structure ([`merge`]), checked against a
//! suite's list of structures ([`uncovered`]), compared with the published planner's measured
//! figures ([`anchors`]) and drawn as one self-contained HTML page of plots ([`page`]).
//!
//! **What merging guarantees.** A structure that appears more than once must have the same
//! results every time (everything but the times and the provenance); the lines that carry a
//! provenance must all have the same options that change results. Otherwise [`merge`] refuses,
//! naming the structure and the two files ([`RunsError`]). The merged reports are sorted by
//! scenario name, so the same lines in any order, split over any number of files, merge to the
//! same result.

pub mod anchors;
pub mod page;

use crate::batch::{BatchError, Provenance, collect_inputs, scenario_name};
use crate::report::SolveReport;
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Why runs cannot be read or merged (bad input: `macc report` exits 2).
#[derive(Debug, thiserror::Error)]
pub enum RunsError {
    #[error("{}: {source}", path.display())]
    /// A run file cannot be read.
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    #[error("{}: no report lines (is it a `macc batch --out` file?)", .0.display())]
    /// A file holds no report line.
    NoReports(PathBuf),
    #[error(
        "{scenario}: different results in {} and {} ({difference})",
        first.display(),
        second.display()
    )]
    /// One structure has different results in two files.
    Conflict {
        /// The structure.
        scenario: String,
        /// The file it was first read from.
        first: PathBuf,
        /// The file with the other result.
        second: PathBuf,
        /// The figures that differ.
        difference: String,
    },
    #[error(
        "the runs' options differ: {scenario} in {} and {earlier} in {} ({difference})",
        second.display(),
        first.display()
    )]
    /// Two files were written with different options.
    OptionsDiffer {
        /// The structure of the later line.
        scenario: String,
        /// The structure of the earlier line.
        earlier: String,
        /// The earlier file.
        first: PathBuf,
        /// The later file.
        second: PathBuf,
        /// The options that differ, `name: this vs that`.
        difference: String,
    },
    #[error(transparent)]
    /// The suite given to check coverage against cannot be listed.
    Suite(#[from] BatchError),
    #[error("{}: {reason}", path.display())]
    /// The anchors file cannot be read or parsed.
    Anchors {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
}

/// The options that differ, `name: a vs b`, joined by `, `.
fn options_difference(a: &BTreeMap<String, Value>, b: &BTreeMap<String, Value>) -> String {
    let keys: BTreeSet<&String> = a.keys().chain(b.keys()).collect();
    keys.into_iter()
        .filter_map(|k| {
            let (x, y) = (
                a.get(k).unwrap_or(&Value::Null),
                b.get(k).unwrap_or(&Value::Null),
            );
            (x != y).then(|| format!("{k}: {x} vs {y}"))
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The lines of one JSON-lines file.
#[derive(Debug)]
pub struct RunFile {
    /// The file.
    pub path: PathBuf,
    /// Its report lines, in file order.
    pub reports: Vec<SolveReport>,
    /// Line numbers (1-based) of the non-blank lines that are not reports (a line cut short
    /// by an interrupted run, say); they are left out.
    pub unreadable: Vec<usize>,
}

/// Reads a `macc batch --out` file.
pub fn read_run(path: &Path) -> Result<RunFile, RunsError> {
    let bytes = std::fs::read(path).map_err(|source| RunsError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut reports = Vec::new();
    let mut unreadable = Vec::new();
    for (i, line) in bytes.split(|&b| b == b'\n').enumerate() {
        let Ok(text) = std::str::from_utf8(line) else {
            unreadable.push(i + 1);
            continue;
        };
        if text.trim().is_empty() {
            continue;
        }
        match serde_json::from_str::<SolveReport>(text) {
            Ok(r) => reports.push(r),
            Err(_) => unreadable.push(i + 1),
        }
    }
    if reports.is_empty() {
        return Err(RunsError::NoReports(path.to_path_buf()));
    }
    Ok(RunFile {
        path: path.to_path_buf(),
        reports,
        unreadable,
    })
}

/// The merged runs: one report per structure, sorted by scenario.
#[derive(Debug)]
pub struct Merged {
    /// One report per structure, sorted by scenario.
    pub reports: Vec<SolveReport>,
    /// The distinct provenances of the lines, in the order first seen, with how many lines
    /// each stamped.
    pub provenances: Vec<(Provenance, usize)>,
    /// Lines without a provenance (written by a macc that did not record it).
    pub without_provenance: usize,
    /// Lines whose structure appeared before, with the same results.
    pub repeated: usize,
}

/// A report's results: its JSON object without the times, the provenance and the high level's
/// count of expanded states (keys `time_s`, `seconds`, `provenance`, `high_level_expanded`, at
/// any depth). The count is effort, like the times: when a pass of the high level's portfolio
/// stops on its time budget, it depends on the machine's speed while the plan does not.
pub fn results(report: &SolveReport) -> Value {
    fn strip(v: &mut Value) {
        match v {
            Value::Object(m) => {
                for key in ["time_s", "seconds", "provenance", "high_level_expanded"] {
                    m.remove(key);
                }
                m.values_mut().for_each(strip);
            }
            Value::Array(a) => a.iter_mut().for_each(strip),
            _ => {}
        }
    }
    let mut v = serde_json::to_value(report).expect("reports always serialise");
    strip(&mut v);
    v
}

/// The first field where two results differ, as `key: a vs b`.
fn difference(a: &Value, b: &Value) -> String {
    if let (Value::Object(x), Value::Object(y)) = (a, b) {
        let keys: BTreeSet<&String> = x.keys().chain(y.keys()).collect();
        for k in keys {
            let (u, v) = (
                x.get(k).unwrap_or(&Value::Null),
                y.get(k).unwrap_or(&Value::Null),
            );
            if u != v {
                return format!("{k}: {u} vs {v}");
            }
        }
    }
    format!("{a} vs {b}")
}

/// Merges runs (see the module documentation for what it refuses).
pub fn merge(runs: &[RunFile]) -> Result<Merged, RunsError> {
    let mut by_scenario: BTreeMap<String, (SolveReport, Value, &Path)> = BTreeMap::new();
    let mut provenances: Vec<(Provenance, usize)> = Vec::new();
    let mut options: Option<(&BTreeMap<String, Value>, &str, &Path)> = None;
    let mut without_provenance = 0;
    let mut repeated = 0;
    for run in runs {
        for report in &run.reports {
            match &report.provenance {
                Some(p) => {
                    match options {
                        None => options = Some((&p.options, &report.scenario, &run.path)),
                        Some((ours, earlier, first)) if *ours != p.options => {
                            return Err(RunsError::OptionsDiffer {
                                scenario: report.scenario.clone(),
                                earlier: earlier.to_string(),
                                first: first.to_path_buf(),
                                second: run.path.clone(),
                                difference: options_difference(&p.options, ours),
                            });
                        }
                        Some(_) => {}
                    }
                    match provenances.iter_mut().find(|(q, _)| q == p) {
                        Some((_, n)) => *n += 1,
                        None => provenances.push((p.clone(), 1)),
                    }
                }
                None => without_provenance += 1,
            }
            let result = results(report);
            match by_scenario.get(&report.scenario) {
                Some((_, earlier, first)) => {
                    if *earlier != result {
                        return Err(RunsError::Conflict {
                            scenario: report.scenario.clone(),
                            first: first.to_path_buf(),
                            second: run.path.clone(),
                            difference: difference(earlier, &result),
                        });
                    }
                    repeated += 1;
                }
                None => {
                    by_scenario.insert(
                        report.scenario.clone(),
                        (report.clone(), result, run.path.as_path()),
                    );
                }
            }
        }
    }
    Ok(Merged {
        reports: by_scenario.into_values().map(|(r, _, _)| r).collect(),
        provenances,
        without_provenance,
        repeated,
    })
}

/// The structures of a suite folder (or files) that no merged report covers, in suite order.
pub fn uncovered(suite: &[PathBuf], merged: &Merged) -> Result<Vec<String>, RunsError> {
    let done: BTreeSet<&str> = merged.reports.iter().map(|r| r.scenario.as_str()).collect();
    Ok(collect_inputs(suite)?
        .iter()
        .map(|p| scenario_name(p))
        .filter(|name| !done.contains(name.as_str()))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::Status;

    fn report(name: &str, makespan: usize, total: f64) -> SolveReport {
        let mut r = SolveReport::new(name, "auto".into(), "astar".into());
        r.status = Status::Solved;
        r.makespan = Some(makespan);
        r.time_s.total = total;
        r
    }

    fn run(path: &str, reports: Vec<SolveReport>) -> RunFile {
        RunFile {
            path: PathBuf::from(path),
            reports,
            unreadable: Vec::new(),
        }
    }

    fn stamped(mut r: SolveReport, time_limit: f64) -> SolveReport {
        let mut options = BTreeMap::new();
        options.insert("time_limit".to_string(), serde_json::json!(time_limit));
        r.provenance = Some(Provenance::now(options, 1, None));
        r
    }

    #[test]
    fn merge_sorts_and_ignores_times_of_repeats() {
        let merged = merge(&[
            run("b.jsonl", vec![report("z", 3, 1.0), report("a", 5, 2.0)]),
            run("c.jsonl", vec![report("a", 5, 9.0)]),
        ])
        .unwrap();
        let names: Vec<&str> = merged.reports.iter().map(|r| r.scenario.as_str()).collect();
        assert_eq!(names, ["a", "z"]);
        assert_eq!(merged.repeated, 1);
        assert_eq!(merged.without_provenance, 3);
    }

    #[test]
    fn merge_refuses_different_results() {
        let err = merge(&[
            run("b.jsonl", vec![report("a", 5, 1.0)]),
            run("c.jsonl", vec![report("a", 6, 1.0)]),
        ])
        .unwrap_err();
        assert_eq!(
            err.to_string(),
            "a: different results in b.jsonl and c.jsonl (makespan: 5 vs 6)"
        );
    }

    #[test]
    fn merge_refuses_different_options() {
        let err = merge(&[
            run("b.jsonl", vec![stamped(report("a", 5, 1.0), 60.0)]),
            run("c.jsonl", vec![stamped(report("q", 5, 1.0), 30.0)]),
        ])
        .unwrap_err();
        assert!(matches!(&err, RunsError::OptionsDiffer { scenario, .. } if scenario == "q"));
        assert_eq!(
            err.to_string(),
            "the runs' options differ: q in c.jsonl and a in b.jsonl (time_limit: 30.0 vs 60.0)"
        );
    }
}
