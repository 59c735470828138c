//! Trip boosts: a trip re-planned as if the robots in its way were not there, then those
//! robots' trips around it.

use super::*;

/// Trips of other robots in the way of a path: at most this many are re-planned around it.
pub(super) const MAX_BLOCKERS: usize = 3;

/// Re-plans trip `k` of robot `r` as if the robots in its way were not there (those whose
/// swept cells the best trip ignoring every other robot would cross), then each of those
/// trips with its block action at its step around the new one. Returns the new plan if it is
/// valid and its (makespan, sum of costs) is lower.
#[allow(clippy::too_many_arguments)] // the pass's state, as `replan_trip` takes it
pub(super) fn boost_trip(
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
