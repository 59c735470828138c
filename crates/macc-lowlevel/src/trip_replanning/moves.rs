//! What the trip searches share: the candidate actions of a state, whether a step fits the
//! fixed rest of the plan, the relaxed view of a stretch of worlds, and the boundary poses.

use super::*;

/// The depot's candidates: wait, or enter at a boundary pose carrying `carry`.
pub(super) fn push_depot_moves(
    boundary: &[Pose],
    carry: macc_world::Carry,
    cand: &mut Vec<Action>,
) {
    cand.push(Action::Wait);
    for q in boundary {
        cand.push(Action::Enter {
            at: q.cell,
            rotation: q.rotation,
            carry,
        });
    }
}

/// The in-world motion candidates from `pose` (moves along the driving axis, one level up, level
/// or down, inside the world, then the turn); the searches check them against the worlds.
pub(super) fn push_motions(dims: macc_world::Dims, pose: Pose, cand: &mut Vec<Action>) {
    for flat in pose.drive_neighbours() {
        for dz in [0, 1, -1] {
            let to = flat.offset(0, 0, dz);
            if dims.contains(to) {
                cand.push(Action::Move { to });
            }
        }
    }
    cand.push(Action::Turn);
}

/// The worlds of one step: before it, after it, and whether they have the same cells.
#[derive(Clone, Copy, Debug)]
pub(super) struct StepWorlds<'w> {
    pub(super) before: &'w Occupancy,
    pub(super) after: &'w Occupancy,
    pub(super) same: bool,
}

/// One step of a robot: the state it starts in, its action, the state it ends in.
#[derive(Clone, Copy, Debug)]
pub(super) struct Step<'s> {
    pub(super) state: &'s RobotState,
    pub(super) action: &'s Action,
    pub(super) end: &'s RobotState,
}

/// Whether one step that [`apply_action`] allowed in the world before it fits the fixed rest
/// of the plan: the end state legal in the worlds before and after the step, a turn's square
/// clear after it, and none of its swept cells reserved by another robot (`reserved` takes a
/// cell index).
pub(super) fn step_fits(
    dims: macc_world::Dims,
    worlds: StepWorlds,
    step: Step,
    reserved: impl Fn(usize) -> bool,
) -> bool {
    let StepWorlds {
        before: w0,
        after: w1,
        same,
    } = worlds;
    let Step { state, action, end } = step;
    // `apply_action` has checked a motion's end state (and a turn's square) in `w0` already; a
    // block action's end state has another carry.
    let block_action = matches!(action, Action::Place(_) | Action::Pickup(_));
    if let RobotState::InWorld { pose, carry } = *end
        && ((block_action && legality(w0, pose, carry).is_err())
            || (!same && legality(w1, pose, carry).is_err()))
    {
        return false;
    }
    if let (Action::Turn, RobotState::InWorld { pose, carry }) = (action, *state)
        && !same
        && !turn_is_clear(w1, pose, carry)
    {
        return false;
    }
    !swept_cell_iter(state, action, end).any(|c| dims.index(c).is_some_and(&reserved))
}

/// The relaxed view of a stretch of worlds (the first one included): the cells filled in every
/// one of them (`sure`) and in any (`poss`).
pub(super) fn relaxed_view<'a>(
    dims: macc_world::Dims,
    worlds: impl Iterator<Item = &'a Occupancy>,
) -> View {
    let cells = dims.cell_count();
    let mut and: Option<Vec<u64>> = None;
    let mut or: Vec<u64> = Vec::new();
    for w in worlds {
        match &mut and {
            None => {
                and = Some(w.words().to_vec());
                or = w.words().to_vec();
            }
            Some(and) => {
                for (i, &x) in w.words().iter().enumerate().take(and.len()) {
                    and[i] &= x;
                    or[i] |= x;
                }
            }
        }
    }
    let and = and.unwrap_or_default();
    let mut sure = Occupancy::empty(dims);
    let mut poss = Occupancy::empty(dims);
    let bit = |v: &[u64], i: usize| v.get(i >> 6).is_some_and(|w| w >> (i & 63) & 1 == 1);
    for i in 0..cells {
        if bit(&and, i) {
            sure.set(dims.cell(i), true);
        }
        if bit(&or, i) {
            poss.set(dims.cell(i), true);
        }
    }
    View { sure, poss }
}

/// Every boundary pose (both rotations), where trips enter and leave.
pub(super) fn boundary_poses(dims: macc_world::Dims) -> Vec<Pose> {
    dims.boundary_cells()
        .flat_map(|c| Rotation::BOTH.map(|r| Pose::new(c, r)))
        .collect()
}
