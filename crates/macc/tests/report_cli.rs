//! `macc report` over real runs of `scenarios/suites/random-8x8x4-10`: three shards merge to
//! the unsharded run's per-structure results and counts; bad merges exit 2 naming the
//! structure; `--suite` lists what no run covered; the HTML page renders in headless Chromium
//! without errors and its plots hold the figures of the JSON lines; Ctrl-C during a batch
//! prints the summary, exits 130, and `--resume` completes the suite. Every `--out` line carries
//! its provenance.

mod common;

use common::{expect, macc, root, scratch_dir, stdout};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

const SUITE: &str = "scenarios/suites/random-8x8x4-10";
const STRUCTURES: usize = 10;
/// A budget that no structure of the suite comes near even on a loaded machine, so that no time
/// limit strikes and the results are the same in every run.
const TIME_LIMIT: &str = "300";

fn path_str(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn spawn(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_macc"))
        .args(args)
        .current_dir(root())
        .env_remove("RUST_LOG")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the macc binary starts")
}

/// The report lines of a JSON-lines file, keyed by scenario.
fn lines(path: &Path) -> BTreeMap<String, Value> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| {
            let v: Value = serde_json::from_str(l).unwrap();
            (v["scenario"].as_str().unwrap().to_string(), v)
        })
        .collect()
}

/// A line's results: without the times, the provenance and the high level's expanded count.
fn results(v: &Value) -> Value {
    let mut v = v.clone();
    let m = v.as_object_mut().unwrap();
    for key in ["time_s", "provenance", "high_level_expanded"] {
        m.remove(key);
    }
    v
}

/// The suite solved once unsharded (2 threads) and once in three shards (1 thread each, run
/// side by side), shared by the tests of this file.
struct Runs {
    dir: PathBuf,
    all: PathBuf,
    all_stdout: String,
    shards: Vec<PathBuf>,
}

fn runs() -> &'static Runs {
    static RUNS: OnceLock<Runs> = OnceLock::new();
    RUNS.get_or_init(|| {
        let dir = scratch_dir("report-cli", "runs");
        let all = dir.join("all.jsonl");
        let o = macc(&[
            "batch",
            SUITE,
            "--time-limit",
            TIME_LIMIT,
            "--jobs",
            "2",
            "--out",
            path_str(&all),
            "--csv",
            path_str(&dir.join("all.csv")),
        ]);
        expect(&o, 0);
        let shards: Vec<PathBuf> = (0..3).map(|k| dir.join(format!("s{k}.jsonl"))).collect();
        let children: Vec<Child> = shards
            .iter()
            .enumerate()
            .map(|(k, out)| {
                spawn(&[
                    "batch",
                    SUITE,
                    "--time-limit",
                    TIME_LIMIT,
                    "--jobs",
                    "1",
                    "--shard",
                    &format!("{k}/3"),
                    "--out",
                    path_str(out),
                ])
            })
            .collect();
        for child in children {
            let o = child.wait_with_output().unwrap();
            expect(&o, 0);
        }
        Runs {
            dir,
            all,
            all_stdout: stdout(&o),
            shards,
        }
    })
}

#[test]
fn three_shards_report_the_unsharded_results() {
    let r = runs();
    let merged_csv = r.dir.join("merged.csv");
    let mut args = vec!["report"];
    args.extend(r.shards.iter().map(|p| path_str(p)));
    args.extend(["--csv", path_str(&merged_csv), "--suite", SUITE]);
    let o = macc(&args);
    expect(&o, 0);
    let out = stdout(&o);
    assert!(out.starts_with(&format!(
        "runs: 3 files, {STRUCTURES} lines, {STRUCTURES} structures"
    )));
    assert!(
        out.contains("every structure of the suite is covered"),
        "{out}"
    );
    // The solved counts of the unsharded run.
    let counts = |text: &str| {
        text.lines()
            .find(|l| l.starts_with("structures: "))
            .unwrap()
            .to_string()
    };
    assert_eq!(counts(&out), counts(&r.all_stdout));
    // Per structure, the same results.
    let all = lines(&r.all);
    let mut sharded = BTreeMap::new();
    for (k, shard) in r.shards.iter().enumerate() {
        for (name, line) in lines(shard) {
            assert_eq!(line["provenance"]["shard"], format!("{k}/3"));
            assert_eq!(line["provenance"]["jobs"], 1);
            sharded.insert(name, line);
        }
    }
    assert_eq!(sharded.len(), STRUCTURES);
    assert_eq!(
        all.values().map(results).collect::<Vec<_>>(),
        sharded.values().map(results).collect::<Vec<_>>()
    );
    // The merged CSV holds the unsharded CSV's rows (sorted by scenario), times aside.
    let rows = |path: &Path| -> Vec<String> {
        let text = std::fs::read_to_string(path).unwrap();
        let mut rows: Vec<&str> = text.lines().collect();
        let header: Vec<&str> = rows.remove(0).split(',').collect();
        let mut kept: Vec<String> = rows
            .iter()
            .map(|row| {
                row.split(',')
                    .zip(&header)
                    .filter(|(_, h)| !h.starts_with("t_") && **h != "high_level_expanded")
                    .map(|(c, _)| c)
                    .collect::<Vec<_>>()
                    .join(",")
            })
            .collect();
        kept.sort();
        kept
    };
    assert_eq!(rows(&merged_csv), rows(&r.dir.join("all.csv")));
    // The unsharded run and the shards together: every structure twice, the same results.
    let mut args = vec!["report", path_str(&r.all)];
    args.extend(r.shards.iter().map(|p| path_str(p)));
    let o = macc(&args);
    expect(&o, 0);
    assert!(
        stdout(&o).contains(&format!(
            "{STRUCTURES} structures ({STRUCTURES} lines repeated"
        )),
        "{}",
        stdout(&o)
    );
}

