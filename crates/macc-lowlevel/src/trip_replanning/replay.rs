//! A plan replayed: its world timeline, every robot's swept cells per step, its block actions,
//! and the windows in which a block action may move.

use super::*;

/// The world and robots of a plan replayed: `worlds[t]` = `W_t` (occupancy) for `t` up to the
/// makespan, and the in-world swept cells of each robot in each step.
pub(super) struct Replay {
    /// Shared by the replays of plans with the same world timeline ([`Replay::with_robot`]).
    pub(super) worlds: Arc<Vec<Occupancy>>,
    /// `swept[r][t]`: robot `r`'s in-world swept cells in step `t`.
    pub(super) swept: Vec<Vec<Vec<usize>>>,
    /// Every block action `(step, robot, action)`.
    pub(super) changes: Vec<(usize, usize, BlockAction)>,
    /// Bit `c` of word `t * words + c / 64`: some robot sweeps cell `c` in step `t` (in a
    /// valid plan at most one does, RULES.md §4 rule 2).
    pub(super) any: Vec<u64>,
    pub(super) words: usize,
}

/// `None` if `deadline` passes first (checked per robot).
pub(super) fn replay(start: &World, robots: &[Vec<Action>], deadline: Instant) -> Option<Replay> {
    let dims = start.dims();
    let horizon = robots.iter().map(Vec::len).max().unwrap_or(0);
    let mut changes = Vec::new();
    let mut swept = Vec::with_capacity(robots.len());
    for (r, acts) in robots.iter().enumerate() {
        if Instant::now() >= deadline {
            return None;
        }
        let mut state = RobotState::Depot;
        let mut sw = Vec::with_capacity(acts.len());
        for (t, a) in acts.iter().enumerate() {
            let next = next_state(state, a);
            let cells: Vec<usize> = swept_cell_iter(&state, a, &next)
                .filter_map(|c| dims.index(c))
                .collect();
            sw.push(cells);
            if let Some(b) = block_change(a) {
                changes.push((t, r, b));
            }
            state = next;
        }
        swept.push(sw);
    }
    changes.sort_by_key(|&(t, r, _)| (t, r));
    let mut worlds = Vec::with_capacity(horizon + 1);
    let mut occ = start.occupancy().clone();
    let mut i = 0;
    for t in 0..=horizon {
        worlds.push(occ.clone());
        while i < changes.len() && changes[i].0 == t {
            changes[i].2.apply_to(&mut occ);
            i += 1;
        }
    }
    let words = dims.cell_count().div_ceil(64);
    let any = any_swept(&swept, horizon, words);
    Some(Replay {
        worlds: Arc::new(worlds),
        swept,
        changes,
        any,
        words,
    })
}

/// The bits of [`Replay::any`] for these swept cells.
pub(super) fn any_swept(swept: &[Vec<Vec<usize>>], horizon: usize, words: usize) -> Vec<u64> {
    let mut any = vec![0u64; (horizon + 1) * words];
    for sw in swept {
        for (t, cs) in sw.iter().enumerate() {
            for &c in cs {
                any[t * words + c / 64] |= 1 << (c % 64);
            }
        }
    }
    any
}

/// In-world swept cells of each step of an action list.
pub(super) fn swept_of(dims: macc_world::Dims, actions: &[Action]) -> Vec<Vec<usize>> {
    let mut state = RobotState::Depot;
    actions
        .iter()
        .map(|a| {
            let next = next_state(state, a);
            let cells = swept_cell_iter(&state, a, &next)
                .filter_map(|c| dims.index(c))
                .collect();
            state = next;
            cells
        })
        .collect()
}

impl Replay {
    /// The replay of the plan with robot `r`'s actions replaced by `actions`, whose block
    /// actions are those of the old list at the same steps (so the world timeline, shared,
    /// and the list of changes stay as they are).
    pub(super) fn with_robot(
        &self,
        dims: macc_world::Dims,
        r: usize,
        actions: &[Action],
    ) -> Replay {
        let mut swept = self.swept.clone();
        swept[r] = swept_of(dims, actions);
        let horizon = swept.iter().map(Vec::len).max().unwrap_or(0);
        let any = any_swept(&swept, horizon, self.words);
        Replay {
            worlds: Arc::clone(&self.worlds),
            swept,
            changes: self.changes.clone(),
            any,
            words: self.words,
        }
    }

    /// Whether some robot sweeps cell `c` in step `t`.
    pub(super) fn swept_by_any(&self, t: usize, c: usize) -> bool {
        self.any
            .get(t * self.words + c / 64)
            .is_some_and(|w| w >> (c % 64) & 1 == 1)
    }
}

/// The steps `lo..=hi` to which a block action on `block` at `step` may move (within `bounds`,
/// always including `step`): no other block action on the block's cells or the cells above or
/// below lies between (`own(step, robot)` names the changes that move with it, not counted). So
/// the rest of the world's timeline stays consistent; whether the other robots' paths still
/// hold is for the validator. `(step, step)` when another such action is at `step` itself.
pub(super) fn action_window(
    dims: macc_world::Dims,
    rp: &Replay,
    block: &Block,
    step: Time,
    (mut lo, mut hi): (Time, Time),
    own: impl Fn(usize, usize) -> bool,
) -> (Time, Time) {
    let mut near = Occupancy::empty(dims);
    for c in block.cells() {
        for x in [c, c.above(), c.below()] {
            if dims.contains(x) {
                near.set(x, true);
            }
        }
    }
    for &(s, rr, b) in &rp.changes {
        if own(s, rr) || !b.block().cells().any(|c| near.is_filled(c)) {
            continue;
        }
        let s = s as Time;
        if s < step {
            lo = lo.max(s + 1);
        } else if s > step {
            hi = hi.min(s - 1);
        } else {
            return (step, step);
        }
    }
    (lo.min(step), hi.max(step))
}
