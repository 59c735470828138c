//! What the passes share with their helper thread: the plan re-planned, the jobs and answers.

use super::passes::{Outcome, try_trip};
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
    pub(super) stats: ReplanStats,
}

/// The helper thread's channels; it has at most one job at a time.
pub(super) struct Helper {
    pub(super) jobs: mpsc::Sender<Job>,
    pub(super) done: mpsc::Receiver<Done>,
    pub(super) busy: bool,
}

/// Starts the helper thread in `scope`: it re-plans the trips of the jobs it is sent (as
/// [`try_trip`] with `aim`) until the job sender is dropped.
pub(super) fn spawn_helper<'scope, 'env>(
    scope: &'scope std::thread::Scope<'scope, 'env>,
    pass: Pass<'env>,
    aim: Aim,
) -> Helper {
    let (job_tx, job_rx) = mpsc::channel::<Job>();
    let (done_tx, done_rx) = mpsc::channel::<Done>();
    scope.spawn(move || {
        for Job {
            epoch,
            pos,
            trip,
            snap,
        } in job_rx
        {
            let mut stats = ReplanStats::default();
            let outcome = try_trip(&pass, &snap, trip, aim, &mut stats);
            if done_tx
                .send(Done {
                    epoch,
                    pos,
                    outcome,
                    stats,
                })
                .is_err()
            {
                break;
            }
        }
    });
    Helper {
        jobs: job_tx,
        done: done_rx,
        busy: false,
    }
}
