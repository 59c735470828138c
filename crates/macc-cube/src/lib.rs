//! # macc-cube — the cube-only MACC setting (`--rules macc2020`)
//!
//! The setting of the earlier MACC work (the exact 2020 model and the hierarchical planner of
//! `seeds/hierarchical-macc-2023.txt`): every block is a cube, robots move to any of their four
//! neighbours without turning, handle a cube from any side, may wait on the grid, the outer
//! ring stays empty, and the sum of costs counts every step on the grid but not entering
//! ([`macc_world::Profile::Macc2020`] states the rules; the validator checks them).
//!
//! The structure is a heightmap, so this crate plans over heights instead of general block sets:
//!
//! **What it takes.** World sizes and a goal of cubes ([`CubeProblem::new`], which rejects
//! anything the profile forbids), the [`Objective`] (makespan then sum of costs, RULES.md's
//! order and the default; or the sum of costs alone), [`SequenceOptions`] for the heightmap
//! search, [`LayerOptions`] for the layered sequences, and for the low level the action
//! dependency graph that `macc_adg::build` (under `Profile::Macc2020`) builds from a sequence
//! ([`ScheduleOptions`]: fleet, objective, lookahead).
//!
//! **What it returns.**
//! - [`plan_sequence`]: a best-first search over heightmaps (deliveries and pick-ups of cubes,
//!   scaffolding only where it can help a goal cube) whose edge costs are the cheapest
//!   single-robot trips in the profile's convention, with an estimate that counts the trips
//!   still needed and the scaffold cubes a staircase needs; a deterministic portfolio of weights
//!   with expansion budgets, the cheapest sequence kept. Outcome: solved, infeasible, out of
//!   budget.
//! - [`plan_layers`]: the makespan-first high level, a sequence that builds layer by layer from
//!   the farthest columns in, with staircases spread around each part of a layer so that
//!   several robots climb at once; [`LayerOutcome`] says where it got stuck otherwise.
//! - [`schedule`]: prioritized space-time planning of every task (one cube action) over the
//!   timeline of the world's heights, with swept-column reservations and the world-mutation
//!   rule (module docs of `schedule`): tours of cheapest paths under the sum of costs, single
//!   trips that return earliest under the makespan (a step onto a column still to change
//!   counting [`ScheduleOptions::visit_penalty`] steps more), optionally with robots parked in
//!   the world after their block action, their returns planned after later tasks
//!   ([`ScheduleOptions::parked_robots`]), and a delivering robot picking up a later cube on
//!   its way out when that trip ends no later than the two would
//!   ([`ScheduleOptions::chained_pickups`]); fleets `auto` (one robot per task) or `n`.
//! - [`plan_makespan_first`]: the makespan-first planner, a deterministic portfolio (layered
//!   sequences, the heightmap search's, each replanned in its plan's time order; then the best
//!   three again under other visit penalties, parked robots and a critical-first order
//!   ([`PlanningOrder`]), then a seeded local search over the order ([`PolishOptions`])) whose
//!   plans are validated and ranked by (makespan, sum of costs) ([`Chosen`], every
//!   [`CandidateOutcome`]); [`PortfolioError`] when none plans.
//! - [`CubeProblem::soc_lower_bound`]: every goal cube's cheapest conceivable trip;
//!   [`CubeProblem::makespan_lower_bound`]: the latest goal cube's earliest conceivable
//!   placement, from the first times of a relaxation ([`EarliestTimes`]) that keeps only the
//!   staircases, then its way out.
//!
//! **What it guarantees.** Deterministic (no hash-order iteration, no time-dependent choice other
//! than the time limits). Every sequence is executable by one robot in order (each step was
//! checked by reachability before and after). The schedule always finds a path for every task
//! within a bounded horizon (it may wait for the world to settle), and its plans are meant to be
//! checked by `macc_world::validate_in(Profile::Macc2020, …)`, which the driver does before it
//! reports anything solved.

#![warn(missing_docs)]

pub mod bound;
mod heights;
mod layers;
mod order;
mod portfolio;
mod schedule;
mod sequence;

pub use bound::EarliestTimes;
pub use heights::Columns;
pub use layers::{LayerOptions, LayerOutcome, StairTiming, plan_layers};
pub use portfolio::{
    CandidateOutcome, Chosen, PlanningOrder, PolishOptions, PortfolioError, PortfolioOptions,
    SequenceSource, StageSeconds, plan_makespan_first,
};
pub use schedule::{ScheduleError, ScheduleOptions, VISIT_PENALTY, schedule};
pub use sequence::{
    CubeSequence, SequenceOptions, SequenceOutcome, SequencePass, goal_heights, plan_sequence,
};

