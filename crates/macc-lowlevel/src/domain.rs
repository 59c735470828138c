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

use crate::timeline::Committed;
use macc_cbs::{AgentId, Cost, Domain, Path, Time};
use macc_world::{
    Action, Block, BlockAction, Carry, Cell, Dims, Occupancy, Pose, Rotation, robot_cells,
    turn_square,
};
use std::rc::Rc;

/// An agent state: bit 0 = action done; the rest = pose index + 1, or 0 at the depot.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) struct St(u32);

impl St {
    pub(crate) const fn depot(done: bool) -> Self {
        St(done as u32)
    }
    fn at(dims: Dims, pose: Pose, done: bool) -> Self {
        let i = pose.index(dims).expect("in-world pose") as u32;
        St(((i + 1) << 1) | done as u32)
    }
    pub(crate) fn done(self) -> bool {
        self.0 & 1 == 1
    }
    fn pose_index(self) -> Option<usize> {
        let p = self.0 >> 1;
        (p != 0).then(|| (p - 1) as usize)
    }
}

/// A constraint on one agent (the domain's own type; the engine only collects them).
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Constraint {
    /// `cell` not in the robot's or its carried block's cells at any time in `lo..=hi`.
    /// (Constraining cells rather than states keeps an agent from dodging a conflict by
    /// merely turning or changing phase on the same cell.)
    Occupy { cell: Cell, lo: Time, hi: Time },
    /// `cell` not in the swept cells of step `time`.
    Sweep { cell: Cell, time: Time },
    /// Not standing on `cell` (the cell below the robot) at any time in `lo..=hi`.
    Stand { cell: Cell, lo: Time, hi: Time },
    /// No turn whose square holds `cell` in any step in `lo..=hi`.
    Turn { cell: Cell, lo: Time, hi: Time },
    /// The block action not in any step in `lo..=hi`.
    Action { lo: Time, hi: Time },
}

impl Constraint {
    fn latest_time(&self) -> Time {
        match *self {
            Constraint::Sweep { time, .. } => time,
            Constraint::Occupy { lo, hi, .. }
            | Constraint::Stand { lo, hi, .. }
            | Constraint::Turn { lo, hi, .. }
            | Constraint::Action { lo, hi } => {
                if hi == Time::MAX {
                    lo
                } else {
                    hi
                }
            }
        }
    }
}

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

/// The maybe-view of a world for one agent: surely and possibly filled cells.
#[derive(Clone, Debug)]
pub(crate) struct View {
    pub(crate) sure: Occupancy,
    pub(crate) poss: Occupancy,
}

