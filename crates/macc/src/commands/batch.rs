//! `macc batch PATH...`: many structures in parallel, one JSON line each, a CSV, and a summary in
//! the form of the paper's Table 1 (see `macc_driver::batch` for the rules).
//!
//! Every line of `--out` carries the run's provenance (build, options that change results,
//! threads, shard, machine, start). The first Ctrl-C lets the structures in flight finish and
//! write their lines, prints the summary of what finished with the count left undone and exits
//! 130; `--resume` then completes the suite. A second Ctrl-C stops at once (exit 130; the lines
//! written are whole).

use crate::error::CliError;
use crate::load::{PlannerArgs, WorldArg};
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use macc_driver::batch::{self, BatchOptions, Prepared, Provenance, Shard, Summary};
use macc_driver::{Robots, SolveReport, Stage};
use macc_world::Dims;
use serde_json::{Value, json};
use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

#[derive(Args, Debug)]
pub struct BatchArgs {
    /// Structure files and folders (.ron, .npy, .txt; folders are not searched recursively).
    #[arg(required = true)]
    pub paths: Vec<PathBuf>,
    #[command(flatten)]
    pub world: WorldArg,
    #[command(flatten)]
    pub planner: PlannerArgs,
    /// Worker threads (default: the available cores).
    #[arg(long, value_name = "J", value_parser = clap::value_parser!(u16).range(1..))]
    pub jobs: Option<u16>,
    /// Write one JSON line per structure, as each finishes.
    #[arg(long, value_name = "FILE.jsonl")]
    pub out: Option<PathBuf>,
    /// Write the same figures as CSV.
    #[arg(long, value_name = "FILE.csv")]
    pub csv: Option<PathBuf>,
    /// Skip the structures already in the --out file and append to it.
    #[arg(long, requires = "out")]
    pub resume: bool,
    /// Solve only the entries K, K+N, ... of the sorted list (0 <= K < N).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<Shard>,
    /// Write each solved structure's plan to `DIR/<scenario>.json`.
    #[arg(long, value_name = "DIR")]
    pub plans_dir: Option<PathBuf>,
    /// Write a Chrome trace of every stage of every structure (open it in Perfetto).
    #[arg(long, value_name = "FILE.json")]
    pub trace: Option<PathBuf>,
}

pub fn run(args: BatchArgs) -> Result<(), CliError> {
    args.planner.check()?;
    let jobs = args.jobs.map_or_else(batch::default_jobs, usize::from);
    let provenance = Provenance::now(
        result_options(&args.planner, args.world.world),
        jobs,
        args.shard.map(|s| s.to_string()),
    );
    let mut options = BatchOptions {
        paths: args.paths,
        world: args.world.world,
        solve: args.planner.options(),
        jobs,
        out: args.out,
        csv: args.csv,
        resume: args.resume,
        shard: args.shard,
        plans_dir: args.plans_dir,
        provenance: Some(provenance),
    };
    if let (true, Some(out)) = (options.resume, &options.out) {
        drop_unreadable_lines(out)?;
    }
    let prepared = batch::prepare(&options)?;
    let bar = if std::io::stderr().is_terminal() {
        let bar = ProgressBar::new(prepared.pending.len() as u64);
        if let Ok(style) = ProgressStyle::with_template(
            "{bar:40} {pos}/{len} [{elapsed_precise}, eta {eta}] {msg}",
        ) {
            bar.set_style(style);
        }
        bar
    } else {
        ProgressBar::hidden()
    };
    let on_done = |r: &SolveReport| {
        // A structure that cannot be read is an `error` line of the --out file and a count in
        // the summary; one line on stderr says which file and why. The batch goes on, and its
        // exit code does not change (RULES.md §7: 0 once it ran through the suite).
        if r.stage == Some(Stage::Load) {
            let reason = r.reason.as_deref().unwrap_or("cannot be read");
            // The loader's reasons start with the file's path; a caught panic's does not.
            let line = if reason.contains(r.scenario.as_str()) {
                reason.to_string()
            } else {
                format!("{}: {reason}", r.scenario)
            };
            bar.suspend(|| eprintln!("macc: {line}"));
        }
        bar.set_message(format!("{} {}", r.scenario, r.status.name()));
        bar.inc(1);
    };
    let stop = stop_on_ctrl_c(&bar);
    let resume = options.resume;
    let mut previous = prepared.previous;
    let mut reports = Vec::new();
    let mut undone = 0;
    for (i, (robots, pending)) in fleet_groups(&args.planner, options.world, prepared.pending)
        .into_iter()
        .enumerate()
    {
        options.solve.robots = robots;
        // The driver's batch solves everything with one fleet, so each fleet gets a run of its
        // own; after the first run the output files hold its lines, and later runs append.
        options.resume = resume || i > 0;
        let prepared = Prepared {
            pending,
            previous: std::mem::take(&mut previous),
        };
        let outcome = batch::execute_until(&options, prepared, &on_done, &stop)?;
        reports.extend(outcome.reports);
        undone += outcome.undone;
    }
    bar.finish_and_clear();
    print!("{}", Summary::of(&reports));
    if stop.load(Ordering::SeqCst) {
        println!(
            "interrupted: {undone} structures left undone (run again with --resume to finish)"
        );
        return Err(CliError::Interrupted(format!(
            "interrupted; {undone} structures left undone"
        )));
    }
    Ok(())
}

