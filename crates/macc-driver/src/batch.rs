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

use crate::pipeline::{SolveOptions, panic_message, solve};
use crate::report::{SolveReport, Stage, Status};
use macc_world::{Dims, Scenario};
use rayon::prelude::*;
use std::collections::{BTreeMap, HashSet};
use std::fmt;
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, BufWriter, Write};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::Mutex;

/// `--shard K/N`: the entries `K, K+N, …` of the sorted list (`0 ≤ K < N`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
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

/// What a batch run does.
#[derive(Clone, Debug)]
pub struct BatchOptions {
    /// Files and folders.
    pub paths: Vec<PathBuf>,
    /// `--world`: the world of every structure.
    pub world: Option<Dims>,
    pub solve: SolveOptions,
    /// Worker threads.
    pub jobs: usize,
    /// JSON lines, one per structure, flushed as each finishes.
    pub out: Option<PathBuf>,
    /// The same figures as CSV.
    pub csv: Option<PathBuf>,
    /// Skip the structures already in `out` (and append to it).
    pub resume: bool,
    pub shard: Option<Shard>,
    /// Write each solved structure's plan to `DIR/<scenario>.json`.
    pub plans_dir: Option<PathBuf>,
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
    Missing(PathBuf),
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("no .ron, .npy or .txt structures in the given paths")]
    Empty,
    #[error("cannot start {0} worker threads: {1}")]
    Pool(usize, String),
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> BatchError + '_ {
    move |source| BatchError::Io {
        path: path.to_path_buf(),
        source,
    }
}

const EXTENSIONS: [&str; 3] = ["ron", "npy", "txt"];

/// The structure files of `paths`: files as given, folders expanded (non-recursively, sorted).
pub fn collect_inputs(paths: &[PathBuf]) -> Result<Vec<PathBuf>, BatchError> {
    let mut out = Vec::new();
    for path in paths {
        if path.is_dir() {
            let mut files = Vec::new();
            for entry in std::fs::read_dir(path).map_err(io_err(path))? {
                let p = entry.map_err(io_err(path))?.path();
                let ext = p
                    .extension()
                    .map(|e| e.to_string_lossy().to_ascii_lowercase());
                if p.is_file() && ext.is_some_and(|e| EXTENSIONS.contains(&e.as_str())) {
                    files.push(p);
                }
            }
            files.sort();
            out.extend(files);
        } else if path.exists() {
            out.push(path.clone());
        } else {
            return Err(BatchError::Missing(path.clone()));
        }
    }
    if out.is_empty() {
        return Err(BatchError::Empty);
    }
    Ok(out)
}

/// The scenario name of a file: its name without the extension.
pub fn scenario_name(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// The world of a `.npy` structure from its file name (see the module documentation).
pub fn npy_world(name: &str) -> Option<Dims> {
    let sizes: Vec<Dims> = name
        .split('_')
        .filter_map(|part| {
            let nums: Vec<i64> = part
                .split('x')
                .map(|n| n.parse::<i64>().ok())
                .collect::<Option<_>>()?;
            match nums[..] {
                [x, y, z] => Dims::new(x, y, z).ok(),
                _ => None,
            }
        })
        .collect();
    if (name.starts_with("random_") || name.starts_with("struct_"))
        && let Some(first) = sizes.first()
    {
        return Dims::new(
            i64::from(first.x()),
            i64::from(first.y()),
            i64::from(first.z()) + 1,
        )
        .ok();
    }
    sizes.last().copied()
}

/// Loads one structure for a batch: `--world`, else the file-name rule for `.npy`; the scenario
/// is named after the file.
pub fn load_structure(path: &Path, world: Option<Dims>) -> Result<Scenario, String> {
    let name = scenario_name(path);
    let is_npy = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("npy"));
    let world = world.or_else(|| if is_npy { npy_world(&name) } else { None });
    let mut scenario = Scenario::load(path, world).map_err(|e| e.to_string())?;
    scenario.name = name;
    Ok(scenario)
}

