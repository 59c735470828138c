//! `macc mapf MAP SCEN… --agents K|FROM..TO[:STEP]`: plain MAPF with the CBS crate on MovingAI
//! files. One scenario and one K: one run, its report, and the exit code of its status. Several
//! scenarios or a range of K: an experiment as MAPF papers run them — per scenario, K increases
//! until the first run that is not solved; one JSON line per run (with `--json`), a success-rate
//! table per K at the end, and a CSV file of all runs with `--csv`.

use crate::error::CliError;
use clap::Args;
use macc_cbs::mapf::{MapfReport, MapfStatus, solve_mapf_files};
use macc_cbs::{
    Bound, Bypass, ConflictSelection, CorridorReasoning, HighLevelHeuristic, Objective,
    RectangleReasoning, SearchConfig, SearchLimits, Suboptimality, SymmetryReasoning,
};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::PathBuf;
use std::time::Duration;

#[derive(Args, Debug)]
pub struct MapfArgs {
    /// MovingAI .map file.
    pub map: PathBuf,
    /// MovingAI .scen files (one or more).
    #[arg(required = true)]
    pub scen: Vec<PathBuf>,
    /// Number of agents (the first K of each scenario), or a range `FROM..TO[:STEP]` (TO
    /// included, STEP 1 by default) run in increasing order until the first failure.
    #[arg(long, value_name = "K|FROM..TO[:STEP]")]
    pub agents: AgentCounts,
    /// Time limit per run in seconds.
    #[arg(long, value_name = "S", default_value_t = 60.0)]
    pub time_limit: f64,
    /// Memory budget per run of the search's own data, in MiB (none by default).
    #[arg(long, value_name = "MIB")]
    pub memory_limit: Option<u64>,
    /// What CBS minimises.
    #[arg(long, value_enum, default_value_t = ObjectiveArg::Soc)]
    pub objective: ObjectiveArg,
    /// Bounded-suboptimal search: the sum of costs is at most W times the proven lower bound
    /// (W = 1: optimal). Sum of costs only.
    #[arg(long, value_name = "W", default_value_t = 1.0)]
    pub suboptimality: f64,
    /// The bounded-suboptimal algorithm (with --suboptimality above 1).
    #[arg(long, value_enum, default_value_t = AlgorithmArg::Eecbs)]
    pub algorithm: AlgorithmArg,
    /// The high-level heuristic of optimal search.
    #[arg(long, value_enum, default_value_t = HeuristicArg::Wdg)]
    pub heuristic: HeuristicArg,
    /// Which conflict is split.
    #[arg(long, value_enum, default_value_t = ConflictsArg::Cardinal)]
    pub conflicts: ConflictsArg,
    /// Bypassing.
    #[arg(long, value_enum, default_value_t = SwitchArg::On)]
    pub bypass: SwitchArg,
    /// Rectangle reasoning.
    #[arg(long, value_enum, default_value_t = SwitchArg::On)]
    pub rectangle: SwitchArg,
    /// Corridor reasoning.
    #[arg(long, value_enum, default_value_t = SwitchArg::On)]
    pub corridor: SwitchArg,
    /// Print each run's report as one JSON line.
    #[arg(long)]
    pub json: bool,
    /// Write every run as one CSV row to FILE.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
}

/// The agent counts to run: one K, or an increasing range.
#[derive(Debug, Clone)]
pub struct AgentCounts(Vec<usize>);

impl std::str::FromStr for AgentCounts {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let number = |v: &str| match v.trim().parse::<usize>() {
            Ok(0) => Err(format!("--agents must be at least 1 (got {v:?})")),
            Ok(k) => Ok(k),
            Err(_) => Err(format!("{v:?} is not a number of agents")),
        };
        let Some((from, rest)) = s.split_once("..") else {
            return Ok(AgentCounts(vec![number(s)?]));
        };
        let (to, step) = match rest.split_once(':') {
            Some((to, step)) => (to, number(step)?),
            None => (rest, 1),
        };
        let (from, to) = (number(from)?, number(to)?);
        if from > to {
            return Err(format!("the range {s:?} is empty"));
        }
        Ok(AgentCounts((from..=to).step_by(step).collect()))
    }
}

