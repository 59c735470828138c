//! Rules profiles: RULES.md's rules (the default) and the cube-only profile of the earlier MACC
//! work (`--rules macc2020`, RULES.md §7; seeds `hierarchical-macc-2023.txt` and the exact 2020
//! model it compares with).
//!
//! Under [`Profile::Macc2020`]:
//! - every block is a cube (length 1) and the outer ring of columns (`x ∈ {0, X−1}` or
//!   `y ∈ {0, Y−1}`) never holds a block, so robots can always enter and leave there;
//! - a robot moves to any of its four neighbours (`z` changing by at most 1) without turning,
//!   and there is no `turn`; it handles a cube from any of the cube's four sides, standing at the
//!   cube's level; it may `wait` inside the world;
//! - the sum of costs counts every step a robot spends on the grid (moves, waits, pick-ups,
//!   deliveries and the `exit`), while `enter` and waits at the depot are free.
//!
//! Everything else (legality, support, nothing above a handled block, robot-robot collisions by
//! occupied and swept cells) is RULES.md's. Rotations of cubes mean nothing in this profile:
//! the profile's functions ignore them.

use crate::geometry::{Block, BlockLength, Carry, Cell, Dims, Pose, Rotation};
use crate::occupancy::Occupancy;
use crate::plan::Plan;
use crate::rules::{self, Action, RobotState, Rule, is_clear_above, legality, placeability};
use std::fmt;
use std::str::FromStr;

/// Which rules a world follows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Profile {
    /// RULES.md: cuboid blocks, robots drive along one axis and turn, no waiting in the world.
    #[default]
    Cuboid,
    /// The cube-only rules of the 2020/2023 MACC work (module docs).
    Macc2020,
}

