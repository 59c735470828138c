//! Trip re-planning, the techniques of the post-optimisation: a finished, valid plan's trips
//! re-planned one at a time ([`passes`], the search in [`search`], the plan's replay in
//! [`replay`], the helper thread in [`speculative`]), boosted ([`boosts`]), in groups
//! ([`groups`]) and merged ([`merges`], the merged trip's search in [`merged_search`]); what
//! the searches share is in [`moves`].
//!
//! A *trip* is one robot's excursion from the depot (its `enter`) back to the depot (its `exit`)
//! with exactly one block action. Repeatedly, one trip is taken out of the plan and re-planned
//! optimally by a time-expanded A* against everything else fixed: the world timeline of every
//! other block action, and every other robot's swept cells at every step (RULES.md §4, rule 2).
//! The new trip must fit the robot's free time between its previous and next trips. Its block
//! action may move within a window in which no other block action touches the block's cells,
//! the cells above or the cells below (so the rest of the world's timeline stays consistent);
//! whether the other robots' paths still hold in the changed timeline is checked by the
//! validator, and if not the trip is re-planned with its block action at its old step (then the
//! world timeline is unchanged and the other robots cannot be affected). A change is kept only
//! when the plan's (makespan, sum of costs) strictly improves, so this only ever helps. A trip
//! that places a cube no robot picks up again is also re-planned with the cube turned (the
//! goal does not fix a cube's rotation, which decides only the sides it is placed from).
//!
//! *Trip boosts* ([`boost_trip`]) take on trips that other robots keep from doing better: the
//! trip is first re-planned as if no other robot were there; the trips of other robots whose
//! swept cells that ideal path crosses (at most [`MAX_BLOCKERS`]) are the blockers. The trip is
//! then re-planned around everything but the blockers, and each blocker after it around
//! everything (its block action at its step, so the world's timeline does not change); the
//! result is kept if it validates and is better: for earlier block actions
//! ([`Aim::EarlierActions`], every trip) the makespan no worse and the trip's block action
//! earlier, else ([`Aim::LowerKey`], the trips that end last) a lower (makespan, sum of costs).
//!
//! *Trip merges* ([`merge_trips`]) make one trip of two: a robot that has placed a block walks
//! on to a pick-up, or carries a block it picked up on to where one of that length is placed.
//! In the post-optimisation every block action stays at its step ([`ActionSteps::Fixed`]);
//! last of all each may move within its [`action_window`] ([`ActionSteps::Movable`]).
//!
//! *Groups of trips* ([`group_pass`]) take on trips that are in each other's way: a trip
//! longer than [`trip_lower_bound`] and the trips of up to [`GROUP_NEIGHBOURS`] robots near it
//! are re-planned one after another in every order, each around everything but the group's
//! trips not yet re-planned, block actions at their steps; a lower bound from each trip
//! re-planned around all but the group's others passes over most groups early.

mod boosts;
mod groups;
mod merged_search;
mod merges;
mod moves;
mod passes;
mod replay;
mod search;
mod speculative;
#[cfg(test)]
mod tests;

pub(crate) use boosts::boost_pass;
pub(crate) use groups::group_pass;
use merged_search::*;
pub(crate) use merges::merge_trips;
use moves::*;
pub(crate) use passes::replan_passes;
use replay::*;
use search::*;
use speculative::*;

use crate::domain::{FieldFrom, FieldUse, INF, View, relaxed_field};
use crate::timeline::next_state;
use macc_world::{
    Action, Block, BlockAction, Occupancy, Plan, Pose, RobotState, Rotation, World, apply_action,
    apply_action_with, legality, robot_cells, swept_cell_iter, turn_is_clear, turn_square,
};
use std::cmp::Reverse;
use std::collections::{BTreeMap, BinaryHeap, HashMap};
use std::hash::{BuildHasherDefault, Hasher};
use std::rc::Rc;
use std::sync::{Arc, mpsc};
use std::time::Instant;

/// A small deterministic hasher for the search's maps (keys are small integers).
#[derive(Default)]
struct NodeHasher(u64);

impl Hasher for NodeHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }
    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(5) ^ x).wrapping_mul(0x517c_c1b7_2722_0a95);
    }
    fn write_u32(&mut self, x: u32) {
        self.write_u64(u64::from(x));
    }
    fn write_u8(&mut self, x: u8) {
        self.write_u64(u64::from(x));
    }
}

type Time = u64;

/// Expansions of one trip search before it gives up.
const SEARCH_EXPANSIONS: u64 = 200_000;

/// The post-optimisation's time: it stops at `deadline`, and starts no validation that
/// (taking about `validation`, as the first one did) would end after it.
/// A speculative post-optimisation also stops once `cancel` is set (its result is then not
/// wanted).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Budget<'a> {
    pub(crate) deadline: Instant,
    pub(crate) validation: std::time::Duration,
    pub(crate) cancel: Option<&'a std::sync::atomic::AtomicBool>,
}

impl Budget<'_> {
    fn cancelled(&self) -> bool {
        self.cancel
            .is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed))
    }
    fn over(&self) -> bool {
        self.cancelled() || Instant::now() >= self.deadline
    }
    fn no_room_to_validate(&self) -> bool {
        self.cancelled() || Instant::now() + self.validation >= self.deadline
    }
}

