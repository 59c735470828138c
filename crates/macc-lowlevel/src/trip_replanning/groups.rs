//! Groups of trips in each other's way, re-planned together in every order.

use super::*;

/// Trips of other robots in a group re-planned together with its seed.
pub(super) const GROUP_NEIGHBOURS: usize = 2;

/// How near (in x and in y, in one step) another trip's swept cells must come to the seed's
/// for it to join the seed's group.
pub(super) const GROUP_REACH: i32 = 2;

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
pub(crate) fn group_pass(pass: &Pass, plan: Plan, max_groups: usize) -> (Plan, GroupStats) {
    let (robots, stats) = group_lists(pass, action_lists(plan), max_groups);
    (Plan::new(robots), stats)
}

/// [`group_pass`] on the action lists `robots`.
fn group_lists(
    pass: &Pass,
    robots: Vec<Vec<Action>>,
    max_groups: usize,
) -> (Vec<Vec<Action>>, GroupStats) {
    let Pass {
        start,
        budget,
        spare,
        ..
    } = *pass;
    let dims = start.dims();
    let mut robots = robots;
    let mut stats = GroupStats::default();
    let mut seen: std::collections::BTreeSet<GroupId> = Default::default();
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
            let try_one = |g: &[usize]| try_group(pass, &robots, &rp, &trips, g);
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
pub(super) fn trip_groups(
    dims: macc_world::Dims,
    rp: &Replay,
    trips: &[GroupTrip],
    seen: &std::collections::BTreeSet<GroupId>,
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
    let mut ids: std::collections::BTreeSet<GroupId> = Default::default();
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

/// A group, known by its trips' (robot, block action step), sorted.
type GroupId = Vec<(usize, usize)>;

/// A group is known by its trips' (robot, block action step), sorted.
pub(super) fn group_id(trips: &[GroupTrip], group: &[usize]) -> GroupId {
    let mut id: GroupId = group
        .iter()
        .map(|&g| (trips[g].robot, trips[g].act))
        .collect();
    id.sort_unstable();
    id
}

/// What trying one group gave.
pub(super) struct GroupTry {
    /// The plan with the group re-planned, valid and better.
    kept: Option<Vec<Vec<Action>>>,
    orders: u64,
    expansions: u64,
    /// No time was left to validate.
    stop: bool,
}

/// Tries one group of [`group_pass`] on the plan `robots` (replayed in `rp`).
fn try_group(
    pass: &Pass,
    robots: &[Vec<Action>],
    rp: &Replay,
    trips: &[GroupTrip],
    group: &[usize],
) -> GroupTry {
    let Pass {
        start,
        goal,
        budget,
        ..
    } = *pass;
    let dims = start.dims();
    let old_key = plan_key(robots);
    let mut search = ReplanStats::default();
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
        let others: Vec<TripSpan> = group
            .iter()
            .filter(|&&h| h != g)
            .map(|&h| trips[h].span())
            .collect();
        let mode = Mode {
            steps: ActionSteps::Fixed,
            aim: Aim::LowerKey,
            reserve: Reserve::ExactExcept(&others),
            accept: Accept::AnyFit,
        };
        let now = t.len();
        alone.push(
            match replan_trip(start, robots, rp, t.trip_ref(), mode, &mut search) {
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
                let rest: Vec<TripSpan> = order[i + 1..]
                    .iter()
                    .map(|&q| trips[group[q]].span())
                    .collect();
                let mode = Mode {
                    steps: ActionSteps::Fixed,
                    aim: Aim::LowerKey,
                    reserve: Reserve::ExactExcept(&rest),
                    accept: Accept::AnyFit,
                };
                match replan_trip(start, &new, &rp2, t.trip_ref(), mode, &mut search) {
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
                && macc_world::validate(start, goal, &Plan::new(new.clone())).is_ok()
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
pub(super) struct GroupTrip {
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

    /// Its steps, as [`Reserve`] takes trips.
    fn span(&self) -> TripSpan {
        TripSpan {
            robot: self.robot,
            enter: self.enter,
            exit: self.exit,
        }
    }

    fn trip_ref(&self) -> TripRef {
        TripRef {
            robot: self.robot,
            trip: self.trip,
        }
    }
}

/// Every trip with one block action of the plan (a merged trip is left as it is).
pub(super) fn single_action_trips(
    dims: macc_world::Dims,
    robots: &[Vec<Action>],
) -> Vec<GroupTrip> {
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
pub(super) fn trip_len(actions: &[Action], k: usize) -> Option<Time> {
    trips_of(actions)?
        .get(k)
        .map(|t| (t.exit - t.enter + 1) as Time)
}

/// Every order of `0..n`, in lexicographic order.
pub(super) fn permutations(n: usize) -> Vec<Vec<usize>> {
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