impl Profile {
    /// The name used on the command line (`--rules`).
    pub const fn name(self) -> &'static str {
        match self {
            Profile::Cuboid => "cuboid",
            Profile::Macc2020 => "macc2020",
        }
    }

    /// Checks that a goal (or start) structure is allowed under the profile: under `macc2020`
    /// every block is a cube and none lies in the outer ring. Returns the first offending
    /// block's index and the rule.
    pub fn check_structure(self, dims: Dims, blocks: &[Block]) -> Result<(), (usize, Rule)> {
        match self {
            Profile::Cuboid => return Ok(()),
            Profile::Macc2020 => {}
        }
        for (i, b) in blocks.iter().enumerate() {
            if b.length != BlockLength::ONE {
                return Err((i, Rule::NotACube));
            }
            if is_outer_ring(dims, b.centre) {
                return Err((i, Rule::OuterRingBlock));
            }
        }
        Ok(())
    }

    /// The in-world motions from a legal state, in a fixed order, as `(action, end pose)`
    /// (enter and exit excluded; the in-world wait excluded too).
    pub fn motions(self, occ: &Occupancy, pose: Pose, carry: Carry) -> Vec<(Action, Pose)> {
        match self {
            Profile::Cuboid => rules_motions(occ, pose, carry),
            Profile::Macc2020 => NEIGHBOURS
                .iter()
                .flat_map(|&(dx, dy)| {
                    [0, 1, -1]
                        .map(|dz| pose.cell.offset(dx, dy, dz))
                        .into_iter()
                })
                .map(|to| (Action::Move { to }, Pose::new(to, pose.rotation)))
                .filter(|(_, end)| rules::is_legal(occ, *end, carry))
                .collect(),
        }
    }

    /// The poses a robot may enter at, in index order. Under `macc2020` robots never turn, so
    /// only rotation 0 is offered: the rotation has no effect there.
    pub fn entry_poses(self, occ: &Occupancy, carry: Carry) -> Vec<Pose> {
        let rotations: &[Rotation] = match self {
            Profile::Cuboid => &Rotation::BOTH,
            Profile::Macc2020 => &[Rotation::AlongX],
        };
        occ.dims()
            .boundary_cells()
            .flat_map(|c| rotations.iter().map(move |&r| Pose::new(c, r)))
            .filter(|&p| rules::is_legal(occ, p, carry))
            .collect()
    }

    /// Where a robot may stand to handle `block`: RULES.md's two access locations, or under
    /// `macc2020` the four neighbours at the block's level (with rotation 0, see
    /// [`Profile::entry_poses`]).
    pub fn access_locations(self, block: &Block) -> Vec<Pose> {
        match self {
            Profile::Cuboid => block.access_locations().to_vec(),
            Profile::Macc2020 => NEIGHBOURS
                .iter()
                .map(|&(dx, dy)| Pose::new(block.centre.offset(dx, dy, 0), Rotation::AlongX))
                .collect(),
        }
    }

    /// Applies one action of one robot to its state, checking the rules that concern the world
    /// before the step, like [`rules::apply_action`] does for RULES.md.
    pub fn apply_action(
        self,
        occ: &Occupancy,
        has_block: impl Fn(&Block) -> bool,
        state: RobotState,
        action: &Action,
    ) -> Result<RobotState, Rule> {
        match self {
            Profile::Cuboid => return rules::apply_action(occ, has_block, state, action),
            Profile::Macc2020 => {}
        }
        let dims = occ.dims();
        match (state, *action) {
            (RobotState::InWorld { .. }, Action::Wait) => Ok(state),
            (RobotState::Depot, Action::Enter { carry, .. }) if !is_cube_carry(carry) => {
                Err(Rule::NotACube)
            }
            (RobotState::InWorld { pose, carry }, Action::Move { to }) => {
                let (mx, my, mz) = (to.x - pose.cell.x, to.y - pose.cell.y, to.z - pose.cell.z);
                if mx.abs() + my.abs() != 1 || mz.abs() > 1 {
                    return Err(Rule::MoveNotToNeighbour);
                }
                let end = Pose::new(to, pose.rotation);
                legality(occ, end, carry)?;
                Ok(RobotState::at(end, carry))
            }
            (RobotState::InWorld { .. }, Action::Turn) => Err(Rule::TurnNotInProfile),
            (RobotState::InWorld { pose, carry }, Action::Place(block)) => {
                if block.length != BlockLength::ONE {
                    return Err(Rule::NotACube);
                }
                if carry != Some(BlockLength::ONE) {
                    return Err(Rule::PlaceWrongCarry);
                }
                if !is_cube_access(pose.cell, block.centre) {
                    return Err(Rule::NotAtAccessLocation);
                }
                if is_outer_ring(dims, block.centre) {
                    return Err(Rule::OuterRingBlock);
                }
                placeability(occ, &block)?;
                Ok(RobotState::at(pose, None))
            }
            (RobotState::InWorld { pose, carry }, Action::Pickup(block)) => {
                if block.length != BlockLength::ONE {
                    return Err(Rule::NotACube);
                }
                if carry.is_some() {
                    return Err(Rule::PickupNotEmptyHanded);
                }
                if !is_cube_access(pose.cell, block.centre) {
                    return Err(Rule::NotAtAccessLocation);
                }
                if !has_block(&block) {
                    return Err(Rule::NoSuchBlock);
                }
                if !is_clear_above(occ, &block) {
                    return Err(Rule::BlockedAbove);
                }
                Ok(RobotState::at(pose, Some(BlockLength::ONE)))
            }
            // Wait at the depot, enter, exit and acting from the depot follow RULES.md.
            _ => rules::apply_action(occ, has_block, state, action),
        }
    }

    /// The cost of `action` done from `state` in the profile's convention: RULES.md counts every
    /// action but `wait`; `macc2020` counts every step on the grid (a wait inside the world
    /// too) and not `enter`.
    pub fn action_cost(self, state: &RobotState, action: &Action) -> u64 {
        match (self, state, action) {
            (Profile::Cuboid, _, a) => a.cost(),
            (Profile::Macc2020, _, Action::Enter { .. }) => 0,
            (Profile::Macc2020, RobotState::Depot, Action::Wait) => 0,
            (Profile::Macc2020, _, _) => 1,
        }
    }

    /// The plan's sum of costs in the profile's convention (see [`Profile::action_cost`]). The
    /// robots' states are followed by kind only (depot or world), so the plan need not be valid.
    pub fn sum_of_costs(self, plan: &Plan) -> u64 {
        match self {
            Profile::Cuboid => plan.sum_of_costs(),
            Profile::Macc2020 => plan
                .robots
                .iter()
                .map(|r| {
                    let mut in_world = false;
                    let mut cost = 0;
                    for a in &r.actions {
                        match a {
                            Action::Enter { .. } => in_world = true,
                            Action::Exit => {
                                in_world = false;
                                cost += 1;
                            }
                            Action::Wait if !in_world => {}
                            _ => cost += 1,
                        }
                    }
                    cost
                })
                .sum(),
        }
    }

    /// The same block as the profile sees it: cubes lose their rotation under `macc2020`.
    pub fn canonical(self, block: Block) -> Block {
        match self {
            Profile::Macc2020 if block.length == BlockLength::ONE => {
                Block::new(block.length, Rotation::AlongX, block.centre)
            }
            _ => block,
        }
    }
}

impl fmt::Display for Profile {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// An unknown profile name.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown rules profile `{0}` (expected `cuboid` or `macc2020`)")]
pub struct UnknownProfile(pub String);

impl FromStr for Profile {
    type Err = UnknownProfile;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim() {
            "cuboid" | "default" => Ok(Profile::Cuboid),
            "macc2020" => Ok(Profile::Macc2020),
            other => Err(UnknownProfile(other.to_string())),
        }
    }
}

/// The four horizontal neighbour offsets, in a fixed order.
pub const NEIGHBOURS: [(i32, i32); 4] = [(1, 0), (-1, 0), (0, 1), (0, -1)];

/// The column of `c` is in the outer ring of the world.
pub fn is_outer_ring(dims: Dims, c: Cell) -> bool {
    c.x == 0 || c.y == 0 || c.x == dims.x() - 1 || c.y == dims.y() - 1
}

