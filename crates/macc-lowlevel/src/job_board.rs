//! The job board: making the first plans and post-optimising the chosen ones, on one thread or
//! two.
//!
//! The work is fixed: make plan 0 (round by round) and the two alternatives (1: critical order,
//! 2: timed order), and, when the round search has more than plain CBS, plan 3 (round by round
//! with plain CBS and prioritized planning, [`crate::RoundSearch::plain`]); validate them,
//! choose the plans to post-optimise by the rule of [`crate::plan`] (the valid ones sorted by
//! (makespan, sum of costs), plan index on ties; the best one, or the best two when the best is
//! long), and by the same rule over plans 3, 1 and 2 (the choice the low level makes without
//! the round search's reasoning), post-optimise those, return the best result and the best
//! result of that second choice (the last steps, on the plans to be returned, follow). So the
//! result is never worse than without that reasoning, as long as the time limit cuts nothing
//! short. What one thread does does not depend on the other, so the result is the same with
//! one thread or two; only the order changes. A [`Board`] (behind a mutex) hands out the jobs:
//! an unmade plan first; then a chosen plan's post-optimisation; before the choice is known,
//! the post-optimisation of a plan that is among the best so far (speculatively: cancelled if
//! it is not chosen in the end); else the thread waits, and its core is the other one's (see
//! [`SpareCore`]).

use crate::trip_replanning::SpareCore;
use crate::{LowLevelPlan, PlanKey, PostOptimisation};
use macc_world::Violation;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Condvar, Mutex, MutexGuard};
use std::time::Duration;

/// The number of plans made: the round-by-round one, two alternatives and the plain
/// round-by-round one.
pub(crate) const PLANS: usize = 4;

/// The index of the plain round-by-round plan.
pub(crate) const PLAIN: usize = 3;

/// Whether the plain round-by-round plan is made (not when plan 0 already is that plan).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum PlainPlan {
    Made,
    NotMade,
}

/// What the threads can do with a plan; `make(i)` gives plan `i` (`None`: the time limit
/// came first), `validate` its violation if it is invalid (and how long it took), `post` the
/// post-optimised plan, stopping early once `cancel` is set.
pub(crate) struct Work<'a> {
    pub(crate) make: &'a (dyn Fn(usize) -> Option<LowLevelPlan> + Sync),
    pub(crate) validate: &'a (dyn Fn(&LowLevelPlan) -> (Option<Violation>, Duration) + Sync),
    pub(crate) post:
        &'a (dyn Fn(LowLevelPlan, Duration, &AtomicBool, SpareCore) -> LowLevelPlan + Sync),
}

/// How many threads share the work.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Threads {
    One,
    Two,
}

/// How the two threads ended.
pub(crate) enum Ended {
    /// The best post-optimised plan; the best one of the plain choice if that is another plan
    /// (the last steps may still make it the better one); `cut`: an alternative was not made
    /// in time.
    Solved {
        best: Box<LowLevelPlan>,
        plain_best: Option<Box<LowLevelPlan>>,
        cut: bool,
    },
    /// The first plan was not made in time.
    NoFirstPlan,
    /// The first plan failed the validator (the violation).
    InvalidFirstPlan(Violation),
}

/// Runs the work on this thread, and with [`Threads::Two`] on one more. On one thread every
/// plan is made before any is post-optimised, so nothing is speculated.
pub(crate) fn run(
    work: &Work,
    post: &PostOptimisation,
    plain: PlainPlan,
    threads: Threads,
) -> Ended {
    let shared = Shared {
        board: Mutex::new((Board::new(post, plain), Store::default())),
        wake: Condvar::new(),
        idle: [AtomicBool::new(false), AtomicBool::new(false)],
        cancel: std::array::from_fn(|_| AtomicBool::new(false)),
    };
    if threads == Threads::Two {
        std::thread::scope(|scope| {
            scope.spawn(|| worker(&shared, work, 1));
            worker(&shared, work, 0);
        });
    } else {
        worker(&shared, work, 0);
    }
    let (board, mut store) = shared.board.into_inner().unwrap_or_else(|e| e.into_inner());
    match board.failed {
        Some(Failure::NoFirstPlan) => return Ended::NoFirstPlan,
        Some(Failure::InvalidFirstPlan) => {
            return match store.violation {
                Some(violation) => Ended::InvalidFirstPlan(violation),
                None => Ended::NoFirstPlan,
            };
        }
        None => {}
    }
    let chosen = board.chosen.unwrap_or_default();
    // The better result; ties: the better start (chosen in that order).
    let pick = |set: &[usize], store: &Store| {
        set.iter()
            .copied()
            .filter(|&i| store.results[i].is_some())
            .min_by_key(|&i| store.results[i].as_ref().map(LowLevelPlan::key))
    };
    let best = pick(&chosen, &store);
    let plain = pick(&board.plain_chosen, &store).filter(|&p| Some(p) != best);
    let plain_best = plain.and_then(|p| store.results[p].take()).map(Box::new);
    match best.and_then(|b| store.results[b].take()) {
        Some(best) => Ended::Solved {
            best: Box::new(best),
            plain_best,
            cut: board.cut,
        },
        // Only if a thread panicked (the scope has re-raised it by then) or nothing was valid.
        None => Ended::NoFirstPlan,
    }
}

