//! `macc mapf MAP SCEN --agents K`: plain MAPF with the CBS crate on MovingAI files.

use crate::error::CliError;
use clap::Args;
use macc_cbs::mapf::{MapfStatus, solve_mapf_files};
use macc_cbs::{Limits, Objective};
use std::path::PathBuf;
use std::time::Duration;

#[derive(Args, Debug)]
pub struct MapfArgs {
    /// MovingAI .map file.
    pub map: PathBuf,
    /// MovingAI .scen file.
    pub scen: PathBuf,
    /// Number of agents (the first K of the scenario).
    #[arg(long, value_name = "K")]
    pub agents: usize,
    /// Time limit in seconds.
    #[arg(long, value_name = "S", default_value_t = 60.0)]
    pub time_limit: f64,
    /// What CBS minimises.
    #[arg(long, value_enum, default_value_t = ObjectiveArg::Soc)]
    pub objective: ObjectiveArg,
    /// Print the report as one JSON object.
    #[arg(long)]
    pub json: bool,
}

#[derive(clap::ValueEnum, Debug, Clone, Copy)]
pub enum ObjectiveArg {
    /// Sum of costs.
    Soc,
    /// Makespan, then sum of costs.
    Makespan,
}

pub fn run(args: MapfArgs) -> Result<(), CliError> {
    // Zero agents is a trivially "solved" empty problem, which is never what was meant.
    if args.agents == 0 {
        return Err(CliError::BadInput(anyhow::anyhow!(
            "--agents must be at least 1"
        )));
    }
    if !(0.0..1e9).contains(&args.time_limit) {
        return Err(CliError::BadInput(anyhow::anyhow!(
            "--time-limit {} is not a number of seconds",
            args.time_limit
        )));
    }
    let limits = Limits {
        time: Some(Duration::from_secs_f64(args.time_limit)),
        ..Limits::default()
    };
    let objective = match args.objective {
        ObjectiveArg::Soc => Objective::SumOfCosts,
        ObjectiveArg::Makespan => Objective::MakespanThenSumOfCosts,
    };
    let report = solve_mapf_files(&args.map, &args.scen, args.agents, limits, objective)?;
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        let opt = |v: Option<u64>| v.map_or_else(|| "-".to_string(), |v| v.to_string());
        println!(
            "{:?}: {} agents, sum of costs {}, makespan {}, nodes {} generated / {} expanded, low level {} calls / {} expansions, {:.1} ms",
            report.status,
            report.agents,
            opt(report.sum_of_costs),
            opt(report.makespan),
            report.high_level_generated,
            report.high_level_expanded,
            report.low_level_calls,
            report.low_level_expansions,
            report.time_ms,
        );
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
