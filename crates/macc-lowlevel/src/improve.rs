//! Post-optimisation of a finished plan: trip re-planning.
//!
//! A *trip* is one robot's excursion from the depot (its `enter`) back to the depot (its `exit`)
//! with exactly one block action. Repeatedly, one trip is taken out of the plan and re-planned
//! optimally by a time-expanded A* against everything else fixed: the world timeline of every
//! other block action, and every other robot's swept cells at every step (RULES.md §4, rule 2).
//! The new trip must fit the robot's free time between its previous and next trips. Its block
//! action may move within a window in which no other block action touches the block's cells,
//! the cells above or the cells below (so the rest of the world's timeline stays consistent);
//! whether the other robots' paths still hold in the changed timeline is checked by the
//! validator, and if not the trip is re-planned with its block action at its old step (then the
//! world timeline is unchanged and the other robots cannot be affected). A change is kept only
//! when the plan's (makespan, sum of costs) strictly improves, so this only ever helps. A trip
//! that places a cube no robot picks up again is also re-planned with the cube turned (the
//! goal does not fix a cube's rotation, which decides only the sides it is placed from).
//!
//! *Trip boosts* ([`boost_trip`]) take on trips that other robots keep from doing better: the
//! trip is first re-planned as if no other robot were there; the trips of other robots whose
//! swept cells that ideal path crosses (at most [`MAX_BLOCKERS`]) are the blockers. The trip is
//! then re-planned around everything but the blockers, and each blocker after it around
//! everything (its block action at its step, so the world's timeline does not change); the
//! result is kept if it validates and is better: in the early mode (every trip) the makespan
//! no worse and the trip's block action earlier, else (the trips that end last) a lower
//! (makespan, sum of costs).
//!
//! *Trip merges* ([`merge_trips`]) make one trip of two: a robot that has placed a block walks
//! on to a pick-up, or carries a block it picked up on to where one of that length is placed.
//! In the post-optimisation every block action stays at its step ([`MergeSteps::Fixed`]);
//! last of all each may move within its [`action_window`] ([`MergeSteps::Movable`]).
//!
//! *Groups of trips* ([`group_pass`]) take on trips that are in each other's way: a trip
//! longer than [`trip_lower_bound`] and the trips of up to [`GROUP_NEIGHBOURS`] robots near it
//! are re-planned one after another in every order, each around everything but the group's
//! trips not yet re-planned, block actions at their steps; a lower bound from each trip
//! re-planned around all but the group's others passes over most groups early.

use crate::domain::{FieldFrom, INF, View, relaxed_field};
use crate::timeline::next_state;
use macc_world::{
    Action, Block, BlockAction, Occupancy, Pose, RobotState, Rotation, World, apply_action,
    apply_action_with, legality, robot_cells, swept_cell_iter, turn_is_clear, turn_square,
};
use std::cmp::Reverse;
use std::collections::{BTreeMap, BinaryHeap, HashMap};
use std::hash::{BuildHasherDefault, Hasher};
use std::rc::Rc;
use std::sync::{Arc, mpsc};

/// A small deterministic hasher for the search's maps (keys are small integers).
#[derive(Default)]
struct NodeHasher(u64);

impl Hasher for NodeHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }
    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(5) ^ x).wrapping_mul(0x517c_c1b7_2722_0a95);
    }
    fn write_u32(&mut self, x: u32) {
        self.write_u64(u64::from(x));
    }
    fn write_u8(&mut self, x: u8) {
        self.write_u64(u64::from(x));
    }
}

type NodeMap<V> = HashMap<Node, V, BuildHasherDefault<NodeHasher>>;
use std::time::Instant;

type Time = u64;

/// The post-optimisation's time: it stops at `deadline`, and starts no validation that
/// (taking about `validation`, as the first one did) would end after it.
/// A speculative post-optimisation also stops once `cancel` is set (its result is then not
/// wanted).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Budget<'a> {
    pub(crate) deadline: Instant,
    pub(crate) validation: std::time::Duration,
    pub(crate) cancel: Option<&'a std::sync::atomic::AtomicBool>,
}

impl Budget<'_> {
    fn cancelled(&self) -> bool {
        self.cancel
            .is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed))
    }
    fn over(&self) -> bool {
        self.cancelled() || Instant::now() >= self.deadline
    }
    fn no_room_to_validate(&self) -> bool {
        self.cancelled() || Instant::now() + self.validation >= self.deadline
    }
}

/// Whether a second core is free for a helper thread: from when the flag is set (by another
/// thread that, its own work done, only waits), or never (`None`). Helpers never change a
/// result (see [`improve`] and [`boost_pass`]), only when it is there.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SpareCore<'a>(pub(crate) Option<&'a std::sync::atomic::AtomicBool>);

impl SpareCore<'_> {
    pub(crate) fn free(self) -> bool {
        self.0
            .is_some_and(|flag| flag.load(std::sync::atomic::Ordering::Relaxed))
    }
}

/// What the pass did.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct ImproveStats {
    pub(crate) trips_replanned: u64,
    pub(crate) improvements: u64,
    pub(crate) expansions: u64,
    /// Changes that re-planned a trip first and the trips in its way after it.
    pub(crate) boosts: u64,
}

impl ImproveStats {
    fn absorb(&mut self, o: &ImproveStats) {
        self.trips_replanned += o.trips_replanned;
        self.improvements += o.improvements;
        self.expansions += o.expansions;
        self.boosts += o.boosts;
    }
}

/// One trip of a robot: indices into its action list; `act`/`action` is its first block action,
/// `acts` all of them (more than one after a merge).
#[derive(Clone, Debug)]
struct Trip {
    enter: usize,
    exit: usize,
    act: usize,
    action: BlockAction,
    acts: Vec<(usize, BlockAction)>,
}

/// The trips of one robot's action list; `None` if it is not a sequence of trips from the
/// depot to the depot with at least one block action each.
fn trips_of(actions: &[Action]) -> Option<Vec<Trip>> {
    let mut trips = Vec::new();
    let mut i = 0;
    while i < actions.len() {
        match actions[i] {
            Action::Wait => i += 1,
            Action::Enter { .. } => {
                let exit = i + actions[i..].iter().position(|a| *a == Action::Exit)?;
                let acts: Vec<(usize, BlockAction)> = (i..exit)
                    .filter_map(|k| block_change(&actions[k]).map(|b| (k, b)))
                    .collect();
                let &(act, action) = acts.first()?;
                trips.push(Trip {
                    enter: i,
                    exit,
                    act,
                    action,
                    acts,
                });
                i = exit + 1;
            }
            _ => return None,
        }
    }
    Some(trips)
}

fn trimmed_len(actions: &[Action]) -> usize {
    actions
        .iter()
        .rposition(|a| *a != Action::Wait)
        .map_or(0, |i| i + 1)
}

fn block_change(a: &Action) -> Option<BlockAction> {
    match *a {
        Action::Place(b) => Some(BlockAction::Add(b)),
        Action::Pickup(b) => Some(BlockAction::Remove(b)),
        _ => None,
    }
}

/// Improves a valid plan by trip re-planning (see the module documentation); returns the plan
/// (valid whenever the input was) and what was done.
///
/// With a spare core (`spare`, from the start or from when it becomes free), a second thread
/// re-plans trips ahead in the order, speculatively, against the same plan: most re-plannings
/// give nothing, and as long as the earlier ones give nothing the later results are what one
/// thread would have computed; after a change, the results made against the old plan are
/// dropped. So the plan (and the statistics, which count only the results used) are the same
/// with one thread or two.
pub(crate) fn improve(
    start: &World,
    goal: &[Block],
    robots: Vec<Vec<Action>>,
    budget: Budget,
    max_passes: usize,
    early: bool,
    spare: SpareCore,
) -> (Vec<Vec<Action>>, ImproveStats) {
    let Some(rp) = replay(start, &robots, budget.deadline) else {
        return (robots, ImproveStats::default());
    };
    let snap = Arc::new(Snapshot { robots, rp });
    if spare.0.is_none() {
        return improve_passes(start, goal, snap, budget, max_passes, early, spare, None);
    }
    std::thread::scope(|scope| {
        let spawn_helper = || {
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
                    let mut stats = ImproveStats::default();
                    let outcome = try_trip(start, goal, &snap, trip, early, budget, &mut stats);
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
        };
        // Returning drops the job sender, which ends the helper's loop.
        improve_passes(
            start,
            goal,
            snap,
            budget,
            max_passes,
            early,
            spare,
            Some(&spawn_helper),
        )
    })
}

/// A plan and its replay, shared with the helper thread.
struct Snapshot {
    robots: Vec<Vec<Action>>,
    rp: Replay,
}

/// A trip for the helper to re-plan: position `pos` of the pass's order, against `snap`, made
/// in `epoch` (a result from an older epoch was made against an older plan).
struct Job {
    epoch: u64,
    pos: usize,
    trip: TripRef,
    snap: Arc<Snapshot>,
}

/// The helper's answer to a [`Job`].
struct Done {
    epoch: u64,
    pos: usize,
    outcome: Outcome,
    stats: ImproveStats,
}

/// The helper thread's channels; it has at most one job at a time.
struct Helper {
    jobs: mpsc::Sender<Job>,
    done: mpsc::Receiver<Done>,
    busy: bool,
}

/// What re-planning one trip of a pass gave.
enum Outcome {
    /// Nothing better.
    Same,
    /// The robot's new action list (validated where the other robots may be affected).
    Changed(Vec<Action>),
    /// No time is left to validate: the pass stops.
    Stop,
}

/// Re-plans one trip, its block action within its window first, else at its step; then, if it
/// places a cube for good, with the cube turned.
fn try_trip(
    start: &World,
    goal: &[Block],
    snap: &Snapshot,
    (r, k): TripRef,
    early: bool,
    budget: Budget,
    stats: &mut ImproveStats,
) -> Outcome {
    if let Some(outcome) = replan_one(
        start,
        goal,
        &snap.robots,
        &snap.rp,
        (r, k),
        early,
        budget,
        stats,
    ) {
        return outcome;
    }
    // A cube placed for good, turned (other access locations); the copy of the plan is made
    // only when the trip as it is gives nothing.
    if let Some(turned) = turned_placement(&snap.robots, (r, k))
        && let Some(outcome) =
            replan_one(start, goal, &turned, &snap.rp, (r, k), early, budget, stats)
    {
        return outcome;
    }
    Outcome::Same
}

/// [`try_trip`] on the plan `robots` (the snapshot's, or it with one cube turned): `None`
/// when nothing better is found.
#[allow(clippy::too_many_arguments)]
fn replan_one(
    start: &World,
    goal: &[Block],
    robots: &[Vec<Action>],
    rp: &Replay,
    (r, k): TripRef,
    early: bool,
    budget: Budget,
    stats: &mut ImproveStats,
) -> Option<Outcome> {
    for flexible in [true, false] {
        let new_list = match replan_trip(
            start,
            robots,
            rp,
            (r, k),
            Mode::plain(flexible, early),
            stats,
        ) {
            Replanned::Better(list) => list,
            Replanned::NotBetter => break,
            Replanned::TryFixed => continue,
        };
        if !flexible {
            return Some(Outcome::Changed(new_list));
        }
        if budget.no_room_to_validate() {
            return Some(Outcome::Stop);
        }
        // In the flexible mode the other robots may be affected: ask the validator.
        let mut new = robots.to_vec();
        new[r] = new_list;
        if macc_world::validate(start, goal, &macc_world::Plan::new(new.clone())).is_ok() {
            return Some(Outcome::Changed(new.swap_remove(r)));
        }
    }
    None
}