use macc_world::{Block, BlockAction, Dims, Profile, Rule, World};

/// The action dependency graph of a cube sequence from `start`: [`macc_adg::build`] under
/// [`Profile::Macc2020`], its other options at their defaults. What [`schedule`] takes.
pub fn action_graph(
    start: &World,
    actions: &[BlockAction],
) -> Result<macc_adg::ActionGraph, macc_adg::AdgError> {
    let options = macc_adg::AdgOptions {
        profile: Profile::Macc2020,
        ..macc_adg::AdgOptions::default()
    };
    macc_adg::build(start, actions, &options)
}

/// What the planner minimises first.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Objective {
    /// RULES.md's order: the makespan, then the sum of costs.
    #[default]
    MakespanThenSumOfCosts,
    /// The sum of costs alone (the 2023 planner's measure); the makespan falls where it may.
    SumOfCosts,
}

impl Objective {
    /// The name on the command line (`--objective`) and in the JSON: `makespan` or `soc`.
    pub const fn name(self) -> &'static str {
        match self {
            Objective::MakespanThenSumOfCosts => "makespan",
            Objective::SumOfCosts => "soc",
        }
    }
}

impl std::fmt::Display for Objective {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// An objective name other than `makespan` or `soc`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown objective `{0}` (expected `makespan` or `soc`)")]
pub struct UnknownObjective(pub String);

impl std::str::FromStr for Objective {
    type Err = UnknownObjective;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "makespan" => Ok(Objective::MakespanThenSumOfCosts),
            "soc" => Ok(Objective::SumOfCosts),
            _ => Err(UnknownObjective(s.to_string())),
        }
    }
}

/// A goal the profile does not allow, or that is not a stack of cubes.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CubeError {
    /// A goal block breaks a rule of the `macc2020` profile.
    #[error("goal block {index} {block}: {rule}")]
    NotAllowed {
        /// The block's position in the goal list.
        index: usize,
        /// The offending block.
        block: Block,
        /// The rule it breaks.
        rule: Rule,
    },
    /// A goal column's cubes do not form one stack from the floor up.
    #[error("goal column ({x}, {y}) has a gap: its cubes do not stand on each other")]
    Gap {
        /// The column's x coordinate.
        x: i32,
        /// The column's y coordinate.
        y: i32,
    },
}

/// A cube structure in its world: the columns and the goal heights.
#[derive(Clone, Debug)]
pub struct CubeProblem {
    /// The columns of the world.
    pub columns: Columns,
    /// The goal height of every column (cubes stacked from the floor), by column index.
    pub goal: Vec<u8>,
}

impl CubeProblem {
    /// Checks the goal against the `macc2020` profile and turns it into heights.
    pub fn new(dims: Dims, goal: &[Block]) -> Result<Self, CubeError> {
        Profile::Macc2020
            .check_structure(dims, goal)
            .map_err(|(index, rule)| CubeError::NotAllowed {
                index,
                block: goal[index],
                rule,
            })?;
        let columns = Columns::new(dims);
        let heights = goal_heights(&columns, goal);
        let mut counts = vec![0usize; columns.len()];
        for b in goal {
            counts[columns.index(b.centre.x, b.centre.y)] += 1;
        }
        for c in 0..columns.len() {
            if counts[c] != usize::from(heights[c]) {
                let (x, y) = columns.xy(c);
                return Err(CubeError::Gap { x, y });
            }
        }
        Ok(Self {
            columns,
            goal: heights,
        })
    }

    /// A lower bound of the makespan: the latest goal cube's earliest conceivable placement
    /// (given the staircase it needs), its way back to the ring and the exit ([`bound`] proves
    /// it), or `None` when some goal cube can never be placed.
    pub fn makespan_lower_bound(&self) -> Option<u64> {
        bound::makespan_lower_bound(&self.columns, &self.goal)
    }

    /// A lower bound of the sum of costs (profile convention): every goal cube at level `z` on a
    /// column `d` steps from the ring needs a robot at least `max(d − 1, z)` moves in and out,
    /// the block action and the exit; other robots and scaffolding ignored.
    pub fn soc_lower_bound(&self) -> u64 {
        (0..self.columns.len())
            .flat_map(|c| (0..self.goal[c]).map(move |z| (c, z)))
            .map(|(c, z)| {
                let reach =
                    u64::from(self.columns.ring_distance(c).saturating_sub(1)).max(z.into());
                2 * reach + 2
            })
            .sum()
    }
}
