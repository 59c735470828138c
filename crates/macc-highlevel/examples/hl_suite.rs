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
        _ => HeuristicKind::Staircase,
    };
    let options = SearchOptions { heuristic, ..SearchOptions::default() };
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
                    stats.dead_ends,
                    match report { Ok(r) => format!("valid soc={}", r.sum_of_costs), Err(v) => format!("INVALID {v}") }
                );
            }
            other => println!("{name}\t{other:?}\t\t\t{:.4}\t{}\t{}", stats.seconds, stats.expanded, stats.generated),
        }
    }
}
