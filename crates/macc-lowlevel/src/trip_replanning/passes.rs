//! The plain passes of trip re-planning over a whole plan, one trip at a time, with a helper
//! thread that re-plans the next trips of the order speculatively.

use super::*;

/// Passes of trip re-planning over a valid plan (see the module documentation), at most
/// `max_passes` (a pass that changes nothing ends them), each over every trip in the order of
/// `aim`; returns the plan (valid whenever the input was) and what was done.
///
/// With a spare core (`pass.spare`, from the start or from when it becomes free), a second
/// thread re-plans trips ahead in the order, speculatively, against the same plan: most
/// re-plannings give nothing, and as long as the earlier ones give nothing the later results
/// are what one thread would have computed; after a change, the results made against the old
/// plan are dropped. So the plan (and the statistics, which count only the results used) are
/// the same with one thread or two.
pub(crate) fn replan_passes(
    pass: &Pass,
    plan: Plan,
    aim: Aim,
    max_passes: usize,
) -> (Plan, ReplanStats) {
    let robots = action_lists(plan);
    let Some(rp) = replay(pass.start, &robots, pass.budget.deadline) else {
        return (Plan::new(robots), ReplanStats::default());
    };
    let snap = Arc::new(Snapshot { robots, rp });
    let (robots, stats) = if pass.spare.0.is_none() {
        run_passes(pass, snap, aim, max_passes, None)
    } else {
        std::thread::scope(|scope| {
            let spawn = || spawn_helper(scope, *pass, aim);
            // Returning drops the job sender, which ends the helper's loop.
            run_passes(pass, snap, aim, max_passes, Some(&spawn))
        })
    };
    (Plan::new(robots), stats)
}

/// What re-planning one trip of a pass gave.
pub(super) enum Outcome {
    /// Nothing better.
    Same,
    /// The robot's new action list (validated where the other robots may be affected).
    Changed(Vec<Action>),
    /// No time is left to validate: the pass stops.
    Stop,
}

/// Re-plans one trip, its block action within its window first, else at its step; then, if it
/// places a cube for good, with the cube turned.
pub(super) fn try_trip(
    pass: &Pass,
    snap: &Snapshot,
    trip: TripRef,
    aim: Aim,
    stats: &mut ReplanStats,
) -> Outcome {
    if let Some(outcome) = replan_one(pass, &snap.robots, &snap.rp, trip, aim, stats) {
        return outcome;
    }
    // A cube placed for good, turned (other access locations); the copy of the plan is made
    // only when the trip as it is gives nothing.
    if let Some(turned) = turned_placement(&snap.robots, trip)
        && let Some(outcome) = replan_one(pass, &turned, &snap.rp, trip, aim, stats)
    {
        return outcome;
    }
    Outcome::Same
}

/// [`try_trip`] on the plan `robots` (the snapshot's, or it with one cube turned): `None`
/// when nothing better is found.
fn replan_one(
    pass: &Pass,
    robots: &[Vec<Action>],
    rp: &Replay,
    trip: TripRef,
    aim: Aim,
    stats: &mut ReplanStats,
) -> Option<Outcome> {
    let r = trip.robot;
    for steps in [ActionSteps::Movable, ActionSteps::Fixed] {
        let mode = Mode::plain(steps, aim);
        let new_list = match replan_trip(pass.start, robots, rp, trip, mode, stats) {
            Replanned::Better(list) => list,
            Replanned::NotBetter => break,
            Replanned::TryFixed => continue,
        };
        if steps == ActionSteps::Fixed {
            return Some(Outcome::Changed(new_list));
        }
        if pass.budget.no_room_to_validate() {
            return Some(Outcome::Stop);
        }
        // With the block action moved the other robots may be affected: ask the validator.
        let mut new = robots.to_vec();
        new[r] = new_list;
        if macc_world::validate(pass.start, pass.goal, &Plan::new(new.clone())).is_ok() {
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
pub(super) fn turned_placement(
    robots: &[Vec<Action>],
    TripRef { robot: r, trip: k }: TripRef,
) -> Option<Vec<Vec<Action>>> {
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

/// The passes of [`replan_passes`] over the replayed plan `snap`, with a helper thread made
/// by `spawn_helper` once `pass.spare` says a core is free.
fn run_passes(
    pass: &Pass,
    mut snap: Arc<Snapshot>,
    aim: Aim,
    max_passes: usize,
    mut spawn_helper: Option<&dyn Fn() -> Helper>,
) -> (Vec<Vec<Action>>, ReplanStats) {
    let Pass {
        start,
        budget,
        spare,
        ..
    } = *pass;
    let early = aim == Aim::EarlierActions;
    let mut helper: Option<Helper> = None;
    let mut stats = ReplanStats::default();
    let finish = |snap: Arc<Snapshot>, stats| {
        let robots = Arc::try_unwrap(snap).map_or_else(|s| s.robots.clone(), |s| s.robots);
        (robots, stats)
    };
    // The plan's version (changes kept so far), and per trip the version at which re-planning
    // it last gave nothing: at the same version it would give nothing again (the searches are
    // deterministic), so it is skipped.
    let mut version = 0u64;
    let mut failed_at: std::collections::BTreeMap<TripRef, u64> = Default::default();
    // Bumped with every change and every pass: the helper's results of older epochs are stale.
    let mut epoch = 0u64;
    for _ in 0..max_passes {
        let mut improved = false;
        // Latest exit first (those set the makespan), or for earlier block actions the
        // earliest block action first (so that later ones can follow them): (sort key, trip).
        let mut order: Vec<(usize, TripRef)> = Vec::new();
        for (r, acts) in snap.robots.iter().enumerate() {
            if let Some(trips) = trips_of(acts) {
                for (k, t) in trips.iter().enumerate() {
                    order.push((t.exit, TripRef { robot: r, trip: k }));
                    if early {
                        order.last_mut().expect("pushed").0 = usize::MAX - t.act;
                    }
                }
            }
        }
        order.sort_by_key(|&(exit, trip)| (Reverse(exit), trip));
        let trip_at = |pos: usize| order[pos].1;
        epoch += 1;
        // Results of this epoch not used yet, by position; positions before `next` have been
        // evaluated or handed to the helper in this epoch; `cursor` is the next one to use.
        let mut results: BTreeMap<usize, (Outcome, ReplanStats)> = BTreeMap::new();
        let mut next = 0;
        let mut cursor = 0;
        loop {
            // Use the results in order, as one thread would have computed them.
            while cursor < order.len() {
                if budget.over() {
                    return finish(snap, stats);
                }
                let trip = trip_at(cursor);
                if failed_at.get(&trip) == Some(&version) {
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
                        failed_at.insert(trip, version);
                    }
                    Outcome::Changed(list) => {
                        let mut robots = snap.robots.clone();
                        robots[trip.robot] = list;
                        stats.changes += 1;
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
                let mut s = ReplanStats::default();
                let outcome = try_trip(pass, &snap, trip_at(pos), aim, &mut s);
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