fn is_cube_carry(carry: Carry) -> bool {
    matches!(carry, None | Some(BlockLength::ONE))
}

/// A robot at `robot` handles a cube at `cube` from one of its four sides, at its level.
fn is_cube_access(robot: Cell, cube: Cell) -> bool {
    robot.z == cube.z && (robot.x - cube.x).abs() + (robot.y - cube.y).abs() == 1
}

fn rules_motions(occ: &Occupancy, pose: Pose, carry: Carry) -> Vec<(Action, Pose)> {
    crate::motion::motions(occ, pose, carry).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube(x: i32, y: i32, z: i32) -> Block {
        Block::new(BlockLength::ONE, Rotation::AlongX, Cell::new(x, y, z))
    }

    fn dims() -> Dims {
        Dims::new(6, 6, 3).unwrap()
    }

    #[test]
    fn structures_must_be_cubes_off_the_ring() {
        let p = Profile::Macc2020;
        assert_eq!(p.check_structure(dims(), &[cube(2, 2, 0)]), Ok(()));
        assert_eq!(
            p.check_structure(dims(), &[cube(2, 2, 0), cube(0, 3, 0)]),
            Err((1, Rule::OuterRingBlock))
        );
        let long = Block::new(BlockLength::THREE, Rotation::AlongX, Cell::new(2, 2, 0));
        assert_eq!(p.check_structure(dims(), &[long]), Err((0, Rule::NotACube)));
        assert_eq!(Profile::Cuboid.check_structure(dims(), &[long]), Ok(()));
    }

    #[test]
    fn moves_go_to_any_neighbour_and_turns_are_refused() {
        let occ = Occupancy::empty(dims());
        let p = Profile::Macc2020;
        let at = RobotState::at(Pose::new(Cell::new(2, 2, 0), Rotation::AlongX), None);
        for to in [Cell::new(3, 2, 0), Cell::new(2, 3, 0), Cell::new(1, 2, 0)] {
            assert!(
                p.apply_action(&occ, |_| false, at, &Action::Move { to })
                    .is_ok()
            );
        }
        assert_eq!(
            p.apply_action(
                &occ,
                |_| false,
                at,
                &Action::Move {
                    to: Cell::new(3, 3, 0)
                }
            ),
            Err(Rule::MoveNotToNeighbour)
        );
        assert_eq!(
            p.apply_action(&occ, |_| false, at, &Action::Turn),
            Err(Rule::TurnNotInProfile)
        );
        assert_eq!(p.apply_action(&occ, |_| false, at, &Action::Wait), Ok(at));
        // RULES.md's rules refuse the sideways move and the in-world wait.
        assert!(
            Profile::Cuboid
                .apply_action(
                    &occ,
                    |_| false,
                    at,
                    &Action::Move {
                        to: Cell::new(3, 2, 0)
                    }
                )
                .is_err()
        );
    }

    #[test]
    fn cubes_are_handled_from_any_side_but_not_on_the_ring() {
        let occ = Occupancy::empty(dims());
        let p = Profile::Macc2020;
        let carrying = |x, y| {
            RobotState::at(
                Pose::new(Cell::new(x, y, 0), Rotation::AlongY),
                Some(BlockLength::ONE),
            )
        };
        for (x, y) in [(1, 2), (3, 2), (2, 1), (2, 3)] {
            assert!(
                p.apply_action(
                    &occ,
                    |_| false,
                    carrying(x, y),
                    &Action::Place(cube(2, 2, 0))
                )
                .is_ok()
            );
        }
        assert_eq!(
            p.apply_action(
                &occ,
                |_| false,
                carrying(1, 1),
                &Action::Place(cube(1, 0, 0))
            ),
            Err(Rule::OuterRingBlock)
        );
        assert_eq!(
            p.apply_action(
                &occ,
                |_| false,
                carrying(3, 3),
                &Action::Place(cube(2, 2, 0))
            ),
            Err(Rule::NotAtAccessLocation)
        );
    }

    #[test]
    fn sum_of_costs_counts_grid_steps_not_entering() {
        let enter = Action::Enter {
            at: Cell::new(0, 2, 0),
            rotation: Rotation::AlongX,
            carry: Some(BlockLength::ONE),
        };
        let plan = Plan::new(vec![vec![
            Action::Wait,
            enter,
            Action::Move {
                to: Cell::new(1, 2, 0),
            },
            Action::Wait,
            Action::Place(cube(2, 2, 0)),
            Action::Move {
                to: Cell::new(0, 2, 0),
            },
            Action::Exit,
        ]]);
        // move, in-world wait, place, move, exit.
        assert_eq!(Profile::Macc2020.sum_of_costs(&plan), 5);
        // RULES.md counts the enter and not the wait (a plan it would reject anyway).
        assert_eq!(Profile::Cuboid.sum_of_costs(&plan), 5);
        assert_eq!("macc2020".parse::<Profile>(), Ok(Profile::Macc2020));
        assert!("termes".parse::<Profile>().is_err());
    }
}
