//! The construction domain for the CBS engine: one agent per task of a round.
//!
//! An agent's state is where its robot is (the depot, or a pose) and whether its block action is
//! done; what it carries follows from the phase (the action's block before a place, nothing
//! before a pick-up, and the reverse after). Transitions are RULES.md §3 primitive actions, each
//! of one step; waiting is only possible at the depot and costs 0.
//!
//! What a transition is checked against:
//! - the committed timeline `W^c_t` (earlier rounds' blocks at their steps), with the other
//!   round agents' block actions as *pending* (paper Defs. 16–20): a cell is *surely filled* if
//!   filled in `W^c_t` and no other round agent will empty it, *possibly filled* if filled or some
//!   other agent will fill it. An end state needs no surely filled cell and, above the floor, a
//!   possibly filled cell below it, in both `W_t` and `W_{t+1}`; a turn needs its square free of
//!   surely filled cells in both; the agent's own change shows in the worlds after its action.
//! - the committed robots (Cell-Set constraints, Def. 15): the swept cells of a step must avoid
//!   every cell a committed robot sweeps in the same step.
//! - the committed paths' future: a block action of step `t` may not change a cell that a
//!   committed robot uses at any step `≥ t` (that would invalidate the committed path).
//! - the ADG: the block action happens at a step `≥` every parent's step + 1.
//!
//! Wrong guesses about the pending actions' timing show up as world conflicts in the joint plan
//! (Robot-World, Action-World, Edge-World, Defs. 21–23), which come before robot-robot vertex and
//! edge conflicts.
//!
//! The parts: [`state`] (agent states, tasks, swept cells), [`constraints`] (what a CBS branch
//! forbids an agent), [`conflicts`] (finding conflicts in a joint plan, splitting on them, and
//! the tie-breaking table), [`fields`] (relaxed views of the worlds and their distance fields,
//! the heuristics) and [`search`] (the CBS domain itself: successors, legality, heuristics).

mod conflicts;
mod constraints;
mod fields;
mod search;
mod state;
#[cfg(test)]
mod tests;

pub(crate) use conflicts::{Conflict, Table};
pub(crate) use constraints::Constraint;
pub(crate) use fields::{FieldFrom, FieldUse, View, relaxed_field};
pub(crate) use state::{Agent, St, SweptCells, TaskSpec};

use crate::timeline::Committed;
use macc_cbs::{AgentId, Cost, Domain, Path, Time};
use macc_world::{
    Action, Block, BlockAction, Carry, Cell, Dims, Occupancy, Pose, Rotation, robot_cells,
    turn_square,
};
use std::rc::Rc;

/// The agents of one round against the committed timeline.
#[derive(Debug)]
pub(crate) struct RoundDomain<'a> {
    dims: Dims,
    committed: &'a Committed,
    pub(crate) agents: Vec<Agent>,
    /// Per cell index: the round agent whose action changes it, and whether it adds.
    owner: Vec<Option<(AgentId, bool)>>,
    boundary: Vec<Pose>,
    slack: Time,
    /// Per-agent objective "earliest block action, then earliest return, then fewest actions"
    /// as path costs (use with [`macc_cbs::Objective::SumOfCosts`]); otherwise unit costs.
    pub(crate) weighted: bool,
    /// Cells of later rounds' blocks: under the weighted objective, each step a robot spends
    /// on them costs [`FUTURE_WEIGHT`] (it would delay those blocks' actions).
    pub(crate) future: Option<Occupancy>,
    /// Conflicts split on, by [`Kind`] (in its order).
    splits: std::cell::Cell<[u64; 5]>,
}

pub(crate) const INF: u32 = u32::MAX;

/// Under the weighted objective: the cost of each step before the block action is done (so the
/// action happens as early as possible first) ...
pub(crate) const ACTION_WEIGHT: Cost = 1_000_000;
/// ... then of each step in the world after it (so the robot is home early), then 1 per
/// step on a cell of a later round's block ...
pub(crate) const RETURN_WEIGHT: Cost = 1_000;
/// ... then of each such step, then 1 per non-wait action.
pub(crate) const FUTURE_WEIGHT: Cost = 100;

/// A robot at the depot enters no earlier than this many steps before its block action could
/// be due (its relaxed distance from the entry pose and the ADG parents' steps): with no
/// waiting in the world, an earlier entry only walks in circles, and the time-expanded search
/// would explore every such walk that ties on the bound.
pub(crate) const ENTER_SLACK: Time = 8;