impl View {
    /// [`macc_world::is_legal`] with "can stand" read in `poss` and the robot's cells in `sure`.
    pub(crate) fn legal(&self, pose: Pose, carry: Carry) -> bool {
        let c = pose.cell;
        self.sure.dims().contains(c)
            && (c.z == 0 || self.poss.is_filled(c.below()))
            && macc_world::robot_cells_clear(&self.sure, pose, carry)
    }
    fn turn_clear(&self, pose: Pose, carry: Carry) -> bool {
        macc_world::turn_is_clear(&self.sure, pose, carry)
    }
    fn supported(&self, b: &Block) -> bool {
        macc_world::is_supported(&self.poss, b)
    }
    /// Maybe-feasible block action (Def. 18) in this view.
    fn feasible(&self, action: &BlockAction, present: bool) -> bool {
        let b = action.block();
        let dims = self.sure.dims();
        let above_clear = b.cells().all(|c| !self.sure.is_filled(c.above()));
        match action {
            BlockAction::Add(_) => {
                above_clear
                    && self.supported(&b)
                    && b.cells()
                        .all(|c| dims.contains(c) && !self.sure.is_filled(c))
            }
            BlockAction::Remove(_) => above_clear && present,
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

/// One task of a round, as an agent.
#[derive(Clone, Debug)]
pub(crate) struct Agent {
    pub(crate) action: BlockAction,
    pub(crate) start: Time,
    /// The block action may happen in no step before this one (ADG parents).
    pub(crate) earliest: Time,
    /// Length of the task's ADG trip (a feasible duration in the sequential world).
    pub(crate) trip_len: Time,
    carry: [Carry; 2],
    access: [Pose; 2],
    /// `views[epoch - view_base][done]`, from the epoch of `start` on (the agent's search
    /// never looks earlier).
    views: Vec<[View; 2]>,
    /// Per view, per pose index: whether the pose is legal there with the view's carry (0: not
    /// worked out yet, 1: legal, 2: not). The searches ask the same few poses again and again.
    /// Each table is made when its view is first used (most views of a long timeline never are).
    legal_memo: Vec<[std::cell::OnceCell<Vec<std::cell::Cell<u8>>>; 2]>,
    view_base: usize,
    /// Relaxed cost-to-go per pose index, before and after the action (`u32::MAX`: none).
    h: [Rc<Vec<u32>>; 2],
    h_depot: u32,
    min_back: u32,
    /// Relaxed steps until the block action is done, per pose index, and from the depot.
    to_action: Rc<Vec<u32>>,
    to_action_depot: u32,
}

/// The task of one agent as the caller gives it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TaskSpec {
    pub(crate) action: BlockAction,
    pub(crate) start: Time,
    pub(crate) earliest: Time,
    pub(crate) trip_len: Time,
}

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
/// would explore every such walk that ties on the bound. (8: one of the 60 anchored structures
/// got a lower makespan, none a higher one, the low level ~10 % faster.)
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
                    let field =
                        relaxed_field(dims, &relaxed, c, FieldFrom::Boundary(&boundary), true);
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
                true,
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
                true,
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

/// Where a relaxed distance field starts: the legal boundary poses at 1, pose indices all at
/// one distance, or pose indices each at its own.
#[derive(Clone, Copy, Debug)]
pub(crate) enum FieldFrom<'s> {
    Boundary(&'s [Pose]),
    Poses(&'s [usize], u32),
    Weighted(&'s [(usize, u32)]),
}

/// A remembered field's inputs: view, carry, and its start (`None`: the boundary, which is
/// the same for every caller of one world size).
type FieldKey = (View, Carry, u8, Option<Vec<(usize, u32)>>);

/// How many relaxed distance fields each thread keeps ([`relaxed_field`]; 4 KiB each in a
/// 10x10x5 world). 48 → 128: −0.6 % instructions on four median structures.
const FIELD_CACHE: usize = 128;

thread_local! {
    /// The last [`FIELD_CACHE`] fields computed on this thread, oldest first. Per thread, so
    /// that threads need no lock; the fields do not depend on the thread.
    static FIELDS: std::cell::RefCell<std::collections::VecDeque<(FieldKey, Rc<Vec<u32>>)>> =
        const { std::cell::RefCell::new(std::collections::VecDeque::new()) };
}

/// A relaxed distance field, remembered: consecutive tasks and rounds, the three plans and
/// the trips re-planned again after a change elsewhere mostly have the same relaxed views.
/// `shared`: other fields of the same view and carry will follow (then they share one
/// [`MotionGraph`]).
pub(crate) fn relaxed_field(
    dims: Dims,
    view: &View,
    carry: Carry,
    from: FieldFrom,
    shared: bool,
) -> Rc<Vec<u32>> {
    let (kind, sources): (u8, Option<Vec<(usize, u32)>>) = match from {
        FieldFrom::Boundary(_) => (0, None),
        FieldFrom::Poses(p, d0) => (1, Some(p.iter().map(|&i| (i, d0)).collect())),
        FieldFrom::Weighted(w) => (2, Some(w.to_vec())),
    };
    FIELDS.with_borrow_mut(|fields| {
        let hit = fields.iter().find(|((v, c, k, s), _)| {
            *c == carry && *k == kind && *s == sources && v.sure == view.sure && v.poss == view.poss
        });
        if let Some((_, d)) = hit {
            return Rc::clone(d);
        }
        let d = Rc::new(field_of(dims, view, carry, from, shared));
        if fields.len() == FIELD_CACHE {
            fields.pop_front();
        }
        fields.push_back(((view.clone(), carry, kind, sources), Rc::clone(&d)));
        d
    })
}

/// The relaxed motion graph of one view and carry: whether each pose is legal, and its
/// neighbours (its legal moves and its turn) in compressed rows. The
/// fields of one view and carry (from the depot, to the action, the heuristic) share it, so a
/// pose's legality and turn are worked out once for all of them.
struct MotionGraph {
    legal: Vec<bool>,
    offsets: Vec<u32>,
    targets: Vec<u32>,
}

impl MotionGraph {
    fn new(dims: Dims, view: &View, carry: Carry) -> Self {
        let poses = 2 * dims.cell_count();
        // The poses in index order (x fastest, then y, then z; each cell's two rotations),
        // made without dividing indices back into cells.
        let mut all_poses = Vec::with_capacity(poses);
        for z in 0..dims.z() {
            for y in 0..dims.y() {
                for x in 0..dims.x() {
                    for r in Rotation::BOTH {
                        all_poses.push(Pose::new(Cell::new(x, y, z), r));
                    }
                }
            }
        }
        let legal: Vec<bool> = all_poses.iter().map(|&p| view.legal(p, carry)).collect();
        let mut offsets = Vec::with_capacity(poses + 1);
        let mut targets = Vec::with_capacity(poses * 3);
        offsets.push(0);
        for (i, &p) in all_poses.iter().enumerate() {
            debug_assert_eq!(p.index(dims), Some(i));
            for flat in p.drive_neighbours() {
                for dz in [0, 1, -1] {
                    if let Some(qi) = Pose::new(flat.offset(0, 0, dz), p.rotation).index(dims)
                        && legal[qi]
                    {
                        targets.push(qi as u32);
                    }
                }
            }
            // The turn: the same cell, the other rotation (pose index `i ^ 1`).
            if legal[i ^ 1] && view.turn_clear(p, carry) {
                targets.push((i ^ 1) as u32);
            }
            offsets.push(targets.len() as u32);
        }
        MotionGraph {
            legal,
            offsets,
            targets,
        }
    }

    fn neighbours(&self, i: usize) -> &[u32] {
        &self.targets[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }

    /// Unit-cost distances from pose indices each at its own initial distance (buckets by
    /// distance: Dijkstra's distances, without a heap).
    fn distances(&self, sources: impl Iterator<Item = (usize, u32)>) -> Vec<u32> {
        let mut dist = vec![INF; self.legal.len()];
        let mut buckets: Vec<Vec<u32>> = Vec::new();
        for (i, d) in sources {
            if d < dist[i] {
                dist[i] = d;
                let d = d as usize;
                if buckets.len() <= d {
                    buckets.resize_with(d + 1, Vec::new);
                }
                buckets[d].push(i as u32);
            }
        }
        let mut level = 0;
        while level < buckets.len() {
            let frontier = std::mem::take(&mut buckets[level]);
            let next = level as u32 + 1;
            for &i in &frontier {
                let i = i as usize;
                if dist[i] != level as u32 {
                    continue;
                }
                for &q in self.neighbours(i) {
                    let q = q as usize;
                    if next < dist[q] {
                        dist[q] = next;
                        if buckets.len() <= next as usize {
                            buckets.resize_with(next as usize + 1, Vec::new);
                        }
                        buckets[next as usize].push(q as u32);
                    }
                }
            }
            level += 1;
        }
        dist
    }
}

/// How many motion graphs each thread keeps (about 17 KiB each in a 10x10x5 world). 16 → 64
/// built 477 instead of 579 graphs on four median structures (−2 % instructions); 256 did not
/// build fewer.
const GRAPH_CACHE: usize = 64;

/// Motion graphs with their view and carry.
type GraphEntry = ((View, Carry), Rc<MotionGraph>);

thread_local! {
    /// The last [`GRAPH_CACHE`] motion graphs built on this thread, oldest first.
    static GRAPHS: std::cell::RefCell<std::collections::VecDeque<GraphEntry>> =
        const { std::cell::RefCell::new(std::collections::VecDeque::new()) };
}

fn motion_graph(dims: Dims, view: &View, carry: Carry) -> Rc<MotionGraph> {
    GRAPHS.with_borrow_mut(|graphs| {
        let hit = graphs
            .iter()
            .find(|((v, c), _)| *c == carry && v.sure == view.sure && v.poss == view.poss);
        if let Some((_, g)) = hit {
            return Rc::clone(g);
        }
        let g = Rc::new(MotionGraph::new(dims, view, carry));
        if graphs.len() == GRAPH_CACHE {
            graphs.pop_front();
        }
        graphs.push_back(((view.clone(), carry), Rc::clone(&g)));
        g
    })
}

/// Distances from the depot (enter = 1) in a relaxed view.
pub(crate) fn relaxed_bfs(dims: Dims, view: &View, carry: Carry, boundary: &[Pose]) -> Vec<u32> {
    let sources: Vec<usize> = boundary
        .iter()
        .filter(|p| view.legal(**p, carry))
        .map(|p| p.index(dims).expect("in world"))
        .collect();
    relaxed_bfs_from(dims, view, carry, &sources, 1)
}

/// Unit-cost distances from pose indices `sources`, all at distance `d0` (breadth-first; the
/// same as [`relaxed_dijkstra`] with equal initial values, faster).
pub(crate) fn relaxed_bfs_from(
    dims: Dims,
    view: &View,
    carry: Carry,
    sources: &[usize],
    d0: u32,
) -> Vec<u32> {
    let mut dist = vec![INF; 2 * dims.cell_count()];
    let mut queue = std::collections::VecDeque::new();
    for &i in sources {
        if dist[i] == INF {
            dist[i] = d0;
            queue.push_back(i);
        }
    }
    // Whether each pose is legal in the view, worked out once (0: not yet, 1: yes, 2: no).
    let mut legal = vec![0u8; dist.len()];
    let mut is_legal = |q: Pose| -> Option<usize> {
        let qi = q.index(dims)?;
        if legal[qi] == 0 {
            legal[qi] = if view.legal(q, carry) { 1 } else { 2 };
        }
        (legal[qi] == 1).then_some(qi)
    };
    while let Some(i) = queue.pop_front() {
        let d = dist[i];
        let p = Pose::from_index(dims, i);
        let mut next = [None; 7];
        let mut n = 0;
        for flat in p.drive_neighbours() {
            for dz in [0, 1, -1] {
                next[n] = is_legal(Pose::new(flat.offset(0, 0, dz), p.rotation));
                n += 1;
            }
        }
        // The turn (the same cell, the other rotation: pose index `i ^ 1`).
        if dist[i ^ 1] == INF && view.turn_clear(p, carry) {
            next[n] = is_legal(Pose::new(p.cell, p.rotation.flipped()));
        }
        for qi in next.into_iter().flatten() {
            if dist[qi] == INF {
                dist[qi] = d + 1;
                queue.push_back(qi);
            }
        }
    }
    dist
}

/// Unit-cost distances in a relaxed view: from the legal `boundary` poses at 1 (the depot's
/// distances, enter = 1), from pose indices all at one distance, or from pose indices each at
/// its own (the relaxed motion graph is symmetric, so these are also distances *to* them).
fn field_of(dims: Dims, view: &View, carry: Carry, from: FieldFrom, shared: bool) -> Vec<u32> {
    // A field alone in its view is cheaper by a search that checks only the poses it reaches.
    match from {
        FieldFrom::Boundary(boundary) if !shared => {
            return relaxed_bfs(dims, view, carry, boundary);
        }
        FieldFrom::Poses(p, d0) if !shared => return relaxed_bfs_from(dims, view, carry, p, d0),
        _ => {}
    }
    let graph = motion_graph(dims, view, carry);
    match from {
        FieldFrom::Boundary(boundary) => graph.distances(
            boundary
                .iter()
                .filter_map(|p| p.index(dims))
                .filter(|&i| graph.legal[i])
                .map(|i| (i, 1)),
        ),
        FieldFrom::Poses(p, d0) => graph.distances(p.iter().map(|&i| (i, d0))),
        FieldFrom::Weighted(w) => graph.distances(w.iter().copied()),
    }
}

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

    fn transition_conflicts(&self, table: &Table, from: &St, to: &St, time: Time) -> u32 {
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

    fn conflicts(&self, paths: &[&Path<St>], out: &mut Vec<Conflict>) {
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

    fn branches(&self, conflict: &Conflict) -> Vec<Vec<(AgentId, Constraint)>> {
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
    fn swept_any(&self, ag: &Agent, from: St, to: St, mut hit: impl FnMut(Cell) -> bool) -> bool {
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
    fn swept(&self, ag: &Agent, from: St, to: St) -> SweptCells {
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

/// The swept cells of one step, on the stack: this runs for every edge the searches check, so
/// it allocates nothing. 40 cells cover blocks of length up to 5: two robot states of 6 cells
/// each, and a 5 × 5 turn square or a block's 5 cells and the 5 above them.
#[derive(Clone, Copy)]
pub(crate) struct SweptCells {
    cells: [Cell; 40],
    len: usize,
}

impl Default for SweptCells {
    fn default() -> Self {
        SweptCells {
            cells: [Cell::new(0, 0, 0); 40],
            len: 0,
        }
    }
}

impl SweptCells {
    fn extend(&mut self, cells: impl IntoIterator<Item = Cell>) {
        for c in cells {
            self.cells[self.len] = c;
            self.len += 1;
        }
    }
}

impl std::ops::Deref for SweptCells {
    type Target = [Cell];
    fn deref(&self) -> &[Cell] {
        &self.cells[..self.len]
    }
}

/// The cells whose filling can support a block (below its centre and below the cells at ±d).
fn support_cells(b: &Block) -> impl Iterator<Item = Cell> + use<> {
    b.cells().map(|c| c.below())
}

#[cfg(test)]
mod tests {
    use super::*;
    use macc_world::{BlockLength, World};

    /// The motion graph's fields are the searches' fields: from the boundary, from poses at
    /// one distance, and from poses each at its own (by definition the least over the sources
    /// of its distance plus the distance from it), in random relaxed worlds.
    #[test]
    fn motion_graph_fields_are_the_search_fields() {
        let dims = Dims::new(6, 5, 3).expect("dims");
        let mut next = crate::test_rng(0x9e37_79b9_7f4a_7c15);
        let boundary: Vec<Pose> = dims
            .boundary_cells()
            .flat_map(|c| Rotation::BOTH.map(|r| Pose::new(c, r)))
            .collect();
        for _ in 0..20 {
            let mut sure = Occupancy::empty(dims);
            let mut poss = Occupancy::empty(dims);
            for i in 0..dims.cell_count() {
                let c = dims.cell(i);
                match next(6) {
                    0 => {
                        sure.set(c, true);
                        poss.set(c, true);
                    }
                    1 => {
                        poss.set(c, true);
                    }
                    _ => {}
                }
            }
            let view = View { sure, poss };
            for carry in [None, Some(BlockLength::ONE), Some(BlockLength::THREE)] {
                let graph_field = |from| field_of(dims, &view, carry, from, true);
                assert_eq!(
                    graph_field(FieldFrom::Boundary(&boundary)),
                    relaxed_bfs(dims, &view, carry, &boundary)
                );
                let sources: Vec<usize> = (0..3)
                    .map(|_| next(2 * dims.cell_count() as u64) as usize)
                    .collect();
                assert_eq!(
                    graph_field(FieldFrom::Poses(&sources, 2)),
                    relaxed_bfs_from(dims, &view, carry, &sources, 2)
                );
                let weighted: Vec<(usize, u32)> =
                    sources.iter().map(|&i| (i, next(9) as u32)).collect();
                let expected: Vec<u32> = {
                    let single: Vec<Vec<u32>> = weighted
                        .iter()
                        .map(|&(i, _)| relaxed_bfs_from(dims, &view, carry, &[i], 0))
                        .collect();
                    (0..2 * dims.cell_count())
                        .map(|p| {
                            weighted
                                .iter()
                                .zip(&single)
                                .filter(|(_, d)| d[p] != INF)
                                .map(|(&(_, d0), d)| d0 + d[p])
                                .min()
                                .unwrap_or(INF)
                        })
                        .collect()
                };
                assert_eq!(graph_field(FieldFrom::Weighted(&weighted)), expected);
            }
        }
    }

    fn b1(x: i32, y: i32) -> Block {
        Block::new(BlockLength::ONE, Rotation::AlongX, Cell::new(x, y, 0))
    }

    fn dims() -> Dims {
        Dims::new(7, 7, 1).expect("dims")
    }

    fn at(x: i32, y: i32, done: bool) -> St {
        St::at(
            dims(),
            Pose::new(Cell::new(x, y, 0), Rotation::AlongX),
            done,
        )
    }

    fn spec(action: BlockAction) -> TaskSpec {
        TaskSpec {
            action,
            start: 0,
            earliest: 0,
            trip_len: 3,
        }
    }

    fn path(start_time: Time, states: Vec<St>) -> Path<St> {
        Path {
            start_time,
            cost: 0,
            states,
        }
    }

    /// Agent 0 places a block at (3, 1) in step 1; agent 1 walks over that cell at time 5.
    #[test]
    fn robot_world_conflict_too_early() {
        let committed = Committed::new(&World::empty(dims()));
        let tasks = [
            spec(BlockAction::Add(b1(3, 1))),
            spec(BlockAction::Add(b1(3, 3))),
        ];
        let domain = RoundDomain::new(&committed, &tasks);
        let d = St::depot(false);
        let p0 = path(0, vec![d, at(3, 0, false), at(3, 0, true), St::depot(true)]);
        let p1 = path(
            0,
            vec![
                d,
                d,
                d,
                d,
                at(3, 0, false),
                at(3, 1, false),
                at(3, 2, false),
            ],
        );
        let mut out = Vec::new();
        domain.conflicts(&[&p0, &p1], &mut out);
        let Some(Conflict::World {
            kind,
            victim,
            culprit,
            time,
            early,
            ..
        }) = out.first().cloned()
        else {
            panic!("expected a world conflict first, got {out:?}");
        };
        assert_eq!(
            (kind, victim, culprit, time, early),
            (Kind::RobotWorld, 1, 0, 5, true)
        );
        let branches = domain.branches(&out[0]);
        assert_eq!(
            branches,
            vec![
                vec![(
                    1,
                    Constraint::Occupy {
                        cell: Cell::new(3, 1, 0),
                        lo: 5,
                        hi: Time::MAX
                    }
                )],
                vec![(0, Constraint::Action { lo: 0, hi: 4 })],
            ]
        );
        // Each branch forbids the current joint plan.
        let allowed = |a: usize, p: &Path<St>, c: &Constraint| {
            p.states.windows(2).enumerate().all(|(k, w)| {
                domain.transition_allowed(
                    a,
                    &w[0],
                    &w[1],
                    p.start_time + k as Time,
                    std::slice::from_ref(c),
                )
            })
        };
        assert!(!allowed(1, &p1, &branches[0][0].1));
        assert!(!allowed(0, &p0, &branches[1][0].1));
    }

    /// Agent 0 removes a block at (3, 1) in step 4; agent 1 relies on the removal at time 2.
    #[test]
    fn robot_world_conflict_too_late() {
        let start = World::with_blocks(dims(), [b1(3, 1)]).expect("world");
        let committed = Committed::new(&start);
        let tasks = [
            spec(BlockAction::Remove(b1(3, 1))),
            spec(BlockAction::Add(b1(3, 3))),
        ];
        let domain = RoundDomain::new(&committed, &tasks);
        let d = St::depot(false);
        let p0 = path(
            0,
            vec![d, d, d, d, at(3, 0, false), at(3, 0, true), St::depot(true)],
        );
        let p1 = path(
            0,
            vec![d, at(3, 0, false), at(3, 1, false), at(3, 2, false)],
        );
        // The maybe-view lets agent 1 plan through the pending removal.
        let mut succ = Vec::new();
        domain.successors(1, &at(3, 0, false), 1, &mut succ);
        assert!(succ.iter().any(|(s, _)| *s == at(3, 1, false)));
        let mut out = Vec::new();
        domain.conflicts(&[&p0, &p1], &mut out);
        let Some(Conflict::World {
            kind,
            victim,
            culprit,
            time,
            early,
            first,
            ..
        }) = out.first().cloned()
        else {
            panic!("expected a world conflict first, got {out:?}");
        };
        assert_eq!(
            (kind, victim, culprit, time, early, first),
            (Kind::RobotWorld, 1, 0, 2, false, 1)
        );
        let branches = domain.branches(&out[0]);
        assert_eq!(
            branches[1],
            vec![(
                0,
                Constraint::Action {
                    lo: 1,
                    hi: Time::MAX
                }
            )]
        );
        assert_eq!(
            branches[0],
            vec![(
                1,
                Constraint::Occupy {
                    cell: Cell::new(3, 1, 0),
                    lo: 0,
                    hi: 2
                }
            )]
        );
    }

    /// A block action may not fill a cell that a committed robot still passes later.
    #[test]
    fn block_action_respects_later_committed_use() {
        let mut committed = Committed::new(&World::empty(dims()));
        // A committed robot waits 4 steps, enters at (3, 0), is at (3, 1) at time 6 and leaves it
        // in step 6, so (3, 1) may be filled from step 7 on.
        let pose = |y| Pose::new(Cell::new(3, y, 0), Rotation::AlongX);
        let mut actions = vec![Action::Wait; 4];
        actions.push(Action::Enter {
            at: pose(0).cell,
            rotation: Rotation::AlongX,
            carry: None,
        });
        actions.push(Action::Move { to: pose(1).cell });
        actions.push(Action::Move { to: pose(0).cell });
        actions.push(Action::Exit);
        committed.commit(0, &actions);
        let tasks = [spec(BlockAction::Add(Block::new(
            BlockLength::ONE,
            Rotation::AlongY,
            Cell::new(3, 1, 0),
        )))];
        let domain = RoundDomain::new(&committed, &tasks);
        let from = St::at(
            dims(),
            Pose::new(Cell::new(2, 1, 0), Rotation::AlongY),
            false,
        );
        let done = St::at(
            dims(),
            Pose::new(Cell::new(2, 1, 0), Rotation::AlongY),
            true,
        );
        for (t, expect) in [(2, false), (6, false), (7, true), (9, true)] {
            let mut succ = Vec::new();
            domain.successors(0, &from, t, &mut succ);
            assert_eq!(
                succ.iter().any(|(s, _)| *s == done),
                expect,
                "block action in step {t}"
            );
        }
        // The committed robot's swept cells are reserved: no entering (3, 0) in step 4.
        let mut succ = Vec::new();
        domain.successors(0, &St::depot(false), 4, &mut succ);
        let entry = St::at(
            dims(),
            Pose::new(Cell::new(3, 0, 0), Rotation::AlongY),
            false,
        );
        assert!(!succ.iter().any(|(s, _)| *s == entry));
        succ.clear();
        domain.successors(0, &St::depot(false), 8, &mut succ);
        assert!(succ.iter().any(|(s, _)| *s == entry));
    }
}
