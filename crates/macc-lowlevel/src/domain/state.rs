//! Agent states, the tasks of a round as agents, and the swept cells of one step.

use super::*;

/// An agent state: bit 0 = action done; the rest = pose index + 1, or 0 at the depot.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) struct St(u32);

impl St {
    pub(crate) const fn depot(done: bool) -> Self {
        St(done as u32)
    }
    pub(super) fn at(dims: Dims, pose: Pose, done: bool) -> Self {
        let i = pose.index(dims).expect("in-world pose") as u32;
        St(((i + 1) << 1) | done as u32)
    }
    pub(crate) fn done(self) -> bool {
        self.0 & 1 == 1
    }
    pub(super) fn pose_index(self) -> Option<usize> {
        let p = self.0 >> 1;
        (p != 0).then(|| (p - 1) as usize)
    }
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
    pub(super) carry: [Carry; 2],
    pub(super) access: [Pose; 2],
    /// `views[epoch - view_base][done]`, from the epoch of `start` on (the agent's search
    /// never looks earlier).
    pub(super) views: Vec<[View; 2]>,
    /// Per view, per pose index: whether the pose is legal there with the view's carry (0: not
    /// worked out yet, 1: legal, 2: not). The searches ask the same few poses again and again.
    /// Each table is made when its view is first used (most views of a long timeline never are).
    pub(super) legal_memo: Vec<[std::cell::OnceCell<Vec<std::cell::Cell<u8>>>; 2]>,
    pub(super) view_base: usize,
    /// Relaxed cost-to-go per pose index, before and after the action (`u32::MAX`: none).
    pub(super) h: [Rc<Vec<u32>>; 2],
    pub(super) h_depot: u32,
    pub(super) min_back: u32,
    /// Relaxed steps until the block action is done, per pose index, and from the depot.
    pub(super) to_action: Rc<Vec<u32>>,
    pub(super) to_action_depot: u32,
}

/// The task of one agent as the caller gives it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TaskSpec {
    pub(crate) action: BlockAction,
    pub(crate) start: Time,
    pub(crate) earliest: Time,
    pub(crate) trip_len: Time,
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
    pub(super) fn extend(&mut self, cells: impl IntoIterator<Item = Cell>) {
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