impl<'a> RoundDomain<'a> {
    pub(crate) fn new(committed: &'a Committed, tasks: &[TaskSpec]) -> Self {
        let dims = committed.dims();
        let mut owner = vec![None; dims.cell_count()];
        for (a, t) in tasks.iter().enumerate() {
            for c in t.action.block().cells() {
                if let Some(i) = dims.index(c) {
                    owner[i] = Some((a, matches!(t.action, BlockAction::Add(_))));
                }
            }
        }
        let boundary: Vec<Pose> = dims
            .boundary_cells()
            .flat_map(|c| Rotation::BOTH.map(|r| Pose::new(c, r)))
            .collect();
        let round_start = tasks.iter().map(|t| t.start).min().unwrap_or(0);
        let first_epoch = committed.epoch_index(round_start);
        // Relaxed world for the heuristics: cells filled at every time from the round start on
        // and emptied by nobody, and cells filled at some time or by some pending action.
        let epochs = &committed.epochs()[first_epoch..];
        let mut always = epochs[0].1.occupancy().clone();
        let mut ever = epochs[0].1.occupancy().clone();
        for (_, w) in &epochs[1..] {
            always.intersect_with(w.occupancy());
            ever.union_with(w.occupancy());
        }
        for t in tasks {
            let b = t.action.block();
            match t.action {
                BlockAction::Add(_) => ever.set_block(&b, true),
                BlockAction::Remove(_) => always.set_block(&b, false),
            }
        }
        let relaxed = View {
            sure: always,
            poss: ever,
        };
        let mut depot_dist: Vec<(Carry, Rc<Vec<u32>>)> = Vec::new();
        let mut agents = Vec::with_capacity(tasks.len());
        for (a, t) in tasks.iter().enumerate() {
            let carry = [t.action.carry_before(), t.action.carry_after()];
            for c in carry {
                if !depot_dist.iter().any(|(k, _)| *k == c) {
                    let field = relaxed_field(
                        dims,
                        &relaxed,
                        c,
                        FieldFrom::Boundary(&boundary),
                        FieldUse::Shared,
                    );
                    depot_dist.push((c, field));
                }
            }
            let dist = |c: Carry| {
                &depot_dist
                    .iter()
                    .find(|(k, _)| *k == c)
                    .expect("computed")
                    .1
            };
            let back = dist(carry[1]).clone();
            let access = t.action.block().access_locations();
            let sources: Vec<(usize, u32)> = access
                .iter()
                .filter_map(|p| {
                    let i = p.index(dims)?;
                    (back[i] != INF && relaxed.legal(*p, carry[0])).then(|| (i, back[i] + 1))
                })
                .collect();
            let min_back = sources.iter().map(|&(_, d)| d - 1).min().unwrap_or(INF);
            let action_sources: Vec<usize> = sources.iter().map(|&(i, _)| i).collect();
            let to_action = relaxed_field(
                dims,
                &relaxed,
                carry[0],
                FieldFrom::Poses(&action_sources, 1),
                FieldUse::Shared,
            );
            // From the depot: enter at a legal boundary pose (one step), then the field's distance.
            let from_depot = |field: &[u32]| -> u32 {
                boundary
                    .iter()
                    .filter(|p| relaxed.legal(**p, carry[0]))
                    .filter_map(|p| {
                        let d = field[p.index(dims)?];
                        (d != INF).then(|| d + 1)
                    })
                    .min()
                    .unwrap_or(INF)
            };
            let to_action_depot = from_depot(&to_action);
            let h0 = relaxed_field(
                dims,
                &relaxed,
                carry[0],
                FieldFrom::Weighted(&sources),
                FieldUse::Shared,
            );
            let h_depot = from_depot(&h0);
            let view_base = committed.epoch_index(t.start);
            let views: Vec<[View; 2]> = committed.epochs()[view_base..]
                .iter()
                .map(|(_, w)| {
                    [false, true].map(|done| agent_view(w.occupancy(), tasks, a, done, &owner))
                })
                .collect();
            agents.push(Agent {
                action: t.action,
                start: t.start,
                earliest: t.earliest,
                trip_len: t.trip_len,
                carry,
                access,
                legal_memo: (0..views.len()).map(|_| Default::default()).collect(),
                views,
                view_base,
                h: [h0, back],
                h_depot,
                min_back,
                to_action,
                to_action_depot,
            });
        }
        let slack = tasks.iter().map(|t| t.trip_len).sum::<Time>() + 16;
        RoundDomain {
            dims,
            committed,
            agents,
            owner,
            boundary,
            slack,
            weighted: false,
            future: None,
            splits: std::cell::Cell::new([0; 5]),
        }
    }

