//! The search itself: A* over (time, pose, block action done) from the depot back to the
//! depot, for the objective of the trip's setting, and the robot's new action list.

use super::*;

/// g = (the block action's step once done, for earlier actions; cost so far).
type G = (Time, Time);

/// Everything one trip search reads.
pub(super) struct TripSearch<'a> {
    pub(super) dims: macc_world::Dims,
    pub(super) setting: &'a TripSetting,
    pub(super) worlds: &'a TripWorlds<'a>,
    pub(super) ids: &'a WorldIds<'a>,
    pub(super) bounds: &'a Bounds,
    pub(super) reserved: Reserved<'a>,
    pub(super) boundary: &'a [Pose],
}

/// How a trip search ended.
pub(super) enum Searched {
    /// A better trip: its actions from the step the robot is free.
    Found(Vec<Action>),
    /// No better trip exists.
    NotBetter,
    /// The search hit its expansion limit.
    GaveUp,
}

impl TripSearch<'_> {
    /// The robot's state at search node `n`.
    fn state_of(&self, n: &Node) -> RobotState {
        if n.pose == 0 {
            RobotState::Depot
        } else {
            let carry = self.setting.carry(n.done);
            RobotState::at(Pose::from_index(self.dims, n.pose as usize - 1), carry)
        }
    }

    /// The search node of state `s` at time `t`.
    fn node_of(&self, t: Time, s: &RobotState, done: bool) -> Node {
        let pose = match s {
            RobotState::Depot => 0,
            RobotState::InWorld { pose, .. } => pose.index(self.dims).expect("in world") as u32 + 1,
        };
        Node { t, pose, done }
    }

    /// Runs the search (its expansions are added to `stats`).
    pub(super) fn run(&self, memo: &mut LegalMemo, stats: &mut ReplanStats) -> Searched {
        let dims = self.dims;
        let TripSetting {
            own,
            own_block,
            a,
            m_rest,
            old_key,
            tmax,
            lo,
            hi,
            early,
            ..
        } = *self.setting;
        let (worlds, ids, bounds, reserved) = (self.worlds, self.ids, self.bounds, &self.reserved);
        let access = own_block.access_locations();
        let carry_before = own.carry_before();
        let start_node = Node {
            t: a,
            pose: 0,
            done: false,
        };
        let Some((p0, a0, h0)) = bounds.estimate(&start_node) else {
            return Searched::NotBetter;
        };
        // The bound already shows that nothing better exists (the usual case: a shortest trip).
        if (p0.max(m_rest), a0, h0) >= old_key {
            return Searched::NotBetter;
        }
        // Every time in the queue's keys fits its fields (longer plans are left as they are).
        if tmax.max(m_rest) >= QueueKey::MAX_TIME {
            return Searched::NotBetter;
        }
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
            if expansions > SEARCH_EXPANSIONS {
                break;
            }
            if n.t >= tmax {
                continue;
            }
            let state = self.state_of(&n);
            let t = n.t;
            let w0 = worlds.at(t, n.done);
            cand.clear();
            match state {
                RobotState::Depot => {
                    push_depot_moves(self.boundary, carry_before, &mut cand);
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
            let (id0, id1) = (ids.id_of(t, n.done), ids.id_of(t + 1, n.done));
            // Every step from here sweeps the robot's cells now: if another robot takes one,
            // no step fits; else the steps other than the own block action need not check
            // them again.
            let here = match state {
                RobotState::InWorld { pose, carry } => Some((pose, carry)),
                RobotState::Depot => None,
            };
            let reserved_now = |i: usize| reserved.at(t as usize, i);
            if here.is_some_and(|(pose, carry)| {
                robot_cells(pose, carry).any(|c| dims.index(c).is_some_and(reserved_now))
            }) {
                continue;
            }
            for action in &cand {
                let is_own = block_change(action).is_some();
                // Every step but the own block action: the rules of `apply_action` and the
                // legality part of `step_fits` (the end state legal after the step too, a
                // turn's square clear after it), with the poses' legality remembered per world.
                let end = if is_own {
                    apply_action(w0, |b| *b == own_block, state, action).ok()
                } else {
                    let same = ids.same_next(t, n.done);
                    let fits = |q: Pose, _: macc_world::Carry| {
                        if memo.legal(&ids.worlds, id0, n.done, q)
                            && (same || memo.legal(&ids.worlds, id1, n.done, q))
                        {
                            Ok(())
                        } else {
                            Err(macc_world::Rule::EndStateBlocked)
                        }
                    };
                    apply_action_with(w0, |b| *b == own_block, state, action, fits)
                        .ok()
                        .filter(|_| match (action, here) {
                            (Action::Turn, Some((pose, carry))) => {
                                same || turn_is_clear(worlds.at(t + 1, n.done), pose, carry)
                            }
                            _ => true,
                        })
                };
                let Some(end) = end else {
                    continue;
                };
                let done = n.done || is_own;
                let m = self.node_of(t + 1, &end, done);
                let g2: G = (
                    if is_own && early { t } else { g.0 },
                    g.1 + Time::from(*action != Action::Wait),
                );
                if best.get(&m).is_some_and(|&(b, ..)| b <= g2) {
                    continue;
                }
                let Some((pm, am, hm)) = bounds.estimate(&m) else {
                    continue;
                };
                let fits = if is_own {
                    let w1 = worlds.at(t + 1, done);
                    let step_worlds = StepWorlds {
                        before: w0,
                        after: w1,
                        same: w0 == w1,
                    };
                    let step = Step {
                        state: &state,
                        action,
                        end: &end,
                    };
                    step_fits(dims, step_worlds, step, reserved_now)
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
                        .any(|c| dims.index(c).is_some_and(reserved_now))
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
            return if expansions > SEARCH_EXPANSIONS {
                Searched::GaveUp
            } else {
                Searched::NotBetter
            };
        };
        if (goal.t.max(m_rest), act, cost) >= old_key {
            return Searched::NotBetter;
        }
        let mut path = Vec::new();
        let mut n = goal;
        while n != start_node {
            let (_, p, act) = best[&n];
            path.push(act);
            n = p;
        }
        path.reverse();
        Searched::Found(path)
    }
}

/// The robot's action list `old` with the re-planned trip `path` in its free time (from step
/// `a` of the setting up to its next trip, if any), trailing waits dropped.
pub(super) fn spliced(old: &[Action], s: &TripSetting, path: Vec<Action>) -> Vec<Action> {
    let mut list: Vec<Action> = old[..s.a as usize].to_vec();
    list.extend(path);
    if let Some(b) = s.next_enter {
        while (list.len() as Time) < b {
            list.push(Action::Wait);
        }
        list.extend_from_slice(&old[b as usize..]);
    }
    while list.last() == Some(&Action::Wait) {
        list.pop();
    }
    list
}