#[derive(clap::ValueEnum, Debug, Clone, Copy)]
pub enum ObjectiveArg {
    /// Sum of costs.
    Soc,
    /// Makespan, then sum of costs.
    Makespan,
}

#[derive(clap::ValueEnum, Debug, Clone, Copy)]
pub enum AlgorithmArg {
    /// ECBS: focal search on conflicts at both levels.
    Ecbs,
    /// EECBS: explicit estimation at the high level.
    Eecbs,
}

#[derive(clap::ValueEnum, Debug, Clone, Copy)]
pub enum HeuristicArg {
    /// None (plain CBS).
    Zero,
    /// Cardinal conflict graph.
    Cg,
    /// Dependency graph.
    Dg,
    /// Weighted dependency graph.
    Wdg,
}

#[derive(clap::ValueEnum, Debug, Clone, Copy)]
pub enum ConflictsArg {
    /// The first conflict.
    First,
    /// Cardinal conflicts first, then semi-cardinal ones.
    Cardinal,
}

#[derive(clap::ValueEnum, Debug, Clone, Copy)]
pub enum SwitchArg {
    On,
    Off,
}

fn config(args: &MapfArgs) -> Result<SearchConfig, CliError> {
    let bad = |m: String| CliError::BadInput(anyhow::anyhow!(m));
    if !(0.0..1e9).contains(&args.time_limit) {
        return Err(bad(format!(
            "--time-limit {} is not a number of seconds",
            args.time_limit
        )));
    }
    let w = Suboptimality::new(args.suboptimality).ok_or_else(|| {
        bad(format!(
            "--suboptimality {} must be a number of at least 1",
            args.suboptimality
        ))
    })?;
    let objective = match args.objective {
        ObjectiveArg::Soc => Objective::SumOfCosts,
        ObjectiveArg::Makespan => Objective::MakespanThenSumOfCosts,
    };
    if w.factor() > 1.0 && objective != Objective::SumOfCosts {
        return Err(bad(
            "--suboptimality applies to the sum of costs only".to_string()
        ));
    }
    let bound = match (w.factor() > 1.0, args.algorithm) {
        (false, _) => Bound::Optimal,
        (true, AlgorithmArg::Ecbs) => Bound::Ecbs(w),
        (true, AlgorithmArg::Eecbs) => Bound::Eecbs(w),
    };
    Ok(SearchConfig {
        objective,
        bound,
        limits: SearchLimits {
            time: Some(Duration::from_secs_f64(args.time_limit)),
            memory_bytes: args.memory_limit.map(|m| m.saturating_mul(1 << 20)),
            ..SearchLimits::default()
        },
        bypass: match args.bypass {
            SwitchArg::On => Bypass::On,
            SwitchArg::Off => Bypass::Off,
        },
        conflict_selection: match args.conflicts {
            ConflictsArg::First => ConflictSelection::First,
            ConflictsArg::Cardinal => ConflictSelection::CardinalFirst,
        },
        heuristic: match args.heuristic {
            HeuristicArg::Zero => HighLevelHeuristic::Zero,
            HeuristicArg::Cg => HighLevelHeuristic::Cardinal,
            HeuristicArg::Dg => HighLevelHeuristic::Dependency,
            HeuristicArg::Wdg => HighLevelHeuristic::WeightedDependency,
        },
        symmetry: SymmetryReasoning {
            rectangle: match args.rectangle {
                SwitchArg::On => RectangleReasoning::On,
                SwitchArg::Off => RectangleReasoning::Off,
            },
            corridor: match args.corridor {
                SwitchArg::On => CorridorReasoning::On,
                SwitchArg::Off => CorridorReasoning::Off,
            },
        },
    })
}

fn opt(v: Option<u64>) -> String {
    v.map_or_else(|| "-".to_string(), |v| v.to_string())
}

fn summary(report: &MapfReport) -> String {
    format!(
        "{:?}: {} agents, sum of costs {}, lower bound {}, makespan {}, nodes {} generated / {} expanded, low level {} calls / {} expansions, {:.1} MiB, {:.1} ms",
        report.status,
        report.agents,
        opt(report.sum_of_costs),
        report.lower_bound,
        opt(report.makespan),
        report.high_level_generated,
        report.high_level_expanded,
        report.low_level_calls,
        report.low_level_expansions,
        report.peak_memory_bytes as f64 / f64::from(1 << 20),
        report.time_ms,
    )
}

