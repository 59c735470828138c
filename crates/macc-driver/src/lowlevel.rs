//! The multi-robot low level (`macc-lowlevel`) behind one small interface.

use macc_adg::ActionGraph;
use macc_lowlevel::{Fleet, LowLevelOptions, LowLevelOutcome, LowLevelPlan};
use macc_world::World;
use std::num::NonZeroUsize;
use std::time::Duration;

/// Whether this build has the multi-robot low level (`--robots N` with N > 1, `--robots auto`).
pub const LOW_LEVEL_AVAILABLE: bool = true;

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
    /// The first plan only, without post-optimisation: for screening candidates.
    Quick,
    /// [`LowLevelOptions::default`].
    Default,
    /// [`LowLevelOptions::thorough`].
    Thorough,
}

impl Effort {
    pub(crate) fn chosen(thorough: bool) -> Self {
        if thorough {
            Effort::Thorough
        } else {
            Effort::Default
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
    let base = match effort {
        Effort::Quick => LowLevelOptions {
            post_optimise: false,
            ..LowLevelOptions::default()
        },
        Effort::Default => LowLevelOptions::default(),
        Effort::Thorough => LowLevelOptions::thorough(),
    };
    let options = LowLevelOptions {
        fleet: fleet.map_or(Fleet::Auto, Fleet::Limited),
        time_limit,
        ..base
    };
    match macc_lowlevel::plan(start, graph, &options) {
        LowLevelOutcome::Solved(plan) => {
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
        LowLevelOutcome::Infeasible { reason } => LowLevelResult::Infeasible(reason),
        LowLevelOutcome::OutOfBudget { reason } => LowLevelResult::OutOfBudget(reason),
    }
}
