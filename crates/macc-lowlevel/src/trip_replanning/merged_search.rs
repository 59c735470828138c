//! The search for one merged trip doing several block actions, each within its window.

use super::*;

/// A state of [`search_merged`]: time, 0 at the depot or pose index + 1, block actions done.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(super) struct PNode {
    t: Time,
    pose: u32,
    phase: u8,
}

/// A block action of a merged trip ([`search_merged`]): its step in the plan, and the steps it
/// may move to ([`action_window`]).
#[derive(Clone, Copy, Debug)]
pub(super) struct MovableAction {
    pub(super) step: Time,
    pub(super) window: (Time, Time),
    pub(super) action: BlockAction,
}

/// The cheapest trip from the depot (from time `a`) back to the depot (by `tmax`), of at most
/// `max_cost` actions, doing the block actions `acts` in order, each at a step of its window,
/// avoiding every robot's swept cells except those of the `excluded` trips. The worlds are the
/// plan's
/// timeline with the trip's own block actions at the steps the search does them. Returns its
/// actions from time `a` (leading waits included).
pub(super) fn search_merged(
    dims: macc_world::Dims,
    rp: &Replay,
    acts: &[MovableAction],
    (a, tmax, max_cost): (Time, Time, Time),
    excluded: &[TripSpan],
    stats: &mut ReplanStats,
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
                .any(|s| s.covers(t) && rp.swept[s.robot][t].contains(&c))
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
    let d_back = relaxed_field(
        dims,
        &view,
        carry(n),
        FieldFrom::Boundary(&boundary),
        FieldUse::Alone,
    );
    let d_acc: Vec<Rc<Vec<u32>>> = (0..n)
        .map(|i| {
            let sources: Vec<usize> = acts[i]
                .action
                .block()
                .access_locations()
                .iter()
                .filter_map(|p| p.index(dims))
                .collect();
            relaxed_field(
                dims,
                &view,
                carry(i),
                FieldFrom::Poses(&sources, 0),
                FieldUse::Alone,
            )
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
        if expansions > SEARCH_EXPANSIONS || m.t >= tmax {
            if expansions > SEARCH_EXPANSIONS {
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
            let worlds = StepWorlds {
                before: &w0,
                after: &w1,
                same,
            };
            let step = Step {
                state: &state,
                action,
                end: &end,
            };
            if !step_fits(dims, worlds, step, |i| reserved(t as usize, i)) {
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
