//! Runs the high level over scenario files, one line per structure (tab-separated: name, status,
//! actions, removes, seconds, expanded, generated, passes, validation):
//! `cargo run --release -p macc-highlevel --example hl_suite -- 10x10x5 FILES...`
//! A world of `auto` takes it from the file name's last `_XxYxZ`. `MACC_TIME=S` sets the time
//! budget, `MACC_HEURISTIC=paper|zero|staircase|pose` the estimate, `MACC_PRINT=1` prints the
//! actions.

use macc_highlevel::{HeuristicKind, Outcome, SearchOptions, plan, single_robot_plan};
use macc_world::{BlockAction, Dims, Scenario, World, validate};
use std::path::Path;

fn main() {
    let mut args = std::env::args().skip(1);
    let Some(world) = args.next() else {
        eprintln!("usage: hl_suite WORLD|auto FILES...");
        std::process::exit(2);
    };
    let heuristic = match std::env::var("MACC_HEURISTIC").as_deref() {
        Ok("paper") => HeuristicKind::Paper,
        Ok("zero") => HeuristicKind::Zero,
        Ok("pose") => HeuristicKind::PoseStaircase,
        _ => HeuristicKind::Staircase,
    };
    let mut options = SearchOptions {
        heuristic,
        ..SearchOptions::default()
    };
    if let Some(t) = std::env::var("MACC_TIME")
        .ok()
        .and_then(|t| t.parse::<f64>().ok())
    {
        options.budget.time_limit = std::time::Duration::from_secs_f64(t);
    }
    // MACC_PASS=focus:weight:expansions[:pose],... runs these passes instead of the default
    // portfolio; MACC_IMPROVE=N sets the improvement pass's expansions (0: none).
    if let Ok(spec) = std::env::var("MACC_PASS") {
        options.strategy =
            macc_highlevel::Strategy::Portfolio(spec.split(',').map(parse_pass).collect());
    }
    if let Some(n) = std::env::var("MACC_IMPROVE")
        .ok()
        .and_then(|n| n.parse::<usize>().ok())
    {
        options.improvement_expansions = n;
    }
    for file in args {
        let path = Path::new(&file);
        let name = path
            .file_stem()
            .unwrap_or_default()
            .to_string_lossy()
            .into_owned();
        let dims = if world == "auto" {
            Dims::parse(name.rsplit('_').next().unwrap_or(""))
        } else {
            Dims::parse(&world)
        };
        let scenario = match dims
            .map_err(|e| e.to_string())
            .and_then(|d| Scenario::load(path, Some(d)).map_err(|e| e.to_string()))
        {
            Ok(s) => s,
            Err(e) => {
                println!("{name}\terror\t{e}");
                continue;
            }
        };
        let cpu_before = thread_cpu_seconds();
        let (outcome, stats) = plan(scenario.dims, &scenario.goal, &options);
        let cpu = thread_cpu_seconds() - cpu_before;
        let Outcome::Solved(actions) = outcome else {
            println!(
                "{name}\t{outcome:?}\t\t\t{:.4}\t{}\t{}\tpasses={}\tcpu={cpu:.4}\troot_h={}",
                stats.seconds, stats.expanded, stats.generated, stats.passes, stats.root_estimate
            );
            continue;
        };
        if std::env::var_os("MACC_PRINT").is_some() {
            actions.iter().for_each(|a| println!("  {a}"));
        }
        let start = World::empty(scenario.dims);
        let verdict = match single_robot_plan(&start, &actions)
            .map(|p| validate(&start, &scenario.goal, &p))
        {
            Ok(Ok(r)) => format!("valid soc={}", r.sum_of_costs),
            Ok(Err(v)) => format!("INVALID {v}"),
            Err(e) => format!("INVALID {e}"),
        };
        let removes = actions
            .iter()
            .filter(|a| matches!(a, BlockAction::Remove(_)))
            .count();
        println!(
            "{name}\tsolved\t{}\t{removes}\t{:.4}\t{}\t{}\tpasses={}\t{verdict}\tcpu={cpu:.4}\troot_h={}\timproved={}",
            actions.len(),
            stats.seconds,
            stats.expanded,
            stats.generated,
            stats.passes,
            stats.root_estimate,
            stats.improved
        );
    }
}

/// `focus:weight:expansions[:pose]`; a weight above 50 is greedy, at most 1 is A*.
fn parse_pass(spec: &str) -> macc_highlevel::Pass {
    let parts: Vec<&str> = spec.split(':').collect();
    let focus = match parts.first().copied() {
        Some("staircase") => macc_highlevel::Focus::Staircase,
        Some("cones") => macc_highlevel::Focus::UnplacedCones,
        _ => macc_highlevel::Focus::Everywhere,
    };
    let mode = match parts.get(1).and_then(|w| w.parse::<f64>().ok()) {
        Some(w) if w > 50.0 => macc_highlevel::SearchMode::Greedy,
        Some(w) if w > 1.0 => macc_highlevel::SearchMode::Weighted(w),
        _ => macc_highlevel::SearchMode::AStar,
    };
    let max_expansions = parts
        .get(2)
        .and_then(|n| n.parse().ok())
        .unwrap_or(usize::MAX);
    let heuristic = (parts.get(3) == Some(&"pose")).then_some(HeuristicKind::PoseStaircase);
    macc_highlevel::Pass {
        focus,
        heuristic,
        mode,
        max_expansions,
    }
}

/// CPU seconds this thread has run (Linux `/proc/thread-self/schedstat`; 0 elsewhere), less
/// sensitive to other processes' load than wall-clock time.
fn thread_cpu_seconds() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(0.0, |ns| ns / 1e9)
}
