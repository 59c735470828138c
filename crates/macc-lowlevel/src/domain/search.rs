//! The CBS domain of a round: start and goal states, successors under the committed timeline
//! and the pending actions, the weighted costs, heuristics and horizons.

use super::*;

impl Domain for RoundDomain<'_> {
    type State = St;
    type Conflict = Conflict;
    type Constraint = Constraint;
    type ConflictTable = Table;

    fn num_agents(&self) -> usize {
        self.agents.len()
    }

    fn start(&self, agent: AgentId) -> (St, Time) {
        (St::depot(false), self.agents[agent].start)
    }

    fn successors(&self, agent: AgentId, s: &St, t: Time, out: &mut Vec<(St, Cost)>) {
        let first = out.len();
        self.plain_successors(agent, s, t, out);
        if self.weighted {
            let extra = if !s.done() {
                ACTION_WEIGHT
            } else if s.pose_index().is_some() {
                RETURN_WEIGHT
            } else {
                0
            };
            let ag = &self.agents[agent];
            for (q, c) in &mut out[first..] {
                *c += extra;
                if let (Some(f), Some(p)) = (&self.future, self.pose_of(*q))
                    && robot_cells(p, ag.carry[q.done() as usize]).any(|x| f.is_filled(x))
                {
                    *c += FUTURE_WEIGHT;
                }
            }
        }
    }

    fn transition_allowed(
        &self,
        agent: AgentId,
        from: &St,
        to: &St,
        time: Time,
        constraints: &[Constraint],
    ) -> bool {
        self.plain_transition_allowed(agent, from, to, time, constraints)
    }

    fn is_goal(&self, _agent: AgentId, s: &St, _t: Time, _c: &[Constraint]) -> bool {
        *s == St::depot(true)
    }

    fn heuristic(&self, agent: AgentId, s: &St, t: Time) -> Option<Cost> {
        let moves = self.moves_heuristic(agent, s)?;
        if !self.weighted || (s.done() && s.pose_index().is_none()) {
            return Some(moves);
        }
        let ag = &self.agents[agent];
        if s.done() {
            return Some(moves * (RETURN_WEIGHT + 1));
        }
        let to_action = match s.pose_index() {
            None => ag.to_action_depot,
            Some(i) => ag.to_action[i],
        };
        if to_action == INF || ag.min_back == INF {
            return None;
        }
        let by_parents = (ag.earliest + 1).saturating_sub(t);
        let steps = (to_action as Time).max(by_parents);
        Some(steps * ACTION_WEIGHT + ag.min_back as Cost * RETURN_WEIGHT + moves)
    }

    fn time_heuristic(&self, agent: AgentId, s: &St, _t: Time) -> Time {
        let h = self.moves_heuristic(agent, s).unwrap_or(0);
        if s.done() {
            return h;
        }
        let ag = &self.agents[agent];
        let by_parents = (ag.earliest + 1 + ag.min_back as Time).saturating_sub(_t);
        h.max(by_parents)
    }

    fn horizon(&self, agent: AgentId, constraints: &[Constraint]) -> Time {
        let ag = &self.agents[agent];
        let latest = constraints
            .iter()
            .map(Constraint::latest_time)
            .max()
            .unwrap_or(0);
        self.committed
            .end()
            .max(ag.start)
            .max(ag.earliest)
            .max(latest)
            + 2 * ag.trip_len
            + self.slack
    }

    fn conflict_table(&self, agent: AgentId, paths: &[&Path<St>]) -> Table {
        self.build_conflict_table(agent, paths)
    }

    fn transition_conflicts(&self, table: &Table, from: &St, to: &St, time: Time) -> u32 {
        self.count_transition_conflicts(table, from, to, time)
    }

    fn conflicts(&self, paths: &[&Path<St>], out: &mut Vec<Conflict>) {
        self.find_conflicts(paths, out)
    }

    fn branches(&self, conflict: &Conflict) -> Vec<Vec<(AgentId, Constraint)>> {
        self.split(conflict)
    }
}

