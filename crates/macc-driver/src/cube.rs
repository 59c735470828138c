//! The pipeline under `--rules macc2020`: the cube planner of `macc-cube` (heightmap high
//! level, the ADG from the profile's trips, the prioritized low level with tours), then the
//! independent validator under the same profile.

use crate::pipeline::{
    Failure, Robots, SolveOptions, record_graph, scaffold_adds, timed, validation_stage,
};
use crate::report::{SolveReport, Stage, Status};
use macc_cube::{
    CubeProblem, Objective, PortfolioError, PortfolioOptions, ScheduleOptions, SequenceOptions,
    SequenceOutcome, plan_makespan_first, plan_sequence, schedule,
};
use macc_world::{Profile, Scenario, World};
use std::time::Instant;
use tracing::info_span;

pub(crate) fn run_stages(
    scenario: &Scenario,
    options: &SolveOptions,
    started: Instant,
    report: &mut SolveReport,
) -> Result<(), (Stage, Failure)> {
    let profile = Profile::Macc2020;
    let problem = CubeProblem::new(scenario.dims, &scenario.goal).map_err(|e| {
        (
            Stage::Load,
            Failure::error(format!("not a structure of the macc2020 rules: {e}")),
        )
    })?;
    report.soc_lower_bound = Some(problem.soc_lower_bound());
    report.makespan_lower_bound = problem.makespan_lower_bound();
    report.objective = Some(options.objective.name().to_string());
    let start_world = World::empty(scenario.dims);
    if options.objective == Objective::MakespanThenSumOfCosts {
        return makespan_first(scenario, options, started, &problem, report);
    }

    let (sequence, secs) = timed(
        info_span!("high_level", seconds = tracing::field::Empty),
        || {
            let search = SequenceOptions {
                time_limit: options
                    .time_limit
                    .min(SequenceOptions::default().time_limit),
                ..SequenceOptions::default()
            };
            match plan_sequence(&problem.columns, &problem.goal, &search) {
                SequenceOutcome::Solved(s) => Ok(s),
                SequenceOutcome::Infeasible { reason } => Err(Failure {
                    status: Status::Infeasible,
                    reason,
                }),
                SequenceOutcome::OutOfBudget { expansions, reason } => Err(Failure {
                    status: Status::Timeout,
                    reason: format!("no sequence after {expansions} expansions ({reason})"),
                }),
            }
        },
    );
    report.time_s.high_level = Some(secs);
    let sequence = sequence.map_err(|f| (Stage::HighLevel, f))?;
    report.high_level_expanded = Some(sequence.expansions);
    let actions = sequence.actions;
    report.abstract_actions = Some(actions.len());
    report.scaffold_blocks = Some(scaffold_adds(&actions, &scenario.goal));

    let (graph, secs) = timed(
        info_span!(
            "interface",
            actions = actions.len(),
            seconds = tracing::field::Empty
        ),
        || {
            let given = macc_adg::AdgOptions {
                profile,
                ..macc_adg::AdgOptions::default()
            };
            macc_adg::build(&start_world, &actions, &given)
                .map_err(|e| Failure::error(e.to_string()))
        },
    );
    report.time_s.interface = Some(secs);
    let graph = graph.map_err(|f| (Stage::Interface, f))?;
    record_graph(report, &graph);

    let deadline = started + options.time_limit;
    let (plan, secs) = timed(
        info_span!("low_level", robots = %options.robots, seconds = tracing::field::Empty),
        || {
            let given = ScheduleOptions {
                robots: match options.robots {
                    Robots::Auto => None,
                    Robots::Limited(n) => Some(n.get()),
                },
                objective: options.objective,
                lookahead: 1,
                visit_penalty: macc_cube::VISIT_PENALTY,
                parked_robots: 0,
                chained_pickups: 0,
            };
            schedule(&problem.columns, &graph, &given, deadline).map_err(|e| Failure {
                status: match e {
                    macc_cube::ScheduleError::TimeLimit { .. } => Status::Timeout,
                    _ => Status::Error,
                },
                reason: e.to_string(),
            })
        },
    );
    report.time_s.low_level = Some(secs);
    let plan = plan.map_err(|f| (Stage::LowLevel, f))?;

    validation_stage(report, &start_world, &scenario.goal, plan, profile)
}

/// The makespan-first planner of `macc-cube` (a portfolio of sequences and low-level orders,
/// [`plan_makespan_first`]), then the validator. Its stage times are summed over the
/// candidates.
fn makespan_first(
    scenario: &Scenario,
    options: &SolveOptions,
    started: Instant,
    problem: &CubeProblem,
    report: &mut SolveReport,
) -> Result<(), (Stage, Failure)> {
    let deadline = started + options.time_limit;
    let portfolio = PortfolioOptions {
        robots: match options.robots {
            Robots::Auto => None,
            Robots::Limited(n) => Some(n.get()),
        },
        ..PortfolioOptions::default()
    };
    let chosen = info_span!("makespan_first")
        .in_scope(|| plan_makespan_first(problem, &portfolio, deadline))
        .map_err(|e| {
            let status = match e {
                PortfolioError::Infeasible { .. } => Status::Infeasible,
                PortfolioError::TimeLimit(_) => Status::Timeout,
                PortfolioError::NoPlan(_) => Status::Error,
            };
            (
                Stage::LowLevel,
                Failure {
                    status,
                    reason: e.to_string(),
                },
            )
        })?;
    report.time_s.high_level = Some(chosen.seconds.high_level);
    report.time_s.interface = Some(chosen.seconds.interface);
    report.time_s.low_level = Some(chosen.seconds.low_level);
    report.high_level_expanded = chosen.expansions;
    report.abstract_actions = Some(chosen.actions.len());
    report.scaffold_blocks = Some(scaffold_adds(&chosen.actions, &scenario.goal));
    record_graph(report, &chosen.graph);
    report.cube_plan = Some(format!(
        "{}, {}, {} reorders, visit penalty {}, {} parked robots, {} improving moves; {} candidates",
        chosen.source,
        chosen.order,
        chosen.reorders,
        chosen.visit_penalty,
        chosen.parked_robots,
        chosen.polished,
        chosen.candidates.len()
    ));
    let start_world = World::empty(scenario.dims);
    validation_stage(
        report,
        &start_world,
        &scenario.goal,
        chosen.plan,
        Profile::Macc2020,
    )
}
