//! Trip boosts: a trip re-planned as if the robots in its way were not there, then those
//! robots' trips around it.

use super::*;

/// Trips of other robots in the way of a path: at most this many are re-planned around it.
pub(super) const MAX_BLOCKERS: usize = 3;

/// Re-plans trip `k` of robot `r` as if the robots in its way were not there (those whose
/// swept cells the best trip ignoring every other robot would cross), then each of those
/// trips with its block action at its step around the new one. Returns the new plan if it is
/// valid and better: with [`Aim::EarlierActions`] the makespan no worse and the trip's block
/// action earlier, with [`Aim::LowerKey`] a lower (makespan, sum of costs).
fn boost_trip(
    pass: &Pass,
    robots: &[Vec<Action>],
    rp: &Replay,
    trip: TripRef,
    aim: Aim,
    stats: &mut ReplanStats,
) -> Option<Vec<Vec<Action>>> {
    let Pass {
        start,
        goal,
        budget,
        ..
    } = *pass;
    let TripRef { robot: r, trip: k } = trip;
    let early = aim == Aim::EarlierActions;
    // The objective: (makespan, then for earlier actions the trip's block action step, else
    // the sum of costs).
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
    for steps in [ActionSteps::Movable, ActionSteps::Fixed] {
        if budget.over() {
            return None;
        }
        let ideal_mode = Mode {
            steps,
            aim,
            reserve: Reserve::Nobody,
            accept: Accept::Better,
        };
        let ideal = match replan_trip(start, robots, rp, trip, ideal_mode, stats) {
            Replanned::Better(list) => list,
            Replanned::NotBetter => return None,
            Replanned::TryFixed => continue,
        };
        // The trips whose swept cells the ideal path crosses.
        let mut blockers: Vec<(TripRef, TripSpan)> = Vec::new();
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
                    let b = (
                        TripRef {
                            robot: rr,
                            trip: kk,
                        },
                        TripSpan {
                            robot: rr,
                            enter: trips[kk].enter,
                            exit: trips[kk].exit,
                        },
                    );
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
        let except: Vec<TripSpan> = blockers.iter().map(|&(_, span)| span).collect();
        let first = Mode {
            steps,
            aim,
            reserve: Reserve::Except(&except),
            accept: Accept::Better,
        };
        let Replanned::Better(list) = replan_trip(start, robots, rp, trip, first, stats) else {
            continue;
        };
        let mut new = robots.to_vec();
        new[r] = list;
        // The blockers, earliest first, each around everything else.
        blockers.sort_by_key(|&(blocker, span)| (span.enter, blocker));
        let mut ok = true;
        for &(blocker, _) in &blockers {
            let rp2 = replay(start, &new, budget.deadline)?;
            let around = Mode {
                steps: ActionSteps::Fixed,
                aim: Aim::LowerKey,
                reserve: Reserve::Exact,
                accept: Accept::AnyFit,
            };
            match replan_trip(start, &new, &rp2, blocker, around, stats) {
                Replanned::Better(list) => new[blocker.robot] = list,
                _ => {
                    ok = false;
                    break;
                }
            }
        }
        if !ok || key(&new) >= old_key || budget.no_room_to_validate() {
            continue;
        }
        if macc_world::validate(start, goal, &Plan::new(new.clone())).is_ok() {
            return Some(new);
        }
    }
    None
}

/// One pass of trip boosts ([`boost_trip`]): for [`Aim::EarlierActions`] on every trip,
/// earliest block action first, for [`Aim::LowerKey`] on the trips that end last, latest
/// first. The next candidate is boosted on a second thread at the same time when `pass.spare`
/// says a core is free, on the same plan; its result is used only if the first one changed
/// nothing (so the outcome is the same as one at a time).
pub(crate) fn boost_pass(pass: &Pass, plan: Plan, aim: Aim) -> (Plan, ReplanStats) {
    let (robots, stats) = boost_lists(pass, action_lists(plan), aim);
    (Plan::new(robots), stats)
}

/// [`boost_pass`] on the action lists `robots`.
fn boost_lists(pass: &Pass, robots: Vec<Vec<Action>>, aim: Aim) -> (Vec<Vec<Action>>, ReplanStats) {
    let Pass {
        start,
        budget,
        spare,
        ..
    } = *pass;
    let early = aim == Aim::EarlierActions;
    let mut robots = robots;
    let mut stats = ReplanStats::default();
    let Some(mut rp) = replay(start, &robots, budget.deadline) else {
        return (robots, stats);
    };
    // (sort key, trip).
    let mut order: Vec<(usize, TripRef)> = Vec::new();
    for (r, acts) in robots.iter().enumerate() {
        if let Some(trips) = trips_of(acts) {
            for (k, t) in trips.iter().enumerate() {
                let key = if early { usize::MAX - t.act } else { t.exit };
                order.push((key, TripRef { robot: r, trip: k }));
            }
        }
    }
    order.sort_by_key(|&(key, trip)| (Reverse(key), trip));
    let eligible = |robots: &[Vec<Action>], TripRef { robot: r, trip: k }: TripRef| -> bool {
        early || trips_of(&robots[r]).is_some_and(|t| t[k].exit + 1 >= makespan_of(robots))
    };
    let mut i = 0;
    while i < order.len() {
        if budget.no_room_to_validate() {
            break;
        }
        let a = order[i].1;
        if !eligible(&robots, a) {
            i += 1;
            continue;
        }
        let next = (i + 1..order.len()).find(|&j| eligible(&robots, order[j].1));
        let boost = |t: TripRef, stats: &mut ReplanStats| {
            stats.trips_replanned += 1;
            boost_trip(pass, &robots, &rp, t, aim, stats)
        };
        let (first, second) = match next {
            Some(j) if spare.free() => std::thread::scope(|scope| {
                let b = order[j].1;
                let other = scope.spawn(move || {
                    let mut s = ReplanStats::default();
                    (boost(b, &mut s), s)
                });
                let mut s = ReplanStats::default();
                let first = boost(a, &mut s);
                let second = other.join().ok();
                stats.absorb(&s);
                (first, second)
            }),
            _ => {
                let mut s = ReplanStats::default();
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
            stats.changes += 1;
            stats.boosts += 1;
            match replay(start, &robots, budget.deadline) {
                Some(x) => rp = x,
                None => return (robots, stats),
            }
        }
    }
    (robots, stats)
}
