//! Single-robot motion in a fixed world: the motion graph, distances from the depot, and the
//! shortest trip that does one block action (depot → action → depot).
//!
//! Motions are undirected: if a move, turn or enter/exit leads from one legal state to another,
//! its reverse leads back. Distances from the depot are therefore also distances to it.

use crate::geometry::Cell;
use crate::geometry::{Carry, Dims, Pose};
use crate::occupancy::Occupancy;
use crate::profile::Profile;
use crate::rules::{
    Action, BlockAction, is_legal, placeability, robot_cells, turn_is_clear, turn_square,
};
use std::collections::VecDeque;

mod table;
pub use table::{OUTSIDE, PoseTable, move_targets};

/// The in-world motions (moves and the turn) from a legal state, in a fixed order, as
/// `(action, end pose)`. Enter and exit are handled by the callers, at boundary cells.
pub fn motions(
    occ: &Occupancy,
    pose: Pose,
    carry: Carry,
) -> impl Iterator<Item = (Action, Pose)> + '_ {
    let moves = pose.drive_neighbours().into_iter().flat_map(move |flat| {
        [0, 1, -1].into_iter().filter_map(move |dz| {
            let to = flat.offset(0, 0, dz);
            let end = Pose::new(to, pose.rotation);
            is_legal(occ, end, carry).then_some((Action::Move { to }, end))
        })
    });
    let turned = Pose::new(pose.cell, pose.rotation.flipped());
    let turn = (turn_is_clear(occ, pose, carry) && is_legal(occ, turned, carry))
        .then_some((Action::Turn, turned));
    moves.chain(turn)
}

/// The legal poses at boundary cells where a robot carrying `carry` may enter, in index order.
pub fn entry_poses(occ: &Occupancy, carry: Carry) -> impl Iterator<Item = Pose> + '_ {
    let dims = occ.dims();
    dims.boundary_cells()
        .flat_map(|c| crate::geometry::Rotation::BOTH.map(|r| Pose::new(c, r)))
        .filter(move |&p| is_legal(occ, p, carry))
}

const UNREACHED: u32 = u32::MAX;

/// One step of the breadth-first search, as [`DistanceField::search`] filters it.
#[derive(Clone, Copy)]
enum Step {
    /// Entering at this pose.
    Enter(Pose),
    /// From a pose, by a motion, to a pose.
    Motion(Pose, Action, Pose),
}

/// Breadth-first distances from the depot to every pose, for one carried length in one world.
///
/// `distance(p)` counts primitive actions: entering costs 1, so a boundary pose is at distance 1.
/// The same number is the cost of going from `p` back to the depot (motions are reversible).
#[derive(Clone, Debug)]
pub struct DistanceField {
    dims: Dims,
    carry: Carry,
    dist: Vec<u32>,
    /// The pose index each pose was first reached from, or `UNREACHED` for entry poses.
    parent: Vec<u32>,
}

impl DistanceField {
    /// The distances of every pose from the depot in the world `occ`, for a robot carrying
    /// `carry`, under RULES.md's motions.
    pub fn from_depot(occ: &Occupancy, carry: Carry) -> Self {
        Self::from_depot_in(Profile::Cuboid, occ, carry)
    }

    /// [`DistanceField::from_depot`] under a rules profile's motions. Distances still count
    /// every action (entering included), whatever the profile's cost convention.
    pub fn from_depot_in(profile: Profile, occ: &Occupancy, carry: Carry) -> Self {
        Self::search(profile, occ, carry, |_| true)
    }

    /// [`DistanceField::from_depot_in`] restricted to the states and turns that read no cell
    /// for which `avoid` holds: a state reads its robot cells (the robot's cell and the
    /// carried block's), and the cell below a raised robot; a turn reads its turning square.
    /// Used to find trips that do not depend on particular cells (the interface stage prefers
    /// trips that do not wait for late actions).
    pub fn from_depot_avoiding(
        profile: Profile,
        occ: &Occupancy,
        carry: Carry,
        avoid: &dyn Fn(Cell) -> bool,
    ) -> Self {
        let state_ok = |p: Pose| {
            !robot_cells(p, carry).any(avoid) && (p.cell.z == 0 || !avoid(p.cell.below()))
        };
        Self::search(profile, occ, carry, |step: Step| match step {
            Step::Enter(q) => state_ok(q),
            Step::Motion(p, Action::Turn, q) => !turn_square(p, carry).any(avoid) && state_ok(q),
            Step::Motion(_, _, q) => state_ok(q),
        })
    }