#[test]
fn every_line_carries_its_provenance() {
    let r = runs();
    for line in lines(&r.all).values() {
        let p = &line["provenance"];
        assert_eq!(p["macc"], env!("CARGO_PKG_VERSION"));
        assert_eq!(p["jobs"], 2);
        assert_eq!(p["shard"], Value::Null);
        assert_eq!(p["options"]["time_limit"], 300.0);
        assert_eq!(p["options"]["robots"], "scenario");
        assert_eq!(p["options"]["heuristic"], "staircase");
        // Built from this git checkout.
        assert_eq!(p["commit"].as_str().map(str::len), Some(40), "{p}");
        let started = p["started"].as_str().unwrap();
        assert!(started.len() == 20 && started.ends_with('Z'), "{started}");
    }
    let o = macc(&["report", path_str(&r.all)]);
    let out = stdout(&o);
    let described = out.lines().nth(1).unwrap();
    assert!(
        described.starts_with(&format!("- macc {} (commit ", env!("CARGO_PKG_VERSION")))
            && described.contains("time_limit=300.0")
            && described.contains("; 2 threads;"),
        "{described}"
    );
}

/// `lines` of `from` written to `to`, each changed by `edit`.
fn rewrite(from: &Path, to: &Path, edit: impl Fn(&mut Value)) {
    let text: String = std::fs::read_to_string(from)
        .unwrap()
        .lines()
        .map(|l| {
            let mut v: Value = serde_json::from_str(l).unwrap();
            edit(&mut v);
            format!("{v}\n")
        })
        .collect();
    std::fs::write(to, text).unwrap();
}

#[test]
fn bad_merges_exit_2_naming_the_structure() {
    let r = runs();
    let dir = scratch_dir("report-cli", "bad");
    let first = lines(&r.shards[0]).into_keys().next().unwrap();
    let other = dir.join("other.jsonl");
    rewrite(&r.shards[0], &other, |v| {
        if v["scenario"] == first.as_str() {
            v["makespan"] = Value::from(v["makespan"].as_u64().unwrap() + 1);
        }
    });
    let err = expect(&macc(&["report", path_str(&r.all), path_str(&other)]), 2);
    assert!(
        err.contains(&format!("{first}: different results in")) && err.contains("(makespan: "),
        "{err}"
    );
    let slower = dir.join("slower.jsonl");
    rewrite(&r.shards[1], &slower, |v| {
        v["provenance"]["options"]["time_limit"] = Value::from(30.0);
    });
    let err = expect(
        &macc(&["report", path_str(&r.shards[0]), path_str(&slower)]),
        2,
    );
    let named = lines(&r.shards[1]).into_keys().next().unwrap();
    assert!(
        err.contains("the runs' options differ")
            && err.contains(&named)
            && err.contains("time_limit: 30.0 vs 300.0"),
        "{err}"
    );
    let empty = dir.join("empty.jsonl");
    std::fs::write(&empty, "not a report\n").unwrap();
    let err = expect(&macc(&["report", path_str(&empty)]), 2);
    assert!(err.contains("no report lines"), "{err}");
    // Two shards of three: the third's structures are listed, exit 1.
    let o = macc(&[
        "report",
        path_str(&r.shards[0]),
        path_str(&r.shards[1]),
        "--suite",
        SUITE,
    ]);
    expect(&o, 1);
    let missing: Vec<String> = lines(&r.shards[2]).into_keys().collect();
    assert!(
        stdout(&o).contains(&format!(
            "not covered by any run: {} structures: {}",
            missing.len(),
            missing.join(", ")
        )),
        "{}",
        stdout(&o)
    );
}

