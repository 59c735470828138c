//! The multi-robot low level (`macc-lowlevel`) behind one small interface.

use crate::pipeline::LowLevelEffort;
use macc_adg::ActionGraph;
use macc_lowlevel::{
    Fleet, LowLevelError, LowLevelOptions, LowLevelPlan, PostOptimisation, RoundSearch,
};
use macc_world::World;
use std::num::NonZeroUsize;
use std::time::Duration;

/// How a low-level run ended.
#[derive(Debug)]
pub(crate) enum LowLevelResult {
    Solved(Box<LowLevelPlan>),
    Infeasible(String),
    OutOfBudget(String),
}

/// How much the low level works on a plan.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Effort {
    /// The first plan only, without post-optimisation, with plain CBS
    /// ([`RoundSearch::plain`]): for screening candidates.
    Quick,
    /// [`PostOptimisation::default`].
    Standard,
    /// [`PostOptimisation::thorough`].
    Thorough,
}

impl From<LowLevelEffort> for Effort {
    fn from(effort: LowLevelEffort) -> Self {
        match effort {
            LowLevelEffort::Standard => Effort::Standard,
            LowLevelEffort::Thorough => Effort::Thorough,
        }
    }
}

/// Runs the low level on the ADG with at most `fleet` robots (`None`: one robot per task),
/// with the post-optimisation `effort` asks for.
/// The low level opens a `round` span per ADG round inside the `low_level` span; each
/// (sub-)round's outcome is also logged as a `round` event (tasks, robots, steps, method, seconds).
pub(crate) fn run(
    start: &World,
    graph: &ActionGraph,
    fleet: Option<NonZeroUsize>,
    time_limit: Duration,
    effort: Effort,
) -> LowLevelResult {
    let mut options = LowLevelOptions {
        fleet: fleet.map_or(Fleet::Auto, Fleet::Limited),
        post: match effort {
            Effort::Quick => None,
            Effort::Standard => Some(PostOptimisation::default()),
            Effort::Thorough => Some(PostOptimisation::thorough()),
        },
        // The screening of candidates compares graphs by their first plans: plain CBS and
        // prioritized planning make them fastest.
        round_search: match effort {
            Effort::Quick => RoundSearch::plain(),
            Effort::Standard | Effort::Thorough => RoundSearch::default(),
        },
        ..LowLevelOptions::default()
    };
    options.limits.time = time_limit;
    match macc_lowlevel::plan(start, graph, &options) {
        Ok(plan) => {
            for (i, r) in plan.rounds.iter().enumerate() {
                tracing::info!(
                    round = i,
                    tasks = r.tasks.len(),
                    robots = r.robots.len(),
                    start_step = r.start_time,
                    end_step = r.end_time,
                    cbs_nodes = r.cbs_nodes,
                    method = ?r.method,
                    seconds = r.seconds,
                    "round"
                );
            }
            LowLevelResult::Solved(Box::new(plan))
        }
        Err(e @ LowLevelError::OutOfTime { .. }) => LowLevelResult::OutOfBudget(e.to_string()),
        Err(e) => LowLevelResult::Infeasible(e.to_string()),
    }
}
