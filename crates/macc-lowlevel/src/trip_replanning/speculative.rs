//! What the passes share with their helper thread: the plan re-planned, the jobs and answers.

use super::passes::Outcome;
use super::*;

/// A plan and its replay, shared with the helper thread.
pub(super) struct Snapshot {
    pub(super) robots: Vec<Vec<Action>>,
    pub(super) rp: Replay,
}

/// A trip for the helper to re-plan: position `pos` of the pass's order, against `snap`, made
/// in `epoch` (a result from an older epoch was made against an older plan).
pub(super) struct Job {
    pub(super) epoch: u64,
    pub(super) pos: usize,
    pub(super) trip: TripRef,
    pub(super) snap: Arc<Snapshot>,
}

/// The helper's answer to a [`Job`].
pub(super) struct Done {
    pub(super) epoch: u64,
    pub(super) pos: usize,
    pub(super) outcome: Outcome,
    pub(super) stats: ImproveStats,
}

/// The helper thread's channels; it has at most one job at a time.
pub(super) struct Helper {
    pub(super) jobs: mpsc::Sender<Job>,
    pub(super) done: mpsc::Receiver<Done>,
    pub(super) busy: bool,
}