/// Solves one file, whatever happens: load errors and panics become error reports.
pub fn solve_file(path: &Path, world: Option<Dims>, options: &SolveOptions) -> SolveReport {
    let name = scenario_name(path);
    let robots = options.robots.to_string();
    let high = options.high_level.name().to_string();
    let attempt = catch_unwind(AssertUnwindSafe(|| {
        load_structure(path, world).map(|s| solve(&s, options))
    }));
    match attempt {
        Ok(Ok(report)) => report,
        Ok(Err(reason)) => SolveReport::load_error(&name, robots, high, reason),
        Err(payload) => SolveReport::load_error(
            &name,
            robots,
            high,
            format!(
                "internal error (panic): {}",
                panic_message(payload.as_ref())
            ),
        ),
    }
}

/// The structures a run will solve, after `--shard` and `--resume`, and the reports already in
/// the `--out` file (when resuming).
#[derive(Debug)]
pub struct Prepared {
    pub pending: Vec<PathBuf>,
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

/// The CSV header; [`csv_row`] writes the matching rows.
pub const CSV_HEADER: &str = "scenario,status,stage,reason,world,goal_blocks,robots_used,abstract_actions,\
scaffold_blocks,sum_of_costs,makespan,soc_lower_bound,valid,t_high_level_s,t_interface_s,\
t_low_level_s,t_validation_s,t_total_s,rounds,largest_round,critical_path,robots,high_level,\
high_level_expanded,rounds_cbs,rounds_prioritized,rounds_sequential";

/// One CSV row (no newline); empty cells for `null`.
pub fn csv_row(r: &SolveReport) -> String {
    fn opt<T: ToString>(v: Option<T>) -> String {
        v.map(|v| v.to_string()).unwrap_or_default()
    }
    fn secs(v: Option<f64>) -> String {
        v.map(|v| format!("{v:.6}")).unwrap_or_default()
    }
    fn quote(s: &str) -> String {
        if s.contains([',', '"', '\n']) {
            format!("\"{}\"", s.replace('"', "\"\""))
        } else {
            s.to_string()
        }
    }
    [
        quote(&r.scenario),
        r.status.name().to_string(),
        opt(r.stage.map(Stage::name)),
        quote(r.reason.as_deref().unwrap_or("")),
        opt(r.world.map(|[x, y, z]| format!("{x}x{y}x{z}"))),
        opt(r.goal_blocks),
        opt(r.robots_used),
        opt(r.abstract_actions),
        opt(r.scaffold_blocks),
        opt(r.sum_of_costs),
        opt(r.makespan),
        opt(r.soc_lower_bound),
        opt(r.valid),
        secs(r.time_s.high_level),
        secs(r.time_s.interface),
        secs(r.time_s.low_level),
        secs(r.time_s.validation),
        secs(Some(r.time_s.total)),
        opt(r.rounds),
        opt(r.largest_round),
        opt(r.critical_path),
        quote(&r.robots),
        quote(&r.high_level),
        opt(r.high_level_expanded),
        opt(r.rounds_cbs),
        opt(r.rounds_prioritized),
        opt(r.rounds_sequential),
    ]
    .join(",")
}

struct Sinks {
    jsonl: Option<BufWriter<File>>,
    csv: Option<BufWriter<File>>,
    reports: Vec<SolveReport>,
    error: Option<BatchError>,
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

/// Solves the pending structures on `options.jobs` threads, writes each line as it finishes and
/// calls `on_done` after each. Returns every report (the previous ones of `--resume` first, then
/// in completion order), plans dropped.
pub fn execute(
    options: &BatchOptions,
    prepared: Prepared,
    on_done: &(dyn Fn(&SolveReport) + Sync),
) -> Result<Vec<SolveReport>, BatchError> {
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
    });
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs.max(1))
        .build()
        .map_err(|e| BatchError::Pool(options.jobs, e.to_string()))?;
    pool.install(|| {
        prepared.pending.par_iter().for_each(|path| {
            let mut report = solve_file(path, options.world, &options.solve);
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
        None => Ok(sinks.reports),
    }
}

/// `prepare` then `execute`, without progress reports.
pub fn run(options: &BatchOptions) -> Result<Vec<SolveReport>, BatchError> {
    let prepared = prepare(options)?;
    execute(options, prepared, &|_| {})
}

/// min / median / mean / max of a sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spread {
    pub count: usize,
    pub min: f64,
    pub median: f64,
    pub mean: f64,
    pub max: f64,
}

impl Spread {
    /// `None` for an empty sample. The median of an even count is the mean of the middle two.
    pub fn of(values: impl IntoIterator<Item = f64>) -> Option<Spread> {
        let mut v: Vec<f64> = values.into_iter().collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 {
            v[n / 2]
        } else {
            (v[n / 2 - 1] + v[n / 2]) / 2.0
        };
        Some(Spread {
            count: n,
            min: v[0],
            median,
            mean: v.iter().sum::<f64>() / n as f64,
            max: v[n - 1],
        })
    }
}

/// The batch summary: counts by status and by failing stage, and Table 1 over the solved.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    pub structures: usize,
    pub by_status: BTreeMap<Status, usize>,
    /// (stage, status) of the structures that were not solved.
    pub failures: BTreeMap<(Stage, Status), usize>,
    /// Rows of Table 1 over the solved structures: (label, spread).
    pub rows: Vec<(&'static str, Option<Spread>)>,
    /// With more than one heuristic (`--also-heuristic`): how many solved structures report each
    /// heuristic's plan.
    pub reported_heuristics: BTreeMap<String, usize>,
    /// With `--refine N`, over the solved structures: how many were refined, on how many a move
    /// was kept, and the sums of (makespan, sum of costs) before and after.
    pub refinement: Option<RefinementSummary>,
    /// With a fleet and the interface's climb on, over the solved structures: how many were
    /// climbed, on how many a move was kept, and the candidate graphs built in all.
    pub climb: Option<ClimbSummary>,
}

/// The interface's climb over a batch's solved structures (see [`Summary::climb`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ClimbSummary {
    pub climbed: usize,
    pub improved: usize,
    pub builds: usize,
}