impl RoundDomain<'_> {
    fn plain_successors(&self, agent: AgentId, s: &St, t: Time, out: &mut Vec<(St, Cost)>) {
        let dims = self.dims;
        let ag = &self.agents[agent];
        let done = s.done();
        let d = done as usize;
        let (e0, e1) = (
            self.committed.epoch_index(t),
            self.committed.epoch_index(t + 1),
        );
        let (e0, e1) = (e0 - ag.view_base, e1 - ag.view_base);
        let (v0, v1) = (&ag.views[e0][d], &ag.views[e1][d]);
        // Most steps change no committed block: then both worlds are one view, checked once.
        let same = e0 == e1;
        let carry = ag.carry[d];
        let memo_legal = |e: usize, q: Pose| -> bool {
            let Some(i) = q.index(dims) else {
                return false;
            };
            let memo = &ag.legal_memo[e][d]
                .get_or_init(|| vec![std::cell::Cell::new(0); 2 * dims.cell_count()])[i];
            if memo.get() == 0 {
                memo.set(if ag.views[e][d].legal(q, carry) { 1 } else { 2 });
            }
            memo.get() == 1
        };
        // (Only with the view's own carry, which the memo assumes.)
        let legal = |q: Pose| memo_legal(e0, q) && (same || memo_legal(e1, q));
        let Some(p) = self.pose_of(*s) else {
            out.push((*s, 0));
            if !done {
                for &q in &self.boundary {
                    let reach = ag.to_action[q.index(dims).expect("boundary pose")];
                    if reach != INF && t + 1 + Time::from(reach) + ENTER_SLACK < ag.earliest {
                        continue;
                    }
                    if legal(q) && self.pose_free(t, q, carry) {
                        out.push((St::at(dims, q, false), 1));
                    }
                }
            }
            return;
        };
        // Every step from a pose sweeps the robot's own cells there: if a committed robot
        // sweeps one of them in this step, nothing is possible (checked once, not per step).
        if !self.pose_free(t, p, carry) {
            return;
        }
        for flat in p.drive_neighbours() {
            for dz in [0, 1, -1] {
                let q = Pose::new(flat.offset(0, 0, dz), p.rotation);
                if legal(q) && self.pose_free(t, q, carry) {
                    out.push((St::at(dims, q, done), 1));
                }
            }
        }
        let q = Pose::new(p.cell, p.rotation.flipped());
        if v0.turn_clear(p, carry)
            && (same || v1.turn_clear(p, carry))
            && legal(q)
            && self.pose_free(t, q, carry)
            && self
                .committed
                .reserved_at(t)
                .is_none_or(|r| macc_world::turn_is_clear(r, p, carry))
        {
            out.push((St::at(dims, q, done), 1));
        }
        if dims.is_boundary(p.cell) {
            out.push((St::depot(done), 1));
        }
        if !done && t >= ag.earliest && ag.access.contains(&p) {
            let b = ag.action.block();
            let after = ag.carry[1];
            let v1_after = &ag.views[e1][1];
            let unused_later = b.cells().all(|c| {
                dims.index(c)
                    .and_then(|i| self.committed.last_use(i))
                    .is_none_or(|u| u < t)
            });
            if unused_later
                && v0.feasible(&ag.action, self.present(t, &b))
                && v0.legal(p, after)
                && v1_after.legal(p, after)
                && self.free(
                    t,
                    robot_cells(p, after).chain(b.cells().flat_map(|c| [c, c.above()])),
                )
            {
                out.push((St::at(dims, p, true), 1));
            }
        }
    }

    fn plain_transition_allowed(
        &self,
        agent: AgentId,
        from: &St,
        to: &St,
        time: Time,
        constraints: &[Constraint],
    ) -> bool {
        if constraints.is_empty() {
            return true;
        }
        let ag = &self.agents[agent];
        let end = self.pose_of(*to);
        let occupies = |cell: Cell| {
            end.is_some_and(|q| robot_cells(q, ag.carry[to.done() as usize]).any(|c| c == cell))
        };
        let stands = |cell: Cell| end.is_some_and(|q| q.cell.z > 0 && q.cell.below() == cell);
        let turn_square_has = |cell: Cell| match (self.pose_of(*from), end) {
            (Some(p), Some(q)) if p.cell == q.cell && from.done() == to.done() => {
                turn_square(p, ag.carry[from.done() as usize]).any(|c| c == cell)
            }
            _ => false,
        };
        let s1 = time + 1;
        constraints.iter().all(|c| match *c {
            Constraint::Occupy { cell, lo, hi } => !((lo..=hi).contains(&s1) && occupies(cell)),
            Constraint::Stand { cell, lo, hi } => !((lo..=hi).contains(&s1) && stands(cell)),
            Constraint::Sweep { cell, time: ct } => {
                !(ct == time && self.swept_any(ag, *from, *to, |c| c == cell))
            }
            Constraint::Turn { cell, lo, hi } => {
                !((lo..=hi).contains(&time) && turn_square_has(cell))
            }
            Constraint::Action { lo, hi } => {
                !(!from.done() && to.done() && (lo..=hi).contains(&time))
            }
        })
    }

    /// The relaxed number of non-wait actions to the goal.
    fn moves_heuristic(&self, agent: AgentId, s: &St) -> Option<Cost> {
        let ag = &self.agents[agent];
        let h = match s.pose_index() {
            None if s.done() => 0,
            None => ag.h_depot,
            Some(i) => ag.h[s.done() as usize][i],
        };
        (h != INF).then_some(h as Cost)
    }

    /// How many conflicts of each kind CBS split on: action-world, robot-world, edge-world,
    /// vertex, edge.
    pub(crate) fn splits(&self) -> [u64; 5] {
        self.splits.get()
    }

    /// Whether `hit` holds for some swept cell of a transition of agent `ag` (the cells of
    /// [`RoundDomain::swept`], not collected: the tie-breaking asks this for every edge).
    pub(super) fn swept_any(
        &self,
        ag: &Agent,
        from: St,
        to: St,
        mut hit: impl FnMut(Cell) -> bool,
    ) -> bool {
        let cf = ag.carry[from.done() as usize];
        let ct = ag.carry[to.done() as usize];
        let p = self.pose_of(from);
        if p.is_some_and(|p| robot_cells(p, cf).any(&mut hit)) {
            return true;
        }
        let Some(q) = self.pose_of(to) else {
            return false;
        };
        if robot_cells(q, ct).any(&mut hit) {
            return true;
        }
        match p {
            Some(_) if from.done() != to.done() => ag
                .action
                .block()
                .cells()
                .flat_map(|c| [c, c.above()])
                .any(hit),
            Some(p) if p.cell == q.cell => turn_square(p, cf).any(hit),
            _ => false,
        }
    }

    /// The swept cells of a transition of agent `ag` (RULES.md §3).
    pub(super) fn swept(&self, ag: &Agent, from: St, to: St) -> SweptCells {
        let cf = ag.carry[from.done() as usize];
        let ct = ag.carry[to.done() as usize];
        let mut cells = SweptCells::default();
        if let Some(p) = self.pose_of(from) {
            cells.extend(robot_cells(p, cf));
        }
        if let Some(q) = self.pose_of(to) {
            cells.extend(robot_cells(q, ct));
            if let Some(p) = self.pose_of(from) {
                if from.done() != to.done() {
                    cells.extend(ag.action.block().cells().flat_map(|c| [c, c.above()]));
                } else if p.cell == q.cell {
                    cells.extend(turn_square(p, cf));
                }
            }
        }
        cells
    }
}