/// The plan with trip `k` of robot `r` placing its length-1 block with the other rotation, if
/// its only block action places a length-1 block that no robot picks up afterwards (its
/// rotation is then free: it decides only the sides it is placed from, RULES.md §3–4). The
/// trip's own moves are left as they are (so that robot's list is not valid as it stands): the
/// caller re-plans the trip. The world's cells, and so every other robot, are unaffected.
fn turned_placement(robots: &[Vec<Action>], (r, k): TripRef) -> Option<Vec<Vec<Action>>> {
    let trip = trips_of(&robots[r])?.into_iter().nth(k)?;
    let (at, BlockAction::Add(block)) = *trip.acts.as_slice().first()? else {
        return None;
    };
    if trip.acts.len() != 1 || block.length != macc_world::BlockLength::ONE {
        return None;
    }
    let picked_up = robots
        .iter()
        .flatten()
        .any(|a| matches!(a, Action::Pickup(b) if b.centre == block.centre));
    if picked_up {
        return None;
    }
    let mut turned = robots.to_vec();
    turned[r][at] = Action::Place(block.turned());
    Some(turned)
}

/// The passes of [`improve`] over the replayed plan `snap`, with a helper thread made by
/// `spawn_helper` once `spare` says a core is free.
#[allow(clippy::too_many_arguments)]
fn improve_passes(
    start: &World,
    goal: &[Block],
    mut snap: Arc<Snapshot>,
    budget: Budget,
    max_passes: usize,
    early: bool,
    spare: SpareCore,
    mut spawn_helper: Option<&dyn Fn() -> Helper>,
) -> (Vec<Vec<Action>>, ImproveStats) {
    let mut helper: Option<Helper> = None;
    let mut stats = ImproveStats::default();
    let finish = |snap: Arc<Snapshot>, stats| {
        let robots = Arc::try_unwrap(snap).map_or_else(|s| s.robots.clone(), |s| s.robots);
        (robots, stats)
    };
    // The plan's version (changes kept so far), and per trip the version at which re-planning
    // it last gave nothing: at the same version it would give nothing again (the searches are
    // deterministic), so it is skipped.
    let mut version = 0u64;
    let mut failed_at: std::collections::BTreeMap<(usize, usize), u64> = Default::default();
    // Bumped with every change and every pass: the helper's results of older epochs are stale.
    let mut epoch = 0u64;
    for _ in 0..max_passes {
        let mut improved = false;
        // (robot, trip ordinal): latest exit first (those set the makespan), or in the early
        // mode earliest block action first (so that later ones can follow them).
        let mut order: Vec<(usize, usize, usize)> = Vec::new();
        for (r, acts) in snap.robots.iter().enumerate() {
            if let Some(trips) = trips_of(acts) {
                for (k, t) in trips.iter().enumerate() {
                    order.push((t.exit, r, k));
                    if early {
                        order.last_mut().expect("pushed").0 = usize::MAX - t.act;
                    }
                }
            }
        }
        order.sort_by_key(|&(exit, r, k)| (Reverse(exit), r, k));
        let trip_at = |pos: usize| (order[pos].1, order[pos].2);
        epoch += 1;
        // Results of this epoch not used yet, by position; positions before `next` have been
        // evaluated or handed to the helper in this epoch; `cursor` is the next one to use.
        let mut results: BTreeMap<usize, (Outcome, ImproveStats)> = BTreeMap::new();
        let mut next = 0;
        let mut cursor = 0;
        loop {
            // Use the results in order, as one thread would have computed them.
            while cursor < order.len() {
                if budget.over() {
                    return finish(snap, stats);
                }
                let (r, k) = trip_at(cursor);
                if failed_at.get(&(r, k)) == Some(&version) {
                    cursor += 1;
                    continue;
                }
                let Some((outcome, s)) = results.remove(&cursor) else {
                    break;
                };
                stats.absorb(&s);
                stats.trips_replanned += 1;
                match outcome {
                    Outcome::Stop => return finish(snap, stats),
                    Outcome::Same => {
                        failed_at.insert((r, k), version);
                    }
                    Outcome::Changed(list) => {
                        let mut robots = snap.robots.clone();
                        robots[r] = list;
                        stats.improvements += 1;
                        improved = true;
                        version += 1;
                        let Some(rp) = replay(start, &robots, budget.deadline) else {
                            return (robots, stats);
                        };
                        snap = Arc::new(Snapshot { robots, rp });
                        epoch += 1;
                        results.clear();
                        next = cursor + 1;
                    }
                }
                cursor += 1;
            }
            if cursor >= order.len() {
                break;
            }
            // The next positions not handed out yet (none is skipped: the versions of the
            // failures ahead do not change within an epoch).
            next = next.max(cursor);
            let mut take = || {
                while next < order.len() && failed_at.get(&trip_at(next)) == Some(&version) {
                    next += 1;
                }
                (next < order.len()).then(|| {
                    next += 1;
                    next - 1
                })
            };
            let mine = take();
            if helper.is_none()
                && spare.free()
                && let Some(spawn) = spawn_helper.take()
            {
                helper = Some(spawn());
            }
            if let Some(h) = helper.as_mut().filter(|h| !h.busy)
                && let Some(pos) = take()
            {
                let job = Job {
                    epoch,
                    pos,
                    trip: trip_at(pos),
                    snap: Arc::clone(&snap),
                };
                h.busy = h.jobs.send(job).is_ok();
            }
            if let Some(pos) = mine {
                let mut s = ImproveStats::default();
                let outcome = try_trip(start, goal, &snap, trip_at(pos), early, budget, &mut s);
                results.insert(pos, (outcome, s));
            }
            // The helper's result: wait for it only when there is nothing else to do.
            if let Some(h) = helper.as_mut().filter(|h| h.busy) {
                let got = if mine.is_none() {
                    h.done.recv().ok()
                } else {
                    h.done.try_recv().ok()
                };
                if let Some(d) = got {
                    h.busy = false;
                    if d.epoch == epoch {
                        results.insert(d.pos, (d.outcome, d.stats));
                    }
                } else if mine.is_none() {
                    // The helper is gone (it panicked): go on alone.
                    helper = None;
                    next = cursor;
                    results.retain(|&p, _| p < cursor);
                }
            }
        }
        if !improved {
            break;
        }
    }
    finish(snap, stats)
}

fn makespan_of(robots: &[Vec<Action>]) -> usize {
    robots.iter().map(|a| trimmed_len(a)).max().unwrap_or(0)
}

fn plan_key(robots: &[Vec<Action>]) -> (usize, u64) {
    let p = macc_world::Plan::new(robots.to_vec());
    (p.makespan(), p.sum_of_costs())
}

/// Trips of other robots in the way of a path: at most this many are re-planned around it.
const MAX_BLOCKERS: usize = 3;

/// Re-plans trip `k` of robot `r` as if the robots in its way were not there (those whose
/// swept cells the best trip ignoring every other robot would cross), then each of those
/// trips with its block action at its step around the new one. Returns the new plan if it is
/// valid and its (makespan, sum of costs) is lower.
#[allow(clippy::too_many_arguments)] // the pass's state, as `replan_trip` takes it
fn boost_trip(
    start: &World,
    goal: &[Block],
    robots: &[Vec<Action>],
    rp: &Replay,
    (r, k): (usize, usize),
    early: bool,
    budget: Budget,
    stats: &mut ImproveStats,
) -> Option<Vec<Vec<Action>>> {
    // The objective: (makespan, then in the early mode the trip's block action step, then the
    // sum of costs, outside the early mode).
    let key = |rs: &[Vec<Action>]| -> (usize, usize, u64) {
        let (m, c) = plan_key(rs);
        if early {
            let act = trips_of(&rs[r]).map_or(usize::MAX, |t| t[k].act);
            (m, act, 0)
        } else {
            (m, 0, c)
        }
    };
    let old_key = key(robots);
    let dims = start.dims();
    for flexible in [true, false] {
        if budget.over() {
            return None;
        }
        let ideal_mode = Mode {
            flexible,
            early,
            reserve: Reserve::Nobody,
            improve: true,
        };
        let ideal = match replan_trip(start, robots, rp, (r, k), ideal_mode, stats) {
            Replanned::Better(list) => list,
            Replanned::NotBetter => return None,
            Replanned::TryFixed => continue,
        };
        // The trips whose swept cells the ideal path crosses.
        let mut blockers: Vec<(usize, usize, usize, usize)> = Vec::new();
        let mut state = RobotState::Depot;
        for (t, a) in ideal.iter().enumerate() {
            let next = next_state(state, a);
            for c in swept_cell_iter(&state, a, &next).filter_map(|c| dims.index(c)) {
                if !rp.swept_by_any(t, c) {
                    continue;
                }
                for (rr, sw) in rp.swept.iter().enumerate() {
                    if rr == r || !sw.get(t).is_some_and(|x| x.contains(&c)) {
                        continue;
                    }
                    let trips = trips_of(&robots[rr])?;
                    let Some(kk) = trips.iter().position(|x| (x.enter..=x.exit).contains(&t))
                    else {
                        continue;
                    };
                    let b = (rr, kk, trips[kk].enter, trips[kk].exit);
                    if !blockers.contains(&b) {
                        blockers.push(b);
                    }
                }
            }
            state = next;
        }
        if blockers.is_empty() || blockers.len() > MAX_BLOCKERS {
            continue;
        }
        let except: Vec<(usize, usize, usize)> =
            blockers.iter().map(|&(rr, _, e, x)| (rr, e, x)).collect();
        let first = Mode {
            flexible,
            early,
            reserve: Reserve::Except(&except),
            improve: true,
        };
        let Replanned::Better(list) = replan_trip(start, robots, rp, (r, k), first, stats) else {
            continue;
        };
        let mut new = robots.to_vec();
        new[r] = list;
        // The blockers, earliest first, each around everything else.
        blockers.sort_by_key(|&(rr, kk, e, _)| (e, rr, kk));
        let mut ok = true;
        for &(rr, kk, _, _) in &blockers {
            let rp2 = replay(start, &new, budget.deadline)?;
            let around = Mode {
                flexible: false,
                early: false,
                reserve: Reserve::Exact,
                improve: false,
            };
            match replan_trip(start, &new, &rp2, (rr, kk), around, stats) {
                Replanned::Better(list) => new[rr] = list,
                _ => {
                    ok = false;
                    break;
                }
            }
        }
        if !ok || key(&new) >= old_key || budget.no_room_to_validate() {
            continue;
        }
        if macc_world::validate(start, goal, &macc_world::Plan::new(new.clone())).is_ok() {
            return Some(new);
        }
    }
    None
}