/// What the two threads share.
struct Shared {
    board: Mutex<(Board, Store)>,
    wake: Condvar,
    /// Per thread: it is waiting, so its core is free for the other's helper threads.
    idle: [AtomicBool; 2],
    /// Per plan: its post-optimisation is no longer wanted.
    cancel: [AtomicBool; PLANS],
}

/// The plans and results themselves.
#[derive(Default)]
struct Store {
    plans: [Option<LowLevelPlan>; PLANS],
    validation: [Duration; PLANS],
    results: [Option<LowLevelPlan>; PLANS],
    violation: Option<Violation>,
}

fn lock(shared: &Shared) -> MutexGuard<'_, (Board, Store)> {
    shared.board.lock().unwrap_or_else(|e| e.into_inner())
}

/// One thread's loop: take a job, do it, report, until there is nothing left.
fn worker(shared: &Shared, work: &Work, me: usize) {
    // A panicking thread must not leave the other waiting for its job.
    struct Alarm<'s>(&'s Shared);
    impl Drop for Alarm<'_> {
        fn drop(&mut self) {
            if std::thread::panicking() {
                lock(self.0).0.panicked = true;
                self.0.wake.notify_all();
            }
        }
    }
    let _alarm = Alarm(shared);
    let mut guard = lock(shared);
    loop {
        let job = guard.0.next_job();
        for (i, flag) in shared.cancel.iter().enumerate() {
            if guard.0.cancelled[i] {
                flag.store(true, Ordering::Relaxed);
            }
        }
        match job {
            Job::Exit => {
                drop(guard);
                shared.wake.notify_all();
                return;
            }
            Job::Wait => {
                shared.idle[me].store(true, Ordering::Relaxed);
                guard = shared.wake.wait(guard).unwrap_or_else(|e| e.into_inner());
                shared.idle[me].store(false, Ordering::Relaxed);
            }
            Job::Make(i) => {
                drop(guard);
                let plan = (work.make)(i);
                let checked = plan.as_ref().map(|p| (work.validate)(p));
                guard = lock(shared);
                let (board, store) = &mut *guard;
                match (plan, checked) {
                    (Some(plan), Some((None, took))) => {
                        board.made(i, Made::Valid(plan.key()));
                        store.plans[i] = Some(plan);
                        store.validation[i] = took;
                    }
                    (_, Some((Some(violation), _))) => {
                        board.made(i, Made::Invalid);
                        if i == 0 {
                            store.violation = Some(violation);
                        }
                    }
                    _ => board.made(i, Made::Missing),
                }
                shared.wake.notify_all();
            }
            Job::Post(i) => {
                let plan = guard.1.plans[i].clone().expect("a made plan");
                let validation = guard.1.validation[i];
                drop(guard);
                let spare = SpareCore(Some(&shared.idle[1 - me]));
                let done = (work.post)(plan, validation, &shared.cancel[i], spare);
                guard = lock(shared);
                let (board, store) = &mut *guard;
                if board.posted(i) {
                    store.results[i] = Some(done);
                }
                shared.wake.notify_all();
            }
        }
    }
}

/// What is known about plan `i`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Made {
    Unclaimed,
    Making,
    /// Not made: the time limit came first.
    Missing,
    /// Not to be made ([`PlainPlan::NotMade`]).
    NotWanted,
    /// Made, but it failed the validator.
    Invalid,
    Valid(PlanKey),
}

