//! `macc show SCENARIO [--world XxYxZ]`: the goal structure printed layer by layer.

use crate::error::CliError;
use crate::load::{self, WorldArg};
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct ShowArgs {
    /// Scenario file (.ron, .npy or heightmap .txt).
    pub scenario: PathBuf,
    #[command(flatten)]
    pub world: WorldArg,
}

pub fn run(args: ShowArgs) -> Result<(), CliError> {
    let scenario = load::scenario(&args.scenario, args.world)?;
    print!("{}", scenario.render_layers());
    Ok(())
}