/// One pass of trip boosts ([`boost_trip`]): in the early mode on every trip, earliest block
/// action first, else on the trips that end last, latest first. The next
/// candidate is boosted on a second thread at the same time when `spare` says a core is free, on
/// the same plan; its result is used only if the first one changed nothing (so the outcome is
/// the same as one at a time).
pub(crate) fn boost_pass(
    start: &World,
    goal: &[Block],
    robots: Vec<Vec<Action>>,
    budget: Budget,
    early: bool,
    spare: SpareCore,
) -> (Vec<Vec<Action>>, ImproveStats) {
    let mut robots = robots;
    let mut stats = ImproveStats::default();
    let Some(mut rp) = replay(start, &robots, budget.deadline) else {
        return (robots, stats);
    };
    let mut order: Vec<(usize, usize, usize)> = Vec::new();
    for (r, acts) in robots.iter().enumerate() {
        if let Some(trips) = trips_of(acts) {
            for (k, t) in trips.iter().enumerate() {
                order.push((if early { usize::MAX - t.act } else { t.exit }, r, k));
            }
        }
    }
    order.sort_by_key(|&(key, r, k)| (Reverse(key), r, k));
    let eligible = |robots: &[Vec<Action>], (r, k): TripRef| -> bool {
        early || trips_of(&robots[r]).is_some_and(|t| t[k].exit + 1 >= makespan_of(robots))
    };
    let mut i = 0;
    while i < order.len() {
        if budget.no_room_to_validate() {
            break;
        }
        let a = (order[i].1, order[i].2);
        if !eligible(&robots, a) {
            i += 1;
            continue;
        }
        let next = (i + 1..order.len()).find(|&j| eligible(&robots, (order[j].1, order[j].2)));
        let boost = |t: TripRef, stats: &mut ImproveStats| {
            stats.trips_replanned += 1;
            boost_trip(start, goal, &robots, &rp, t, early, budget, stats)
        };
        let (first, second) = match next {
            Some(j) if spare.free() => std::thread::scope(|scope| {
                let b = (order[j].1, order[j].2);
                let other = scope.spawn(move || {
                    let mut s = ImproveStats::default();
                    (boost(b, &mut s), s)
                });
                let mut s = ImproveStats::default();
                let first = boost(a, &mut s);
                let second = other.join().ok();
                stats.absorb(&s);
                (first, second)
            }),
            _ => {
                let mut s = ImproveStats::default();
                let first = boost(a, &mut s);
                stats.absorb(&s);
                (first, None)
            }
        };
        if let Some((_, s)) = &second {
            stats.absorb(s);
        }
        let found = match (first, second, next) {
            (Some(new), _, _) => {
                i += 1;
                Some(new)
            }
            // The second candidate was boosted on the same (unchanged) plan.
            (None, Some((result, _)), Some(j)) => {
                i = j + 1;
                result
            }
            (None, _, _) => {
                i += 1;
                None
            }
        };
        if let Some(new) = found {
            robots = new;
            stats.improvements += 1;
            stats.boosts += 1;
            match replay(start, &robots, budget.deadline) {
                Some(x) => rp = x,
                None => return (robots, stats),
            }
        }
    }
    (robots, stats)
}

/// A lower bound on the actions of any trip doing a block action on `block`: enter, walk to
/// an access location, act, walk back, exit. Every move changes x or y by one and z by at
/// most one, so a walk between the boundary (at z = 0) and an access location at `(x, y, z)`
/// takes at least max(its x-y distance to the nearest boundary cell, z) moves.
fn trip_lower_bound(dims: macc_world::Dims, block: &Block) -> Time {
    block
        .access_locations()
        .iter()
        .filter(|p| dims.contains(p.cell))
        .map(|p| {
            let c = p.cell;
            let flat = c.x.min(c.y).min(dims.x() - 1 - c.x).min(dims.y() - 1 - c.y);
            3 + 2 * flat.max(c.z) as Time
        })
        .min()
        .unwrap_or(0)
}

/// What re-planning one trip gave.
enum Replanned {
    /// The robot's new action list.
    Better(Vec<Action>),
    /// No better trip exists in this mode's window (nor in a smaller one).
    NotBetter,
    /// The flexible mode does not apply; re-plan with the block action at its step.
    TryFixed,
}

/// The world and robots of a plan replayed: `worlds[t]` = `W_t` (occupancy) for `t` up to the
/// makespan, and the in-world swept cells of each robot in each step.
struct Replay {
    /// Shared by the replays of plans with the same world timeline ([`Replay::with_robot`]).
    worlds: Arc<Vec<Occupancy>>,
    /// `swept[r][t]`: robot `r`'s in-world swept cells in step `t`.
    swept: Vec<Vec<Vec<usize>>>,
    /// Every block action `(step, robot, action)`.
    changes: Vec<(usize, usize, BlockAction)>,
    /// Bit `c` of word `t * words + c / 64`: some robot sweeps cell `c` in step `t` (in a
    /// valid plan at most one does, RULES.md §4 rule 2).
    any: Vec<u64>,
    words: usize,
}

/// `None` if `deadline` passes first (checked per robot).
fn replay(start: &World, robots: &[Vec<Action>], deadline: Instant) -> Option<Replay> {
    let dims = start.dims();
    let horizon = robots.iter().map(Vec::len).max().unwrap_or(0);
    let mut changes = Vec::new();
    let mut swept = Vec::with_capacity(robots.len());
    for (r, acts) in robots.iter().enumerate() {
        if Instant::now() >= deadline {
            return None;
        }
        let mut state = RobotState::Depot;
        let mut sw = Vec::with_capacity(acts.len());
        for (t, a) in acts.iter().enumerate() {
            let next = next_state(state, a);
            let cells: Vec<usize> = swept_cell_iter(&state, a, &next)
                .filter_map(|c| dims.index(c))
                .collect();
            sw.push(cells);
            if let Some(b) = block_change(a) {
                changes.push((t, r, b));
            }
            state = next;
        }
        swept.push(sw);
    }
    changes.sort_by_key(|&(t, r, _)| (t, r));
    let mut worlds = Vec::with_capacity(horizon + 1);
    let mut occ = start.occupancy().clone();
    let mut i = 0;
    for t in 0..=horizon {
        worlds.push(occ.clone());
        while i < changes.len() && changes[i].0 == t {
            changes[i].2.apply_to(&mut occ);
            i += 1;
        }
    }
    let words = dims.cell_count().div_ceil(64);
    let any = any_swept(&swept, horizon, words);
    Some(Replay {
        worlds: Arc::new(worlds),
        swept,
        changes,
        any,
        words,
    })
}

/// The bits of [`Replay::any`] for these swept cells.
fn any_swept(swept: &[Vec<Vec<usize>>], horizon: usize, words: usize) -> Vec<u64> {
    let mut any = vec![0u64; (horizon + 1) * words];
    for sw in swept {
        for (t, cs) in sw.iter().enumerate() {
            for &c in cs {
                any[t * words + c / 64] |= 1 << (c % 64);
            }
        }
    }
    any
}

/// In-world swept cells of each step of an action list.
fn swept_of(dims: macc_world::Dims, actions: &[Action]) -> Vec<Vec<usize>> {
    let mut state = RobotState::Depot;
    actions
        .iter()
        .map(|a| {
            let next = next_state(state, a);
            let cells = swept_cell_iter(&state, a, &next)
                .filter_map(|c| dims.index(c))
                .collect();
            state = next;
            cells
        })
        .collect()
}

impl Replay {
    /// The replay of the plan with robot `r`'s actions replaced by `actions`, whose block
    /// actions are those of the old list at the same steps (so the world timeline, shared,
    /// and the list of changes stay as they are).
    fn with_robot(&self, dims: macc_world::Dims, r: usize, actions: &[Action]) -> Replay {
        let mut swept = self.swept.clone();
        swept[r] = swept_of(dims, actions);
        let horizon = swept.iter().map(Vec::len).max().unwrap_or(0);
        let any = any_swept(&swept, horizon, self.words);
        Replay {
            worlds: Arc::clone(&self.worlds),
            swept,
            changes: self.changes.clone(),
            any,
            words: self.words,
        }
    }

    /// Whether some robot sweeps cell `c` in step `t`.
    fn swept_by_any(&self, t: usize, c: usize) -> bool {
        self.any
            .get(t * self.words + c / 64)
            .is_some_and(|w| w >> (c % 64) & 1 == 1)
    }
}

/// The steps `lo..=hi` to which a block action on `block` at `step` may move (within `bounds`,
/// always including `step`): no other block action on the block's cells or the cells above or
/// below lies between (`own(step, robot)` names the changes that move with it, not counted). So
/// the rest of the world's timeline stays consistent; whether the other robots' paths still
/// hold is for the validator. `(step, step)` when another such action is at `step` itself.
fn action_window(
    dims: macc_world::Dims,
    rp: &Replay,
    block: &Block,
    step: Time,
    (mut lo, mut hi): (Time, Time),
    own: impl Fn(usize, usize) -> bool,
) -> (Time, Time) {
    let mut near = Occupancy::empty(dims);
    for c in block.cells() {
        for x in [c, c.above(), c.below()] {
            if dims.contains(x) {
                near.set(x, true);
            }
        }
    }
    for &(s, rr, b) in &rp.changes {
        if own(s, rr) || !b.block().cells().any(|c| near.is_filled(c)) {
            continue;
        }
        let s = s as Time;
        if s < step {
            lo = lo.max(s + 1);
        } else if s > step {
            hi = hi.min(s - 1);
        } else {
            return (step, step);
        }
    }
    (lo.min(step), hi.max(step))
}

/// A search state: the time, then 0 at the depot or pose index + 1, and whether the block action
/// is done.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
struct Node {
    t: Time,
    pose: u32,
    done: bool,
}

/// A queue entry of [`replan_trip`]'s search: (f = (end, action step, cost), later time
/// first, g, node) packed into two integers whose order is that tuple's, so that the heap
/// compares two words instead of nine fields. Times must be below [`QueueKey::MAX_TIME`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct QueueKey(u128, u64);

impl QueueKey {
    const BITS: u32 = 21;
    const MASK: u128 = (1 << Self::BITS) - 1;
    /// Every time and cost of a key is below this.
    const MAX_TIME: Time = 1 << (Self::BITS - 1);

    fn new(f: [Time; 3], g: (Time, Time), n: Node) -> Self {
        let later_first = Self::MASK - u128::from(n.t);
        let fields = [f[0], f[1], f[2]].map(u128::from);
        let hi = fields[0] << (5 * Self::BITS)
            | fields[1] << (4 * Self::BITS)
            | fields[2] << (3 * Self::BITS)
            | later_first << (2 * Self::BITS)
            | u128::from(g.0) << Self::BITS
            | u128::from(g.1);
        QueueKey(hi, u64::from(n.pose) << 1 | u64::from(n.done))
    }

    fn get(self) -> ([Time; 3], (Time, Time), Node) {
        let field = |k: u32| ((self.0 >> (k * Self::BITS)) & Self::MASK) as Time;
        let node = Node {
            t: Self::MASK as Time - field(2),
            pose: (self.1 >> 1) as u32,
            done: self.1 & 1 == 1,
        };
        ([field(5), field(4), field(3)], (field(1), field(0)), node)
    }
}

/// Which other robots' swept cells a re-planned trip must keep off.
#[derive(Clone, Copy, Debug)]
enum Reserve<'a> {
    /// Every other robot's, in a valid plan.
    Others,
    /// Every other robot's except those of these trips `(robot, enter, exit)`, in a valid plan.
    Except(&'a [(usize, usize, usize)]),
    /// Every other robot's, in a plan that may be invalid (robots may share cells in a step).
    Exact,
    /// Nobody's (only the world's timeline counts).
    Nobody,
    /// Every other robot's except those of these trips `(robot, enter, exit)`, in a plan that
    /// may be invalid.
    ExactExcept(&'a [(usize, usize, usize)]),
}

/// How to re-plan a trip.
#[derive(Clone, Copy, Debug)]
struct Mode<'a> {
    /// The block action may move within its window (else it stays at its step).
    flexible: bool,
    /// The objective puts the block action's step right after the makespan.
    early: bool,
    reserve: Reserve<'a>,
    /// Only a trip that improves the plan's objective is wanted (else: any trip within the
    /// robot's free time and the plan's makespan).
    improve: bool,
}

impl Mode<'_> {
    fn plain(flexible: bool, early: bool) -> Self {
        Mode {
            flexible,
            early,
            reserve: Reserve::Others,
            improve: true,
        }
    }
}

