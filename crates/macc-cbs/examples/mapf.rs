//! Solves a MovingAI MAPF instance with CBS.
//!
//! `cargo run -p macc-cbs --release --example mapf -- MAP SCEN --agents K [--json]
//!  [--makespan] [--max-nodes N] [--time-limit SECONDS]`

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use macc_cbs::mapf::{MapfStatus, solve_mapf_files};
use macc_cbs::{Limits, Objective};

const USAGE: &str =
    "usage: mapf MAP SCEN --agents K [--json] [--makespan] [--max-nodes N] [--time-limit SECONDS]";

fn main() -> ExitCode {
    let mut files = Vec::new();
    let mut agents = None;
    let mut json = false;
    let mut objective = Objective::SumOfCosts;
    let mut limits = Limits::default();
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
    let ([map, scen], Some(agents)) = (
        <[PathBuf; 2]>::try_from(files).unwrap_or_else(|_| [PathBuf::new(), PathBuf::new()]),
        agents,
    ) else {
        eprintln!("error: need MAP, SCEN and --agents\n{USAGE}");
        return ExitCode::from(2);
    };
    if map.as_os_str().is_empty() {
        eprintln!("error: need exactly two files, MAP and SCEN\n{USAGE}");
        return ExitCode::from(2);
    }
    let report = match solve_mapf_files(&map, &scen, agents, limits, objective) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    if json {
        match serde_json::to_string_pretty(&report) {
            Ok(s) => println!("{s}"),
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::FAILURE;
            }
        }
    } else {
        println!("status: {:?}", report.status);
        if let Some(l) = report.limit {
            println!("limit: {l:?}");
        }
        if let (Some(soc), Some(ms)) = (report.sum_of_costs, report.makespan) {
            println!("sum of costs: {soc}\nmakespan: {ms}");
        }
        println!(
            "high-level nodes: {} generated, {} expanded\nlow-level: {} calls, {} expansions\ntime: {:.3} ms",
            report.high_level_generated,
            report.high_level_expanded,
            report.low_level_calls,
            report.low_level_expansions,
            report.time_ms
        );
        if report.status == MapfStatus::Solved {
            for (a, p) in report.paths.iter().enumerate() {
                let cells: Vec<String> = p.iter().map(|c| format!("({},{})", c.x, c.y)).collect();
                println!("agent {a}: {}", cells.join(" "));
            }
        }
    }
    ExitCode::SUCCESS
}
