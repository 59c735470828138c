//! # macc-world — the world of the cuboid-MACC problem
//!
//! The bottom crate of macc: the rules of `RULES.md` §1–4 and everything that reads or writes
//! the project's files. Every planner crate builds on it; it depends on no planner code.
//!
//! **What it takes.** World sizes ([`Dims`]), blocks ([`Block`]: an odd [`BlockLength`], a
//! [`Rotation`], a centre [`Cell`]), robot states ([`RobotState`]) and primitive [`Action`]s;
//! scenario files (RON, `.npy`, heightmap `.txt`) and plan files (JSON, RON).
//!
//! **What it returns.**
//! - [`Occupancy`]: a bitset over the cells, usable as a search key; [`World`]: the block set
//!   with its occupancy.
//! - The rule functions of [`rules`]: [`is_supported`], [`can_stand`], [`is_legal`],
//!   [`turn_is_clear`], [`placeability`], access locations ([`Block::access_locations`]), swept
//!   cells ([`swept_cells`]) and [`apply_action`], which checks one primitive action.
//! - Single-robot motion ([`motion`]): the motion graph, [`DistanceField`] (BFS distances from
//!   the depot for one carried length), and [`shortest_trip`] (depot → block action → depot).
//! - [`Scenario`] loading with complete validation, and the [`Plan`] file format.
//! - The independent [`validate`](validate::validate) function: it replays a multi-robot plan
//!   step by step and reports the first violation, or makespan, sum of costs and robots used.
//!
//! **Names.** A function of RULES.md's rules has a twin under another rules profile
//! ([`Profile`]) named with `_in`, the profile first ([`shortest_trip_in`],
//! [`DistanceField::from_depot_in`], [`validate_in`]); `_with` names a variant that asks a
//! caller's function for one of its checks ([`apply_action_with`]); `_avoiding` one that keeps
//! off the cells a caller's predicate names ([`shortest_trip_avoiding`]).
//!
//! **What it guarantees.** Every function is deterministic (no hash-order iteration). Loading
//! never panics: malformed input gives a typed error naming the file, the block and the rule.
//! The validator uses only the rule functions of this crate.

#![warn(missing_docs)]

pub mod geometry;
pub mod motion;
pub mod occupancy;
pub mod plan;
pub mod profile;
pub mod rules;
pub mod scenario;
pub mod validate;
pub mod world;

pub use geometry::{Block, BlockLength, Carry, Cell, Dims, DimsError, Pose, Rotation, span_cells};
pub use motion::{
    BlockSet, DistanceField, PoseTable, Trip, TripError, action_is_possible, best_access,
    entry_poses, motions, shortest_trip, shortest_trip_avoiding, shortest_trip_in,
};
pub use occupancy::Occupancy;
pub use plan::{Plan, RobotPlan};
pub use profile::{Profile, UnknownProfile};
pub use rules::{
    Action, BlockAction, BlockChange, RobotState, Rule, apply_action, apply_action_with, can_stand,
    is_access_location, is_clear_above, is_legal, is_supported, legality, placeability,
    robot_cells, robot_cells_clear, swept_cell_iter, swept_cells, turn_is_clear, turn_square,
};
pub use scenario::{Scenario, ScenarioError};
pub use validate::{ValidationReport, Violation, validate, validate_in};
pub use world::{World, WorldError};