/// Re-plans trip `k` of robot `r`; returns the robot's new action list if the plan's (makespan,
/// sum of costs) strictly improves (or, without `mode.improve`, any trip that fits).
fn replan_trip(
    start: &World,
    robots: &[Vec<Action>],
    rp: &Replay,
    (r, k): (usize, usize),
    mode: Mode<'_>,
    stats: &mut ImproveStats,
) -> Replanned {
    let Mode {
        flexible, early, ..
    } = mode;
    let dims = start.dims();
    let Some(trips) = trips_of(&robots[r]) else {
        return Replanned::NotBetter;
    };
    let trip = trips[k].clone();
    if trip.acts.len() != 1 {
        return Replanned::NotBetter;
    }
    let own = trip.action;
    let own_block = own.block();
    let big_t = trip.act as Time;
    let a = if k > 0 { trips[k - 1].exit + 1 } else { 0 } as Time;
    let next_enter = trips.get(k + 1).map(|t| t.enter as Time);
    // The makespan of everything else.
    let m_rest = robots
        .iter()
        .enumerate()
        .map(|(i, acts)| {
            if i != r || next_enter.is_some() {
                trimmed_len(acts) as Time
            } else {
                a
            }
        })
        .max()
        .unwrap_or(0);
    let old_end = trip.exit as Time + 1;
    let old_cost = (trip.exit - trip.enter + 1) as Time;
    // The objective: (makespan, then in the early mode the block action's step, then cost).
    let old_key = if mode.improve {
        (
            old_end.max(m_rest),
            if early { trip.act as Time } else { 0 },
            // In a boost's early mode only an earlier block action counts.
            if early && !matches!(mode.reserve, Reserve::Others) {
                0
            } else {
                old_cost
            },
        )
    } else {
        (Time::MAX, Time::MAX, Time::MAX)
    };
    let tmax = next_enter.unwrap_or(old_end.max(m_rest));
    // Off the makespan, a trip as short as any trip to this block can be is not improved on
    // (outside the early mode), whatever the other robots do: skip the searches.
    if mode.improve && !early && old_end <= m_rest && old_cost <= trip_lower_bound(dims, &own_block)
    {
        return Replanned::NotBetter;
    }

    // The window of the block action's step.
    let (lo, hi) = if flexible {
        let own = |s: usize, rr: usize| rr == r && s == trip.act;
        let w = action_window(dims, rp, &own_block, big_t, (a + 1, tmax), own);
        if w == (big_t, big_t) {
            return Replanned::TryFixed;
        }
        w
    } else {
        (big_t, big_t)
    };

    // Worlds: occupancy at time t given whether the own action is done by then.
    let last = rp.worlds.len() - 1;
    let n_times = tmax as usize + 2;
    let normal = |t: usize| -> &Occupancy { &rp.worlds[t.min(last)] };
    // The worlds with the own change moved are needed only where the action's step can differ
    // from the old one: times lo+1 ..= hi (none in the fixed mode).
    let toggled: Vec<Occupancy> = (lo as usize + 1..=hi as usize)
        .map(|t| {
            let mut x = normal(t).clone();
            if t as Time <= big_t {
                own.apply_to(&mut x);
            } else {
                match own {
                    BlockAction::Add(b) => x.set_block(&b, false),
                    BlockAction::Remove(b) => x.set_block(&b, true),
                }
            }
            x
        })
        .collect();
    let occ = |t: Time, done: bool| -> &Occupancy {
        let t = (t as usize).min(n_times - 1);
        if (t as Time <= big_t) == done
            && let Some(x) = toggled.get(t.wrapping_sub(lo as usize + 1))
        {
            x
        } else {
            normal(t)
        }
    };
    // Per step of the trip and done or not: whether the world after it has the same cells.
    let same_next: Vec<[bool; 2]> = (a..=tmax)
        .map(|t| [false, true].map(|done| occ(t, done) == occ(t + 1, done)))
        .collect();
    // The distinct worlds of the trip's steps (equal neighbours, and both sides of `done`
    // where the own change does not matter, share one), so that a pose's legality is checked
    // once per world: `world_id[t - a][done]`.
    let mut worlds: Vec<&Occupancy> = Vec::new();
    let mut world_id: Vec<[usize; 2]> = Vec::with_capacity(n_times - a as usize);
    for t in a..n_times as Time {
        let mut ids = [0; 2];
        for done in [false, true] {
            let w = occ(t, done);
            let d = usize::from(done);
            ids[d] = if done && std::ptr::eq(w, occ(t, false)) {
                ids[0]
            } else if t > a && t <= tmax + 1 && same_next[(t - 1 - a) as usize][d] {
                world_id[(t - 1 - a) as usize][d]
            } else {
                worlds.push(w);
                worlds.len() - 1
            };
        }
        world_id.push(ids);
    }
    let id_of = |t: Time, done: bool| {
        world_id[(t.min(n_times as Time - 1) - a) as usize][usize::from(done)]
    };
    let pose_count = dims.cell_count() * 2;
    let carry_of = |done: bool| {
        if done {
            own.carry_after()
        } else {
            own.carry_before()
        }
    };
    // Per world, lazily: 0 unknown, 1 legal, 2 not, per (done, pose index).
    let mut legal_memo: Vec<Vec<u8>> = vec![Vec::new(); worlds.len()];
    let mut legal = |id: usize, done: bool, pose: Pose| -> bool {
        let Some(i) = pose.index(dims) else {
            return false;
        };
        let table = &mut legal_memo[id];
        if table.is_empty() {
            table.resize(2 * pose_count, 0);
        }
        let k = usize::from(done) * pose_count + i;
        if table[k] == 0 {
            table[k] = if legality(worlds[id], pose, carry_of(done)).is_ok() {
                1
            } else {
                2
            };
        }
        table[k] == 1
    };
    // The other robots' swept cells per step: all of them, less this trip's own (no two robots
    // sweep one cell in one step of the valid plan).
    let own_swept = |t: usize| -> &[usize] {
        if (trip.enter..=trip.exit).contains(&t) {
            &rp.swept[r][t]
        } else {
            &[]
        }
    };
    let reserved =
        |t: usize, c: usize| -> bool {
            match mode.reserve {
                Reserve::Nobody => false,
                Reserve::Others => rp.swept_by_any(t, c) && !own_swept(t).contains(&c),
                Reserve::Except(trips) => {
                    rp.swept_by_any(t, c)
                        && !own_swept(t).contains(&c)
                        && !trips
                            .iter()
                            .any(|&(rr, e, x)| (e..=x).contains(&t) && rp.swept[rr][t].contains(&c))
                }
                Reserve::ExactExcept(trips) => {
                    rp.swept_by_any(t, c)
                        && rp.swept.iter().enumerate().any(|(rr, sw)| {
                            rr != r
                                && sw.get(t).is_some_and(|x| x.contains(&c))
                                && !trips
                                    .iter()
                                    .any(|&(tr, e, x)| tr == rr && (e..=x).contains(&t))
                        })
                }
                Reserve::Exact => {
                    rp.swept_by_any(t, c)
                        && (!own_swept(t).contains(&c)
                            || rp.swept.iter().enumerate().any(|(rr, sw)| {
                                rr != r && sw.get(t).is_some_and(|x| x.contains(&c))
                            }))
                }
            }
        };
    // Relaxed view for the heuristics: surely filled at every time, possibly filled at some.
    let from = a as usize;
    let view = relaxed_view(dims, (from..n_times).map(normal).chain(toggled.iter()));
    let boundary = boundary_poses(dims);
    let carry_before = own.carry_before();
    let carry_after = own.carry_after();
    let d_back = relaxed_field(
        dims,
        &view,
        carry_after,
        FieldFrom::Boundary(&boundary),
        false,
    );
    let access = own_block.access_locations();
    let sources: Vec<usize> = access.iter().filter_map(|p| p.index(dims)).collect();
    let d_acc = relaxed_field(
        dims,
        &view,
        carry_before,
        FieldFrom::Poses(&sources, 0),
        false,
    );
    let min_back = access
        .iter()
        .filter_map(|p| p.index(dims))
        .map(|i| d_back[i])
        .min()
        .unwrap_or(INF);
    let d_acc_depot = boundary
        .iter()
        .filter(|p| view.legal(**p, carry_before))
        .filter_map(|p| {
            let d = d_acc[p.index(dims)?];
            (d != INF).then(|| d + 1)
        })
        .min()
        .unwrap_or(INF);
    if min_back == INF || d_acc_depot == INF {
        return Replanned::NotBetter;
    }
    let min_back = min_back as Time;
    // (primary, earliest action step if not done, cost-to-go): primary = the earliest
    // possible return time; None = dead end.
    let estimate = |n: &Node| -> Option<(Time, Time, Time)> {
        let (end, act, hc) = match (n.pose, n.done) {
            (0, true) => (n.t, 0, 0),
            (p, true) => {
                let d = d_back[p as usize - 1];
                if d == INF {
                    return None;
                }
                (n.t + d as Time, 0, d as Time)
            }
            (p, false) => {
                let (d, depot) = if p == 0 {
                    (d_acc_depot, true)
                } else {
                    (d_acc[p as usize - 1], false)
                };
                if d == INF {
                    return None;
                }
                let act = (n.t + d as Time).max(lo);
                if act > hi {
                    return None;
                }
                let in_world = if depot { d as Time } else { act - n.t };
                (act + 1 + min_back, act, in_world + 1 + min_back)
            }
        };
        (end <= tmax).then_some((end, if early { act } else { 0 }, hc))
    };
    let state_of = |n: &Node| -> RobotState {
        if n.pose == 0 {
            RobotState::Depot
        } else {
            let carry = if n.done { carry_after } else { carry_before };
            RobotState::at(Pose::from_index(dims, n.pose as usize - 1), carry)
        }
    };
    let node_of = |t: Time, s: &RobotState, done: bool| -> Node {
        let pose = match s {
            RobotState::Depot => 0,
            RobotState::InWorld { pose, .. } => pose.index(dims).expect("in world") as u32 + 1,
        };
        Node { t, pose, done }
    };

    let start_node = Node {
        t: a,
        pose: 0,
        done: false,
    };
    let Some((p0, a0, h0)) = estimate(&start_node) else {
        return Replanned::NotBetter;
    };
    // The bound already shows that nothing better exists (the usual case: a shortest trip).
    if (p0.max(m_rest), a0, h0) >= old_key {
        return Replanned::NotBetter;
    }
    // Every time in the queue's keys fits its fields (longer plans are left as they are).
    if tmax.max(m_rest) >= QueueKey::MAX_TIME {
        return Replanned::NotBetter;
    }
    // g = (the block action's step once done, in the early mode; cost so far).
    type G = (Time, Time);
    let mut heap = BinaryHeap::new();
    // Per node reached: the best g and the node and action it was reached by.
    let mut best: NodeMap<(G, Node, Action)> = NodeMap::default();
    best.insert(start_node, ((0, 0), start_node, Action::Wait));
    heap.push(Reverse(QueueKey::new(
        [p0.max(m_rest), a0, h0],
        (0, 0),
        start_node,
    )));
    let mut expansions = 0u64;
    let mut cand: Vec<Action> = Vec::new();
    let mut goal = None;
    while let Some(Reverse(key)) = heap.pop() {
        let ([f0, f1, f2], g, n) = key.get();
        if best.get(&n).is_some_and(|&(b, ..)| b < g) {
            continue;
        }
        if (f0, f1, f2) >= old_key {
            break; // every remaining path is at least as costly as the old trip
        }
        if n.pose == 0 && n.done {
            goal = Some((n, g));
            break;
        }
        expansions += 1;
        if expansions > 200_000 {
            break;
        }
        if n.t >= tmax {
            continue;
        }
        let state = state_of(&n);
        let t = n.t;
        let w0 = occ(t, n.done);
        cand.clear();
        match state {
            RobotState::Depot => {
                push_depot_moves(&boundary, carry_before, &mut cand);
            }
            RobotState::InWorld { pose, .. } => {
                push_motions(dims, pose, &mut cand);
                if dims.is_boundary(pose.cell) {
                    cand.push(Action::Exit);
                }
                if !n.done && (lo..=hi).contains(&t) && access.contains(&pose) {
                    cand.push(own.primitive());
                }
            }
        }
        let (id0, id1) = (id_of(t, n.done), id_of(t + 1, n.done));
        // Every step from here sweeps the robot's cells now: if another robot takes one, no
        // step fits; else the steps other than the own block action need not check them again.
        let here = match state {
            RobotState::InWorld { pose, carry } => Some((pose, carry)),
            RobotState::Depot => None,
        };
        if here.is_some_and(|(pose, carry)| {
            robot_cells(pose, carry).any(|c| dims.index(c).is_some_and(|i| reserved(t as usize, i)))
        }) {
            continue;
        }
        for action in &cand {
            let is_own = block_change(action).is_some();
            // Every step but the own block action: the rules of `apply_action` and the
            // legality part of `step_fits` (the end state legal after the step too, a turn's
            // square clear after it), with the poses' legality remembered per world.
            let end = if is_own {
                apply_action(w0, |b| *b == own_block, state, action).ok()
            } else {
                let same = same_next[(t - a) as usize][usize::from(n.done)];
                let fits = |q: Pose, _: macc_world::Carry| {
                    if legal(id0, n.done, q) && (same || legal(id1, n.done, q)) {
                        Ok(())
                    } else {
                        Err(macc_world::Rule::EndStateBlocked)
                    }
                };
                apply_action_with(w0, |b| *b == own_block, state, action, fits)
                    .ok()
                    .filter(|_| match (action, here) {
                        (Action::Turn, Some((pose, carry))) => {
                            same || turn_is_clear(occ(t + 1, n.done), pose, carry)
                        }
                        _ => true,
                    })
            };
            let Some(end) = end else {
                continue;
            };
            let done = n.done || is_own;
            let m = node_of(t + 1, &end, done);
            let g2: G = (
                if is_own && early { t } else { g.0 },
                g.1 + Time::from(*action != Action::Wait),
            );
            if best.get(&m).is_some_and(|&(b, ..)| b <= g2) {
                continue;
            }
            let Some((pm, am, hm)) = estimate(&m) else {
                continue;
            };
            let fits = if is_own {
                let w1 = occ(t + 1, done);
                step_fits(dims, w0, w1, w0 == w1, &state, action, &end, |i| {
                    reserved(t as usize, i)
                })
            } else {
                // The cells now are checked above: the end's and a turn's square are left.
                let end_cells = match end {
                    RobotState::InWorld { pose, carry } => Some(robot_cells(pose, carry)),
                    RobotState::Depot => None,
                };
                let square = match (action, here) {
                    (Action::Turn, Some((pose, carry))) => Some(turn_square(pose, carry)),
                    _ => None,
                };
                !end_cells
                    .into_iter()
                    .flatten()
                    .chain(square.into_iter().flatten())
                    .any(|c| dims.index(c).is_some_and(|i| reserved(t as usize, i)))
            };
            if !fits {
                continue;
            }
            best.insert(m, (g2, n, *action));
            let act = if done { g2.0 } else { am };
            heap.push(Reverse(QueueKey::new(
                [pm.max(m_rest), act, g2.1 + hm],
                g2,
                m,
            )));
        }
    }
    stats.expansions += expansions;
    let Some((goal, (act, cost))) = goal else {
        // The search gave up (expansion limit) in the flexible mode: the fixed one is smaller.
        return if flexible && expansions > 200_000 {
            Replanned::TryFixed
        } else {
            Replanned::NotBetter
        };
    };
    if (goal.t.max(m_rest), act, cost) >= old_key {
        return Replanned::NotBetter;
    }
    let mut path = Vec::new();
    let mut n = goal;
    while n != start_node {
        let (_, p, act) = best[&n];
        path.push(act);
        n = p;
    }
    path.reverse();
    let old = &robots[r];
    let mut list: Vec<Action> = old[..a as usize].to_vec();
    list.extend(path);
    if let Some(b) = next_enter {
        while (list.len() as Time) < b {
            list.push(Action::Wait);
        }
        list.extend_from_slice(&old[b as usize..]);
    }
    while list.last() == Some(&Action::Wait) {
        list.pop();
    }
    Replanned::Better(list)
}