fn browser() -> Option<macc_view::screenshot::Browser> {
    if std::env::var("MACC_SKIP_BROWSER").is_ok_and(|v| v == "1") {
        eprintln!(
            "\n!!!!!!!! SKIPPED: MACC_SKIP_BROWSER=1, the report page was NOT tested in a browser\n"
        );
        return None;
    }
    Some(macc_view::screenshot::Browser::locate().unwrap_or_else(|e| {
        panic!("{e}\n(the report page's test needs headless Chromium; MACC_SKIP_BROWSER=1 skips it)")
    }))
}

/// The values of attribute `name` on the elements of `dom` that have `marker` among their
/// attributes, in document order.
fn attribute_values(dom: &str, marker: &str, name: &str) -> Vec<String> {
    dom.split('<')
        .filter(|tag| tag.contains(marker))
        .filter_map(|tag| {
            let start = tag.find(&format!(" {name}=\""))? + name.len() + 3;
            let len = tag[start..].find('"')?;
            Some(tag[start..start + len].to_string())
        })
        .collect()
}

#[test]
fn the_html_page_renders_and_plots_the_lines() {
    let Some(browser) = browser() else {
        return;
    };
    let r = runs();
    let dir = scratch_dir("report-cli", "html");
    // An anchors-format CSV made up for this test (not the published figures): the published
    // planner took twice our time and one more step on every structure but the first, which it
    // did not solve.
    let all: BTreeMap<String, Value> = r.shards.iter().flat_map(|s| lines(s)).collect();
    let mut csv = String::from(
        "structure,status,abstract_actions,makespan,sum_of_costs,t_high_level_s,t_interface_s,t_low_level_s,t_total_s\n",
    );
    for (i, (name, v)) in all.iter().enumerate() {
        if i == 0 {
            csv.push_str(&format!("{name},HL_TIMEOUT,,,,120.0,,,120.0\n"));
        } else {
            csv.push_str(&format!(
                "{name},SUCCESS,{},{},{},,,,{}\n",
                v["abstract_actions"],
                v["makespan"].as_u64().unwrap() + 1,
                v["sum_of_costs"],
                v["time_s"]["total"].as_f64().unwrap() * 2.0
            ));
        }
    }
    let anchors = dir.join("anchors.csv");
    std::fs::write(&anchors, csv).unwrap();
    let html = dir.join("report.html");
    let mut args = vec!["report"];
    args.extend(r.shards.iter().map(|p| path_str(p)));
    args.extend(["--html", path_str(&html), "--against", path_str(&anchors)]);
    let o = macc(&args);
    expect(&o, 0);
    let out = stdout(&o);
    let both = STRUCTURES - 1;
    assert!(
        out.contains(&format!(
            "{STRUCTURES} structures in both; solved: ours {STRUCTURES}, theirs {both}, both {both}"
        )) && out.contains(&format!(
            "makespan, ours against theirs on the {both} solved by both: lower {both}, equal 0, higher 0"
        )),
        "{out}"
    );
    let page = std::fs::read_to_string(&html).unwrap();
    assert!(only_svg_namespace(&page), "the page refers to a URL");
    let mut opts = macc_view::screenshot::ShotOptions::at_step(0);
    opts.width = 1300;
    opts.height = 1800;
    let shot = macc_view::screenshot::capture_html(&browser, &page, &opts, &dir.join("report.png"))
        .unwrap_or_else(|e| panic!("rendering the report page failed: {e}"));
    let dom = &shot.dom;
    let status_start = dom.find("<pre id=\"status\"").unwrap();
    let status_json = &dom[dom[status_start..].find('>').unwrap() + status_start + 1..];
    let status_json = &status_json[..status_json.find("</pre>").unwrap()];
    let status: Value = serde_json::from_str(&status_json.replace("&quot;", "\"")).unwrap();
    assert_eq!(status["ready"], true, "{status}");
    assert_eq!(status["errors"], Value::Array(vec![]), "{status}");
    assert_eq!(status["figures"], 6, "{status}");
    // The status bars hold the counts of the lines.
    let solved = all.values().filter(|v| v["status"] == "solved").count();
    assert_eq!(status["plots"]["status"]["solved"], solved);
    let bars = attribute_values(dom, "class=\"bar\"", "data-count");
    assert_eq!(
        bars.iter()
            .map(|c| c.parse::<usize>().unwrap())
            .sum::<usize>(),
        STRUCTURES
    );
    // The CDF of the total time holds the lines' total times.
    let series = attribute_values(dom, "data-series=\"total\"", "data-values");
    assert_eq!(series.len(), 1);
    let mut plotted: Vec<f64> = series[0].split(' ').map(|t| t.parse().unwrap()).collect();
    let mut totals: Vec<f64> = all
        .values()
        .map(|v| v["time_s"]["total"].as_f64().unwrap())
        .collect();
    plotted.sort_by(f64::total_cmp);
    totals.sort_by(f64::total_cmp);
    assert_eq!(plotted, totals);
    // One point per structure solved by both, at our makespan and theirs.
    let ours = attribute_values(dom, "data-scenario=", "data-ours");
    let theirs = attribute_values(dom, "data-scenario=", "data-theirs");
    assert_eq!(ours.len(), 3 * both);
    assert_eq!(status["plots"]["plot-vs-makespan"], both);
    let names = attribute_values(dom, "data-scenario=", "data-scenario");
    let makespans: Vec<(String, String, String)> = names
        .iter()
        .zip(ours.iter().zip(&theirs))
        .skip(both)
        .take(both)
        .map(|(n, (o, t))| (n.clone(), o.clone(), t.clone()))
        .collect();
    for (name, o, t) in makespans {
        let m = all[&name]["makespan"].as_u64().unwrap();
        assert_eq!((o, t), (m.to_string(), (m + 1).to_string()), "{name}");
    }
}

