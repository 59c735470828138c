//! `macc tree HEIGHTMAP --method M`: the tree-based planner on a heightmap, checked.

use crate::error::CliError;
use clap::Args;
use macc_tree::{Heightmap, SearchOptions, TreeMethod, summarize};
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct TreeArgs {
    /// Heightmap .txt file.
    pub heightmap: PathBuf,
    /// tbt, rbr, mst, rmst or search.
    #[arg(long, value_name = "METHOD")]
    pub method: TreeMethod,
    /// Print `{method, additions, removals, operations, valid}` as one JSON object.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: TreeArgs) -> Result<(), CliError> {
    let path = args.heightmap.display();
    let goal = Heightmap::from_file(&args.heightmap)?;
    // An all-ground heightmap has nothing to build: bad input, as for `show` and `solve`, whose
    // loader rejects it with the same words.
    if goal.total_blocks() == 0 {
        return Err(CliError::BadInput(anyhow::anyhow!(
            "{path}: the structure has no blocks"
        )));
    }
    let summary = summarize(&goal, args.method, &SearchOptions::default())
        .map_err(|e| CliError::Negative(format!("{path}: {e}")))?;
    if args.json {
        println!("{}", serde_json::to_string(&summary)?);
    } else {
        println!(
            "{}: {} additions, {} removals, {} operations, valid {}",
            summary.method, summary.additions, summary.removals, summary.operations, summary.valid
        );
    }
    if summary.valid {
        Ok(())
    } else {
        Err(CliError::Negative(format!(
            "{path}: the checker rejected the tree plan"
        )))
    }
}