/// Trips of other robots in a group re-planned together with its seed.
const GROUP_NEIGHBOURS: usize = 2;

/// How near (in x and in y, in one step) another trip's swept cells must come to the seed's
/// for it to join the seed's group.
const GROUP_REACH: i32 = 2;

/// What [`group_pass`] did.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct GroupStats {
    /// Groups formed and looked at.
    pub(crate) groups: u64,
    /// Orders of a group re-planned trip by trip (the others were cut short by the bound).
    pub(crate) orders: u64,
    /// Groups whose re-planning was kept.
    pub(crate) kept: u64,
    pub(crate) expansions: u64,
}

/// Re-plans small groups of trips together, for trips that the robots around them keep from
/// being short (a trip re-planned alone must go round the others as they are, so neither of
/// two trips in each other's way gets shorter on its own).
///
/// A group is a *seed*, a trip longer than any trip to its block can be (the longest excess
/// over [`trip_lower_bound`] first), and the trips of up to [`GROUP_NEIGHBOURS`] other robots
/// whose swept cells come within [`GROUP_REACH`] of the seed's in the same steps (the most such
/// steps first). Every trip of the group is first re-planned around everything but the
/// group's other trips: its length then bounds its length in any order from below, and if
/// these lengths add up to no less than the group's now, the group is passed over. Otherwise,
/// for every order of the group led by a trip that got shorter that way, the trips are
/// re-planned in turn, each around everything but the group's trips not yet re-planned, until
/// the bound shows the order cannot help. Block actions stay at their steps, so the world's
/// timeline does not change. The first order whose plan validates with a lower (makespan, sum
/// of costs) is kept, and the seeds are taken again from the new plan. At most `max_groups`
/// groups are looked at (a group is looked at once). With a spare core (`spare`) the next group
/// is tried at the same time on the same plan, and its result is used only if the first one
/// changed nothing: the plan and the counts are those of one group after the other.
pub(crate) fn group_pass(
    start: &World,
    goal: &[Block],
    robots: Vec<Vec<Action>>,
    budget: Budget,
    max_groups: usize,
    spare: SpareCore,
) -> (Vec<Vec<Action>>, GroupStats) {
    let dims = start.dims();
    let mut robots = robots;
    let mut stats = GroupStats::default();
    let mut seen: std::collections::BTreeSet<Vec<(usize, usize)>> = Default::default();
    'restart: loop {
        if budget.over() {
            return (robots, stats);
        }
        let Some(rp) = replay(start, &robots, budget.deadline) else {
            return (robots, stats);
        };
        let trips = single_action_trips(dims, &robots);
        let groups = trip_groups(dims, &rp, &trips, &seen);
        let mut i = 0;
        while i < groups.len() {
            if stats.groups >= max_groups as u64 || budget.no_room_to_validate() {
                return (robots, stats);
            }
            // With a spare core the next group is tried at the same time, on the same plan;
            // its result counts only if this one's changes nothing (as one after the other).
            let ahead = groups
                .get(i + 1)
                .filter(|_| stats.groups + 1 < max_groups as u64 && spare.free());
            let try_one = |g: &[usize]| try_group(start, goal, &robots, &rp, &trips, g, budget);
            let (first, second) = match ahead {
                Some(next) => std::thread::scope(|scope| {
                    let other = scope.spawn(|| try_one(next));
                    let first = try_one(&groups[i]);
                    (first, other.join().ok())
                }),
                None => (try_one(&groups[i]), None),
            };
            for (k, tried) in std::iter::once(first).chain(second).enumerate() {
                seen.insert(group_id(&trips, &groups[i + k]));
                stats.groups += 1;
                stats.orders += tried.orders;
                stats.expansions += tried.expansions;
                if let Some(new) = tried.kept {
                    robots = new;
                    stats.kept += 1;
                    continue 'restart;
                }
                if tried.stop {
                    return (robots, stats);
                }
            }
            i += if ahead.is_some() { 2 } else { 1 };
        }
        return (robots, stats);
    }
}

/// The groups of a plan, seed by seed (see [`group_pass`]), except those in `seen`; each once.
fn trip_groups(
    dims: macc_world::Dims,
    rp: &Replay,
    trips: &[GroupTrip],
    seen: &std::collections::BTreeSet<Vec<(usize, usize)>>,
) -> Vec<Vec<usize>> {
    let mut seeds: Vec<usize> = (0..trips.len()).filter(|&i| trips[i].excess > 0).collect();
    seeds.sort_by_key(|&i| (Reverse(trips[i].excess), trips[i].act, trips[i].robot));
    let near = |a: &[usize], b: &[usize]| {
        a.iter().any(|&x| {
            let p = dims.cell(x);
            b.iter().any(|&y| {
                let q = dims.cell(y);
                (p.x - q.x).abs() <= GROUP_REACH && (p.y - q.y).abs() <= GROUP_REACH
            })
        })
    };
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut ids: std::collections::BTreeSet<Vec<(usize, usize)>> = Default::default();
    for &si in &seeds {
        let seed = &trips[si];
        // Other robots' trips, by the number of steps they come near the seed.
        let mut close: Vec<(usize, usize)> = Vec::new();
        for (j, t) in trips.iter().enumerate() {
            if t.robot == seed.robot || t.exit < seed.enter || t.enter > seed.exit {
                continue;
            }
            let steps = (seed.enter.max(t.enter)..=seed.exit.min(t.exit))
                .filter(|&s| near(&rp.swept[seed.robot][s], &rp.swept[t.robot][s]))
                .count();
            if steps > 0 {
                close.push((steps, j));
            }
        }
        close.sort_by_key(|&(steps, j)| (Reverse(steps), j));
        let mut group = vec![si];
        for &(_, j) in &close {
            if group.len() > GROUP_NEIGHBOURS {
                break;
            }
            if group.iter().all(|&g| trips[g].robot != trips[j].robot) {
                group.push(j);
            }
        }
        if group.len() < 2 {
            continue;
        }
        let id = group_id(trips, &group);
        if !seen.contains(&id) && ids.insert(id) {
            groups.push(group);
        }
    }
    groups
}

/// A group is known by its trips' (robot, block action step), sorted.
fn group_id(trips: &[GroupTrip], group: &[usize]) -> Vec<(usize, usize)> {
    let mut id: Vec<(usize, usize)> = group
        .iter()
        .map(|&g| (trips[g].robot, trips[g].act))
        .collect();
    id.sort_unstable();
    id
}

/// What trying one group gave.
struct GroupTry {
    /// The plan with the group re-planned, valid and better.
    kept: Option<Vec<Vec<Action>>>,
    orders: u64,
    expansions: u64,
    /// No time was left to validate.
    stop: bool,
}

