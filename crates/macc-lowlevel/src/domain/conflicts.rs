//! Conflicts of a joint plan (world conflicts, then vertex and edge), how CBS splits on them,
//! and the table of the other agents' cells for the searches' tie-breaking.

use super::*;

/// What a world conflict is about, on the victim's side.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Item {
    /// Its state at a time occupies the cell.
    Occupy(Cell),
    /// Its state at a time stands on the cell.
    Stand(Cell),
    /// Its turn in a step sweeps the cell.
    Turn(Cell),
    /// Its block action in a step.
    Action,
}

/// The kinds of conflict, in the order they are resolved.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Kind {
    ActionWorld,
    RobotWorld,
    EdgeWorld,
    Vertex,
    Edge,
}

#[derive(Clone, Debug)]
pub(crate) enum Conflict {
    /// Agent `victim`'s `item` at `time` is invalid because of agent `culprit`'s block action:
    /// done too early (its change already shows in the world `last`) or too late (it does not
    /// show yet in the world `first`). `first..=last` are the worlds the item is checked in.
    World {
        kind: Kind,
        victim: AgentId,
        culprit: AgentId,
        item: Item,
        time: Time,
        first: Time,
        last: Time,
        early: bool,
    },
    /// Two robots' occupied cells meet at `time`.
    Vertex {
        a: AgentId,
        b: AgentId,
        cell: Cell,
        time: Time,
    },
    /// Two robots' swept cells meet in step `time`.
    Edge {
        a: AgentId,
        b: AgentId,
        cell: Cell,
        time: Time,
    },
}

impl Conflict {
    fn key(&self) -> (Kind, Time) {
        match *self {
            Conflict::World { kind, time, .. } => (kind, time),
            Conflict::Vertex { time, .. } => (Kind::Vertex, time),
            Conflict::Edge { time, .. } => (Kind::Edge, time),
        }
    }
}

/// The other agents' cells for conflict-avoidance tie-breaking: per time the occupied cells,
/// per step the swept cells (in-world, as bitsets).
#[derive(Debug, Default)]
pub(crate) struct Table {
    agent: AgentId,
    start: Time,
    occupied: Vec<Occupancy>,
    swept: Vec<Occupancy>,
}