/// Where plan `i`'s post-optimisation is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Post {
    NotStarted,
    Running,
    Done,
    /// Cancelled: its result is dropped.
    Dropped,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Job {
    Make(usize),
    Post(usize),
    Wait,
    Exit,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Failure {
    NoFirstPlan,
    InvalidFirstPlan,
}

/// The jobs' state: which plans are made and post-optimised, and which are chosen.
#[derive(Debug)]
pub(crate) struct Board {
    made: [Made; PLANS],
    post: [Post; PLANS],
    /// The plans to post-optimise, best first, once every plan is made.
    chosen: Option<Vec<usize>>,
    /// Of them, the choice with the plain plan in plan 0's place (empty without it).
    plain_chosen: Vec<usize>,
    /// Post-optimisations no longer wanted.
    cancelled: [bool; PLANS],
    /// An alternative was not made in time (it and the ones after it are left out).
    cut: bool,
    failed: Option<Failure>,
    panicked: bool,
    large_makespan: usize,
    post_optimised_plans: usize,
}

impl Board {
    pub(crate) fn new(post: &PostOptimisation, plain: PlainPlan) -> Self {
        let mut made = [Made::Unclaimed; PLANS];
        if plain == PlainPlan::NotMade {
            made[PLAIN] = Made::NotWanted;
        }
        Board {
            made,
            post: [Post::NotStarted; PLANS],
            chosen: None,
            plain_chosen: Vec::new(),
            cancelled: [false; PLANS],
            cut: false,
            failed: None,
            panicked: false,
            large_makespan: post.two_plans_from_makespan,
            post_optimised_plans: post.plans.get(),
        }
    }

    /// How many of the best plans get the post-optimisation when the best has key `top`.
    fn wanted(&self, top: PlanKey) -> usize {
        let n = if top.makespan >= self.large_makespan {
            2
        } else {
            self.post_optimised_plans
        };
        n.min(2)
    }

    /// The valid plans among `candidates`, best first (ties: the earlier in `candidates`).
    fn best_of(&self, candidates: impl Iterator<Item = usize>) -> Vec<usize> {
        let mut valid: Vec<(PlanKey, usize, usize)> = candidates
            .enumerate()
            .filter_map(|(rank, i)| match self.made[i] {
                Made::Valid(k) => Some((k, rank, i)),
                _ => None,
            })
            .collect();
        valid.sort();
        let n = valid.first().map_or(0, |&(top, _, _)| self.wanted(top));
        valid.into_iter().take(n).map(|(_, _, i)| i).collect()
    }

    pub(crate) fn made(&mut self, i: usize, made: Made) {
        self.made[i] = made;
    }

    /// Records that plan `i`'s post-optimisation has ended; whether its result is wanted.
    pub(crate) fn posted(&mut self, i: usize) -> bool {
        let wanted = !self.cancelled[i];
        self.post[i] = if wanted { Post::Done } else { Post::Dropped };
        wanted
    }

    /// Makes the choice once every plan is made; cancels the post-optimisations not chosen.
    fn choose(&mut self) {
        if self.chosen.is_some()
            || self
                .made
                .iter()
                .any(|m| matches!(m, Made::Unclaimed | Made::Making))
        {
            return;
        }
        match self.made[0] {
            Made::Missing => self.failed = Some(Failure::NoFirstPlan),
            Made::Invalid => self.failed = Some(Failure::InvalidFirstPlan),
            _ => {}
        }
        // An alternative not made cuts it and the ones after it.
        let kept = match self.made[1..].iter().position(|m| *m == Made::Missing) {
            Some(k) => {
                self.cut = true;
                1 + k
            }
            None => PLANS,
        };
        let mut chosen = self.best_of(0..kept);
        // The choice without the round search's reasoning: the plain plan in plan 0's place.
        if self.made[PLAIN] != Made::NotWanted {
            self.plain_chosen = self.best_of(std::iter::once(PLAIN).chain(1..kept.min(PLAIN)));
            for &i in &self.plain_chosen {
                if !chosen.contains(&i) {
                    chosen.push(i);
                }
            }
        }
        for i in 0..PLANS {
            if !chosen.contains(&i) {
                self.cancelled[i] = true;
            }
        }
        self.chosen = Some(chosen);
    }

    /// The next job for a free thread (the job is marked taken).
    pub(crate) fn next_job(&mut self) -> Job {
        self.choose();
        if self.failed.is_some() || self.panicked {
            self.cancelled = [true; PLANS];
            return Job::Exit;
        }
        if let Some(i) = (0..PLANS).find(|&i| self.made[i] == Made::Unclaimed) {
            self.made[i] = Made::Making;
            return Job::Make(i);
        }
        let candidates = match &self.chosen {
            Some(chosen) if chosen.iter().all(|&i| self.post[i] == Post::Done) => {
                return Job::Exit;
            }
            Some(chosen) => chosen.clone(),
            // Speculatively: the best so far (the plans still being made can only push
            // them down).
            None => self.best_of(0..PLANS),
        };
        match candidates
            .into_iter()
            .find(|&i| self.post[i] == Post::NotStarted)
        {
            Some(i) => {
                self.post[i] = Post::Running;
                Job::Post(i)
            }
            None => Job::Wait,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(makespan: usize, sum_of_costs: u64) -> PlanKey {
        PlanKey {
            makespan,
            sum_of_costs,
        }
    }

    fn board() -> Board {
        Board::new(&PostOptimisation::default(), PlainPlan::NotMade)
    }

    #[test]
    fn plans_are_made_first_then_the_best_is_speculated_and_kept_when_chosen() {
        let mut b = board();
        assert_eq!(b.next_job(), Job::Make(0));
        assert_eq!(b.next_job(), Job::Make(1));
        // The critical-order plan is there: speculate on it while the others are made.
        b.made(1, Made::Valid(key(40, 210)));
        assert_eq!(b.next_job(), Job::Make(2));
        assert_eq!(b.next_job(), Job::Post(1));
        assert_eq!(b.next_job(), Job::Wait);
        b.made(2, Made::Valid(key(41, 100)));
        assert_eq!(b.next_job(), Job::Wait);
        // A worse first plan: the speculation is the choice.
        b.made(0, Made::Valid(key(40, 220)));
        assert_eq!(b.next_job(), Job::Wait);
        assert_eq!(b.chosen, Some(vec![1]));
        assert!(b.posted(1));
        assert_eq!(b.next_job(), Job::Exit);
        assert_eq!(b.cancelled, [true, false, true, true]);
    }

    #[test]
    fn a_better_first_plan_cancels_the_speculation() {
        let mut b = board();
        b.next_job();
        b.next_job();
        b.made(1, Made::Valid(key(40, 210)));
        b.next_job();
        b.made(2, Made::Valid(key(40, 230)));
        assert_eq!(b.next_job(), Job::Post(1));
        b.made(0, Made::Valid(key(40, 200)));
        assert_eq!(b.next_job(), Job::Post(0));
        assert!(b.cancelled[1]);
        assert!(!b.posted(1));
        assert!(b.posted(0));
        assert_eq!(b.next_job(), Job::Exit);
    }

    #[test]
    fn long_plans_get_two_post_optimisations_at_once() {
        let mut b = board();
        for i in 0..PLAIN {
            assert_eq!(b.next_job(), Job::Make(i));
        }
        b.made(0, Made::Valid(key(65, 300)));
        b.made(1, Made::Valid(key(67, 250)));
        b.made(2, Made::Valid(key(70, 200)));
        assert_eq!(b.next_job(), Job::Post(0));
        assert_eq!(b.next_job(), Job::Post(1));
        assert_eq!(b.next_job(), Job::Wait);
        assert!(b.posted(1));
        assert_eq!(b.next_job(), Job::Wait);
        assert!(b.posted(0));
        assert_eq!(b.next_job(), Job::Exit);
    }

    #[test]
    fn the_plain_plan_is_made_last_and_its_choice_is_post_optimised_too() {
        let mut b = Board::new(&PostOptimisation::default(), PlainPlan::Made);
        for i in 0..PLANS {
            assert_eq!(b.next_job(), Job::Make(i));
        }
        b.made(0, Made::Valid(key(30, 200)));
        b.made(1, Made::Valid(key(31, 150)));
        b.made(2, Made::Valid(key(32, 150)));
        b.made(PLAIN, Made::Valid(key(31, 150)));
        // Plan 0 is the best of all; without the reasoning, plan 3 ties with plan 1 and comes
        // first (it stands in plan 0's place).
        assert_eq!(b.next_job(), Job::Post(0));
        assert_eq!(b.chosen, Some(vec![0, PLAIN]));
        assert_eq!(b.next_job(), Job::Post(PLAIN));
        assert_eq!(b.cancelled, [false, true, true, false]);

        let mut b = Board::new(&PostOptimisation::default(), PlainPlan::Made);
        for _ in 0..PLANS {
            b.next_job();
        }
        b.made(0, Made::Valid(key(30, 200)));
        b.made(1, Made::Valid(key(29, 150)));
        b.made(2, Made::Valid(key(32, 150)));
        b.made(PLAIN, Made::Valid(key(31, 150)));
        // Plan 1 is the best both ways: one post-optimisation.
        assert_eq!(b.next_job(), Job::Post(1));
        assert_eq!(b.chosen, Some(vec![1]));
        assert_eq!(b.next_job(), Job::Wait);
    }

    #[test]
    fn a_missing_alternative_cuts_the_ones_after_it_and_a_missing_first_plan_fails() {
        let mut b = board();
        for _ in 0..PLANS {
            b.next_job();
        }
        b.made(0, Made::Valid(key(40, 300)));
        b.made(1, Made::Missing);
        b.made(2, Made::Valid(key(30, 100)));
        assert_eq!(b.next_job(), Job::Post(0));
        assert_eq!(b.chosen, Some(vec![0]));
        assert!(b.cut);

        let mut b = board();
        for _ in 0..PLANS {
            b.next_job();
        }
        b.made(1, Made::Valid(key(40, 300)));
        b.made(2, Made::Valid(key(40, 300)));
        b.made(0, Made::Missing);
        assert_eq!(b.next_job(), Job::Exit);
        assert_eq!(b.failed, Some(Failure::NoFirstPlan));
        b.made(0, Made::Invalid);
    }
}
