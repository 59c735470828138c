//! Runs the whole chain — high level, ADG, low level, independent validation — over structure
//! files and prints one line per structure.
//!
//! ```text
//! cargo run -p macc-lowlevel --release --example ll_suite -- WORLD [--robots auto|N]
//!     [--hl-time S] [--time-limit S] FILES...
//! ```
//! `WORLD` is `XxYxZ` (e.g. `10x10x5`) or `auto` (the last `_XxYxZ` of each file name).

use macc_lowlevel::{Fleet, LowLevelOptions, LowLevelOutcome, plan};
use macc_world::{Dims, Scenario, World};
use std::num::NonZeroUsize;
use std::path::Path;
use std::time::{Duration, Instant};

fn world_from_name(path: &Path) -> Option<Dims> {
    let stem = path.file_stem()?.to_str()?;
    stem.rsplit('_').find_map(|part| Dims::parse(part).ok())
}

fn usage(msg: &str) -> ! {
    eprintln!(
        "error: {msg}\nusage: ll_suite WORLD|auto [--robots auto|N] [--hl-time S] [--time-limit S] FILES..."
    );
    std::process::exit(2)
}

fn main() {
    let mut args = std::env::args().skip(1);
    let world = args.next().unwrap_or_else(|| usage("missing WORLD"));
    let fixed = if world == "auto" {
        None
    } else {
        Some(Dims::parse(&world).unwrap_or_else(|e| usage(&e.to_string())))
    };
    let mut fleet = Fleet::Auto;
    let mut hl_time = 10.0f64;
    let mut ll_time = 30.0f64;
    let mut files = Vec::new();
    while let Some(a) = args.next() {
        let mut value = |name: &str| {
            args.next()
                .unwrap_or_else(|| usage(&format!("{name} needs a value")))
        };
        match a.as_str() {
            "--robots" => {
                let v = value("--robots");
                fleet = if v == "auto" {
                    Fleet::Auto
                } else {
                    let n: usize = v
                        .parse()
                        .unwrap_or_else(|_| usage("--robots takes auto or N"));
                    Fleet::Limited(
                        NonZeroUsize::new(n).unwrap_or_else(|| usage("--robots must be > 0")),
                    )
                };
            }
            "--hl-time" => {
                hl_time = value("--hl-time")
                    .parse()
                    .unwrap_or_else(|_| usage("bad --hl-time"))
            }
            "--time-limit" => {
                ll_time = value("--time-limit")
                    .parse()
                    .unwrap_or_else(|_| usage("bad --time-limit"))
            }
            _ => files.push(a),
        }
    }
    if files.is_empty() {
        usage("no files");
    }
    println!(
        "{:<44} {:>9} {:>5} {:>6} {:>6} {:>4} {:>5} {:>8} {:>8} {:>8} {:>8}  methods",
        "structure",
        "status",
        "acts",
        "rounds",
        "robots",
        "mk",
        "soc",
        "hl_s",
        "adg_s",
        "ll_s",
        "total_s"
    );
    let (mut solved, mut total) = (0usize, 0usize);
    for f in &files {
        total += 1;
        let path = Path::new(f);
        let dims = match fixed.or_else(|| world_from_name(path)) {
            Some(d) => d,
            None => {
                println!("{f:<44} error: no world size in the name");
                continue;
            }
        };
        let scenario = match Scenario::load(path, Some(dims)) {
            Ok(s) => s,
            Err(e) => {
                println!("{f:<44} error: {e}");
                continue;
            }
        };
        let t0 = Instant::now();
        let mut hl = macc_highlevel::SearchOptions::default();
        hl.budget.time_limit = Duration::from_secs_f64(hl_time);
        let (outcome, _) = macc_highlevel::plan(dims, &scenario.goal, &hl);
        let t_hl = t0.elapsed().as_secs_f64();
        let macc_highlevel::Outcome::Solved(actions) = outcome else {
            println!("{:<44} {:>9} hl_s {t_hl:.3}", scenario.name, "hl_fail");
            continue;
        };
        let t1 = Instant::now();
        let start = World::empty(dims);
        let graph = match macc_adg::build(&start, &actions) {
            Ok(g) => g,
            Err(e) => {
                println!("{:<44} adg_fail {e}", scenario.name);
                continue;
            }
        };
        let t_adg = t1.elapsed().as_secs_f64();
        let t2 = Instant::now();
        let options = LowLevelOptions {
            fleet,
            time_limit: Duration::from_secs_f64(ll_time),
            ..LowLevelOptions::default()
        };
        let result = plan(&start, &graph, &options);
        let t_ll = t2.elapsed().as_secs_f64();
        match result {
            LowLevelOutcome::Solved(p) => {
                let valid = macc_world::validate(&start, &scenario.goal, &p.plan).is_ok();
                if valid {
                    solved += 1;
                }
                let s = &p.stats;
                println!(
                    "{:<44} {:>9} {:>5} {:>6} {:>6} {:>4} {:>5} {:>8.3} {:>8.3} {:>8.3} {:>8.3}  cbs={} prio={} seq={} nodes={}{}",
                    scenario.name,
                    if valid { "solved" } else { "INVALID" },
                    actions.len(),
                    graph.round_count(),
                    p.robots_used,
                    p.makespan,
                    p.sum_of_costs,
                    t_hl,
                    t_adg,
                    t_ll,
                    t_hl + t_adg + t_ll,
                    s.rounds_cbs,
                    s.rounds_prioritized,
                    s.rounds_sequential,
                    s.cbs_nodes,
                    if s.invalid_first_plan.is_some() {
                        " SAFETY-NET"
                    } else {
                        ""
                    }
                );
                if std::env::var_os("LL_SUITE_ROUNDS").is_some() {
                    for (r, st) in p.rounds.iter().zip(&s.per_round) {
                        println!(
                            "    round tasks {:?} method {:?} nodes {} expansions {} t {}..{} {:.3}s {}",
                            r.tasks,
                            r.method,
                            st.cbs_nodes,
                            st.low_level_expansions,
                            r.start_time,
                            r.end_time,
                            r.seconds,
                            r.fallback_reason.as_deref().unwrap_or("")
                        );
                    }
                    println!("    conflicts {:?}", s.conflicts);
                }
                if let Some(v) = &s.invalid_first_plan {
                    println!("    first plan invalid: {v}");
                }
            }
            LowLevelOutcome::Infeasible { reason } => {
                println!("{:<44} infeasible {reason}", scenario.name)
            }
            LowLevelOutcome::OutOfBudget { reason } => {
                println!("{:<44} out_of_budget {reason}", scenario.name)
            }
        }
    }
    println!("solved {solved} of {total}");
}
