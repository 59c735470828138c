//! Solves a MovingAI MAPF instance with CBS.
//!
//! `cargo run -p macc-cbs --release --example mapf -- MAP SCEN --agents K [--json]
//!  [--makespan] [--max-nodes N] [--time-limit SECONDS]`

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use macc_cbs::mapf::{MapfReport, MapfStatus, solve_mapf_files};
use macc_cbs::{Objective, SearchConfig, SearchLimits};

const USAGE: &str =
    "usage: mapf MAP SCEN --agents K [--json] [--makespan] [--max-nodes N] [--time-limit SECONDS]";

fn main() -> ExitCode {
    let mut files = Vec::new();
    let mut agents = None;
    let mut json = false;
    let mut objective = Objective::SumOfCosts;
    let mut limits = SearchLimits::default();
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        let mut value = |name: &str| args.next().ok_or_else(|| format!("{name} needs a value"));
        let parsed: Result<(), String> = match arg.as_str() {
            "--agents" => value("--agents").and_then(|v| {
                v.parse()
                    .map(|k| agents = Some(k))
                    .map_err(|_| format!("bad --agents {v:?}"))
            }),
            "--max-nodes" => value("--max-nodes").and_then(|v| {
                v.parse()
                    .map(|n| limits.max_nodes = Some(n))
                    .map_err(|_| format!("bad --max-nodes {v:?}"))
            }),
            "--time-limit" => value("--time-limit").and_then(|v| {
                v.parse::<f64>()
                    .ok()
                    .and_then(|s| Duration::try_from_secs_f64(s).ok())
                    .map(|d| limits.time = Some(d))
                    .ok_or_else(|| format!("bad --time-limit {v:?}"))
            }),
            "--json" => {
                json = true;
                Ok(())
            }
            "--makespan" => {
                objective = Objective::MakespanThenSumOfCosts;
                Ok(())
            }
            "-h" | "--help" => {
                println!("{USAGE}");
                return ExitCode::SUCCESS;
            }
            other if !other.starts_with("--") => {
                files.push(PathBuf::from(other));
                Ok(())
            }
            other => Err(format!("unknown option {other:?}")),
        };
        if let Err(e) = parsed {
            eprintln!("error: {e}\n{USAGE}");
            return ExitCode::from(2);
        }
    }
    let Ok([map, scen]) = <[PathBuf; 2]>::try_from(files) else {
        eprintln!("error: need exactly two files, MAP and SCEN\n{USAGE}");
        return ExitCode::from(2);
    };
    let Some(agents) = agents else {
        eprintln!("error: need --agents K\n{USAGE}");
        return ExitCode::from(2);
    };
    let config = SearchConfig {
        objective,
        limits,
        ..SearchConfig::default()
    };
    let report = match solve_mapf_files(&map, &scen, agents, &config) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    // Write errors (a closed pipe, say) end the program quietly instead of panicking.
    let _ = print_report(&report, json);
    ExitCode::SUCCESS
}

fn print_report(report: &MapfReport, json: bool) -> std::io::Result<()> {
    let mut out = std::io::stdout().lock();
    if json {
        let text = serde_json::to_string_pretty(report).map_err(std::io::Error::other)?;
        return writeln!(out, "{text}");
    }
    writeln!(out, "status: {:?}", report.status)?;
    if let Some(l) = report.limit {
        writeln!(out, "limit: {l:?}")?;
    }
    if let (Some(soc), Some(ms)) = (report.sum_of_costs, report.makespan) {
        writeln!(out, "sum of costs: {soc}\nmakespan: {ms}")?;
    }
    writeln!(out, "lower bound: {}", report.lower_bound)?;
    writeln!(
        out,
        "high-level nodes: {} generated, {} expanded\nlow-level: {} calls, {} expansions\ntime: {:.3} ms",
        report.high_level_generated,
        report.high_level_expanded,
        report.low_level_calls,
        report.low_level_expansions,
        report.time_ms
    )?;
    if report.status == MapfStatus::Solved {
        for (a, p) in report.paths.iter().enumerate() {
            let cells: Vec<String> = p.iter().map(|c| format!("({},{})", c.x, c.y)).collect();
            writeln!(out, "agent {a}: {}", cells.join(" "))?;
        }
    }
    Ok(())
}
