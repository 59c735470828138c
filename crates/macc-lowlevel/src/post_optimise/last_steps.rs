//! The last steps, on the plan to be returned only, sharing one budget: groups of trips
//! re-planned together, then trip merges whose block actions may move.

use super::{keep_if_better, remember_before};
use crate::job_board::Threads;
use crate::trip_replanning::{self, ActionSteps, Aim, Budget, Pass, SpareCore};
use crate::{LastSteps, LowLevelPlan, MovedMerges};
use macc_world::{Block, World};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// What the last steps work with: the start world, the goal, which steps
/// ([`crate::PostOptimisation::last_steps`]), the hard deadline, and the threads the plans
/// were made on (with two, the other core is free now).
pub(crate) struct LastStepsRun<'a> {
    pub(crate) start: &'a World,
    pub(crate) goal: &'a [Block],
    pub(crate) steps: &'a LastSteps,
    pub(crate) hard: Instant,
    pub(crate) threads: Threads,
}

/// The last steps on the plan to be returned, sharing one budget: up to the hard deadline,
/// less room for one more validation like this plan's (timed here; the driver validates the
/// result again): the groups of trips ([`LastSteps::trip_groups`]), then the merges with moved
/// block actions ([`LastSteps::moved_merges`]). Nothing happens to a plan that does not
/// validate.
pub(crate) fn last_steps(mut done: LowLevelPlan, run: &LastStepsRun) -> LowLevelPlan {
    let steps = run.steps;
    let hard = run.hard;
    if (steps.trip_groups == 0 && steps.moved_merges == MovedMerges::Off) || Instant::now() >= hard
    {
        return done;
    }
    let began = Instant::now();
    let valid = macc_world::validate(run.start, run.goal, &done.plan).is_ok();
    let validation = began.elapsed();
    if !valid {
        return done;
    }
    let budget = Budget {
        deadline: hard.checked_sub(validation).unwrap_or(hard),
        validation,
        cancel: None,
    };
    // The plans are made: the other thread's core, if there is one, is free.
    let free = AtomicBool::new(run.threads == Threads::Two);
    let pass = Pass {
        start: run.start,
        goal: run.goal,
        budget,
        spare: SpareCore(Some(&free)),
    };
    if steps.trip_groups > 0 {
        done = replan_groups(&pass, done, steps.trip_groups);
    }
    if steps.moved_merges == MovedMerges::On && Instant::now() < budget.deadline {
        done = merge_with_moved_actions(&pass, done);
    }
    done
}

/// A last step, on the plan to be returned: up to `max_groups` groups of trips re-planned
/// together (see `trip_replanning::group_pass`). The plan is returned changed only if the pass
/// kept a change (each of which it validated).
fn replan_groups(pass: &Pass, mut done: LowLevelPlan, max_groups: usize) -> LowLevelPlan {
    let _span = tracing::info_span!("trip_groups", makespan = done.makespan).entered();
    let began = Instant::now();
    let (plan, s) = trip_replanning::group_pass(pass, done.plan.clone(), max_groups);
    let post = &mut done.stats.post;
    post.trip_group_seconds = began.elapsed().as_secs_f64();
    post.trip_groups = s.groups;
    post.trip_group_orders = s.orders;
    post.trip_groups_kept = s.kept;
    post.expansions += s.expansions;
    done.stats.time_limit_reached |= Instant::now() >= pass.budget.deadline;
    if s.kept > 0 {
        remember_before(&mut done);
        (done.makespan, done.sum_of_costs) = (plan.makespan(), plan.sum_of_costs());
        done.plan = plan;
    }
    done
}

/// The very last step, on the plan to be returned: trip merges whose block actions may move
/// within their windows (`trip_replanning::merge_trips` with [`ActionSteps::Movable`]), then,
/// if one was kept, one plain pass of trip re-planning. The plan is returned changed only if
/// the result validates with a lower (makespan, sum of costs).
fn merge_with_moved_actions(pass: &Pass, mut done: LowLevelPlan) -> LowLevelPlan {
    let _span = tracing::info_span!("moved_merges", makespan = done.makespan).entered();
    let began = Instant::now();
    let (plan, s) = trip_replanning::merge_trips(pass, done.plan.clone(), ActionSteps::Movable);
    done.stats.post.moved_merges = s.changes;
    done.stats.post.expansions += s.expansions;
    if s.changes > 0 {
        let (again, s2) = trip_replanning::replan_passes(pass, plan, Aim::LowerKey, 1);
        done.stats.post.expansions += s2.expansions;
        keep_if_better(pass.start, pass.goal, &mut done, again);
    }
    done.stats.post.moved_merge_seconds = began.elapsed().as_secs_f64();
    done.stats.time_limit_reached |= Instant::now() >= pass.budget.deadline;
    done
}
