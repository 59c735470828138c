//! The time-expanded A* that re-plans one trip against the rest of the plan.

use super::*;

/// What re-planning one trip gave.
pub(super) enum Replanned {
    /// The robot's new action list.
    Better(Vec<Action>),
    /// No better trip exists in this mode's window (nor in a smaller one).
    NotBetter,
    /// The flexible mode does not apply; re-plan with the block action at its step.
    TryFixed,
}

/// A search state: the time, then 0 at the depot or pose index + 1, and whether the block action
/// is done.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(super) struct Node {
    t: Time,
    pose: u32,
    done: bool,
}

/// A queue entry of [`replan_trip`]'s search: (f = (end, action step, cost), later time
/// first, g, node) packed into two integers whose order is that tuple's, so that the heap
/// compares two words instead of nine fields. Times must be below [`QueueKey::MAX_TIME`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(super) struct QueueKey(u128, u64);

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
pub(super) enum Reserve<'a> {
    /// Every other robot's, in a valid plan.
    Others,
    /// Every other robot's except those of these trips, in a valid plan.
    Except(&'a [TripSpan]),
    /// Every other robot's, in a plan that may be invalid (robots may share cells in a step).
    Exact,
    /// Nobody's (only the world's timeline counts).
    Nobody,
    /// Every other robot's except those of these trips, in a plan that may be invalid.
    ExactExcept(&'a [TripSpan]),
}

/// Which re-planned trips [`replan_trip`] returns.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Accept {
    /// Only a trip that improves the plan's objective.
    Better,
    /// Any trip within the robot's free time and the plan's makespan.
    AnyFit,
}

/// How to re-plan a trip.
#[derive(Clone, Copy, Debug)]
pub(super) struct Mode<'a> {
    /// Whether the block action may move within its window or stays at its step.
    pub(super) steps: ActionSteps,
    /// With [`Aim::EarlierActions`] the objective puts the block action's step right after the
    /// makespan.
    pub(super) aim: Aim,
    pub(super) reserve: Reserve<'a>,
    pub(super) accept: Accept,
}

impl Mode<'_> {
    /// Around every other robot, for a better trip.
    pub(super) fn plain(steps: ActionSteps, aim: Aim) -> Self {
        Mode {
            steps,
            aim,
            reserve: Reserve::Others,
            accept: Accept::Better,
        }
    }
}

/// Re-plans trip `k` of robot `r`; returns the robot's new action list if the plan's (makespan,
/// sum of costs) strictly improves (or, with [`Accept::AnyFit`], any trip that fits).
pub(super) fn replan_trip(
    start: &World,
    robots: &[Vec<Action>],
    rp: &Replay,
    TripRef { robot: r, trip: k }: TripRef,
    mode: Mode<'_>,
    stats: &mut ReplanStats,
) -> Replanned {
    let flexible = mode.steps == ActionSteps::Movable;
    let early = mode.aim == Aim::EarlierActions;
    let improve = mode.accept == Accept::Better;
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
    let old_key = if improve {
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
    if improve && !early && old_end <= m_rest && old_cost <= trip_lower_bound(dims, &own_block) {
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
                            .any(|s| s.covers(t) && rp.swept[s.robot][t].contains(&c))
                }
                Reserve::ExactExcept(trips) => {
                    rp.swept_by_any(t, c)
                        && rp.swept.iter().enumerate().any(|(rr, sw)| {
                            rr != r
                                && sw.get(t).is_some_and(|x| x.contains(&c))
                                && !trips.iter().any(|s| s.robot == rr && s.covers(t))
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
                let worlds = StepWorlds {
                    before: w0,
                    after: w1,
                    same: w0 == w1,
                };
                let step = Step {
                    state: &state,
                    action,
                    end: &end,
                };
                step_fits(dims, worlds, step, |i| reserved(t as usize, i))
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
