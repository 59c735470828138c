//! Trip merges: one trip instead of two (place, then walk on to a pick-up; or carry a picked-up
//! block on to where one of its length is placed).

use super::*;

/// Merges pairs of trips into one (a robot that has just placed a block walks on to pick up a
/// block, or carries the block it picked up on to where a block of that length is placed).
/// Each block action of the two trips may move within its [`action_window`] (in the merged
/// trip's free time), so the rest of the world's timeline stays consistent: a scaffold can be
/// taken away as soon as the robot that placed the last block on it is there, not when the
/// robot of its own trip would have come. Each merge is kept only if the plan's (makespan, sum
/// of costs) strictly improves and it validates (which checks the other robots against the
/// moved actions). With [`ActionSteps::Fixed`] every block action stays at its step. Returns
/// the plan and what was done (`changes`: the merges kept).
pub(crate) fn merge_trips(pass: &Pass, plan: Plan, steps: ActionSteps) -> (Plan, ReplanStats) {
    let mut robots = action_lists(plan);
    let mut stats = ReplanStats::default();
    let Pass {
        start,
        goal,
        budget,
        ..
    } = *pass;
    merge_pairs(start, goal, &mut robots, budget, steps, &mut stats);
    (Plan::new(robots), stats)
}

/// [`merge_trips`] on the action lists `robots`; returns whether anything changed.
fn merge_pairs(
    start: &World,
    goal: &[Block],
    robots: &mut Vec<Vec<Action>>,
    budget: Budget,
    steps: ActionSteps,
    stats: &mut ReplanStats,
) -> bool {
    let dims = start.dims();
    let mut changed = false;
    // Candidate pairs that failed, so that they are not tried again: each trip by (robot, step
    // of its first block action).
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
                            ActionSteps::Fixed => {
                                let gap = ty - tx - 1;
                                if gap >= saved {
                                    continue;
                                }
                                gap
                            }
                            // An estimate for the order only: the merged trip is planned anew
                            // from the depot, so it may gain elsewhere too.
                            ActionSteps::Movable => {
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
                        let x = TripRef { robot: r1, trip: i };
                        let y = TripRef { robot: r2, trip: j };
                        cands.push((saved.saturating_sub(gap), x, y));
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
        for &(_, x, y) in cands.iter().take(MERGE_TRIES) {
            let (TripRef { robot: r1, trip: i }, TripRef { robot: r2, trip: j }) = (x, y);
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
                        ActionSteps::Fixed => (t as Time, t as Time),
                        ActionSteps::Movable => action_window(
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
            let excluded = [
                TripSpan {
                    robot: r1,
                    enter: x.enter,
                    exit: x.exit,
                },
                TripSpan {
                    robot: r2,
                    enter: y.enter,
                    exit: y.exit,
                },
            ];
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
                stats.changes += 1;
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
pub(super) fn access_distance(a: &Block, b: &Block) -> Time {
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

/// Candidate pairs tried per round of [`merge_trips`] (best estimated gain first).
pub(super) const MERGE_TRIES: usize = 24;
