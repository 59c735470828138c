//! The multi-robot low level behind one small interface, so that the pipeline does not change
//! when the `macc-lowlevel` crate lands.

use macc_adg::ActionGraph;
use macc_world::{Plan, World};
use std::num::NonZeroUsize;
use std::time::Duration;

/// Whether this build has the multi-robot low level (`--robots N` with N > 1, `--robots auto`).
pub const LOW_LEVEL_AVAILABLE: bool = false;

/// How a low-level run ended.
#[derive(Debug)]
// Until `macc-lowlevel` is wired in, only `Unavailable` is built.
#[allow(dead_code)]
pub(crate) enum LowLevelResult {
    Solved(Plan),
    Infeasible(String),
    OutOfBudget(String),
    Unavailable(String),
}

/// Runs the low level on the ADG with at most `fleet` robots (`None`: one robot per task).
pub(crate) fn run(
    _start: &World,
    _graph: &ActionGraph,
    _fleet: Option<NonZeroUsize>,
    _time_limit: Duration,
) -> LowLevelResult {
    LowLevelResult::Unavailable("low level not available".to_string())
}
