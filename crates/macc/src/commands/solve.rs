//! `macc solve SCENARIO`: the whole pipeline on one structure (RULES.md §7).

use crate::error::CliError;
use crate::load::{self, PlannerArgs, WorldArg};
use clap::Args;
use macc_driver::{SolveReport, solve};
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct SolveArgs {
    /// Scenario file (.ron, .npy with --world, or heightmap .txt).
    pub scenario: PathBuf,
    #[command(flatten)]
    pub world: WorldArg,
    #[command(flatten)]
    pub planner: PlannerArgs,
    /// Write the plan (when solved) to this file (.json or .ron).
    #[arg(long, value_name = "FILE")]
    pub plan_out: Option<PathBuf>,
    /// Write the scenario the plan is for (RON; the input, or the enlarged world of the tree
    /// high level with the goal moved), so that `macc validate` can replay the plan.
    #[arg(long, value_name = "FILE.ron")]
    pub scenario_out: Option<PathBuf>,
    /// Write an HTML 3D view of the plan (when solved).
    #[arg(long, value_name = "FILE.html")]
    pub view: Option<PathBuf>,
    /// Print the report as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Write a Chrome trace of the stages (open it in Perfetto).
    #[arg(long, value_name = "FILE.json")]
    pub trace: Option<PathBuf>,
}

pub fn run(args: SolveArgs) -> Result<(), CliError> {
    args.planner.check()?;
    let scenario = load::named_scenario(&args.scenario, args.world)?;
    load::check_profile(&args.scenario, &scenario, args.planner.rules.rules)?;
    load::check_high_level(&args.scenario, &scenario, &args.planner)?;
    let report = solve(&scenario, &args.planner.options_for(&scenario));
    if args.json {
        println!("{}", report.to_json_line());
    } else {
        print!("{}", human(&report));
    }
    if let Some(plan) = report.plan.as_ref().filter(|_| report.is_solved()) {
        let scenario = report.solved_scenario.as_ref().unwrap_or(&scenario);
        if let Some(path) = &args.plan_out {
            plan.save(path)?;
        }
        if let Some(path) = &args.scenario_out {
            std::fs::write(path, macc_driver::generate::to_ron(scenario))
                .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        }
        if let Some(path) = &args.view {
            let rules = args.planner.rules.rules;
            let timeline = macc_driver::timeline::timeline_with(scenario, plan, rules)?;
            macc_view::write_html(&timeline, path)?;
        }
    }
    if report.is_solved() {
        Ok(())
    } else {
        let stage = report.stage.map_or("?", |s| s.name());
        let reason = report.reason.as_deref().unwrap_or("no reason given");
        let message = format!(
            "{}: {} in {stage}: {reason}",
            report.scenario,
            report.status.name()
        );
        Err(CliError::Negative(message))
    }
}

fn opt<T: ToString>(v: Option<T>) -> String {
    v.map_or_else(|| "-".to_string(), |v| v.to_string())
}

fn secs(v: Option<f64>) -> String {
    v.map_or_else(|| "-".to_string(), |v| format!("{v:.3} s"))
}

/// The human summary: what was solved, its figures, the time per stage.
pub fn human(r: &SolveReport) -> String {
    let mut out = format!("{}: {}", r.scenario, r.status.name());
    if let Some(stage) = r.stage {
        out.push_str(&format!(" in {}", stage.name()));
    }
    if let Some(reason) = &r.reason {
        out.push_str(&format!(" ({reason})"));
    }
    out.push('\n');
    if let Some(note) = &r.note {
        out.push_str(&format!("  note: {note}\n"));
    }
    out.push_str(&format!(
        "  world {}, {} goal blocks, {} abstract actions ({} scaffold), ADG rounds {} (largest {}), critical path {}\n",
        opt(r.world.map(|[x, y, z]| format!("{x}x{y}x{z}"))),
        opt(r.goal_blocks),
        opt(r.abstract_actions),
        opt(r.scaffold_blocks),
        opt(r.rounds),
        opt(r.largest_round),
        opt(r.critical_path),
    ));
    out.push_str(&format!(
        "  robots used {}, makespan {}, sum of costs {} (lower bound {}), valid {}\n",
        opt(r.robots_used),
        opt(r.makespan),
        opt(r.sum_of_costs),
        opt(r.soc_lower_bound),
        opt(r.valid),
    ));
    out.push_str(&format!(
        "  time: high level {}, interface {}, low level {}, validation {}, total {}\n",
        secs(r.time_s.high_level),
        secs(r.time_s.interface),
        secs(r.time_s.low_level),
        secs(r.time_s.validation),
        secs(Some(r.time_s.total)),
    ));
    if let Some(candidates) = &r.candidates {
        let each: Vec<String> = candidates
            .iter()
            .map(|c| {
                let outcome = match (c.status, c.makespan, c.sum_of_costs) {
                    (macc_driver::Status::Solved, Some(m), Some(s)) => {
                        format!("makespan {m}, sum of costs {s}")
                    }
                    (status, ..) => status.name().to_string(),
                };
                let mark = if c.chosen { " (reported)" } else { "" };
                format!(
                    "{} {outcome}, {}{mark}",
                    c.heuristic,
                    secs(Some(c.time_s.total))
                )
            })
            .collect();
        out.push_str(&format!(
            "  heuristics (times above are their sums): {}\n",
            each.join("; ")
        ));
    }
    if let Some(f) = &r.refinement {
        let kept = if f.kept.is_empty() {
            String::new()
        } else {
            let names: Vec<&str> = f.kept.iter().map(|k| k.name()).collect();
            format!(" ({})", names.join(", "))
        };
        out.push_str(&format!(
            "  refinement: {} moved sequences planned in full ({} screened out by their quick plans, {} not executable, {} in an order planned already), {} kept{kept}, from makespan {}, sum of costs {}; {} climbs; stopped: {}, {}\n",
            f.evaluated,
            f.screened_out,
            f.not_executable,
            f.same_order,
            f.kept.len(),
            f.makespan_before,
            f.sum_of_costs_before,
            f.climbs,
            f.stopped.words(),
            secs(Some(f.seconds)),
        ));
    }
    out
}