    /// Breadth-first search from the depot over the legal states `allowed` admits.
    fn search(
        profile: Profile,
        occ: &Occupancy,
        carry: Carry,
        allowed: impl Fn(Step) -> bool,
    ) -> Self {
        let dims = occ.dims();
        let n = 2 * dims.cell_count();
        let mut dist = vec![UNREACHED; n];
        let mut parent = vec![UNREACHED; n];
        let mut queue = VecDeque::new();
        for p in profile.entry_poses(occ, carry) {
            if !allowed(Step::Enter(p)) {
                continue;
            }
            let i = p.index(dims).expect("entry poses are in the world");
            dist[i] = 1;
            queue.push_back(p);
        }
        let mut visit =
            |p: Pose, a: Action, q: Pose, dist: &mut Vec<u32>, queue: &mut VecDeque<Pose>| {
                let pi = p.index(dims).expect("queued poses are in the world");
                let qi = q.index(dims).expect("legal poses are in the world");
                if dist[qi] == UNREACHED && allowed(Step::Motion(p, a, q)) {
                    dist[qi] = dist[pi] + 1;
                    parent[qi] = pi as u32;
                    queue.push_back(q);
                }
            };
        while let Some(p) = queue.pop_front() {
            match profile {
                // The hot path of RULES.md's planners: no intermediate vector.
                Profile::Cuboid => {
                    for (a, q) in motions(occ, p, carry) {
                        visit(p, a, q, &mut dist, &mut queue);
                    }
                }
                Profile::Macc2020 => {
                    for (a, q) in profile.motions(occ, p, carry) {
                        visit(p, a, q, &mut dist, &mut queue);
                    }
                }
            }
        }
        Self {
            dims,
            carry,
            dist,
            parent,
        }
    }

    /// What the robot carries in every pose of this field.
    pub fn carry(&self) -> Carry {
        self.carry
    }

    /// Actions from the depot to standing at `pose`, or `None` when unreachable.
    pub fn distance(&self, pose: Pose) -> Option<u32> {
        let d = self.dist[pose.index(self.dims)?];
        (d != UNREACHED).then_some(d)
    }

    /// Whether a robot can stand at `pose` after some actions from the depot.
    pub fn is_reachable(&self, pose: Pose) -> bool {
        self.distance(pose).is_some()
    }

    /// The poses from an entry pose to `pose`, inclusive.
    fn chain(&self, pose: Pose) -> Option<Vec<Pose>> {
        self.distance(pose)?;
        let mut chain = vec![pose];
        let mut i = pose.index(self.dims)?;
        while self.parent[i] != UNREACHED {
            i = self.parent[i] as usize;
            chain.push(Pose::from_index(self.dims, i));
        }
        chain.reverse();
        Some(chain)
    }

    /// A shortest action list from the depot to `pose` (starting with `enter`).
    pub fn path_from_depot(&self, pose: Pose) -> Option<Vec<Action>> {
        let chain = self.chain(pose)?;
        let first = chain[0];
        let mut actions = vec![Action::Enter {
            at: first.cell,
            rotation: first.rotation,
            carry: self.carry,
        }];
        actions.extend(chain.windows(2).map(|w| step_between(w[0], w[1])));
        Some(actions)
    }

    /// A shortest action list from `pose` back to the depot (ending with `exit`).
    pub fn path_to_depot(&self, pose: Pose) -> Option<Vec<Action>> {
        let chain = self.chain(pose)?;
        let mut actions: Vec<Action> = chain
            .windows(2)
            .rev()
            .map(|w| step_between(w[1], w[0]))
            .collect();
        actions.push(Action::Exit);
        Some(actions)
    }
}

/// The primitive that takes a robot from one pose to an adjacent one (a move or a turn).
fn step_between(from: Pose, to: Pose) -> Action {
    if from.cell == to.cell {
        Action::Turn
    } else {
        Action::Move { to: to.cell }
    }
}

/// A single-robot round trip: enter, go to an access location, do the block action, go back.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Trip {
    /// The action done.
    pub action: BlockAction,
    /// Where the robot stands when it does it.
    pub access: Pose,
    /// All primitive actions, from the `enter` to the `exit`.
    pub actions: Vec<Action>,
}

impl Trip {
    /// Number of primitive actions (every one costs 1).
    pub fn cost(&self) -> u64 {
        self.actions.len() as u64
    }

    /// Index in [`Trip::actions`] of the block action itself.
    pub fn action_step(&self) -> usize {
        self.actions
            .iter()
            .position(|a| matches!(a, Action::Place(_) | Action::Pickup(_)))
            .expect("a trip contains its block action")
    }
}

/// Why a block action cannot be done by one robot in a given world.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum TripError {
    /// The block action itself breaks a rule in this world.
    #[error("{action}: {rule}")]
    Rule {
        /// The block action.
        action: BlockAction,
        /// The rule it breaks.
        rule: crate::rules::Rule,
    },
    /// No access location of the block is reachable from the depot with a way back.
    #[error("{action}: no access location is reachable from the depot and back")]
    Unreachable {
        /// The block action.
        action: BlockAction,
    },
}

