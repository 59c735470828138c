//! `macc generate`: random test structures like the paper's (see `macc_driver::generate`).

use crate::error::CliError;
use clap::Args;
use macc_world::Dims;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct GenerateArgs {
    /// Number of structures.
    #[arg(long, value_name = "N")]
    pub count: u64,
    /// Seed; structure i of a seed is always the same.
    #[arg(long, value_name = "S", default_value_t = 0)]
    pub seed: u64,
    /// World size XxYxZ.
    #[arg(long, value_name = "XxYxZ", value_parser = parse_world)]
    pub world: Dims,
    /// Blocks per structure.
    #[arg(long, value_name = "B")]
    pub blocks: usize,
    /// Centre each structure in this larger world XxYxZ (the file is then named
    /// `…_in_<X>x<Y>x<Z>.ron`): the same structure in worlds of growing size.
    #[arg(long, value_name = "XxYxZ", value_parser = parse_world)]
    pub centre_in: Option<Dims>,
    /// Folder to write `random_<X>x<Y>x<Z>_<B>block_s<S>_n<i>.ron` into.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

fn parse_world(text: &str) -> Result<Dims, String> {
    Dims::parse(text).map_err(|e| e.to_string())
}

pub fn run(args: GenerateArgs) -> Result<(), CliError> {
    // Zero structures would "succeed" by writing nothing.
    if args.count == 0 {
        return Err(CliError::BadInput(anyhow::anyhow!(
            "--count must be at least 1"
        )));
    }
    // Blocks are disjoint, so no more than the world's cells fit; a larger count is a typo that
    // would otherwise make the generator allocate for it (or search for room that is not there).
    let cells = args.world.cell_count();
    if args.blocks > cells {
        return Err(CliError::BadInput(anyhow::anyhow!(
            "--blocks {} is more than the {cells} cells of the {} world",
            args.blocks,
            args.world
        )));
    }
    let paths = macc_driver::generate::write_suite(
        &args.out,
        args.world,
        args.blocks,
        args.seed,
        args.count,
        args.centre_in,
    )?;
    for p in &paths {
        println!("{}", p.display());
    }
    Ok(())
}
