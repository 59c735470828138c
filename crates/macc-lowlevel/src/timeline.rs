//! The committed timeline: what earlier rounds (and earlier agents of a prioritized round) have
//! fixed — the world at every time, the cells their robots sweep at every step, and the latest
//! step at which they use each cell.

use macc_cbs::Time;
use macc_world::{
    Action, BlockAction, Dims, Occupancy, Pose, RobotState, World, swept_cell_iter, swept_cells,
};

/// The committed part of the plan, as seen by the robots planned after it.
#[derive(Clone, Debug)]
pub(crate) struct Committed {
    dims: Dims,
    /// Block changes `(step, action)`: the action of step `τ` shows from `W_{τ+1}` on.
    changes: Vec<(Time, BlockAction)>,
    /// `(x, W_x)`: the world from time `x` until the next entry, ascending, first at 0.
    epochs: Vec<(Time, World)>,
    /// `reserved[t]`: in-world cells swept by committed robots in step `t`.
    reserved: Vec<Occupancy>,
    /// Per cell index: the latest step at which a committed robot uses the cell (occupies,
    /// sweeps, stands on, or needs it as support of a block it places).
    last_use: Vec<Option<Time>>,
    /// Every committed robot is back at the depot and every committed change is done by then.
    end: Time,
    /// Every pose by its index ([`Pose::index`]): the searches decode states to poses in their
    /// inner loops, and a look-up is cheaper than the three divisions of [`Pose::from_index`].
    poses: std::sync::Arc<[Pose]>,
}

impl Committed {
    pub(crate) fn new(start: &World) -> Self {
        let dims = start.dims();
        Committed {
            dims,
            changes: Vec::new(),
            epochs: vec![(0, start.clone())],
            reserved: Vec::new(),
            last_use: vec![None; dims.cell_count()],
            end: 0,
            poses: (0..2 * dims.cell_count())
                .map(|i| Pose::from_index(dims, i))
                .collect(),
        }
    }

    /// Every pose by its index.
    pub(crate) fn poses(&self) -> &[Pose] {
        &self.poses
    }

    pub(crate) fn dims(&self) -> Dims {
        self.dims
    }

    /// The time from which nothing committed happens any more.
    pub(crate) fn end(&self) -> Time {
        self.end
    }

    pub(crate) fn epochs(&self) -> &[(Time, World)] {
        &self.epochs
    }

    /// Index into [`Committed::epochs`] of the world `W_x`.
    pub(crate) fn epoch_index(&self, x: Time) -> usize {
        self.epochs.partition_point(|(from, _)| *from <= x) - 1
    }

    /// `W_x` of the committed timeline.
    pub(crate) fn world_at(&self, x: Time) -> &World {
        &self.epochs[self.epoch_index(x)].1
    }

    /// Cells swept by committed robots in step `t`, if any.
    pub(crate) fn reserved_at(&self, t: Time) -> Option<&Occupancy> {
        self.reserved.get(t as usize)
    }

    /// The latest step at which a committed robot uses the cell of dense index `i`.
    pub(crate) fn last_use(&self, i: usize) -> Option<Time> {
        self.last_use[i]
    }

    /// Commits one robot's actions, the first one in step `start_time`.
    pub(crate) fn commit(&mut self, start_time: Time, actions: &[Action]) {
        let dims = self.dims;
        let mut state = RobotState::Depot;
        // The earliest step of a new block change, if any.
        let mut changed: Option<Time> = None;
        for (k, action) in actions.iter().enumerate() {
            let t = start_time + k as Time;
            let next = next_state(state, action);
            let ti = t as usize;
            while self.reserved.len() <= ti {
                self.reserved.push(Occupancy::empty(dims));
            }
            let mut used: Vec<macc_world::Cell> = swept_cells(&state, action, &next);
            for s in [state, next] {
                if let RobotState::InWorld { pose, .. } = s
                    && pose.cell.z > 0
                {
                    used.push(pose.cell.below());
                }
            }
            if let Action::Place(b) = action {
                used.extend(b.cells().map(|c| c.below()));
            }
            for c in &used {
                if let Some(i) = dims.index(*c) {
                    self.last_use[i] = Some(self.last_use[i].map_or(t, |u| u.max(t)));
                }
            }
            for c in swept_cell_iter(&state, action, &next) {
                self.reserved[ti].set(c, true);
            }
            match action {
                Action::Place(b) => {
                    self.changes.push((t, BlockAction::Add(*b)));
                    changed = Some(changed.map_or(t, |c| c.min(t)));
                }
                Action::Pickup(b) => {
                    self.changes.push((t, BlockAction::Remove(*b)));
                    changed = Some(changed.map_or(t, |c| c.min(t)));
                }
                _ => {}
            }
            if *action != Action::Wait || next != RobotState::Depot {
                self.end = self.end.max(t + 1);
            }
            state = next;
        }
        debug_assert_eq!(
            state,
            RobotState::Depot,
            "committed robots end at the depot"
        );
        if let Some(first) = changed {
            self.rebuild_epochs(first);
        }
    }

    /// Rebuilds the epochs from the one holding `W_first` on (`first` is the earliest step of
    /// a new change): the epochs before it are unchanged, and no older change has a step
    /// between that epoch's start and `first` (it would have started a later epoch).
    fn rebuild_epochs(&mut self, first: Time) {
        // Stable sort: equal steps keep commit order; actions of one step never touch the same
        // cells, so their order within a step does not matter.
        self.changes.sort_by_key(|(t, _)| *t);
        let e = self.epoch_index(first);
        self.epochs.truncate(e + 1);
        let from = self.epochs[e].0;
        let mut world = self.epochs[e].1.clone();
        let mut i = self.changes.partition_point(|(t, _)| *t < from);
        let mut epochs = std::mem::take(&mut self.epochs);
        while i < self.changes.len() {
            let t = self.changes[i].0;
            while i < self.changes.len() && self.changes[i].0 == t {
                let ok = world.apply(&self.changes[i].1);
                debug_assert!(ok.is_ok(), "committed changes apply in time order: {ok:?}");
                i += 1;
            }
            epochs.push((t + 1, world.clone()));
        }
        self.epochs = epochs;
    }
}

/// The state after `action`, computed from the action alone (the committed actions are known to
/// be valid; this only tracks poses).
pub(crate) fn next_state(state: RobotState, action: &Action) -> RobotState {
    match (state, *action) {
        (s, Action::Wait) => s,
        (
            _,
            Action::Enter {
                at,
                rotation,
                carry,
            },
        ) => RobotState::at(macc_world::Pose::new(at, rotation), carry),
        (_, Action::Exit) => RobotState::Depot,
        (RobotState::InWorld { pose, carry }, Action::Move { to }) => {
            RobotState::at(macc_world::Pose::new(to, pose.rotation), carry)
        }
        (RobotState::InWorld { pose, carry }, Action::Turn) => RobotState::at(
            macc_world::Pose::new(pose.cell, pose.rotation.flipped()),
            carry,
        ),
        (RobotState::InWorld { pose, .. }, Action::Place(_)) => RobotState::at(pose, None),
        (RobotState::InWorld { pose, .. }, Action::Pickup(b)) => {
            RobotState::at(pose, Some(b.length))
        }
        (RobotState::Depot, _) => RobotState::Depot,
    }
}