impl RoundDomain<'_> {
    pub(super) fn build_conflict_table(&self, agent: AgentId, paths: &[&Path<St>]) -> Table {
        let dims = self.dims;
        let others = || paths.iter().enumerate().filter(|&(b, _)| b != agent);
        let start = others().map(|(_, p)| p.start_time).min().unwrap_or(0);
        let end = others().map(|(_, p)| p.end_time()).max().unwrap_or(0);
        let len = end.saturating_sub(start) as usize + 2;
        let mut table = Table {
            agent,
            start,
            occupied: vec![Occupancy::empty(dims); len],
            swept: vec![Occupancy::empty(dims); len],
        };
        for (b, p) in others() {
            let ag = &self.agents[b];
            for (k, w) in p.states.windows(2).enumerate() {
                let i = (p.start_time + k as Time - start) as usize;
                if let Some(q) = self.pose_of(w[1]) {
                    for c in robot_cells(q, ag.carry[w[1].done() as usize]) {
                        table.occupied[i + 1].set(c, true);
                    }
                }
                for &c in self.swept(ag, w[0], w[1]).iter() {
                    table.swept[i].set(c, true);
                }
            }
        }
        table
    }

    pub(super) fn count_transition_conflicts(
        &self,
        table: &Table,
        from: &St,
        to: &St,
        time: Time,
    ) -> u32 {
        // Alone in its round (prioritized planning), an agent has no one to conflict with.
        if self.agents.len() == 1 || (to.pose_index().is_none() && from.pose_index().is_none()) {
            return 0;
        }
        let ag = &self.agents[table.agent];
        let mut n = 0;
        // Relying on, or getting in the way of, another round agent's block.
        if let Some(q) = self.pose_of(*to) {
            let cells = robot_cells(q, ag.carry[to.done() as usize]).chain([q.cell.below()]);
            for c in cells {
                if let Some(i) = self.dims.index(c)
                    && self.owner[i].is_some_and(|(j, _)| j != table.agent)
                {
                    n += 1;
                }
            }
        }
        if time < table.start {
            return n;
        }
        let i = (time - table.start) as usize;
        if let Some(sw) = table.swept.get(i) {
            if self.swept_any(ag, *from, *to, |c| sw.is_filled(c)) {
                n += 1;
            }
            if let (Some(q), Some(occ)) = (self.pose_of(*to), table.occupied.get(i + 1))
                && robot_cells(q, ag.carry[to.done() as usize]).any(|c| occ.is_filled(c))
            {
                n += 1;
            }
        }
        n
    }

    pub(super) fn find_conflicts(&self, paths: &[&Path<St>], out: &mut Vec<Conflict>) {
        let dims = self.dims;
        let n = paths.len();
        // The step of each agent's block action.
        let steps: Vec<Option<Time>> = paths
            .iter()
            .map(|p| {
                p.states
                    .windows(2)
                    .position(|w| !w[0].done() && w[1].done())
                    .map(|k| p.start_time + k as Time)
            })
            .collect();
        let mut found: Vec<Conflict> = Vec::new();
        for (i, path) in paths.iter().enumerate() {
            let ag = &self.agents[i];
            for (k, w) in path.states.windows(2).enumerate() {
                let t = path.start_time + k as Time;
                let (from, to) = (w[0], w[1]);
                let world = |kind,
                             culprit: (AgentId, bool, Cell),
                             item: fn(Cell) -> Item,
                             time,
                             first,
                             last| Conflict::World {
                    kind,
                    victim: i,
                    culprit: culprit.0,
                    item: item(culprit.2),
                    time,
                    first,
                    last,
                    early: culprit.1,
                };
                // Action-World: the block action against W_t.
                if !from.done() && to.done() {
                    let b = ag.action.block();
                    let mut hit = b
                        .cells()
                        .flat_map(|c| [c, c.above()])
                        .find_map(|c| self.culprit(i, c, false, t, t, &steps));
                    if hit.is_none() && matches!(ag.action, BlockAction::Add(_)) {
                        let mut occ = self.committed.world_at(t).occupancy().clone();
                        for c in support_cells(&b) {
                            occ.set(c, self.actual_filled(c, t, &steps));
                        }
                        if !macc_world::is_supported(&occ, &b) {
                            hit = support_cells(&b)
                                .find_map(|c| self.culprit(i, c, true, t, t, &steps));
                        }
                    }
                    if let Some(h) = hit {
                        found.push(world(Kind::ActionWorld, h, |_| Item::Action, t, t, t));
                    }
                }
                // Robot-World: the end state against W_t and W_{t+1}.
                if let Some(q) = self.pose_of(to) {
                    let carry = ag.carry[to.done() as usize];
                    let hit = robot_cells(q, carry)
                        .find_map(|c| self.culprit(i, c, false, t, t + 1, &steps));
                    if let Some(h) = hit {
                        found.push(world(Kind::RobotWorld, h, Item::Occupy, t + 1, t, t + 1));
                    } else if q.cell.z > 0
                        && let Some(h) = self.culprit(i, q.cell.below(), true, t, t + 1, &steps)
                    {
                        found.push(world(Kind::RobotWorld, h, Item::Stand, t + 1, t, t + 1));
                    }
                }
                // Edge-World: a turn's square against W_t and W_{t+1}.
                if let (Some(p), Some(q)) = (self.pose_of(from), self.pose_of(to))
                    && p.cell == q.cell
                    && from.done() == to.done()
                {
                    let carry = ag.carry[from.done() as usize];
                    if let Some(h) = turn_square(p, carry)
                        .find_map(|c| self.culprit(i, c, false, t, t + 1, &steps))
                    {
                        found.push(world(Kind::EdgeWorld, h, Item::Turn, t, t, t + 1));
                    }
                }
            }
        }
        // Robot-robot: occupied cells at each time, swept cells of each step.
        let t0 = paths.iter().map(|p| p.start_time).min().unwrap_or(0);
        let t1 = paths.iter().map(|p| p.end_time()).max().unwrap_or(0);
        let mut owner_v: Vec<u32> = vec![u32::MAX; dims.cell_count()];
        let mut owner_e: Vec<u32> = vec![u32::MAX; dims.cell_count()];
        let mut stamp_v: Vec<Time> = vec![Time::MAX; dims.cell_count()];
        let mut stamp_e: Vec<Time> = vec![Time::MAX; dims.cell_count()];
        let state_at =
            |a: usize, x: Time| -> St { paths[a].state_at(x).copied().unwrap_or(St::depot(false)) };
        let mut pairs_v: Vec<(usize, usize)> = Vec::new();
        for t in t0..t1 {
            pairs_v.clear();
            for a in 0..n {
                let (from, to) = (state_at(a, t), state_at(a, t + 1));
                let ag = &self.agents[a];
                if let Some(q) = self.pose_of(to) {
                    for c in robot_cells(q, ag.carry[to.done() as usize]) {
                        let Some(ci) = dims.index(c) else { continue };
                        if stamp_v[ci] == t && owner_v[ci] as usize != a {
                            let b = owner_v[ci] as usize;
                            if !pairs_v.contains(&(b, a)) {
                                pairs_v.push((b, a));
                                found.push(Conflict::Vertex {
                                    a: b,
                                    b: a,
                                    cell: c,
                                    time: t + 1,
                                });
                            }
                        } else {
                            stamp_v[ci] = t;
                            owner_v[ci] = a as u32;
                        }
                    }
                }
                if from == to && from.pose_index().is_none() {
                    continue;
                }
                for &c in self.swept(ag, from, to).iter() {
                    let Some(ci) = dims.index(c) else { continue };
                    if stamp_e[ci] == t && owner_e[ci] as usize != a {
                        let b = owner_e[ci] as usize;
                        if !pairs_v.contains(&(b, a)) {
                            pairs_v.push((b, a));
                            found.push(Conflict::Edge {
                                a: b,
                                b: a,
                                cell: c,
                                time: t,
                            });
                        }
                    } else {
                        stamp_e[ci] = t;
                        owner_e[ci] = a as u32;
                    }
                }
            }
        }
        found.sort_by_key(Conflict::key);
        out.extend(found);
    }

    pub(super) fn split(&self, conflict: &Conflict) -> Vec<Vec<(AgentId, Constraint)>> {
        let mut splits = self.splits.get();
        splits[conflict.key().0 as usize] += 1;
        self.splits.set(splits);
        match *conflict {
            Conflict::World {
                victim,
                culprit,
                item,
                time,
                first,
                last,
                early,
                ..
            } => {
                // Too early: the culprit acts at a step >= last, or the victim's item is
                // banned from `time` on. Too late: the culprit acts at a step < first, or the
                // item is banned up to `time`. Either pair admits every valid joint plan.
                let (culprit_ban, lo, hi) = if early {
                    (
                        Constraint::Action {
                            lo: 0,
                            hi: last.saturating_sub(1),
                        },
                        time,
                        Time::MAX,
                    )
                } else {
                    (
                        Constraint::Action {
                            lo: first,
                            hi: Time::MAX,
                        },
                        0,
                        time,
                    )
                };
                let victim_ban = match item {
                    Item::Occupy(cell) => Constraint::Occupy { cell, lo, hi },
                    Item::Stand(cell) => Constraint::Stand { cell, lo, hi },
                    Item::Turn(cell) => Constraint::Turn { cell, lo, hi },
                    Item::Action => Constraint::Action { lo, hi },
                };
                vec![vec![(victim, victim_ban)], vec![(culprit, culprit_ban)]]
            }
            Conflict::Vertex { a, b, cell, time } => vec![
                vec![(
                    a,
                    Constraint::Occupy {
                        cell,
                        lo: time,
                        hi: time,
                    },
                )],
                vec![(
                    b,
                    Constraint::Occupy {
                        cell,
                        lo: time,
                        hi: time,
                    },
                )],
            ],
            Conflict::Edge { a, b, cell, time } => vec![
                vec![(a, Constraint::Sweep { cell, time })],
                vec![(b, Constraint::Sweep { cell, time })],
            ],
        }
    }
}

/// The cells whose filling can support a block (below its centre and below the cells at ±d).
fn support_cells(b: &Block) -> impl Iterator<Item = Cell> + use<> {
    b.cells().map(|c| c.below())
}
