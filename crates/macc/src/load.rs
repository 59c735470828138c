//! Input helpers shared by the subcommands: the `--world` option and scenario/plan loading.

use crate::error::CliError;
use clap::Args;
use macc_world::plan::Plan;
use macc_world::{Dims, Scenario};
use std::path::Path;

/// The `--world XxYxZ` option, for every subcommand that reads a scenario. `.npy` structures
/// need it; for `.ron` files it must match the file; for heightmaps it overrides the default.
#[derive(Args, Debug, Clone, Copy)]
pub struct WorldArg {
    /// World size XxYxZ (required for .npy structures, e.g. 10x10x5).
    #[arg(long, value_name = "XxYxZ", value_parser = parse_world)]
    pub world: Option<Dims>,
}

/// clap value parser: a bad size is a usage error (exit 2) with the reason from [`Dims::parse`].
fn parse_world(text: &str) -> Result<Dims, String> {
    Dims::parse(text).map_err(|e| e.to_string())
}

/// Loads a scenario by extension; every failure is bad input and names the file.
pub fn scenario(path: &Path, world: WorldArg) -> Result<Scenario, CliError> {
    Ok(Scenario::load(path, world.world)?)
}

/// Loads a plan file (`.json` or `.ron`); every failure is bad input and names the file.
pub fn plan(path: &Path) -> Result<Plan, CliError> {
    Ok(Plan::load(path)?)
}
