//! `macc batch`: many structures solved in parallel, one JSON line each, a CSV, and the summary in
//! the form of the paper's Table 1.
//!
//! **Inputs.** Files and folders; a folder contributes its `.ron`, `.npy` and `.txt` files (not
//! recursively), sorted by name; the arguments keep their order. The list is the same whatever the
//! thread count, and `--shard K/N` takes its entries `K, K+N, K+2N, …`, so the outputs of the `N`
//! shards concatenate to the whole suite.
//!
//! **World sizes of `.npy` files** ([`npy_world`]): `--world` if given; else, for the published
//! random suites, whose names give the *structure's* extent (`random_10x10x4_15block_n3`,
//! `struct_10x10x4_n0`, `struct_7x7x3_n2`), that extent with one more level (`10x10x5`, `7x7x4`),
//! the world they were run in; else the last `_XxYxZ` of the name (`bridge_7x7x4` → `7x7x4`, the
//! custom structures). Otherwise the structure is reported as an error asking for `--world`.
//! `.ron` files hold their world; heightmaps get `Z` = max height + 1 unless `--world` says
//! otherwise.
//!
//! **Robustness.** A structure that cannot be read (such as the published
//! `manual-solution_*.npy`, an action sequence rather than a structure) is an `error` line with
//! stage `load` and the loader's reason; a panic anywhere in one structure is caught and reported;
//! budget overruns are reported. Nothing stops the batch.
//!
//! **Determinism.** Each structure is solved on its own with the same options, so its plan does
//! not depend on `--jobs`; lines are written in completion order.
//!
//! **Provenance** ([`Provenance`]). With [`BatchOptions::provenance`] set, every JSON line
//! carries the build, the options that change results, the threads, the shard, the machine and
//! the start time of the run that wrote it, so a file (a merge of shards, a resumed run) explains
//! itself line by line; each line is still the object of RULES.md §7.
//!
//! **Stopping** ([`execute_until`]). When the caller's stop flag is raised, no structure starts;
//! those in flight finish and are written, and the [`Outcome`] counts the structures left
//! undone, which `--resume` solves later.

mod csv;
mod inputs;
mod provenance;
mod summary;

pub use csv::{CSV_HEADER, csv_row};
pub use inputs::{collect_inputs, load_structure, npy_world, scenario_name, solve_file};
pub use provenance::{Build, Provenance, utc_now};
pub use summary::{ClimbSummary, RefinementSummary, Spread, Summary};

use crate::pipeline::SolveOptions;
use crate::report::SolveReport;
use macc_world::Dims;
use rayon::prelude::*;
use std::collections::HashSet;
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

/// `--shard K/N`: the entries `K, K+N, …` of the sorted list (`0 ≤ K < N`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// K: which of the `count` shards this run takes.
    pub index: usize,
    /// N: how many shards the list is cut into.
    pub count: usize,
}