    /// The pose of a state in the world (none at the depot).
    fn pose_of(&self, s: St) -> Option<Pose> {
        s.pose_index().map(|i| self.committed.poses()[i])
    }

    /// Whether the robot's cells in `pose` avoid the committed robots' cells of step `t`
    /// ([`RoundDomain::free`] of [`robot_cells`], faster).
    fn pose_free(&self, t: Time, pose: Pose, carry: Carry) -> bool {
        self.committed
            .reserved_at(t)
            .is_none_or(|r| macc_world::robot_cells_clear(r, pose, carry))
    }

    /// Whether the swept cells avoid the committed robots' cells of step `t`.
    fn free(&self, t: Time, cells: impl IntoIterator<Item = Cell>) -> bool {
        match self.committed.reserved_at(t) {
            None => true,
            Some(r) => cells.into_iter().all(|c| !r.is_filled(c)),
        }
    }

    /// Converts a path of agent `a` to primitive actions, from its start time.
    pub(crate) fn actions(&self, a: AgentId, path: &Path<St>) -> Vec<Action> {
        let ag = &self.agents[a];
        path.states
            .windows(2)
            .map(|w| self.action_between(ag, w[0], w[1]))
            .collect()
    }

    fn action_between(&self, ag: &Agent, from: St, to: St) -> Action {
        let carry = ag.carry[from.done() as usize];
        match (self.pose_of(from), self.pose_of(to)) {
            (None, None) => Action::Wait,
            (None, Some(p)) => Action::Enter {
                at: p.cell,
                rotation: p.rotation,
                carry,
            },
            (Some(_), None) => Action::Exit,
            (Some(p), Some(q)) => {
                if from.done() != to.done() {
                    ag.action.primitive()
                } else if p.cell == q.cell {
                    Action::Turn
                } else {
                    Action::Move { to: q.cell }
                }
            }
        }
    }

    /// Whether the committed world holds exactly `b` at `x` (for a pick-up).
    fn present(&self, x: Time, b: &Block) -> bool {
        self.committed.world_at(x).contains(b)
    }

    /// Whether cell `c` is filled in the actual world `W_x` of the joint plan, given each round
    /// agent's action step.
    fn actual_filled(&self, c: Cell, x: Time, steps: &[Option<Time>]) -> bool {
        if let Some(i) = self.dims.index(c)
            && let Some((j, add)) = self.owner[i]
            && steps[j].is_some_and(|tj| tj < x)
        {
            return add;
        }
        self.committed.world_at(x).occupancy().is_filled(c)
    }

    /// The first requirement of agent `i` on cell `c` (`filled` = it must be filled) in worlds
    /// `first..=last` that another round agent's action breaks: `(culprit, early)`.
    fn culprit(
        &self,
        i: AgentId,
        c: Cell,
        filled: bool,
        first: Time,
        last: Time,
        steps: &[Option<Time>],
    ) -> Option<(AgentId, bool, Cell)> {
        let ci = self.dims.index(c)?;
        let (j, add) = self.owner[ci]?;
        if j == i {
            return None;
        }
        for x in [first, last] {
            if self.actual_filled(c, x, steps) != filled {
                // Filled when it must be empty: an ADD already done is early, a REMOVE not done
                // yet is late; empty when it must be filled: the reverse.
                return Some((j, add != filled, c));
            }
        }
        None
    }
}

/// The view of agent `a` (phase `done`) of one committed world.
fn agent_view(
    occ: &Occupancy,
    tasks: &[TaskSpec],
    a: usize,
    done: bool,
    _owner: &[Option<(AgentId, bool)>],
) -> View {
    let mut sure = occ.clone();
    let mut poss = occ.clone();
    for (j, t) in tasks.iter().enumerate() {
        let b = t.action.block();
        if j == a {
            if done {
                t.action.apply_to(&mut sure);
                t.action.apply_to(&mut poss);
            }
            continue;
        }
        match t.action {
            BlockAction::Add(_) => poss.set_block(&b, true),
            BlockAction::Remove(_) => sure.set_block(&b, false),
        }
    }
    View { sure, poss }
}
