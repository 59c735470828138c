//! Runs the high level over scenario files and prints one line per structure:
//! `cargo run --release -p macc-highlevel --example hl_suite -- 10x10x5 FILES...`
//! (a world of `auto` takes it from the file name's last `_XxYxZ`).

use macc_highlevel::{HeuristicKind, Outcome, SearchOptions, plan, single_robot_plan};
use macc_world::{Dims, Scenario, World, validate};
use std::path::Path;

fn main() {
    let mut args = std::env::args().skip(1);
    let world = args.next().expect("world size or auto");
    let heuristic = match std::env::var("MACC_HEURISTIC").as_deref() {
        Ok("paper") => HeuristicKind::Paper,
        Ok("zero") => HeuristicKind::Zero,
        Ok("pose") => HeuristicKind::PoseStaircase,
        _ => HeuristicKind::Staircase,
    };
    let mode = match std::env::var("MACC_WEIGHT").ok().and_then(|w| w.parse::<f64>().ok()) {
        Some(w) if w > 50.0 => macc_highlevel::SearchMode::Greedy,
        Some(w) => macc_highlevel::SearchMode::Weighted(w),
        None => macc_highlevel::SearchMode::AStar,
    };
    let mut options = SearchOptions { heuristic, mode, ..SearchOptions::default() };
    if std::env::var_os("MACC_WEIGHT").is_some() {
        options.passes.clear();
    }
    if let Some(t) = std::env::var("MACC_TIME").ok().and_then(|t| t.parse::<f64>().ok()) {
        options.budget.time_limit = std::time::Duration::from_secs_f64(t);
    }
    for file in args {
        let path = Path::new(&file);
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let dims = if world == "auto" {
            Dims::parse(name.rsplit('_').next().unwrap()).unwrap()
        } else {
            Dims::parse(&world).unwrap()
        };
        let scenario = match Scenario::load(path, Some(dims)) {
            Ok(s) => s,
            Err(e) => {
                println!("{name}\terror\t{e}");
                continue;
            }
        };
        let (outcome, stats) = plan(scenario.dims, &scenario.goal, &options);
        match outcome {
            Outcome::Solved(actions) => {
                if std::env::var_os("MACC_HL_PRINT").is_some() {
                    for a in &actions {
                        println!("  {a}");
                    }
                }
                let start = World::empty(scenario.dims);
                let plan = single_robot_plan(&start, &actions).expect("executable");
                let report = validate(&start, &scenario.goal, &plan);
                let removes = actions.iter().filter(|a| matches!(a, macc_world::BlockAction::Remove(_))).count();
                println!(
                    "{name}\tsolved\t{}\t{}\t{:.4}\t{}\t{}\t{}\t{}\t{}",
                    actions.len(),
                    removes,
                    stats.seconds,
                    stats.expanded,
                    stats.generated,
                    stats.duplicates,
                    format!("{} passes={}", stats.dead_ends, stats.passes),
                    match report { Ok(r) => format!("valid soc={}", r.sum_of_costs), Err(v) => format!("INVALID {v}") }
                );
            }
            other => println!("{name}\t{other:?}\t\t\t{:.4}\t{}\t{}", stats.seconds, stats.expanded, stats.generated),
        }
    }
}