/// The flag the first Ctrl-C raises (no structure starts after it; those in flight finish);
/// the second Ctrl-C exits at once with 130. Without a handler (one is installed already) the
/// flag is never raised and Ctrl-C keeps its default effect.
fn stop_on_ctrl_c(bar: &ProgressBar) -> Arc<AtomicBool> {
    let stop = Arc::new(AtomicBool::new(false));
    let presses = AtomicUsize::new(0);
    let flag = Arc::clone(&stop);
    let bar = bar.clone();
    let installed = ctrlc::set_handler(move || {
        if presses.fetch_add(1, Ordering::SeqCst) == 0 {
            flag.store(true, Ordering::SeqCst);
            bar.suspend(|| {
                eprintln!(
                    "macc: interrupted: finishing the structures in flight (Ctrl-C again stops at once)"
                )
            });
        } else {
            eprintln!("macc: interrupted again: stopping now");
            std::process::exit(130);
        }
    });
    if let Err(e) = installed {
        tracing::warn!("cannot handle Ctrl-C: {e}");
    }
    stop
}

/// The options that change results, by their command-line names, for the provenance of every
/// line. `robots` is `scenario` when each scenario's own fleet (else auto) is used.
fn result_options(planner: &PlannerArgs, world: Option<Dims>) -> BTreeMap<String, Value> {
    fn name<T: ValueEnum>(v: &T) -> Value {
        v.to_possible_value()
            .map_or(Value::Null, |p| json!(p.get_name()))
    }
    let mut o = BTreeMap::new();
    let mut put = |k: &str, v: Value| {
        o.insert(k.to_string(), v);
    };
    put(
        "robots",
        json!(
            planner
                .robots
                .map_or("scenario".to_string(), |r| r.to_string())
        ),
    );
    put("world", json!(world.map(|w| w.to_string())));
    put("time_limit", json!(planner.time_limit));
    put("memory_limit", json!(planner.memory_limit));
    put("high_level", name(&planner.high_level));
    put("heuristic", name(&planner.heuristic));
    put(
        "also_heuristic",
        Value::Array(planner.also_heuristic.iter().map(name).collect()),
    );
    put("refine", json!(planner.refine));
    put("climb", json!(planner.climb));
    put("thorough", json!(planner.thorough));
    put("single_pass", json!(planner.single_pass));
    put("objective", json!(planner.objective.name()));
    put("weight", json!(planner.weight));
    put("greedy", json!(planner.greedy));
    put("max_nodes", json!(planner.max_nodes));
    put("tree_method", json!(planner.tree_method.to_string()));
    put("rules", json!(planner.rules.rules.to_string()));
    o
}