/// Whether a second core is free for a helper thread: from when the flag is set (by another
/// thread that, its own work done, only waits), or never (`None`). Helpers never change a
/// result (see [`replan_passes`] and [`boost_pass`]), only when it is there.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SpareCore<'a>(pub(crate) Option<&'a std::sync::atomic::AtomicBool>);

impl SpareCore<'_> {
    pub(crate) fn free(self) -> bool {
        self.0
            .is_some_and(|flag| flag.load(std::sync::atomic::Ordering::Relaxed))
    }
}

/// What the pass did.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct ReplanStats {
    pub(crate) trips_replanned: u64,
    pub(crate) changes: u64,
    pub(crate) expansions: u64,
    /// Changes that re-planned a trip first and the trips in its way after it.
    pub(crate) boosts: u64,
}

impl ReplanStats {
    fn absorb(&mut self, o: &ReplanStats) {
        self.trips_replanned += o.trips_replanned;
        self.changes += o.changes;
        self.expansions += o.expansions;
        self.boosts += o.boosts;
    }
}

/// One trip of a robot: indices into its action list; `act`/`action` is its first block action,
/// `acts` all of them (more than one after a merge).
#[derive(Clone, Debug)]
struct Trip {
    enter: usize,
    exit: usize,
    act: usize,
    action: BlockAction,
    acts: Vec<(usize, BlockAction)>,
}

/// The trips of one robot's action list; `None` if it is not a sequence of trips from the
/// depot to the depot with at least one block action each.
fn trips_of(actions: &[Action]) -> Option<Vec<Trip>> {
    let mut trips = Vec::new();
    let mut i = 0;
    while i < actions.len() {
        match actions[i] {
            Action::Wait => i += 1,
            Action::Enter { .. } => {
                let exit = i + actions[i..].iter().position(|a| *a == Action::Exit)?;
                let acts: Vec<(usize, BlockAction)> = (i..exit)
                    .filter_map(|k| block_change(&actions[k]).map(|b| (k, b)))
                    .collect();
                let &(act, action) = acts.first()?;
                trips.push(Trip {
                    enter: i,
                    exit,
                    act,
                    action,
                    acts,
                });
                i = exit + 1;
            }
            _ => return None,
        }
    }
    Some(trips)
}

fn trimmed_len(actions: &[Action]) -> usize {
    actions
        .iter()
        .rposition(|a| *a != Action::Wait)
        .map_or(0, |i| i + 1)
}

fn block_change(a: &Action) -> Option<BlockAction> {
    match *a {
        Action::Place(b) => Some(BlockAction::Add(b)),
        Action::Pickup(b) => Some(BlockAction::Remove(b)),
        _ => None,
    }
}

fn makespan_of(robots: &[Vec<Action>]) -> usize {
    robots.iter().map(|a| trimmed_len(a)).max().unwrap_or(0)
}

fn plan_key(robots: &[Vec<Action>]) -> (usize, u64) {
    let p = macc_world::Plan::new(robots.to_vec());
    (p.makespan(), p.sum_of_costs())
}

/// A lower bound on the actions of any trip doing a block action on `block`: enter, walk to
/// an access location, act, walk back, exit. Every move changes x or y by one and z by at
/// most one, so a walk between the boundary (at z = 0) and an access location at `(x, y, z)`
/// takes at least max(its x-y distance to the nearest boundary cell, z) moves.
fn trip_lower_bound(dims: macc_world::Dims, block: &Block) -> Time {
    block
        .access_locations()
        .iter()
        .filter(|p| dims.contains(p.cell))
        .map(|p| {
            let c = p.cell;
            let flat = c.x.min(c.y).min(dims.x() - 1 - c.x).min(dims.y() - 1 - c.y);
            3 + 2 * flat.max(c.z) as Time
        })
        .min()
        .unwrap_or(0)
}

/// A trip of a plan: its robot and its ordinal among that robot's trips.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub(crate) struct TripRef {
    pub(crate) robot: usize,
    pub(crate) trip: usize,
}

/// The steps of a trip of a plan: its robot, and the steps of its `enter` and its `exit`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct TripSpan {
    pub(crate) robot: usize,
    pub(crate) enter: usize,
    pub(crate) exit: usize,
}

impl TripSpan {
    /// Whether step `t` is one of the trip's.
    fn covers(&self, t: usize) -> bool {
        (self.enter..=self.exit).contains(&t)
    }
}

/// What a pass of trip re-planning (or of trip boosts) aims at, and so the order it takes the
/// trips in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Aim {
    /// A lower (makespan, sum of costs); the trips that end last first.
    LowerKey,
    /// Block actions earlier, the makespan no worse (so that later ones can follow); the
    /// earliest block action first.
    EarlierActions,
}

/// Where the block actions of the trips a search plans may go.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum ActionSteps {
    /// At their steps: the world's timeline does not change.
    Fixed,
    /// Anywhere in their [`action_window`]s.
    Movable,
}

/// What every pass over a plan works with: the start world, the goal, the budget, and whether
/// a second core may help.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Pass<'a> {
    pub(crate) start: &'a World,
    pub(crate) goal: &'a [Block],
    pub(crate) budget: Budget<'a>,
    pub(crate) spare: SpareCore<'a>,
}

/// A plan's action lists, one per robot (the passes work on these).
fn action_lists(plan: macc_world::Plan) -> Vec<Vec<Action>> {
    plan.robots.into_iter().map(|r| r.actions).collect()
}
