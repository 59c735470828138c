//! `macc view SCENARIO PLAN -o plan.html`: a validated plan as a self-contained 3D HTML page.

use crate::error::CliError;
use crate::load::{self, WorldArg};
use clap::Args;
use macc_driver::timeline::{TimelineError, timeline};
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct ViewArgs {
    /// Scenario file (.ron, .npy with --world, or heightmap .txt).
    pub scenario: PathBuf,
    /// Plan file (.json or .ron).
    pub plan: PathBuf,
    #[command(flatten)]
    pub world: WorldArg,
    /// The HTML file to write.
    #[arg(short, long, value_name = "FILE.html")]
    pub output: PathBuf,
}

pub fn run(args: ViewArgs) -> Result<(), CliError> {
    let scenario = load::named_scenario(&args.scenario, args.world)?;
    let plan = load::plan(&args.plan)?;
    let timeline = match timeline(&scenario, &plan) {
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
