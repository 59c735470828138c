//! The post-optimisation of a finished plan: rounds of trip re-planning (block actions earlier,
//! plain passes, trip merges), then trip boosts; each result kept only if the plan validates
//! with a lower (makespan, sum of costs). [`last_steps`] holds what runs on the plan to be
//! returned only.

mod last_steps;

pub(crate) use last_steps::{LastStepsRun, last_steps};

use crate::trip_replanning::{self, ActionSteps, Aim, Budget, Pass, ReplanStats, SpareCore};
use crate::{LowLevelPlan, PlanKey, PostOptimisation};
use macc_world::{Block, Plan, World};
use std::time::Instant;

/// Plain passes of trip re-planning over the whole plan in one round (a pass that changes
/// nothing ends them).
const PLAIN_PASSES: usize = 2;

/// Up to [`PostOptimisation::rounds`] rounds of [`post_optimise`], until one gains nothing,
/// then the trip boosts ([`PostOptimisation::boosts`]); `spare`: a second thread may help
/// with the trip re-planning.
pub(crate) fn post_optimise_rounds(
    start: &World,
    goal: &[Block],
    mut done: LowLevelPlan,
    budget: Budget,
    options: &PostOptimisation,
    spare: SpareCore,
) -> LowLevelPlan {
    let pass = Pass {
        start,
        goal,
        budget,
        spare,
    };
    for _ in 0..options.rounds.get() {
        let before = done.key();
        done = post_optimise(&pass, done, &[]);
        if done.key() == before {
            break;
        }
    }
    // Then trip boosts, and if one helped the usual passes again (kept only if better, so
    // never worse than without): block actions earlier, then the trips that end last.
    if let Some(t) = options.boosts {
        let boosts: Vec<Aim> = [
            (Aim::EarlierActions, t.early_from_makespan),
            (Aim::LowerKey, t.late_from_makespan),
        ]
        .into_iter()
        .filter(|&(_, from)| done.makespan >= from)
        .map(|(aim, _)| aim)
        .collect();
        if !boosts.is_empty() {
            done = post_optimise(&pass, done, &boosts);
        }
    }
    done
}

/// One round of trip re-planning over a validated plan (see `trip_replanning/`): first the
/// trip boosts `boosts` (if any, in that order; the round stops there unless one helped), then
/// one pass that moves block actions as early as the rest allows (so later ones can follow;
/// the makespan never gets worse, the sum of costs may), plain passes, trip merges, and one
/// more plain pass. The result is kept only if it validates and its (makespan, sum of costs)
/// is lower.
fn post_optimise(pass: &Pass, mut done: LowLevelPlan, boosts: &[Aim]) -> LowLevelPlan {
    let deadline = pass.budget.deadline;
    if Instant::now() >= deadline {
        done.stats.time_limit_reached = true;
        return done;
    }
    let _span = tracing::info_span!(
        "post_optimise",
        boosts = ?boosts,
        makespan = done.makespan,
        alternative = ?done.stats.alternative
    )
    .entered();
    let mut plan = done.plan.clone();
    let mut stats = Vec::new();
    if !boosts.is_empty() {
        // Trip boosts alone (the plain passes gave all they could before); the usual passes
        // follow only if one helped.
        let mut helped = false;
        for &aim in boosts {
            let (boosted, s) = trip_replanning::boost_pass(pass, plan, aim);
            plan = boosted;
            helped |= s.changes > 0;
            stats.push(s);
        }
        if !helped {
            return done;
        }
    }
    let (plan, s) = trip_replanning::replan_passes(pass, plan, Aim::EarlierActions, 1);
    stats.push(s);
    let (plan, s) = trip_replanning::replan_passes(pass, plan, Aim::LowerKey, PLAIN_PASSES);
    stats.push(s);
    // Last: merge trips (place, then walk on to a pick-up, or carry a picked-up block on to
    // its next place), then one plain pass for the others.
    let (mut plan, merges) = trip_replanning::merge_trips(pass, plan, ActionSteps::Fixed);
    if merges.changes > 0 {
        let (again, s) = trip_replanning::replan_passes(pass, plan, Aim::LowerKey, 1);
        plan = again;
        stats.push(s);
    }
    stats.push(merges);
    done.stats.time_limit_reached |= Instant::now() >= deadline;
    for s in stats {
        add_counts(&mut done, &s);
    }
    keep_if_better(pass.start, pass.goal, &mut done, plan);
    done
}

/// Adds the counts of a pass to the plan's post-optimisation counters.
fn add_counts(done: &mut LowLevelPlan, s: &ReplanStats) {
    let post = &mut done.stats.post;
    post.trips_replanned += s.trips_replanned;
    post.changes += s.changes;
    post.expansions += s.expansions;
}

/// Makes `plan` the plan of `done` if it validates with a lower (makespan, sum of costs), with
/// its figures (a merge can leave a robot with nothing to do) and the old key remembered as the
/// one before the post-optimisation.
fn keep_if_better(start: &World, goal: &[Block], done: &mut LowLevelPlan, plan: Plan) {
    let key = PlanKey::of(&plan);
    if key < done.key() && macc_world::validate(start, goal, &plan).is_ok() {
        remember_before(done);
        (done.makespan, done.sum_of_costs) = (key.makespan, key.sum_of_costs);
        done.robots_used = plan.robots_used();
        done.plan = plan;
    }
}

/// Records the plan's key as the one before the post-optimisation, unless there is one.
fn remember_before(done: &mut LowLevelPlan) {
    if done.stats.post.before.is_none() {
        done.stats.post.before = Some(done.key());
    }
}
