//! `macc validate SCENARIO PLAN [--world XxYxZ] [--json]`: replays a plan with the independent
//! validator of macc-world, from the empty world to the scenario's goal.

use crate::error::CliError;
use crate::load::{self, RulesArg, WorldArg};
use clap::Args;
use macc_world::{ValidationReport, Violation, World, validate_in};
use serde::Serialize;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct ValidateArgs {
    /// Scenario file (.ron, .npy or heightmap .txt).
    pub scenario: PathBuf,
    /// Plan file (.json or .ron, format macc-plan/1).
    pub plan: PathBuf,
    #[command(flatten)]
    pub world: WorldArg,
    #[command(flatten)]
    pub rules: RulesArg,
    /// Print the verdict as one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

/// The `--json` verdict: `{"valid":true,"makespan":..,"sum_of_costs":..,"robots_used":..}`, or
/// `{"valid":false,"violation":{..},"message":".."}`. A struct keeps the keys in this order.
#[derive(Serialize)]
struct Verdict {
    valid: bool,
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    report: Option<ValidationReport>,
    #[serde(skip_serializing_if = "Option::is_none")]
    violation: Option<Violation>,
    #[serde(skip_serializing_if = "Option::is_none")]
    message: Option<String>,
}

pub fn run(args: ValidateArgs) -> Result<(), CliError> {
    let scenario = load::scenario(&args.scenario, args.world)?;
    load::check_profile(&args.scenario, &scenario, args.rules.rules)?;
    let plan = load::plan(&args.plan)?;
    let start = World::empty(scenario.dims);
    match validate_in(args.rules.rules, &start, &scenario.goal, &plan) {
        Ok(report) => {
            if args.json {
                let out = Verdict {
                    valid: true,
                    report: Some(report),
                    violation: None,
                    message: None,
                };
                println!("{}", serde_json::to_string(&out)?);
            } else {
                println!(
                    "valid: makespan {}, sum of costs {}, robots used {}",
                    report.makespan, report.sum_of_costs, report.robots_used
                );
            }
            Ok(())
        }
        Err(violation) => {
            if args.json {
                let out = Verdict {
                    valid: false,
                    report: None,
                    message: Some(violation.to_string()),
                    violation: Some(violation.clone()),
                };
                println!("{}", serde_json::to_string(&out)?);
            }
            Err(CliError::Negative(format!("invalid: {violation}")))
        }
    }
}
