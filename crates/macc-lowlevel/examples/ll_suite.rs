//! Runs the whole chain — high level, ADG, low level, independent validation — over structure
//! files and prints one line per structure.
//!
//! ```text
//! cargo run -p macc-lowlevel --release --example ll_suite -- WORLD [--robots auto|N]
//!     [--hl-time S] [--time-limit S] FILES...
//! ```
//! `WORLD` is `XxYxZ` (e.g. `10x10x5`) or `auto` (the last `_XxYxZ` of each file name).
//! `--no-post-optimise` turns the low level's post-optimisation off; `--no-boosts` its trip
//! boosts, `--boost-makespan M` boosts every trip from makespan M on
//! (the last trips' boosts stay on every plan);
//! `--groups N` the groups of trips re-planned together at the end (0: none); `--plans N` and `--rounds N` set
//! how many plans get it and how many rounds of it. `--cache DIR` keeps each structure's high-level sequence in `DIR/NAME.json` and reuses it on
//! later runs (for iterating on the low level alone). `--heuristic staircase|paper|zero` picks the
//! high level's estimate. Each line also gives the graph's chain estimate (`chain=`) and the sum of
//! its single-robot trips (`solo=`).

use macc_lowlevel::{
    Fleet, LowLevelError, LowLevelOptions, PostOptimisation, TripBoosts, chain_estimate, plan,
};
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
    let mut cache: Option<std::path::PathBuf> = None;
    let mut post_optimise = true;
    let mut heuristic = macc_highlevel::HeuristicKind::Staircase;
    let mut boosts = true;
    let defaults = LowLevelOptions::default();
    let default_post = PostOptimisation::default();
    let default_boosts = default_post.boosts.expect("boosts on by default");
    let mut boost_makespan = default_boosts.early_from_makespan;
    let mut plans = default_post.plans;
    let mut rounds = default_post.rounds;
    let mut round_expansions = defaults.limits.round_expansions_per_cell;
    let mut trip_groups = default_post.last_steps.trip_groups;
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
            "--cache" => cache = Some(value("--cache").into()),
            "--heuristic" => {
                heuristic = match value("--heuristic").as_str() {
                    "staircase" => macc_highlevel::HeuristicKind::Staircase,
                    "paper" => macc_highlevel::HeuristicKind::Paper,
                    "zero" => macc_highlevel::HeuristicKind::Zero,
                    _ => usage("--heuristic takes staircase, paper or zero"),
                }
            }
            "--no-post-optimise" => post_optimise = false,
            "--no-boosts" => boosts = false,
            "--boost-makespan" => {
                boost_makespan = value("--boost-makespan")
                    .parse()
                    .unwrap_or_else(|_| usage("bad --boost-makespan"))
            }
            "--plans" => {
                plans = value("--plans")
                    .parse()
                    .unwrap_or_else(|_| usage("bad --plans"))
            }
            "--round-expansions-per-cell" => {
                round_expansions = value("--round-expansions-per-cell")
                    .parse()
                    .unwrap_or_else(|_| usage("bad --round-expansions-per-cell"))
            }
            "--groups" => {
                trip_groups = value("--groups")
                    .parse()
                    .unwrap_or_else(|_| usage("bad --groups"))
            }
            "--rounds" => {
                rounds = value("--rounds")
                    .parse()
                    .unwrap_or_else(|_| usage("bad --rounds"))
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
        let cached = cache
            .as_ref()
            .map(|d| d.join(format!("{}.json", scenario.name)));
        let from_cache: Option<Vec<macc_world::BlockAction>> = cached
            .as_ref()
            .and_then(|p| std::fs::read_to_string(p).ok())
            .and_then(|s| serde_json::from_str(&s).ok());
        let actions = match from_cache {
            Some(a) => a,
            None => {
                let mut hl = macc_highlevel::SearchOptions::default();
                hl.budget.time_limit = Duration::from_secs_f64(hl_time);
                hl.heuristic = heuristic;
                let (outcome, _) = macc_highlevel::plan(dims, &scenario.goal, &hl);
                let macc_highlevel::Outcome::Solved(actions) = outcome else {
                    let t_hl = t0.elapsed().as_secs_f64();
                    println!("{:<44} {:>9} hl_s {t_hl:.3}", scenario.name, "hl_fail");
                    continue;
                };
                if let Some(p) = &cached {
                    let json = serde_json::to_string(&actions).expect("actions serialise");
                    if let Err(e) = std::fs::write(p, json) {
                        eprintln!("warning: cannot write {}: {e}", p.display());
                    }
                }
                actions
            }
        };
        let t_hl = t0.elapsed().as_secs_f64();
        let t1 = Instant::now();
        let start = World::empty(dims);
        // As the driver: one robot does the sequence in order, a fleet gets the reordered graph.
        let built = if fleet == Fleet::Limited(NonZeroUsize::MIN) {
            macc_adg::build(&start, &actions, &macc_adg::AdgOptions::default())
        } else {
            macc_adg::build(
                &start,
                &actions,
                &macc_adg::AdgOptions {
                    order: macc_adg::SequenceOrder::Reordered,
                    ..macc_adg::AdgOptions::default()
                },
            )
        };
        let graph = match built {
            Ok(g) => g,
            Err(e) => {
                println!("{:<44} adg_fail {e}", scenario.name);
                continue;
            }
        };
        let t_adg = t1.elapsed().as_secs_f64();
        let t2 = Instant::now();
        let mut options = LowLevelOptions {
            fleet,
            ..LowLevelOptions::default()
        };
        options.limits.time = Duration::from_secs_f64(ll_time);
        options.limits.round_expansions_per_cell = round_expansions;
        options.post = post_optimise.then(|| {
            let mut post = PostOptimisation {
                plans,
                rounds,
                boosts: boosts.then_some(TripBoosts {
                    early_from_makespan: boost_makespan,
                    ..default_boosts
                }),
                ..PostOptimisation::default()
            };
            post.last_steps.trip_groups = trip_groups;
            post
        });
        let result = plan(&start, &graph, &options);
        let t_ll = t2.elapsed().as_secs_f64();
        match result {
            Ok(p) => {
                let valid = macc_world::validate(&start, &scenario.goal, &p.plan).is_ok();
                if valid {
                    solved += 1;
                }
                let s = &p.stats;
                println!(
                    "{:<44} {:>9} {:>5} {:>6} {:>6} {:>4} {:>5} {:>8.3} {:>8.3} {:>8.3} {:>8.3}  chain={} solo={} cbs={} prio={} seq={} nodes={} before={:?} trips={} changes={} exp={} groups={}/{}/{}/{:.4} alt={:?}{}",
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
                    chain_estimate(&graph),
                    graph.trips().iter().map(|t| t.cost()).sum::<u64>(),
                    s.rounds_cbs,
                    s.rounds_prioritized,
                    s.rounds_sequential,
                    s.cbs_nodes,
                    s.post.before,
                    s.post.trips_replanned,
                    s.post.changes,
                    s.post.expansions,
                    s.post.trip_groups,
                    s.post.trip_group_orders,
                    s.post.trip_groups_kept,
                    s.post.trip_group_seconds,
                    s.alternative,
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
                            r.fallback_reason.map(|f| f.to_string()).unwrap_or_default()
                        );
                    }
                    println!("    conflicts {:?}", s.conflicts);
                }
                if std::env::var_os("LL_SUITE_TRIPS").is_some() {
                    // Each task: its block action's step in the plan, its ADG parents, its trip.
                    let mut step_of = vec![None; graph.len()];
                    for (r, rp) in p.plan.robots.iter().enumerate() {
                        let mut enter = 0;
                        for (t, a) in rp.actions.iter().enumerate() {
                            match a {
                                macc_world::Action::Enter { .. } => enter = t,
                                macc_world::Action::Place(_) | macc_world::Action::Pickup(_) => {
                                    let exit = t + rp.actions[t..]
                                        .iter()
                                        .position(|x| *x == macc_world::Action::Exit)
                                        .unwrap_or(0);
                                    let k = graph
                                        .actions()
                                        .iter()
                                        .position(|b| b.primitive() == *a)
                                        .unwrap_or(usize::MAX);
                                    step_of[k.min(graph.len() - 1)] = Some((r, enter, t, exit));
                                }
                                _ => {}
                            }
                        }
                    }
                    for (k, step) in step_of.iter().enumerate() {
                        let trip = &graph.trips()[k];
                        println!(
                            "    task {k:>2} {} (robot, enter, act, exit) {:?} parents {:?} adg trip {}+{}",
                            graph.actions()[k],
                            step,
                            graph.predecessors(k),
                            trip.action_step(),
                            trip.cost() - trip.action_step() as u64
                        );
                    }
                }
                if let Some(v) = &s.invalid_first_plan {
                    println!("    first plan invalid: {v}");
                }
            }
            Err(e @ LowLevelError::OutOfTime { .. }) => {
                println!("{:<44} out_of_budget {e}", scenario.name)
            }
            Err(e) => println!("{:<44} infeasible {e}", scenario.name),
        }
    }
    println!("solved {solved} of {total}");
}