/// The refinement over a batch's solved structures (see [`Summary::refinement`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RefinementSummary {
    pub refined: usize,
    pub improved: usize,
    pub makespan_before: u64,
    pub makespan_after: u64,
    pub sum_of_costs_before: u64,
    pub sum_of_costs_after: u64,
}

impl Summary {
    pub fn of(reports: &[SolveReport]) -> Summary {
        let mut by_status = BTreeMap::new();
        let mut failures = BTreeMap::new();
        for r in reports {
            *by_status.entry(r.status).or_insert(0) += 1;
            if let (Some(stage), false) = (r.stage, r.is_solved()) {
                *failures.entry((stage, r.status)).or_insert(0) += 1;
            }
        }
        let solved: Vec<&SolveReport> = reports.iter().filter(|r| r.is_solved()).collect();
        let spread = |f: &dyn Fn(&SolveReport) -> Option<f64>| {
            Spread::of(solved.iter().filter_map(|r| f(r)))
        };
        let rows = vec![
            ("high level (s)", spread(&|r| r.time_s.high_level)),
            ("interface (s)", spread(&|r| r.time_s.interface)),
            ("low level (s)", spread(&|r| r.time_s.low_level)),
            ("validation (s)", spread(&|r| r.time_s.validation)),
            ("total (s)", spread(&|r| Some(r.time_s.total))),
            (
                "abstract actions",
                spread(&|r| r.abstract_actions.map(|v| v as f64)),
            ),
            (
                "scaffold blocks",
                spread(&|r| r.scaffold_blocks.map(|v| v as f64)),
            ),
            ("makespan", spread(&|r| r.makespan.map(|v| v as f64))),
            (
                "sum of costs",
                spread(&|r| r.sum_of_costs.map(|v| v as f64)),
            ),
            (
                "SoC lower bound",
                spread(&|r| r.soc_lower_bound.map(|v| v as f64)),
            ),
            ("robots used", spread(&|r| r.robots_used.map(|v| v as f64))),
        ];
        let mut reported_heuristics = BTreeMap::new();
        for h in solved.iter().filter_map(|r| r.heuristic.as_ref()) {
            *reported_heuristics.entry(h.clone()).or_insert(0) += 1;
        }
        let mut refinement: Option<RefinementSummary> = None;
        for r in &solved {
            let (Some(f), Some(makespan), Some(soc)) = (&r.refinement, r.makespan, r.sum_of_costs)
            else {
                continue;
            };
            let sum = refinement.get_or_insert_with(RefinementSummary::default);
            sum.refined += 1;
            sum.improved += usize::from(!f.kept.is_empty());
            sum.makespan_before += f.makespan_before as u64;
            sum.makespan_after += makespan as u64;
            sum.sum_of_costs_before += f.sum_of_costs_before;
            sum.sum_of_costs_after += soc;
        }
        let mut climb: Option<ClimbSummary> = None;
        for c in solved.iter().filter_map(|r| r.climb) {
            let sum = climb.get_or_insert_with(ClimbSummary::default);
            sum.climbed += 1;
            sum.improved += usize::from(c.kept > 0);
            sum.builds += c.builds;
        }
        Summary {
            structures: reports.len(),
            by_status,
            failures,
            rows,
            reported_heuristics,
            refinement,
            climb,
        }
    }