pub fn run(args: MapfArgs) -> Result<(), CliError> {
    let config = config(&args)?;
    let counts = &args.agents.0;
    if args.scen.len() == 1 && counts.len() == 1 && args.csv.is_none() {
        return single(&args, &config, counts[0]);
    }
    experiment(&args, &config)
}

fn single(args: &MapfArgs, config: &SearchConfig, k: usize) -> Result<(), CliError> {
    let report = solve_mapf_files(&args.map, &args.scen[0], k, config)?;
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        println!("{}", summary(&report));
    }
    match report.status {
        MapfStatus::Solved => Ok(()),
        MapfStatus::Infeasible => Err(CliError::Negative("infeasible".to_string())),
        MapfStatus::LimitReached => Err(CliError::Negative(format!(
            "limit reached: {}",
            report
                .limit
                .map_or_else(|| "unknown".to_string(), |l| format!("{l:?}"))
        ))),
    }
}

/// One run of an experiment, as printed and written.
#[derive(serde::Serialize)]
struct Run<'a> {
    scen: String,
    k: usize,
    #[serde(flatten)]
    report: &'a MapfReport,
}

const CSV_HEADER: &str = "scen,agents,status,limit,sum_of_costs,lower_bound,makespan,high_level_generated,high_level_expanded,low_level_calls,low_level_expansions,peak_memory_bytes,time_ms";

fn experiment(args: &MapfArgs, config: &SearchConfig) -> Result<(), CliError> {
    let mut csv = match &args.csv {
        Some(path) => {
            let mut file = std::fs::File::create(path)
                .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))?;
            writeln!(file, "{CSV_HEADER}")?;
            Some(file)
        }
        None => None,
    };
    // Per K: the times of the solved runs in ms.
    let mut table: BTreeMap<usize, Vec<f64>> = BTreeMap::new();
    for scen in &args.scen {
        let mut failed = false;
        for &k in &args.agents.0 {
            let entry = table.entry(k).or_default();
            if failed {
                // Beyond the first failure every larger K counts as a failure.
                continue;
            }
            let report = solve_mapf_files(&args.map, scen, k, config)?;
            let solved = report.status == MapfStatus::Solved;
            if solved {
                entry.push(report.time_ms);
            }
            let run = Run {
                scen: scen.display().to_string(),
                k,
                report: &without_paths(&report),
            };
            if args.json {
                println!("{}", serde_json::to_string(&run)?);
            } else {
                println!("{} k={k}: {}", run.scen, summary(&report));
            }
            if let Some(file) = csv.as_mut() {
                // The names of the JSON lines.
                let name = |v: serde_json::Value| v.as_str().unwrap_or_default().to_string();
                let status = name(serde_json::to_value(report.status)?);
                let limit = report
                    .limit
                    .map(serde_json::to_value)
                    .transpose()?
                    .map_or_else(String::new, name);
                writeln!(
                    file,
                    "{},{k},{status},{limit},{},{},{},{},{},{},{},{},{:.3}",
                    run.scen,
                    opt(report.sum_of_costs),
                    report.lower_bound,
                    opt(report.makespan),
                    report.high_level_generated,
                    report.high_level_expanded,
                    report.low_level_calls,
                    report.low_level_expansions,
                    report.peak_memory_bytes,
                    report.time_ms,
                )?;
            }
            failed = !solved;
        }
    }
    let scens = args.scen.len();
    eprintln!("agents  solved  success  median time (solved)");
    for (k, times) in &table {
        let mut times = times.clone();
        times.sort_by(f64::total_cmp);
        let median = if times.is_empty() {
            "-".to_string()
        } else {
            format!("{:.1} ms", times[times.len() / 2])
        };
        eprintln!(
            "{k:>6}  {:>3}/{scens:<3} {:>6.0}%  {median}",
            times.len(),
            100.0 * times.len() as f64 / scens as f64
        );
    }
    Ok(())
}

/// A report without its paths, for experiment lines.
fn without_paths(report: &MapfReport) -> MapfReport {
    MapfReport {
        paths: Vec::new(),
        ..report.clone()
    }
}