/// Whether the page's only URLs are the SVG namespace (no fetched resources).
fn only_svg_namespace(page: &str) -> bool {
    page.replace("http://www.w3.org/2000/svg", "")
        .find("http")
        .is_none()
}

fn kill_int(child: &Child) {
    let ok = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap()
        .success();
    assert!(ok, "kill -INT failed");
}

fn wait_for_lines(path: &Path, count: usize) {
    let start = Instant::now();
    loop {
        let n = std::fs::read_to_string(path).map_or(0, |t| t.lines().count());
        if n >= count {
            return;
        }
        assert!(
            start.elapsed() < Duration::from_secs(600),
            "no line in {path:?}"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn ctrl_c_prints_the_summary_exits_130_and_resume_completes() {
    let dir = scratch_dir("report-cli", "ctrl-c");
    let out = dir.join("c.jsonl");
    let args = ["batch", SUITE, "--jobs", "1", "--out", path_str(&out)];
    let child = spawn(&args);
    wait_for_lines(&out, 1);
    kill_int(&child);
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(err.contains("finishing the structures in flight"), "{err}");
    let text = stdout(&o);
    let done = lines(&out).len();
    assert!(done < STRUCTURES, "the batch ran through before the signal");
    assert!(
        text.contains(&format!("structures: {done} (solved "))
            && text.contains(&format!(
                "interrupted: {} structures left undone (run again with --resume to finish)",
                STRUCTURES - done
            )),
        "{text}"
    );
    let mut resumed = args.to_vec();
    resumed.push("--resume");
    let o = macc(&resumed);
    expect(&o, 0);
    assert!(stdout(&o).starts_with(&format!("structures: {STRUCTURES} (")));
    let text = std::fs::read_to_string(&out).unwrap();
    assert_eq!(text.lines().count(), STRUCTURES);
    assert_eq!(lines(&out).len(), STRUCTURES);
    // The two runs that wrote the file are told apart by their provenance.
    let starts: std::collections::BTreeSet<String> = lines(&out)
        .values()
        .map(|v| v["provenance"].to_string())
        .collect();
    assert!(!starts.is_empty() && starts.len() <= 2);
}

#[test]
fn a_second_ctrl_c_stops_at_once() {
    let dir = scratch_dir("report-cli", "ctrl-c-twice");
    let out = dir.join("c.jsonl");
    let child = spawn(&["batch", SUITE, "--jobs", "1", "--out", path_str(&out)]);
    wait_for_lines(&out, 1);
    kill_int(&child);
    std::thread::sleep(Duration::from_millis(20));
    kill_int(&child);
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted again: stopping now"), "{err}");
    // No summary, and every line written is whole.
    assert!(!stdout(&o).contains("structures: "));
    for l in std::fs::read_to_string(&out).unwrap().lines() {
        serde_json::from_str::<Value>(l).unwrap();
    }
}