    pub fn solved(&self) -> usize {
        self.by_status.get(&Status::Solved).copied().unwrap_or(0)
    }
}

fn number(v: f64) -> String {
    if v == v.trunc() && v.abs() < 1e9 {
        format!("{v:.0}")
    } else if v.abs() >= 100.0 {
        format!("{v:.1}")
    } else if v.abs() >= 1.0 {
        format!("{v:.2}")
    } else {
        format!("{v:.3}")
    }
}

impl fmt::Display for Summary {
    /// A markdown table in the form of the paper's Table 1, after the counts.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let counts: Vec<String> = Status::ALL
            .iter()
            .map(|s| {
                format!(
                    "{} {}",
                    s.name(),
                    self.by_status.get(s).copied().unwrap_or(0)
                )
            })
            .collect();
        writeln!(f, "structures: {} ({})", self.structures, counts.join(", "))?;
        if !self.failures.is_empty() {
            let fails: Vec<String> = self
                .failures
                .iter()
                .map(|((stage, status), n)| format!("{} {}: {n}", stage.name(), status.name()))
                .collect();
            writeln!(f, "not solved, by stage: {}", fails.join(", "))?;
        }
        if !self.reported_heuristics.is_empty() {
            let each: Vec<String> = self
                .reported_heuristics
                .iter()
                .map(|(h, n)| format!("{h} {n}"))
                .collect();
            writeln!(f, "plans reported, by heuristic: {}", each.join(", "))?;
        }
        if let Some(r) = &self.refinement {
            writeln!(
                f,
                "refinement: a move kept on {} of {} refined; sum of makespans {} -> {}, of sums of costs {} -> {}",
                r.improved,
                r.refined,
                r.makespan_before,
                r.makespan_after,
                r.sum_of_costs_before,
                r.sum_of_costs_after
            )?;
        }
        if let Some(c) = &self.climb {
            writeln!(
                f,
                "interface climb: a move kept on {} of {} climbed ({} candidate graphs)",
                c.improved, c.climbed, c.builds
            )?;
        }
        writeln!(f, "over the {} solved:", self.solved())?;
        writeln!(f, "| | min | median | mean | max |")?;
        writeln!(f, "|---|---|---|---|---|")?;
        for (label, spread) in &self.rows {
            match spread {
                Some(s) => writeln!(
                    f,
                    "| {label} | {} | {} | {} | {} |",
                    number(s.min),
                    number(s.median),
                    number(s.mean),
                    number(s.max)
                )?,
                None => writeln!(f, "| {label} | – | – | – | – |")?,
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn npy_world_rule() {
        let d = |s: &str| npy_world(s).map(|d| d.to_string());
        assert_eq!(d("random_10x10x4_15block_n3").as_deref(), Some("10x10x5"));
        assert_eq!(d("struct_10x10x4_n0").as_deref(), Some("10x10x5"));
        assert_eq!(d("struct_7x7x3_n2").as_deref(), Some("7x7x4"));
        assert_eq!(d("bridge_7x7x4").as_deref(), Some("7x7x4"));
        assert_eq!(
            d("manual-solution_length74_brooklyn_bridge_12x18x6").as_deref(),
            Some("12x18x6")
        );
        assert_eq!(d("something"), None);
        assert_eq!(d("odd_3x4"), None);
    }

    #[test]
    fn shard_parsing() {
        assert_eq!("1/3".parse::<Shard>(), Ok(Shard { index: 1, count: 3 }));
        assert!("3/3".parse::<Shard>().is_err());
        assert!("0/0".parse::<Shard>().is_err());
        assert!("x".parse::<Shard>().is_err());
    }

    #[test]
    fn summary_counts_the_reported_heuristics() {
        let report = |status: Status, heuristic: Option<&str>| {
            let mut r = SolveReport::new("s", "auto".to_string(), "astar".to_string());
            r.status = status;
            r.valid = Some(status == Status::Solved);
            r.heuristic = heuristic.map(str::to_string);
            r
        };
        let plain = Summary::of(&[report(Status::Solved, None)]);
        assert!(plain.reported_heuristics.is_empty());
        assert!(!plain.to_string().contains("by heuristic"));
        let both = Summary::of(&[
            report(Status::Solved, Some("paper")),
            report(Status::Solved, Some("staircase")),
            report(Status::Solved, Some("paper")),
            // Not solved: its candidate is not counted.
            report(Status::Timeout, Some("staircase")),
        ]);
        assert!(
            both.to_string()
                .contains("plans reported, by heuristic: paper 2, staircase 1\n"),
            "{both}"
        );
    }

    #[test]
    fn summary_sums_the_refinement() {
        let report = |status: Status, before: (usize, u64), after: (usize, u64), kept: usize| {
            let mut r = SolveReport::new("s", "auto".to_string(), "astar".to_string());
            r.status = status;
            r.valid = Some(status == Status::Solved);
            r.makespan = Some(after.0);
            r.sum_of_costs = Some(after.1);
            r.refinement = Some(crate::Refinement {
                evaluated: 10,
                screened_out: 20,
                not_executable: 3,
                same_order: 2,
                makespan_before: before.0,
                sum_of_costs_before: before.1,
                kept: vec![macc_highlevel::MoveKind::Shift; kept],
                climbs: 2,
                stopped: crate::RefinementStop::Budget,
                seconds: 0.1,
            });
            r
        };
        let plain = Summary::of(&[SolveReport::new("s", "auto".into(), "astar".into())]);
        assert_eq!(plain.refinement, None);
        assert!(!plain.to_string().contains("refinement"));
        let summary = Summary::of(&[
            report(Status::Solved, (40, 200), (38, 202), 2),
            report(Status::Solved, (20, 90), (20, 90), 0),
            // Not solved: not counted.
            report(Status::Timeout, (10, 10), (9, 9), 1),
        ]);
        assert!(
            summary.to_string().contains(
                "refinement: a move kept on 1 of 2 refined; sum of makespans 60 -> 58, of sums of costs 290 -> 292\n"
            ),
            "{summary}"
        );
    }

    #[test]
    fn summary_counts_the_interface_climb() {
        let report = |status: Status, kept: usize| {
            let mut r = SolveReport::new("s", "auto".to_string(), "astar".to_string());
            r.status = status;
            r.climb = Some(macc_adg::ClimbStats { builds: 50, kept });
            r
        };
        let plain = Summary::of(&[SolveReport::new("s", "auto".into(), "astar".into())]);
        assert_eq!(plain.climb, None);
        assert!(!plain.to_string().contains("climb"));
        let summary = Summary::of(&[
            report(Status::Solved, 2),
            report(Status::Solved, 0),
            // Not solved: not counted.
            report(Status::Timeout, 1),
        ]);
        assert_eq!(
            summary.climb,
            Some(ClimbSummary {
                climbed: 2,
                improved: 1,
                builds: 100
            })
        );
        assert!(
            summary.to_string().contains(
                "interface climb: a move kept on 1 of 2 climbed (100 candidate graphs)\n"
            ),
            "{summary}"
        );
    }

    #[test]
    fn spread_statistics() {
        let s = Spread::of([4.0, 1.0, 3.0, 2.0]).unwrap();
        assert_eq!((s.min, s.median, s.mean, s.max), (1.0, 2.5, 2.5, 4.0));
        assert_eq!(Spread::of([7.0]).unwrap().median, 7.0);
        assert!(Spread::of([]).is_none());
    }
}