/// The world a trip sees: its occupancy, and whether exactly a given block is present.
pub trait BlockSet {
    /// The filled cells of the world.
    fn occupancy(&self) -> &Occupancy;
    /// Whether exactly `block` (length, rotation and centre) is in the world.
    fn contains_block(&self, block: &crate::geometry::Block) -> bool;
}

impl BlockSet for crate::world::World {
    fn occupancy(&self) -> &Occupancy {
        crate::world::World::occupancy(self)
    }
    fn contains_block(&self, block: &crate::geometry::Block) -> bool {
        self.contains(block)
    }
}

/// Checks that `action` is executable in `world` by one robot (paper Def. 14 under RULES.md):
/// the block may be placed (empty in-world cells, support, nothing above) or is present with
/// nothing above, and some access location is reachable from the depot before the action,
/// carrying the right thing, and leads back to the depot after it.
///
/// Returns the shortest such trip; ties go to the first access location.
pub fn shortest_trip(world: &impl BlockSet, action: BlockAction) -> Result<Trip, TripError> {
    shortest_trip_in(Profile::Cuboid, world, action)
}

/// [`shortest_trip`] under a rules profile: its motions, its access locations, and under
/// `macc2020` its ban on blocks in the outer ring.
pub fn shortest_trip_in(
    profile: Profile,
    world: &impl BlockSet,
    action: BlockAction,
) -> Result<Trip, TripError> {
    trip_search(profile, world, action, None)
}

/// [`shortest_trip_in`] among the trips whose states and turns read no cell for which `avoid`
/// holds (see [`DistanceField::from_depot_avoiding`]); the block action's own cells, support
/// and the cells above it are not filtered. [`TripError::Unreachable`] when no such trip exists.
pub fn shortest_trip_avoiding(
    profile: Profile,
    world: &impl BlockSet,
    action: BlockAction,
    avoid: &dyn Fn(Cell) -> bool,
) -> Result<Trip, TripError> {
    trip_search(profile, world, action, Some(avoid))
}

/// The checks a trip search makes before it searches: the block is allowed under `profile`, and
/// an add is placeable in `world`, a removed block is there with nothing on top of it. A trip
/// search gives these errors first (then [`TripError::Unreachable`] if no trip exists).
pub fn action_is_possible(
    profile: Profile,
    world: &impl BlockSet,
    action: BlockAction,
) -> Result<(), TripError> {
    let occ = world.occupancy();
    if let Err((_, rule)) = profile.check_structure(occ.dims(), &[action.block()]) {
        return Err(TripError::Rule { action, rule });
    }
    match action {
        BlockAction::Add(b) => {
            placeability(occ, &b).map_err(|rule| TripError::Rule { action, rule })?
        }
        BlockAction::Remove(b) => {
            if !world.contains_block(&b) {
                return Err(TripError::Rule {
                    action,
                    rule: crate::rules::Rule::NoSuchBlock,
                });
            }
            if !crate::rules::is_clear_above(occ, &b) {
                return Err(TripError::Rule {
                    action,
                    rule: crate::rules::Rule::BlockedAbove,
                });
            }
        }
    }
    Ok(())
}

/// The access location of `block` with the shortest trip through it: the way there (`to`,
/// from the depot, carrying what the action needs) plus the way back (`back`, to the depot, in
/// the world after the action); ties go to the first in the profile's order. `None` if no
/// access location is reachable both ways.
pub fn best_access(
    profile: Profile,
    block: &crate::geometry::Block,
    to: impl Fn(Pose) -> Option<u32>,
    back: impl Fn(Pose) -> Option<u32>,
) -> Option<Pose> {
    profile
        .access_locations(block)
        .into_iter()
        .filter_map(|a| Some((to(a)? + back(a)?, a)))
        .min_by_key(|&(d, _)| d)
        .map(|(_, a)| a)
}

fn trip_search(
    profile: Profile,
    world: &impl BlockSet,
    action: BlockAction,
    avoid: Option<&dyn Fn(Cell) -> bool>,
) -> Result<Trip, TripError> {
    action_is_possible(profile, world, action)?;
    let occ = world.occupancy();
    let block = action.block();
    let mut after = occ.clone();
    action.apply_to(&mut after);
    let field = |occ: &Occupancy, carry: Carry| match avoid {
        None => DistanceField::from_depot_in(profile, occ, carry),
        Some(avoid) => DistanceField::from_depot_avoiding(profile, occ, carry, avoid),
    };
    let to = field(occ, action.carry_before());
    let back = field(&after, action.carry_after());
    let Some(access) = best_access(profile, &block, |a| to.distance(a), |a| back.distance(a))
    else {
        return Err(TripError::Unreachable { action });
    };
    let mut actions = to.path_from_depot(access).expect("reachable");
    actions.push(action.primitive());
    actions.extend(back.path_to_depot(access).expect("reachable"));
    Ok(Trip {
        action,
        access,
        actions,
    })
}
