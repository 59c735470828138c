//! `macc batch PATH...`: many structures in parallel, one JSON line each, a CSV, and a summary in
//! the form of the paper's Table 1 (see `macc_driver::batch` for the rules).

use crate::error::CliError;
use crate::load::{PlannerArgs, WorldArg};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use macc_driver::batch::{self, BatchOptions, Shard, Summary};
use std::io::IsTerminal;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct BatchArgs {
    /// Structure files and folders (.ron, .npy, .txt; folders are not searched recursively).
    #[arg(required = true)]
    pub paths: Vec<PathBuf>,
    #[command(flatten)]
    pub world: WorldArg,
    #[command(flatten)]
    pub planner: PlannerArgs,
    /// Worker threads (default: the available cores).
    #[arg(long, value_name = "J", value_parser = clap::value_parser!(u16).range(1..))]
    pub jobs: Option<u16>,
    /// Write one JSON line per structure, as each finishes.
    #[arg(long, value_name = "FILE.jsonl")]
    pub out: Option<PathBuf>,
    /// Write the same figures as CSV.
    #[arg(long, value_name = "FILE.csv")]
    pub csv: Option<PathBuf>,
    /// Skip the structures already in the --out file and append to it.
    #[arg(long, requires = "out")]
    pub resume: bool,
    /// Solve only the entries K, K+N, ... of the sorted list (0 <= K < N).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<Shard>,
    /// Write each solved structure's plan to DIR/<scenario>.json.
    #[arg(long, value_name = "DIR")]
    pub plans_dir: Option<PathBuf>,
    /// Write a Chrome trace of every stage of every structure (open it in Perfetto).
    #[arg(long, value_name = "FILE.json")]
    pub trace: Option<PathBuf>,
}

pub fn run(args: BatchArgs) -> Result<(), CliError> {
    args.planner.check()?;
    let options = BatchOptions {
        paths: args.paths,
        world: args.world.world,
        solve: args.planner.options(),
        jobs: args.jobs.map_or_else(batch::default_jobs, usize::from),
        out: args.out,
        csv: args.csv,
        resume: args.resume,
        shard: args.shard,
        plans_dir: args.plans_dir,
    };
    let prepared = batch::prepare(&options)?;
    let bar = if std::io::stderr().is_terminal() {
        let bar = ProgressBar::new(prepared.pending.len() as u64);
        if let Ok(style) = ProgressStyle::with_template(
            "{bar:40} {pos}/{len} [{elapsed_precise}, eta {eta}] {msg}",
        ) {
            bar.set_style(style);
        }
        bar
    } else {
        ProgressBar::hidden()
    };
    let reports = batch::execute(&options, prepared, &|r| {
        bar.set_message(format!("{} {}", r.scenario, r.status.name()));
        bar.inc(1);
    })?;
    bar.finish_and_clear();
    print!("{}", Summary::of(&reports));
    Ok(())
}
