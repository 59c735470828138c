//! [`solve_in_region`]: the pipeline on the region, the expansion and the real validation, or
//! the whole world when one of them fails.

use super::{Region, RegionPolicy, RegionReport, WIDER_MARGIN, expand};
use crate::pipeline::{HighLevel, Robots, SolveOptions, validation_stage};
use crate::report::{SolveReport, Status, one_line};
use crate::soc_lower_bound;
use macc_world::{Profile, Scenario, World};
use std::time::Instant;
use tracing::info_span;

/// The report of `scenario` planned in its region, when [`crate::solve`] should plan in one
/// (RULES.md's rules, the A* high level, a fleet rather than one robot, [`RegionPolicy::Auto`]
/// and a world at least [`super::WORLD_TO_REGION`] times the region); `None` otherwise.
///
/// The region's report is kept (its stages' times and figures, its candidates and refinement)
/// with the real world's plan, figures and validation; the expansion's time is added to the low
/// level's. When the region is not solved, or its plan cannot be expanded, or the real validator
/// rejects it, a region [`WIDER_MARGIN`] cells wider is tried (`region.retried` says why), and
/// when that fails too the whole world is planned with the time left and `region.fallback` says
/// why.
pub(crate) fn solve_in_region(scenario: &Scenario, options: &SolveOptions) -> Option<SolveReport> {
    let applies = options.region == RegionPolicy::Auto
        && options.rules == Profile::Cuboid
        && matches!(options.high_level, HighLevel::AStar { .. })
        && options.robots != Robots::ONE;
    if !applies {
        return None;
    }
    let region = Region::around(scenario.dims, &scenario.goal)?;
    let started = Instant::now();
    let span = info_span!("region", dims = %region.dims, origin = %region.origin);
    let _entered = span.enter();
    let whole = SolveOptions {
        region: RegionPolicy::WholeWorld,
        ..options.clone()
    };
    let mut summary = RegionReport::new(&region);
    let first = match planned_in_region(scenario, &whole, &region, &mut summary) {
        Ok(mut report) => {
            report.region = Some(summary);
            report.time_s.total = started.elapsed().as_secs_f64();
            return Some(report);
        }
        Err(reason) => reason,
    };
    tracing::info!(reason = %first, "region plan not used: trying a wider region");
    // A wider region, in the time left: the robots' ways to the border differ there.
    let wider = Region::with_margin(scenario.dims, &scenario.goal, WIDER_MARGIN)
        .filter(|w| w.dims != region.dims);
    let fallback = match wider {
        Some(wider) => {
            let left = options.time_limit.saturating_sub(started.elapsed());
            let mut again = RegionReport::new(&wider);
            again.retried = Some(one_line(&first));
            let timed = SolveOptions {
                time_limit: left,
                ..whole.clone()
            };
            match planned_in_region(scenario, &timed, &wider, &mut again) {
                Ok(mut report) => {
                    report.region = Some(again);
                    report.time_s.total = started.elapsed().as_secs_f64();
                    return Some(report);
                }
                Err(reason) => format!("{first}; in the wider region: {reason}"),
            }
        }
        None => first,
    };
    tracing::info!(reason = %fallback, "region plan not used: planning in the whole world");
    let left = options.time_limit.saturating_sub(started.elapsed());
    let mut report = crate::solve(
        scenario,
        &SolveOptions {
            time_limit: left,
            ..whole
        },
    );
    summary.fallback = Some(one_line(&fallback));
    report.region = Some(summary);
    report.time_s.total = started.elapsed().as_secs_f64();
    Some(report)
}

/// The region's pipeline, the expansion and the real validation; the reason when one fails.
fn planned_in_region(
    scenario: &Scenario,
    whole: &SolveOptions,
    region: &Region,
    summary: &mut RegionReport,
) -> Result<SolveReport, String> {
    let inner = region.scenario(scenario);
    let mut report = crate::solve(&inner, whole);
    if report.status != Status::Solved {
        return Err(format!(
            "the region was not solved ({}: {})",
            report.status.name(),
            report.reason.as_deref().unwrap_or("no reason")
        ));
    }
    let plan = report
        .plan
        .take()
        .ok_or("the region's report has no plan")?;
    let fleet = match whole.robots {
        Robots::Auto => None,
        Robots::Limited(n) => Some(n),
    };
    let t0 = Instant::now();
    let expansion = {
        let span = info_span!("expansion");
        let _entered = span.enter();
        expand(region, &plan, fleet).map_err(|e| e.to_string())?
    };
    let secs = t0.elapsed().as_secs_f64();
    summary.shift = Some(expansion.shift);
    summary.expansion_s = Some(secs);
    report.time_s.low_level = Some(report.time_s.low_level.unwrap_or(0.0) + secs);
    let dims = scenario.dims;
    report.world = Some([dims.x(), dims.y(), dims.z()]);
    report.soc_lower_bound = Some(soc_lower_bound(dims, &scenario.goal));
    let region_validation = report.time_s.validation.unwrap_or(0.0);
    let verdict = validation_stage(
        &mut report,
        &World::empty(dims),
        &scenario.goal,
        expansion.plan,
        Profile::Cuboid,
    );
    report.time_s.validation = Some(report.time_s.validation.unwrap_or(0.0) + region_validation);
    match verdict {
        Ok(()) => Ok(report),
        Err((_, failure)) => Err(failure.reason),
    }
}