impl FromStr for Shard {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || format!("`{s}` is not a shard K/N with 0 <= K < N");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let index: usize = k.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// What a batch run does.
#[derive(Clone, Debug)]
pub struct BatchOptions {
    /// Files and folders.
    pub paths: Vec<PathBuf>,
    /// `--world`: the world of every structure.
    pub world: Option<Dims>,
    /// How each structure is solved.
    pub solve: SolveOptions,
    /// Worker threads.
    pub jobs: usize,
    /// JSON lines, one per structure, flushed as each finishes.
    pub out: Option<PathBuf>,
    /// The same figures as CSV.
    pub csv: Option<PathBuf>,
    /// Skip the structures already in `out` (and append to it).
    pub resume: bool,
    /// `--shard K/N`: solve only every N-th structure of the sorted list, from the K-th.
    pub shard: Option<Shard>,
    /// Write each solved structure's plan to `DIR/<scenario>.json`.
    pub plans_dir: Option<PathBuf>,
    /// Stamped on every JSON line written (see the module documentation).
    pub provenance: Option<Provenance>,
}

impl BatchOptions {
    /// Defaults for everything but the inputs.
    pub fn new(paths: Vec<PathBuf>) -> Self {
        BatchOptions {
            paths,
            world: None,
            solve: SolveOptions::default(),
            jobs: default_jobs(),
            out: None,
            csv: None,
            resume: false,
            shard: None,
            plans_dir: None,
            provenance: None,
        }
    }
}

/// The number of available cores (at least 1).
pub fn default_jobs() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Why a batch could not run at all (bad input: exit 2).
#[derive(Debug, thiserror::Error)]
pub enum BatchError {
    #[error("{}: no such file or folder", .0.display())]
    /// A path given on the command line does not exist.
    Missing(PathBuf),
    #[error("{}: {source}", path.display())]
    /// A file or folder cannot be read or written.
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    #[error("no .ron, .npy or .txt structures in the given paths")]
    /// The paths hold no structure files.
    Empty,
    #[error("cannot start {0} worker threads: {1}")]
    /// The worker pool cannot start: the thread count asked for and the pool's error.
    Pool(usize, String),
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> BatchError + '_ {
    move |source| BatchError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// The structures a run will solve, after `--shard` and `--resume`, and the reports already in
/// the `--out` file (when resuming).
#[derive(Debug)]
pub struct Prepared {
    /// The structure files still to solve, in sorted order.
    pub pending: Vec<PathBuf>,
    /// The reports already in the `--out` file (with `--resume`).
    pub previous: Vec<SolveReport>,
}

/// Lists the inputs, applies the shard and skips what `--resume` finds done.
pub fn prepare(options: &BatchOptions) -> Result<Prepared, BatchError> {
    let mut inputs = collect_inputs(&options.paths)?;
    if let Some(shard) = options.shard {
        inputs = inputs
            .into_iter()
            .enumerate()
            .filter(|(i, _)| i % shard.count == shard.index)
            .map(|(_, p)| p)
            .collect();
    }
    let mut previous = Vec::new();
    if options.resume
        && let Some(out) = &options.out
        && out.exists()
    {
        previous = read_reports(out)?;
        // Rewrite the file with its complete lines only, so appending never glues a new line to
        // a line cut short by an interrupted run.
        let mut text = String::new();
        for r in &previous {
            text.push_str(&r.to_json_line());
            text.push('\n');
        }
        std::fs::write(out, text).map_err(io_err(out))?;
        let done: HashSet<&str> = previous.iter().map(|r| r.scenario.as_str()).collect();
        inputs.retain(|p| !done.contains(scenario_name(p).as_str()));
    }
    Ok(Prepared {
        pending: inputs,
        previous,
    })
}

/// The reports of a JSON-lines file; lines that do not parse (e.g. cut short) are left out.
pub fn read_reports(path: &Path) -> Result<Vec<SolveReport>, BatchError> {
    let file = File::open(path).map_err(io_err(path))?;
    let mut out = Vec::new();
    for line in BufReader::new(file).lines() {
        let line = line.map_err(io_err(path))?;
        if let Ok(r) = serde_json::from_str::<SolveReport>(&line) {
            out.push(r);
        }
    }
    Ok(out)
}

struct Sinks {
    jsonl: Option<BufWriter<File>>,
    csv: Option<BufWriter<File>>,
    reports: Vec<SolveReport>,
    error: Option<BatchError>,
    undone: usize,
}

fn open_for(path: &Path, append: bool) -> Result<File, BatchError> {
    let mut o = OpenOptions::new();
    o.create(true);
    if append {
        o.append(true);
    } else {
        o.write(true).truncate(true);
    }
    o.open(path).map_err(io_err(path))
}

/// What [`execute_until`] did: every report (the previous ones of `--resume` first, then in
/// completion order, plans dropped) and how many pending structures it left undone because the
/// stop flag was raised.
#[derive(Debug)]
pub struct Outcome {
    /// Every report: the previous ones of `--resume` first, then in completion order.
    pub reports: Vec<SolveReport>,
    /// How many pending structures were left unsolved because the stop flag was raised.
    pub undone: usize,
}

/// Solves the pending structures on `options.jobs` threads, writes each line as it finishes and
/// calls `on_done` after each. Returns every report (the previous ones of `--resume` first, then
/// in completion order), plans dropped.
pub fn execute(
    options: &BatchOptions,
    prepared: Prepared,
    on_done: &(dyn Fn(&SolveReport) + Sync),
) -> Result<Vec<SolveReport>, BatchError> {
    let never = AtomicBool::new(false);
    execute_until(options, prepared, on_done, &never).map(|o| o.reports)
}

/// [`execute`], except that once `stop` is raised no further structure starts: the ones in
/// flight finish (and are written), the others are counted in [`Outcome::undone`].
pub fn execute_until(
    options: &BatchOptions,
    prepared: Prepared,
    on_done: &(dyn Fn(&SolveReport) + Sync),
    stop: &AtomicBool,
) -> Result<Outcome, BatchError> {
    let jsonl = match &options.out {
        Some(p) => Some(BufWriter::new(open_for(p, options.resume)?)),
        None => None,
    };
    let csv = match &options.csv {
        Some(p) => {
            let append = options.resume && p.metadata().is_ok_and(|m| m.len() > 0);
            let mut w = BufWriter::new(open_for(p, append)?);
            if !append {
                writeln!(w, "{CSV_HEADER}").map_err(io_err(p))?;
                w.flush().map_err(io_err(p))?;
            }
            Some(w)
        }
        None => None,
    };
    if let Some(dir) = &options.plans_dir {
        std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    }
    let sinks = Mutex::new(Sinks {
        jsonl,
        csv,
        reports: prepared.previous,
        error: None,
        undone: 0,
    });
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs.max(1))
        .build()
        .map_err(|e| BatchError::Pool(options.jobs, e.to_string()))?;
    pool.install(|| {
        prepared.pending.par_iter().for_each(|path| {
            if stop.load(Ordering::SeqCst) {
                sinks.lock().unwrap_or_else(|p| p.into_inner()).undone += 1;
                return;
            }
            let mut report = solve_file(path, options.world, &options.solve);
            report.provenance.clone_from(&options.provenance);
            let plan_error = match (&options.plans_dir, &report.plan) {
                (Some(dir), Some(plan)) if report.is_solved() => plan
                    .save(&dir.join(format!("{}.json", report.scenario)))
                    .err()
                    .map(|e| BatchError::Io {
                        path: dir.clone(),
                        source: std::io::Error::other(e.to_string()),
                    }),
                _ => None,
            };
            report.plan = None;
            let mut s = sinks.lock().unwrap_or_else(|p| p.into_inner());
            let mut result = Ok(());
            if let (Some(w), Some(p)) = (s.jsonl.as_mut(), &options.out) {
                result = writeln!(w, "{}", report.to_json_line())
                    .and_then(|()| w.flush())
                    .map_err(io_err(p));
            }
            if let (Some(w), Some(p), Ok(())) = (s.csv.as_mut(), &options.csv, &result) {
                result = writeln!(w, "{}", csv_row(&report))
                    .and_then(|()| w.flush())
                    .map_err(io_err(p));
            }
            if let Some(e) = result.err().or(plan_error)
                && s.error.is_none()
            {
                s.error = Some(e);
            }
            on_done(&report);
            s.reports.push(report);
        });
    });
    let sinks = sinks.into_inner().unwrap_or_else(|p| p.into_inner());
    match sinks.error {
        Some(e) => Err(e),
        None => Ok(Outcome {
            reports: sinks.reports,
            undone: sinks.undone,
        }),
    }
}

/// `prepare` then `execute`, without progress reports.
pub fn run(options: &BatchOptions) -> Result<Vec<SolveReport>, BatchError> {
    let prepared = prepare(options)?;
    execute(options, prepared, &|_| {})
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_parsing() {
        assert_eq!("1/3".parse::<Shard>(), Ok(Shard { index: 1, count: 3 }));
        assert!("3/3".parse::<Shard>().is_err());
        assert!("0/0".parse::<Shard>().is_err());
        assert!("x".parse::<Shard>().is_err());
    }
}
