//! The time-expanded A* that re-plans one trip against the rest of the plan, in named steps:
//! [`setting`] (the trip, the robot's free time, the objective to beat and the window of the
//! block action), [`worlds`] (the worlds of the trip's steps and the poses' legality in them),
//! [`bounds`] (the relaxed distance fields that bound the rest of a trip), [`reserved`] (the
//! cells the other robots sweep), and [`astar`] (the search itself and the new action list).

mod astar;
mod bounds;
mod node;
mod reserved;
mod setting;
mod worlds;

use node::{Node, QueueKey};

/// The search's map of nodes reached.
type NodeMap<V> = HashMap<Node, V, BuildHasherDefault<NodeHasher>>;

use super::*;
use bounds::Bounds;
use reserved::Reserved;
use setting::TripSetting;
use worlds::{LegalMemo, TripWorlds, WorldIds};

/// What re-planning one trip gave.
pub(super) enum Replanned {
    /// The robot's new action list.
    Better(Vec<Action>),
    /// No better trip exists with this [`Mode`] (nor with its block action at its step).
    NotBetter,
    /// [`ActionSteps::Movable`] does not apply; re-plan with the block action at its step.
    TryFixed,
}

/// Which other robots' swept cells a re-planned trip must keep off.
#[derive(Clone, Copy, Debug)]
pub(super) enum Reserve<'a> {
    /// Every other robot's, in a valid plan.
    Others,
    /// Every other robot's except those of these trips, in a valid plan.
    Except(&'a [TripSpan]),
    /// Every other robot's, in a plan that may be invalid (robots may share cells in a step).
    Exact,
    /// Nobody's (only the world's timeline counts).
    Nobody,
    /// Every other robot's except those of these trips, in a plan that may be invalid.
    ExactExcept(&'a [TripSpan]),
}

/// Which re-planned trips [`replan_trip`] returns.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Accept {
    /// Only a trip that improves the plan's objective.
    Better,
    /// Any trip within the robot's free time and the plan's makespan.
    AnyFit,
}

/// How to re-plan a trip.
#[derive(Clone, Copy, Debug)]
pub(super) struct Mode<'a> {
    /// Whether the block action may move within its window or stays at its step.
    pub(super) steps: ActionSteps,
    /// With [`Aim::EarlierActions`] the objective puts the block action's step right after the
    /// makespan.
    pub(super) aim: Aim,
    pub(super) reserve: Reserve<'a>,
    pub(super) accept: Accept,
}

impl Mode<'_> {
    /// Around every other robot, for a better trip.
    pub(super) fn plain(steps: ActionSteps, aim: Aim) -> Self {
        Mode {
            steps,
            aim,
            reserve: Reserve::Others,
            accept: Accept::Better,
        }
    }
}

/// Re-plans trip `k` of robot `r`; returns the robot's new action list if the plan's (makespan,
/// sum of costs) strictly improves (or, with [`Accept::AnyFit`], any trip that fits).
pub(super) fn replan_trip(
    start: &World,
    robots: &[Vec<Action>],
    rp: &Replay,
    trip: TripRef,
    mode: Mode<'_>,
    stats: &mut ReplanStats,
) -> Replanned {
    let dims = start.dims();
    let setting = match TripSetting::new(dims, robots, rp, trip, mode) {
        Ok(setting) => setting,
        Err(outcome) => return outcome,
    };
    let worlds = TripWorlds::new(rp, &setting);
    let ids = WorldIds::new(&worlds, &setting);
    let boundary = boundary_poses(dims);
    let Some(bounds) = Bounds::new(dims, &worlds, &setting, &boundary) else {
        return Replanned::NotBetter;
    };
    let search = astar::TripSearch {
        dims,
        setting: &setting,
        worlds: &worlds,
        ids: &ids,
        bounds: &bounds,
        reserved: Reserved::new(rp, &setting, mode.reserve),
        boundary: &boundary,
    };
    let mut memo = LegalMemo::new(dims, &setting, ids.len());
    match search.run(&mut memo, stats) {
        astar::Searched::Found(path) => {
            Replanned::Better(astar::spliced(&robots[setting.robot], &setting, path))
        }
        astar::Searched::GaveUp if setting.flexible => Replanned::TryFixed,
        astar::Searched::GaveUp | astar::Searched::NotBetter => Replanned::NotBetter,
    }
}
