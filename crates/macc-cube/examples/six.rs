//! Solves heightmaps under `macc2020` and prints one line each: the six MACC structures by
//! default (`$MACC_SHARED/suites/macc-six`, `MACC_SHARED` defaulting to `../shared`), or the
//! files given. `MACC_ROBOTS=n` limits the fleet, `MACC_OBJECTIVE=soc` ranks by sum of costs,
//! `MACC_LAYERS=r` plans the layered sequence with `r` roots instead of the heightmap search's,
//! `MACC_LOOKAHEAD=k` and `MACC_PARKED=p` set the makespan-first low level's lookahead and parked
//! robots, and `MACC_PORTFOLIO=moves` runs the whole makespan-first portfolio instead (with that
//! many local-search moves) and lists its candidates.

use macc_cube::{
    CubeProblem, Objective, ScheduleOptions, SequenceOptions, SequenceOutcome, plan_sequence,
    schedule,
};
use macc_world::{Profile, Scenario, World, validate_in};
use std::path::PathBuf;
use std::time::{Duration, Instant};

fn main() {
    let args: Vec<PathBuf> = std::env::args().skip(1).map(PathBuf::from).collect();
    let files = if args.is_empty() {
        let shared = std::env::var("MACC_SHARED").unwrap_or_else(|_| "../shared".to_string());
        let dir = PathBuf::from(shared).join("suites/macc-six");
        let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
            .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
            .map(|e| e.expect("entry").path())
            .filter(|p| p.extension().is_some_and(|e| e == "txt"))
            .collect();
        v.sort();
        v
    } else {
        args
    };
    let robots = std::env::var("MACC_ROBOTS")
        .ok()
        .and_then(|s| s.parse().ok());
    let objective: Objective = std::env::var("MACC_OBJECTIVE")
        .map(|s| s.parse().expect("makespan or soc"))
        .unwrap_or_default();
    for file in files {
        let scenario = Scenario::load(&file, None).expect("loads");
        let t0 = Instant::now();
        let problem = CubeProblem::new(scenario.dims, &scenario.goal).expect("a cube goal");
        // MACC_PORTFOLIO=moves: the makespan-first portfolio with that many polish moves, its
        // candidates listed.
        if let Some(moves) = std::env::var("MACC_PORTFOLIO")
            .ok()
            .and_then(|m| m.parse().ok())
        {
            let mut options = macc_cube::PortfolioOptions {
                robots,
                ..macc_cube::PortfolioOptions::default()
            };
            options.polish.moves = moves;
            let chosen = macc_cube::plan_makespan_first(
                &problem,
                &options,
                Instant::now() + Duration::from_secs(60),
            )
            .expect("a plan");
            for c in &chosen.candidates {
                println!(
                    "  {}, {} ({} reorders): {:?}",
                    c.source, c.order, c.reorders, c.result
                );
            }
            println!(
                "{:<16} makespan {:>3} (lb {:>3}) soc {:>4} from {}, {}, penalty {}, parked {}, polished {} in {:.2}s",
                scenario.name,
                chosen.makespan,
                problem.makespan_lower_bound().unwrap_or(0),
                chosen.sum_of_costs,
                chosen.source,
                chosen.order,
                chosen.visit_penalty,
                chosen.parked_robots,
                chosen.polished,
                t0.elapsed().as_secs_f64()
            );
            continue;
        }
        let mut options = SequenceOptions::default();
        // MACC_PASSES="w:exp,w:exp" (weights in tenths) and MACC_TIME override the defaults.
        if let Ok(passes) = std::env::var("MACC_PASSES") {
            options.passes = passes
                .split(',')
                .map(|p| {
                    let (w, e) = p.split_once(':').expect("w:exp");
                    macc_cube::SequencePass {
                        weight_tenths: w.parse().expect("weight"),
                        max_expansions: e.parse().expect("expansions"),
                    }
                })
                .collect();
        }
        if let Some(t) = std::env::var("MACC_TIME").ok().and_then(|t| t.parse().ok()) {
            options.time_limit = Duration::from_secs_f64(t);
        }
        let outcome = match std::env::var("MACC_LAYERS")
            .ok()
            .and_then(|r| r.parse().ok())
        {
            Some(roots) => match macc_cube::plan_layers(
                &problem.columns,
                &problem.goal,
                macc_cube::LayerOptions {
                    roots,
                    stairs: if std::env::var("MACC_STAIRS_FIRST").is_ok() {
                        macc_cube::StairTiming::First
                    } else {
                        macc_cube::StairTiming::PerLayer
                    },
                },
            ) {
                macc_cube::LayerOutcome::Solved(actions) => {
                    SequenceOutcome::Solved(macc_cube::CubeSequence {
                        actions,
                        trip_cost: 0,
                        expansions: 0,
                        weight_tenths: 0,
                    })
                }
                stuck => {
                    println!("{}: {stuck:?}", scenario.name);
                    continue;
                }
            },
            None => plan_sequence(&problem.columns, &problem.goal, &options),
        };
        let hl = t0.elapsed().as_secs_f64();
        let SequenceOutcome::Solved(seq) = outcome else {
            println!("{}: high level {outcome:?}", scenario.name);
            continue;
        };
        let start = World::empty(scenario.dims);
        let graph = macc_adg::build(
            &start,
            &seq.actions,
            &macc_adg::AdgOptions {
                profile: Profile::Macc2020,
                order: if std::env::var("MACC_REORDER").is_ok() {
                    macc_adg::SequenceOrder::Reordered
                } else {
                    macc_adg::SequenceOrder::AsGiven
                },
                ..macc_adg::AdgOptions::default()
            },
        )
        .expect("adg");
        let deadline = Instant::now() + Duration::from_secs(10);
        let plan = schedule(
            &problem.columns,
            &graph,
            &ScheduleOptions {
                robots,
                objective,
                lookahead: std::env::var("MACC_LOOKAHEAD")
                    .ok()
                    .and_then(|s| s.parse().ok())
                    .unwrap_or(1),
                visit_penalty: macc_cube::VISIT_PENALTY,
                parked_robots: std::env::var("MACC_PARKED")
                    .ok()
                    .and_then(|s| s.parse().ok())
                    .unwrap_or(0),
                chained_pickups: std::env::var("MACC_CHAIN")
                    .ok()
                    .and_then(|s| s.parse().ok())
                    .unwrap_or(0),
            },
            deadline,
        )
        .expect("schedule");
        let total = t0.elapsed().as_secs_f64();
        if let Ok(dir) = std::env::var("MACC_PLAN_DIR") {
            let out = PathBuf::from(dir).join(format!("{}.json", scenario.name));
            plan.save(&out).expect("plan saved");
        }
        let verdict = validate_in(Profile::Macc2020, &start, &scenario.goal, &plan);
        match verdict {
            Ok(r) => println!(
                "{:<16} rounds {:>3} actions {:>3} trips {:>4} soc {:>4} (lb {:>4}) makespan {:>3} (lb {:>3}) robots {:>3} expansions {:>6} w{} hl {:.3}s total {:.3}s",
                scenario.name,
                graph.round_count(),
                seq.actions.len(),
                seq.trip_cost,
                r.sum_of_costs,
                problem.soc_lower_bound(),
                r.makespan,
                problem.makespan_lower_bound().unwrap_or(0),
                r.robots_used,
                seq.expansions,
                seq.weight_tenths,
                hl,
                total
            ),
            Err(v) => println!("{}: INVALID {v}", scenario.name),
        }
    }
}