/// Tries one group of [`group_pass`] on the plan `robots` (replayed in `rp`).
fn try_group(
    start: &World,
    goal: &[Block],
    robots: &[Vec<Action>],
    rp: &Replay,
    trips: &[GroupTrip],
    group: &[usize],
    budget: Budget,
) -> GroupTry {
    let dims = start.dims();
    let old_key = plan_key(robots);
    let mut search = ImproveStats::default();
    let mut out = GroupTry {
        kept: None,
        orders: 0,
        expansions: 0,
        stop: false,
    };
    // Each trip around everything but the group's other trips: (list, length alone, length
    // now).
    let mut alone: Vec<(Vec<Action>, Time, Time)> = Vec::with_capacity(group.len());
    for &g in group {
        let t = &trips[g];
        // A trip as short as any trip to its block can be stays as it is.
        if t.excess == 0 {
            alone.push((robots[t.robot].clone(), t.len(), t.len()));
            continue;
        }
        let others: Vec<(usize, usize, usize)> = group
            .iter()
            .filter(|&&h| h != g)
            .map(|&h| trips[h].span())
            .collect();
        let mode = Mode {
            flexible: false,
            early: false,
            reserve: Reserve::ExactExcept(&others),
            improve: false,
        };
        let now = t.len();
        alone.push(
            match replan_trip(start, robots, rp, (t.robot, t.trip), mode, &mut search) {
                Replanned::Better(list) => {
                    let len = trip_len(&list, t.trip).unwrap_or(now);
                    (list, len, now)
                }
                _ => (robots[t.robot].clone(), now, now),
            },
        );
    }
    let now: Time = alone.iter().map(|a| a.2).sum();
    if alone.iter().map(|a| a.1).sum::<Time>() < now {
        for order in permutations(group.len()) {
            // An order led by a trip no shorter alone is an order of the others with that
            // trip as it is: that is the group of another seed.
            let lead = order[0];
            if alone[lead].1 >= alone[lead].2 {
                continue;
            }
            if budget.no_room_to_validate() {
                out.stop = true;
                break;
            }
            out.orders += 1;
            let r0 = trips[group[lead]].robot;
            let mut new = robots.to_vec();
            new[r0] = alone[lead].0.clone();
            let mut rp2 = rp.with_robot(dims, r0, &new[r0]);
            let mut so_far = alone[lead].1;
            let mut ok = true;
            for (i, &o) in order.iter().enumerate().skip(1) {
                // The bound: the lengths so far, and the rest's lengths alone.
                if so_far + order[i..].iter().map(|&q| alone[q].1).sum::<Time>() >= now {
                    ok = false;
                    break;
                }
                let t = &trips[group[o]];
                let rest: Vec<(usize, usize, usize)> = order[i + 1..]
                    .iter()
                    .map(|&q| trips[group[q]].span())
                    .collect();
                let mode = Mode {
                    flexible: false,
                    early: false,
                    reserve: Reserve::ExactExcept(&rest),
                    improve: false,
                };
                match replan_trip(start, &new, &rp2, (t.robot, t.trip), mode, &mut search) {
                    Replanned::Better(list) => {
                        so_far += trip_len(&list, t.trip).unwrap_or(alone[o].2);
                        rp2 = rp2.with_robot(dims, t.robot, &list);
                        new[t.robot] = list;
                    }
                    _ => {
                        ok = false;
                        break;
                    }
                }
            }
            if ok
                && plan_key(&new) < old_key
                && macc_world::validate(start, goal, &macc_world::Plan::new(new.clone())).is_ok()
            {
                out.kept = Some(new);
                break;
            }
        }
    }
    out.expansions = search.expansions;
    out
}

/// A trip with one block action, for [`group_pass`].
struct GroupTrip {
    robot: usize,
    /// Its ordinal among the robot's trips.
    trip: usize,
    enter: usize,
    exit: usize,
    act: usize,
    /// Its length over [`trip_lower_bound`].
    excess: Time,
}

impl GroupTrip {
    fn len(&self) -> Time {
        (self.exit - self.enter + 1) as Time
    }

    /// `(robot, enter, exit)`, as [`Reserve`] takes trips.
    fn span(&self) -> (usize, usize, usize) {
        (self.robot, self.enter, self.exit)
    }
}

/// Every trip with one block action of the plan (a merged trip is left as it is).
fn single_action_trips(dims: macc_world::Dims, robots: &[Vec<Action>]) -> Vec<GroupTrip> {
    let mut out = Vec::new();
    for (robot, acts) in robots.iter().enumerate() {
        let Some(trips) = trips_of(acts) else {
            continue;
        };
        for (trip, t) in trips.iter().enumerate() {
            if t.acts.len() == 1 {
                let len = (t.exit - t.enter + 1) as Time;
                out.push(GroupTrip {
                    robot,
                    trip,
                    enter: t.enter,
                    exit: t.exit,
                    act: t.act,
                    excess: len.saturating_sub(trip_lower_bound(dims, &t.action.block())),
                });
            }
        }
    }
    out
}

/// The length of trip `k` of an action list.
fn trip_len(actions: &[Action], k: usize) -> Option<Time> {
    trips_of(actions)?
        .get(k)
        .map(|t| (t.exit - t.enter + 1) as Time)
}

/// Every order of `0..n`, in lexicographic order.
fn permutations(n: usize) -> Vec<Vec<usize>> {
    fn extend(prefix: &mut Vec<usize>, n: usize, out: &mut Vec<Vec<usize>>) {
        if prefix.len() == n {
            out.push(prefix.clone());
            return;
        }
        for i in 0..n {
            if !prefix.contains(&i) {
                prefix.push(i);
                extend(prefix, n, out);
                prefix.pop();
            }
        }
    }
    let mut out = Vec::new();
    extend(&mut Vec::with_capacity(n), n, &mut out);
    out
}

/// Merges pairs of trips into one (a robot that has just placed a block walks on to pick up a
/// block, or carries the block it picked up on to where a block of that length is placed).
/// Each block action of the two trips may move within its [`action_window`] (in the merged
/// trip's free time), so the rest of the world's timeline stays consistent: a scaffold can be
/// taken away as soon as the robot that placed the last block on it is there, not when the
/// robot of its own trip would have come. Each merge is kept only if the plan's (makespan, sum
/// of costs) strictly improves and it validates (which checks the other robots against the
/// moved actions). Returns whether anything changed.
pub(crate) fn merge_trips(
    start: &World,
    goal: &[Block],
    robots: &mut Vec<Vec<Action>>,
    budget: Budget,
    steps: MergeSteps,
    stats: &mut ImproveStats,
) -> bool {
    let dims = start.dims();
    let mut changed = false;
    // Candidate pairs that failed, so that they are not tried again: (robot, first act step).
    let mut failed: Vec<((usize, usize), (usize, usize))> = Vec::new();
    loop {
        if budget.over() {
            return changed;
        }
        let trips: Vec<Option<Vec<Trip>>> = robots.iter().map(|a| trips_of(a)).collect();
        let Some(rp) = replay(start, robots, budget.deadline) else {
            return changed;
        };
        // (gain estimate, X = (robot, trip), Y = (robot, trip)).
        let mut cands: Vec<(usize, TripRef, TripRef)> = Vec::new();
        for (r1, t1) in trips.iter().enumerate() {
            let Some(t1) = t1 else { continue };
            for (i, x) in t1.iter().enumerate() {
                let &(tx, ax) = x.acts.last().expect("a trip has a block action");
                for (r2, t2) in trips.iter().enumerate() {
                    let Some(t2) = t2 else { continue };
                    for (j, y) in t2.iter().enumerate() {
                        let (ty, ay) = y.acts[0];
                        if ty <= tx || ax.carry_after() != ay.carry_before() {
                            continue;
                        }
                        // Robot r1 must be free until Y is done.
                        if r1 == r2 && j != i + 1 {
                            continue;
                        }
                        if r1 != r2 && t1.get(i + 1).is_some_and(|n| n.enter <= ty + 1) {
                            continue;
                        }
                        let saved = (x.exit - tx) + (ty - y.enter);
                        if failed.contains(&((r1, x.act), (r2, y.act))) {
                            continue;
                        }
                        let gap = match steps {
                            // Exact: the robot is in the world between the two steps.
                            MergeSteps::Fixed => {
                                let gap = ty - tx - 1;
                                if gap >= saved {
                                    continue;
                                }
                                gap
                            }
                            // An estimate for the order only: the merged trip is planned anew
                            // from the depot, so it may gain elsewhere too.
                            MergeSteps::Movable => {
                                let own = |s: usize, rr: usize| {
                                    (rr, s) == (r1, tx) || (rr, s) == (r2, ty)
                                };
                                let all = (0, Time::MAX);
                                let (bx, by) = (ax.block(), ay.block());
                                let (_, hi_x) = action_window(dims, &rp, &bx, tx as Time, all, own);
                                let (lo_y, _) = action_window(dims, &rp, &by, ty as Time, all, own);
                                lo_y.saturating_sub(hi_x.saturating_add(1))
                                    .max(access_distance(&bx, &by))
                                    as usize
                            }
                        };
                        cands.push((saved.saturating_sub(gap), (r1, i), (r2, j)));
                    }
                }
            }
        }
        cands.sort_by_key(|&(g, x, y)| (Reverse(g), x, y));
        let mut merged = false;
        let key = |rs: &[Vec<Action>]| {
            let p = macc_world::Plan::new(rs.to_vec());
            (p.makespan(), p.sum_of_costs())
        };
        let old_key = key(robots);
        for &(_, (r1, i), (r2, j)) in cands.iter().take(MERGE_TRIES) {
            if budget.over() {
                return changed;
            }
            stats.trips_replanned += 1;
            let t1 = trips[r1].as_ref().expect("candidate");
            let t2 = trips[r2].as_ref().expect("candidate");
            let (x, y) = (&t1[i], &t2[j]);
            let a = if i > 0 { t1[i - 1].exit + 1 } else { 0 };
            // r1's next trip after the merged one.
            let next = if r1 == r2 {
                t1.get(i + 2)
            } else {
                t1.get(i + 1)
            };
            let tmax = next.map_or(old_key.0 as Time, |n| n.enter as Time);
            let own = |s: usize, rr: usize| {
                (rr == r1 && x.acts.iter().any(|&(t, _)| t == s))
                    || (rr == r2 && y.acts.iter().any(|&(t, _)| t == s))
            };
            let acts: Vec<MovableAction> = (x.acts.iter().chain(&y.acts))
                .map(|&(t, action)| MovableAction {
                    step: t as Time,
                    window: match steps {
                        MergeSteps::Fixed => (t as Time, t as Time),
                        MergeSteps::Movable => action_window(
                            dims,
                            &rp,
                            &action.block(),
                            t as Time,
                            (a as Time + 1, tmax),
                            own,
                        ),
                    },
                    action,
                })
                .collect();
            let excluded = [(r1, x.enter, x.exit), (r2, y.enter, y.exit)];
            // Only a merged trip cheaper than the two is looked for (a merge that would only
            // shorten the makespan at a higher cost is passed over).
            let max_cost = (x.exit - x.enter + y.exit - y.enter + 1) as Time;
            let bounds = (a as Time, tmax, max_cost);
            let found = search_merged(dims, &rp, &acts, bounds, &excluded, stats);
            let mut ok = false;
            if let Some(path) = found {
                let mut new = robots.clone();
                // Y's trip becomes waiting at the depot.
                for a in &mut new[r2][y.enter..=y.exit] {
                    *a = Action::Wait;
                }
                let old1 = &new[r1];
                let mut list: Vec<Action> = old1[..a].to_vec();
                list.extend(path);
                if let Some(n) = next {
                    while list.len() < n.enter {
                        list.push(Action::Wait);
                    }
                    list.extend_from_slice(&old1[n.enter..]);
                }
                new[r1] = list;
                for l in new.iter_mut() {
                    while l.last() == Some(&Action::Wait) {
                        l.pop();
                    }
                }
                if key(&new) < old_key && budget.no_room_to_validate() {
                    return changed;
                }
                if key(&new) < old_key
                    && macc_world::validate(start, goal, &macc_world::Plan::new(new.clone()))
                        .is_ok()
                {
                    *robots = new;
                    ok = true;
                }
            }
            if ok {
                stats.improvements += 1;
                merged = true;
                changed = true;
                break;
            }
            failed.push(((r1, x.act), (r2, y.act)));
        }
        if !merged {
            return changed;
        }
    }
}

/// A lower bound on the moves between an access location of `a` and one of `b`: each move
/// changes x or y by one and z by at most one.
fn access_distance(a: &Block, b: &Block) -> Time {
    let mut best = Time::MAX;
    for p in a.access_locations() {
        for q in b.access_locations() {
            let (d, e) = (p.cell, q.cell);
            let flat = d.x.abs_diff(e.x) + d.y.abs_diff(e.y);
            best = best.min(Time::from(flat.max(d.z.abs_diff(e.z))));
        }
    }
    best
}

/// (robot, trip ordinal).
type TripRef = (usize, usize);

/// Where [`merge_trips`] may put the block actions of the trips it merges.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum MergeSteps {
    /// At their steps: the world's timeline does not change.
    Fixed,
    /// Anywhere in their [`action_window`]s.
    Movable,
}

/// Candidate pairs tried per round of [`merge_trips`] (best estimated gain first).
const MERGE_TRIES: usize = 24;

/// A state of [`search_fixed`]: time, 0 at the depot or pose index + 1, block actions done.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
struct PNode {
    t: Time,
    pose: u32,
    phase: u8,
}

