//! `macc adg SCENARIO`: runs the high level and prints the action dependency graph's summary,
//! or the graph in Graphviz DOT.

use crate::error::CliError;
use crate::load::{self, PlannerArgs, WorldArg};
use clap::Args;
use macc_world::World;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct AdgArgs {
    /// Scenario file (.ron, .npy with --world, or heightmap .txt).
    pub scenario: PathBuf,
    #[command(flatten)]
    pub world: WorldArg,
    #[command(flatten)]
    pub planner: PlannerArgs,
    /// Print the graph in Graphviz DOT instead of its summary.
    #[arg(long, conflicts_with = "json")]
    pub dot: bool,
    /// Print the summary as one JSON object.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: AdgArgs) -> Result<(), CliError> {
    if !args.planner.also_heuristic.is_empty() {
        return Err(CliError::BadInput(anyhow::anyhow!(
            "--also-heuristic is for solve and batch: adg prints the graph of one sequence"
        )));
    }
    if args.planner.refine > 0 || args.planner.thorough {
        return Err(CliError::BadInput(anyhow::anyhow!(
            "--refine and --thorough are for solve and batch: adg prints the graph of the high level's sequence"
        )));
    }
    let scenario = load::named_scenario(&args.scenario, args.world)?;
    load::check_high_level(&args.scenario, &scenario, &args.planner)?;
    let options = args.planner.options_for(&scenario);
    // Failures name the scenario first, like those of `solve`.
    let name = &scenario.name;
    let (actions, _) = macc_driver::abstract_plan(&scenario, &options);
    let actions = actions.map_err(|(status, reason)| {
        CliError::Negative(format!("{name}: high level: {}: {reason}", status.name()))
    })?;
    // The graph `solve` plans: the interface's climb included.
    let (graph, _) = macc_driver::interface_graph(
        &World::empty(scenario.dims),
        &scenario.goal,
        &actions,
        options.robots,
        options.climb,
        Some(options.time_limit / 10),
    )
    .map_err(|e| CliError::Negative(format!("{name}: interface: {e}")))?;
    if args.dot {
        print!("{}", graph.to_dot());
    } else if args.json {
        println!("{}", serde_json::to_string(&graph.summary())?);
    } else {
        let s = graph.summary();
        println!(
            "{}: {} actions, {} edges ({} conflicts before reduction), {} rounds (largest {}), critical path {} actions / {} steps",
            scenario.name,
            s.actions,
            s.edges,
            s.conflict_edges,
            s.rounds,
            s.largest_round,
            s.critical_path,
            s.critical_path_steps
        );
    }
    Ok(())
}