/// The pending structures grouped by fleet, each group in list order, the groups in the order of
/// their first structure: `--robots` for all when given; else each scenario's own fleet
/// (RULES.md §5), or auto. Only `.ron` files can give a fleet, so only they are read here (the
/// driver reads them again to solve them; one that cannot be read is left to its report).
/// Never empty, so that a run with nothing left to do still writes its (empty) outputs.
fn fleet_groups(
    planner: &PlannerArgs,
    world: Option<Dims>,
    pending: Vec<PathBuf>,
) -> Vec<(Robots, Vec<PathBuf>)> {
    let mut groups: Vec<(Robots, Vec<PathBuf>)> = Vec::new();
    for path in pending {
        let is_ron = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("ron"));
        let fleet = if planner.robots.is_none() && is_ron {
            // Like the driver's own load, a panic here must not stop the batch.
            catch_unwind(AssertUnwindSafe(|| batch::load_structure(&path, world)))
                .ok()
                .and_then(Result::ok)
                .and_then(|s| s.robots)
        } else {
            None
        };
        let robots = planner.fleet(fleet);
        match groups.iter_mut().find(|(r, _)| *r == robots) {
            Some((_, paths)) => paths.push(path),
            None => groups.push((robots, vec![path])),
        }
    }
    if groups.is_empty() {
        groups.push((planner.fleet(None), Vec::new()));
    }
    groups
}

/// Most dropped lines listed by number in the warning.
const LISTED_LINES: usize = 10;

/// `--resume` keeps only the lines of the --out file that are reports: the driver leaves the
/// others out (a line cut short by an interrupted run, say) and solves their structures again.
/// This says which lines go and why, in one warning line on stderr. Lines that are not UTF-8,
/// which the driver cannot read at all, are removed from the file here, so that they are dropped
/// like the rest instead of stopping the batch. A file that cannot be read is left to the driver
/// to report.
fn drop_unreadable_lines(out: &Path) -> Result<(), CliError> {
    let Ok(bytes) = std::fs::read(out) else {
        return Ok(());
    };
    let mut kept: Vec<&[u8]> = Vec::new();
    let mut dropped: Vec<String> = Vec::new();
    let mut not_utf8 = false;
    for (i, line) in bytes.split(|&b| b == b'\n').enumerate() {
        let line = line.strip_suffix(b"\r").unwrap_or(line);
        let why = match std::str::from_utf8(line) {
            Err(_) => {
                not_utf8 = true;
                "not UTF-8 text".to_string()
            }
            // Blank lines hold nothing to lose.
            Ok(text) if text.trim().is_empty() => continue,
            Ok(text) => match serde_json::from_str::<SolveReport>(text) {
                Ok(_) => {
                    kept.push(line);
                    continue;
                }
                Err(e) => format!("not a report: {e}"),
            },
        };
        dropped.push(format!("{} ({why})", i + 1));
    }
    if dropped.is_empty() {
        return Ok(());
    }
    let count = dropped.len();
    let more = count.saturating_sub(LISTED_LINES);
    dropped.truncate(LISTED_LINES);
    let mut listed = dropped.join(", ");
    if more > 0 {
        listed.push_str(&format!(" and {more} more"));
    }
    let (lines, their) = if count == 1 {
        ("line", "its structure is")
    } else {
        ("lines", "their structures are")
    };
    eprintln!(
        "macc: warning: {}: dropping {lines} {listed}; {their} solved again",
        out.display()
    );
    if not_utf8 {
        let text: Vec<u8> = kept
            .iter()
            .flat_map(|l| l.iter().chain(b"\n"))
            .copied()
            .collect();
        std::fs::write(out, text).map_err(|e| anyhow::anyhow!("{}: {e}", out.display()))?;
    }
    Ok(())
}