/// The depot's candidates: wait, or enter at a boundary pose carrying `carry`.
fn push_depot_moves(boundary: &[Pose], carry: macc_world::Carry, cand: &mut Vec<Action>) {
    cand.push(Action::Wait);
    for q in boundary {
        cand.push(Action::Enter {
            at: q.cell,
            rotation: q.rotation,
            carry,
        });
    }
}

/// The in-world motion candidates from `pose` (moves along the driving axis, one level up, level
/// or down, inside the world, then the turn); the searches check them against the worlds.
fn push_motions(dims: macc_world::Dims, pose: Pose, cand: &mut Vec<Action>) {
    for flat in pose.drive_neighbours() {
        for dz in [0, 1, -1] {
            let to = flat.offset(0, 0, dz);
            if dims.contains(to) {
                cand.push(Action::Move { to });
            }
        }
    }
    cand.push(Action::Turn);
}

/// Whether one step that [`apply_action`] allowed in `w0` fits the fixed rest of the plan: the
/// end state legal in the worlds before and after the step, a turn's square clear after it, and
/// none of its swept cells reserved by another robot (`reserved` takes a cell index). `same`:
/// `w1` has the same cells as `w0`.
#[allow(clippy::too_many_arguments)] // the step and its two worlds
fn step_fits(
    dims: macc_world::Dims,
    w0: &Occupancy,
    w1: &Occupancy,
    same: bool,
    state: &RobotState,
    action: &Action,
    end: &RobotState,
    reserved: impl Fn(usize) -> bool,
) -> bool {
    // `apply_action` has checked a motion's end state (and a turn's square) in `w0` already; a
    // block action's end state has another carry.
    let block_action = matches!(action, Action::Place(_) | Action::Pickup(_));
    if let RobotState::InWorld { pose, carry } = *end
        && ((block_action && legality(w0, pose, carry).is_err())
            || (!same && legality(w1, pose, carry).is_err()))
    {
        return false;
    }
    if let (Action::Turn, RobotState::InWorld { pose, carry }) = (action, *state)
        && !same
        && !turn_is_clear(w1, pose, carry)
    {
        return false;
    }
    !swept_cell_iter(state, action, end).any(|c| dims.index(c).is_some_and(&reserved))
}

/// The relaxed view of a stretch of worlds (the first one included): the cells filled in every
/// one of them (`sure`) and in any (`poss`).
fn relaxed_view<'a>(dims: macc_world::Dims, worlds: impl Iterator<Item = &'a Occupancy>) -> View {
    let cells = dims.cell_count();
    let mut and: Option<Vec<u64>> = None;
    let mut or: Vec<u64> = Vec::new();
    for w in worlds {
        match &mut and {
            None => {
                and = Some(w.words().to_vec());
                or = w.words().to_vec();
            }
            Some(and) => {
                for (i, &x) in w.words().iter().enumerate().take(and.len()) {
                    and[i] &= x;
                    or[i] |= x;
                }
            }
        }
    }
    let and = and.unwrap_or_default();
    let mut sure = Occupancy::empty(dims);
    let mut poss = Occupancy::empty(dims);
    let bit = |v: &[u64], i: usize| v.get(i >> 6).is_some_and(|w| w >> (i & 63) & 1 == 1);
    for i in 0..cells {
        if bit(&and, i) {
            sure.set(dims.cell(i), true);
        }
        if bit(&or, i) {
            poss.set(dims.cell(i), true);
        }
    }
    View { sure, poss }
}

/// Every boundary pose (both rotations), where trips enter and leave.
fn boundary_poses(dims: macc_world::Dims) -> Vec<Pose> {
    dims.boundary_cells()
        .flat_map(|c| Rotation::BOTH.map(|r| Pose::new(c, r)))
        .collect()
}

/// A block action of a merged trip ([`search_merged`]): its step in the plan, and the steps it
/// may move to ([`action_window`]).
#[derive(Clone, Copy, Debug)]
struct MovableAction {
    step: Time,
    window: (Time, Time),
    action: BlockAction,
}

