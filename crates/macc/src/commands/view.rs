//! `macc view SCENARIO PLAN -o plan.html`: a validated plan as a self-contained 3D HTML page.

use crate::error::CliError;
use crate::load::{self, RulesArg, WorldArg};
use clap::Args;
use macc_driver::timeline::{TimelineError, timeline_with};
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct ViewArgs {
    /// Scenario file (.ron, .npy with --world, or heightmap .txt).
    pub scenario: PathBuf,
    /// Plan file (.json or .ron).
    pub plan: PathBuf,
    #[command(flatten)]
    pub world: WorldArg,
    #[command(flatten)]
    pub rules: RulesArg,
    /// The HTML file to write.
    #[arg(short, long, value_name = "FILE.html")]
    pub output: PathBuf,
}

pub fn run(args: ViewArgs) -> Result<(), CliError> {
    let scenario = load::named_scenario(&args.scenario, args.world)?;
    let plan = load::plan(&args.plan)?;
    let timeline = match timeline_with(&scenario, &plan, args.rules.rules) {
        Ok(t) => t,
        Err(TimelineError::Invalid(v)) => {
            return Err(CliError::Negative(format!("invalid: {v}")));
        }
        Err(e) => return Err(e.into()),
    };
    macc_view::write_html(&timeline, &args.output)?;
    println!("{}", args.output.display());
    Ok(())
}