/// The cheapest trip from the depot (from time `a`) back to the depot (by `tmax`), of at most
/// `max_cost` actions, doing the block actions `acts` in order, each at a step of its window,
/// avoiding every robot's swept cells except those of the `excluded` trips `(robot, enter,
/// exit)`. The worlds are the plan's
/// timeline with the trip's own block actions at the steps the search does them. Returns its
/// actions from time `a` (leading waits included).
fn search_merged(
    dims: macc_world::Dims,
    rp: &Replay,
    acts: &[MovableAction],
    (a, tmax, max_cost): (Time, Time, Time),
    excluded: &[(usize, usize, usize)],
    stats: &mut ImproveStats,
) -> Option<Vec<Action>> {
    let n = acts.len();
    let last = rp.worlds.len() - 1;
    // The world at time `t` when the first `phase` block actions are done: the plan's, with
    // each own action that is done and was not yet, or not and was, turned over.
    let mut toggled: HashMap<(Time, u32), Rc<Occupancy>, BuildHasherDefault<NodeHasher>> =
        HashMap::default();
    let mut world = |t: Time, phase: usize| -> Rc<Occupancy> {
        let mask = (0..n)
            .filter(|&i| (i < phase) != (t > acts[i].step))
            .fold(0u32, |m, i| m | 1 << i);
        Rc::clone(toggled.entry((t, mask)).or_insert_with(|| {
            let mut w = rp.worlds[(t as usize).min(last)].clone();
            for (i, x) in acts.iter().enumerate() {
                if mask >> i & 1 == 1 {
                    // Done before its old step, or not yet after it.
                    match x.action {
                        BlockAction::Add(b) => w.set_block(&b, t <= x.step),
                        BlockAction::Remove(b) => w.set_block(&b, t > x.step),
                    }
                }
            }
            Rc::new(w)
        }))
    };
    let reserved = |t: usize, c: usize| -> bool {
        rp.swept_by_any(t, c)
            && !excluded
                .iter()
                .any(|&(r, e, x)| (e..=x).contains(&t) && rp.swept[r][t].contains(&c))
    };
    let carry = |phase: usize| -> macc_world::Carry {
        if phase < n {
            acts[phase].action.carry_before()
        } else {
            acts[n - 1].action.carry_after()
        }
    };
    // Relaxed view over the times of the trip, the own blocks' cells either way where they
    // may move.
    let (from, to) = (a as usize, tmax as usize + 1);
    let mut view = relaxed_view(dims, (from..=to).map(|t| &rp.worlds[t.min(last)]));
    for x in acts.iter().filter(|x| x.window != (x.step, x.step)) {
        let b = x.action.block();
        view.sure.set_block(&b, false);
        view.poss.set_block(&b, true);
    }
    let boundary = boundary_poses(dims);
    let d_back = relaxed_field(dims, &view, carry(n), FieldFrom::Boundary(&boundary), false);
    let d_acc: Vec<Rc<Vec<u32>>> = (0..n)
        .map(|i| {
            let sources: Vec<usize> = acts[i]
                .action
                .block()
                .access_locations()
                .iter()
                .filter_map(|p| p.index(dims))
                .collect();
            relaxed_field(dims, &view, carry(i), FieldFrom::Poses(&sources, 0), false)
        })
        .collect();
    let min_back = acts[n - 1]
        .action
        .block()
        .access_locations()
        .iter()
        .filter_map(|p| p.index(dims))
        .map(|k| d_back[k])
        .min()
        .unwrap_or(INF);
    let d_acc_depot = boundary
        .iter()
        .filter(|p| view.legal(**p, carry(0)))
        .filter_map(|p| {
            let d = d_acc[0][p.index(dims)?];
            (d != INF).then(|| d + 1)
        })
        .min()
        .unwrap_or(INF);
    if min_back == INF || d_acc_depot == INF {
        return None;
    }
    let back = min_back as Time;
    let (lo_last, hi_first) = (acts[n - 1].window.0, acts[0].window.1);
    // From a block action to the last one, at least: each action's step and the walk to the
    // next one's access location. (In the world a robot acts every step, so this is a cost too.)
    let mut later_acts = vec![0 as Time; n];
    for i in (0..n - 1).rev() {
        let walk = acts[i]
            .action
            .block()
            .access_locations()
            .iter()
            .filter_map(|p| p.index(dims))
            .map(|k| d_acc[i + 1][k])
            .min()
            .unwrap_or(INF);
        if walk == INF {
            return None;
        }
        later_acts[i] = later_acts[i + 1] + 1 + walk as Time;
    }
    let later_acts = |phase: usize| later_acts[phase];
    // (earliest end, cost-to-go), None = dead end.
    let estimate = |m: &PNode| -> Option<(Time, Time)> {
        let phase = m.phase as usize;
        let (end, hc) = if phase == n {
            if m.pose == 0 {
                (m.t, 0)
            } else {
                let d = d_back[m.pose as usize - 1];
                if d == INF {
                    return None;
                }
                (m.t + d as Time, d as Time)
            }
        } else if m.pose == 0 {
            if phase > 0 || m.t + d_acc_depot as Time > hi_first {
                return None;
            }
            let first = m.t + d_acc_depot as Time;
            let last_act = lo_last.max(first + later_acts(0));
            let between = lo_last.saturating_sub(hi_first).max(later_acts(0));
            (
                last_act + 1 + back,
                d_acc_depot as Time + between + 1 + back,
            )
        } else {
            let d = d_acc[phase][m.pose as usize - 1];
            if d == INF || m.t + d as Time > acts[phase].window.1 {
                return None;
            }
            let last_act = lo_last.max(m.t + d as Time + later_acts(phase));
            (last_act + 1 + back, (last_act - m.t) + 1 + back)
        };
        (end <= tmax).then_some((end, hc))
    };
    let start_node = PNode {
        t: a,
        pose: 0,
        phase: 0,
    };
    let (end0, h0) = estimate(&start_node)?;
    if h0 > max_cost {
        return None;
    }
    let mut heap = BinaryHeap::new();
    let mut best: HashMap<PNode, Time, BuildHasherDefault<NodeHasher>> = HashMap::default();
    let mut parent: HashMap<PNode, (PNode, Action), BuildHasherDefault<NodeHasher>> =
        HashMap::default();
    best.insert(start_node, 0);
    // Cheapest first, then the earliest end (the trip may be the plan's last), then later
    // states first.
    heap.push(Reverse((h0, end0, Reverse(a), 0, start_node)));
    let has = |b: &Block| acts.iter().any(|x| x.action.block() == *b);
    let mut expansions = 0u64;
    let mut cand: Vec<Action> = Vec::new();
    let mut goal = None;
    while let Some(Reverse((_, _, _, g, m))) = heap.pop() {
        if best.get(&m).is_some_and(|&b| b < g) {
            continue;
        }
        let phase = m.phase as usize;
        if m.pose == 0 && phase == n {
            goal = Some(m);
            break;
        }
        expansions += 1;
        if expansions > 200_000 || m.t >= tmax {
            if expansions > 200_000 {
                break;
            }
            continue;
        }
        let t = m.t;
        let state = if m.pose == 0 {
            RobotState::Depot
        } else {
            RobotState::at(Pose::from_index(dims, m.pose as usize - 1), carry(phase))
        };
        cand.clear();
        match state {
            RobotState::Depot => {
                push_depot_moves(&boundary, carry(0), &mut cand);
            }
            RobotState::InWorld { pose, .. } => {
                let window = acts.get(phase).map(|x| x.window);
                if let Some((lo, hi)) = window
                    && (lo..=hi).contains(&t)
                {
                    cand.push(acts[phase].action.primitive());
                }
                // At the end of its window the block action is due now.
                if window.is_none_or(|(_, hi)| t < hi) {
                    push_motions(dims, pose, &mut cand);
                    if phase == n && dims.is_boundary(pose.cell) {
                        cand.push(Action::Exit);
                    }
                }
            }
        }
        let w0 = world(t, phase);
        // The next world after a motion, and after the block action (at most one of the
        // candidates).
        let after_motion = world(t + 1, phase);
        let same_after_motion = w0 == after_motion;
        for action in &cand {
            let Ok(end) = apply_action(&w0, has, state, action) else {
                continue;
            };
            let acts_now = block_change(action).is_some();
            let next_phase = phase + usize::from(acts_now);
            let (w1, same) = if acts_now {
                let w1 = world(t + 1, next_phase);
                let same = w0 == w1;
                (w1, same)
            } else {
                (Rc::clone(&after_motion), same_after_motion)
            };
            let pose = match end {
                RobotState::Depot => 0,
                RobotState::InWorld { pose, .. } => pose.index(dims).expect("in world") as u32 + 1,
            };
            let node = PNode {
                t: t + 1,
                pose,
                phase: next_phase as u8,
            };
            let g2 = g + Time::from(*action != Action::Wait);
            if best.get(&node).is_some_and(|&b| b <= g2) {
                continue;
            }
            let Some((finish, h)) = estimate(&node).filter(|&(_, h)| g2 + h <= max_cost) else {
                continue;
            };
            if !step_fits(dims, &w0, &w1, same, &state, action, &end, |i| {
                reserved(t as usize, i)
            }) {
                continue;
            }
            best.insert(node, g2);
            parent.insert(node, (m, *action));
            heap.push(Reverse((g2 + h, finish, Reverse(node.t), g2, node)));
        }
    }
    stats.expansions += expansions;
    let goal = goal?;
    let mut path = Vec::new();
    let mut x = goal;
    while x != start_node {
        let (p, act) = parent[&x];
        path.push(act);
        x = p;
    }
    path.reverse();
    Some(path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use macc_world::{BlockLength, Cell, Dims, Plan};

    /// The packed queue keys order as the tuples they pack, and give them back.
    #[test]
    fn queue_keys_order_as_their_tuples() {
        let mut next = crate::test_rng(0x2545_f491_4f6c_dd1d);
        let mut keys = Vec::new();
        for _ in 0..2000 {
            // Small ranges, so that many keys tie on their first fields.
            let f = [next(4), next(4), next(4)];
            let g = (next(3), next(3));
            let n = Node {
                t: [0, 1, QueueKey::MAX_TIME - 1][next(3) as usize],
                pose: next(3) as u32,
                done: next(2) == 1,
            };
            let key = QueueKey::new(f, g, n);
            assert_eq!(key.get(), (f, g, n));
            keys.push(((f[0], f[1], f[2], Reverse(n.t), g, n), key));
        }
        for (a, ka) in &keys[..200] {
            for (b, kb) in &keys {
                assert_eq!(a.cmp(b), ka.cmp(kb), "{a:?} {b:?}");
            }
        }
    }

    /// A robot that dithers before placing its block gets a shortest trip, and the plan stays
    /// valid; a plan that is already shortest is left alone.
    #[test]
    fn detour_is_removed() {
        let dims = Dims::new(7, 7, 1).expect("dims");
        let start = World::empty(dims);
        let block = Block::new(BlockLength::ONE, Rotation::AlongX, Cell::new(3, 3, 0));
        let at = |y| Cell::new(3, y, 0);
        let mv = |y| Action::Move { to: at(y) };
        let detour = vec![
            Action::Enter {
                at: at(0),
                rotation: Rotation::AlongX,
                carry: Some(BlockLength::ONE),
            },
            mv(1),
            mv(2),
            mv(1),
            mv(2),
            Action::Place(block),
            mv(1),
            mv(0),
            Action::Exit,
        ];
        let goal = [block];
        let before = Plan::new(vec![detour.clone()]);
        assert!(macc_world::validate(&start, &goal, &before).is_ok());
        let deadline = Budget {
            deadline: Instant::now() + std::time::Duration::from_secs(10),
            validation: std::time::Duration::ZERO,
            cancel: None,
        };
        let (robots, stats) = improve(
            &start,
            &goal,
            vec![detour],
            deadline,
            4,
            false,
            SpareCore(None),
        );
        let after = Plan::new(robots.clone());
        assert!(macc_world::validate(&start, &goal, &after).is_ok());
        assert_eq!(after.sum_of_costs(), 7, "{robots:?}");
        assert!(after.makespan() <= before.makespan());
        assert!(stats.improvements >= 1);
        let core = std::sync::atomic::AtomicBool::new(true);
        let (again, stats) = improve(
            &start,
            &goal,
            robots.clone(),
            deadline,
            4,
            false,
            SpareCore(Some(&core)),
        );
        assert_eq!(again, robots);
        assert_eq!(stats.improvements, 0);
    }

    /// A cube placed for good may be placed with the other rotation: from the boundary cell
    /// beside it (enter, place, exit) instead of from a cell one step in on the other axis.
    /// A cube that is picked up again keeps its rotation.
    #[test]
    fn a_cube_placed_for_good_is_turned_for_a_shorter_trip() {
        let dims = Dims::new(5, 5, 1).expect("dims");
        let start = World::empty(dims);
        // Rotation 0: access (1, 1, 0) and (1, 3, 0); rotation 1 has (0, 2, 0) on the boundary.
        let block = Block::new(BlockLength::ONE, Rotation::AlongX, Cell::new(1, 2, 0));
        let along_y = |x, y| Action::Move {
            to: Cell::new(x, y, 0),
        };
        let long_way = vec![
            Action::Enter {
                at: Cell::new(1, 0, 0),
                rotation: Rotation::AlongX,
                carry: Some(BlockLength::ONE),
            },
            along_y(1, 1),
            Action::Place(block),
            along_y(1, 0),
            Action::Exit,
        ];
        let goal = [block];
        assert!(macc_world::validate(&start, &goal, &Plan::new(vec![long_way.clone()])).is_ok());
        let budget = Budget {
            deadline: Instant::now() + std::time::Duration::from_secs(10),
            validation: std::time::Duration::ZERO,
            cancel: None,
        };
        let (robots, _) = improve(
            &start,
            &goal,
            vec![long_way.clone()],
            budget,
            4,
            false,
            SpareCore(None),
        );
        let after = Plan::new(robots.clone());
        assert!(macc_world::validate(&start, &goal, &after).is_ok());
        assert_eq!(after.sum_of_costs(), 3, "{robots:?}");
        let turned = Block {
            rotation: Rotation::AlongY,
            ..block
        };
        assert!(robots[0].contains(&Action::Place(turned)), "{robots:?}");

        // The same cube picked up again by a second trip: its rotation must stay.
        let pickup = vec![
            Action::Wait,
            Action::Wait,
            Action::Wait,
            Action::Wait,
            Action::Wait,
            Action::Enter {
                at: Cell::new(1, 4, 0),
                rotation: Rotation::AlongX,
                carry: None,
            },
            along_y(1, 3),
            Action::Pickup(block),
            along_y(1, 4),
            Action::Exit,
        ];
        let plan = vec![long_way, pickup];
        assert!(macc_world::validate(&start, &[], &Plan::new(plan.clone())).is_ok());
        assert!(turned_placement(&plan, (0, 0)).is_none());
        let (robots, _) = improve(&start, &[], plan, budget, 4, false, SpareCore(None));
        assert!(macc_world::validate(&start, &[], &Plan::new(robots.clone())).is_ok());
        assert!(!robots.iter().flatten().any(|a| *a == Action::Place(turned)));
    }

    /// A robot that places a block next to one that another robot picks up a few steps later
    /// walks over and does the pick-up itself: one trip instead of two, same steps.
    /// The block that [`place_then_pickup`]'s second robot picks up.
    const PICKED_UP: Block = Block::new(BlockLength::ONE, Rotation::AlongX, Cell::new(3, 3, 0));

    /// A 7x7x1 world with one cube at (3, 3): one robot places a cube at (1, 3) from the
    /// depot and back (steps 0–6), another, after `waits` steps at the depot, picks up the
    /// cube at (3, 3) and goes back. Returns the start world, the goal and the two lists.
    fn place_then_pickup(waits: usize) -> (World, [Block; 1], Vec<Action>, Vec<Action>) {
        let dims = Dims::new(7, 7, 1).expect("dims");
        let b1 = Block::new(BlockLength::ONE, Rotation::AlongX, Cell::new(1, 3, 0));
        let b2 = PICKED_UP;
        let start = World::with_blocks(dims, [b2]).expect("world");
        let c = |x, y| Cell::new(x, y, 0);
        let mv = |x, y| Action::Move { to: c(x, y) };
        let r0 = vec![
            Action::Enter {
                at: c(1, 0),
                rotation: Rotation::AlongX,
                carry: Some(BlockLength::ONE),
            },
            mv(1, 1),
            mv(1, 2),
            Action::Place(b1),
            mv(1, 1),
            mv(1, 0),
            Action::Exit,
        ];
        let mut r1 = vec![Action::Wait; waits];
        r1.extend([
            Action::Enter {
                at: c(3, 0),
                rotation: Rotation::AlongX,
                carry: None,
            },
            mv(3, 1),
            mv(3, 2),
            Action::Pickup(b2),
            mv(3, 1),
            mv(3, 0),
            Action::Exit,
        ]);
        (start, [b1], r0, r1)
    }

    /// A pick-up planned long after a nearby placement: merged with its step kept, the robot
    /// would have to pace in the world until then (no gain, so no merge); with the pick-up
    /// moved to just after the placement, one short trip does both.
    #[test]
    fn a_late_pickup_is_moved_to_merge() {
        let (start, goal, r0, r1) = place_then_pickup(20);
        let b2 = PICKED_UP;
        let before = Plan::new(vec![r0.clone(), r1.clone()]);
        assert!(macc_world::validate(&start, &goal, &before).is_ok());
        let budget = Budget {
            deadline: Instant::now() + std::time::Duration::from_secs(10),
            validation: std::time::Duration::ZERO,
            cancel: None,
        };
        let mut stats = ImproveStats::default();
        let mut fixed = vec![r0.clone(), r1.clone()];
        assert!(!merge_trips(
            &start,
            &goal,
            &mut fixed,
            budget,
            MergeSteps::Fixed,
            &mut stats
        ));
        let mut robots = vec![r0, r1];
        assert!(merge_trips(
            &start,
            &goal,
            &mut robots,
            budget,
            MergeSteps::Movable,
            &mut stats
        ));
        let after = Plan::new(robots.clone());
        assert!(macc_world::validate(&start, &goal, &after).is_ok());
        assert!(after.sum_of_costs() < before.sum_of_costs(), "{robots:?}");
        assert!(after.makespan() < before.makespan(), "{robots:?}");
        assert!(robots[1].is_empty(), "{robots:?}");
        let pickup = robots[0].iter().position(|a| *a == Action::Pickup(b2));
        assert!(pickup.is_some_and(|t| t < 23), "{robots:?}");
    }

    #[test]
    fn place_then_pickup_trips_merge() {
        let (start, goal, r0, r1) = place_then_pickup(5);
        let before = Plan::new(vec![r0.clone(), r1.clone()]);
        assert!(macc_world::validate(&start, &goal, &before).is_ok());
        let mut robots = vec![r0, r1];
        let mut stats = ImproveStats::default();
        let deadline = Budget {
            deadline: Instant::now() + std::time::Duration::from_secs(10),
            validation: std::time::Duration::ZERO,
            cancel: None,
        };
        assert!(merge_trips(
            &start,
            &goal,
            &mut robots,
            deadline,
            MergeSteps::Fixed,
            &mut stats
        ));
        let after = Plan::new(robots.clone());
        assert!(macc_world::validate(&start, &goal, &after).is_ok());
        assert_eq!(after.sum_of_costs(), 12, "{robots:?}");
        assert_eq!(after.makespan(), before.makespan());
        assert!(robots[1].is_empty(), "{robots:?}");
    }
}
