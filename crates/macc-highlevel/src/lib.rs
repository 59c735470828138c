//! # macc-highlevel — A* over abstract ADD/REMOVE block actions
//!
//! The high level of the cuboid-MACC planner (paper §4.1 under RULES.md): the shortest sequence
//! of abstract actions — ADD or REMOVE one block — that builds a goal structure from the empty
//! world, such that one robot can do them in order, each by a trip depot → action → depot.
//!
//! **Takes** a world size and goal blocks ([`Problem::new`]) and [`SearchOptions`] (heuristic,
//! mode, budgets). **Returns** an [`Outcome`] — `Solved(actions)`, `Infeasible` or
//! `OutOfBudget(limit)` — with [`SearchStats`]; [`single_robot_plan`] turns a sequence into a
//! primitive one-robot [`Plan`] made of shortest trips.
//!
//! **Guarantees.**
//! - Abstract actions: ADD of a goal block; ADD of a length-1 scaffold in the cone of cells below
//!   the goal ([`Problem::scaffold_cells`]); REMOVE of a placed scaffold. Goal blocks are never
//!   removed. A length-1 goal block is added with whichever rotation reaches it (its given one
//!   first): the goal does not fix a cube's rotation (RULES.md §4.4), which decides only the
//!   sides it is handled from. Every action in a returned sequence is executable (paper Def. 14 under RULES.md):
//!   target cells empty, supported, nothing directly above, and some access location reachable
//!   from the depot before and back to it after, carrying the right thing.
//! - The state is the occupancy. The two rotations of a scaffold fill the same cell, so they
//!   are one state; the state remembers which rotations the ADD allowed, and the REMOVE picks one
//!   of those that it allows too (exact duplicate detection over that key).
//! - Reachability per carried length is kept as a forest updated incrementally from the parent
//!   state ([`reach::ReachForest::updated`]); it answers exactly as a breadth-first search.
//! - Found sequences are shortened in plan space (scaffold ADD/REMOVE pairs the rest does not
//!   need are dropped, every action's executability re-checked), never lengthened.
//! - When the first passes fail, the goal is planned in stages (parts built one after another,
//!   level by level, each part's scaffolding removed by a clean-up stage; see `staged`), and the
//!   staged sequence becomes an incumbent that later passes only replace by a shorter one. A
//!   part congruent to an earlier one (a horizontal rotation or reflection and a translation
//!   away) may take over that part's sequence, carried over and re-checked action by action.
//! - A goal of 40 blocks or more is planned one block at a time first: one stage per goal block
//!   that also takes its scaffolding away, the blocks by level as they become ready, a block
//!   whose stage fails tried again after a block near it, and a few restarts with the block that
//!   got stuck promoted (first in its level, then with the blocks under it as soon as they are
//!   ready). Then, until [`SearchOptions::large_goal_improvement`], the plan by parts looks for a
//!   shorter sequence: stages before any pass over the whole goal (an expansion over a large
//!   goal evaluates children for every block), with the greedy passes only and small expansion
//!   caps per stage; a clean-up that fails is planned together with the stages before it, a part
//!   that still fails is planned again without burying a scaffold, and a part that fails then is
//!   moved to the front of the build order (a few times at most). The shorter of the two, once
//!   unneeded scaffold pairs are dropped, is final.
//! - A level of a part whose last block needs a climb the estimates cannot see (its access
//!   locations inside the level's other blocks are gone when it comes last, as for the outer
//!   one of three long blocks side by side) gets that climb built first, by a stage whose goal
//!   is the climb's cubes; the level's other blocks follow (the same way), that block last, and
//!   the climb stays until then (see `staged`). It fires only when the bound it rests on — the
//!   cheapest pose climb to a block of the level with the others placed — exceeds the pose
//!   estimate of the level by two cubes or more and the stage's first pass fails; otherwise the
//!   stage is planned as before.
//! - Deterministic: no hash-order iteration influences the result, and the search is one thread
//!   whatever the caller's thread count. Budgets are counts of expansions except the wall-clock
//!   time limit, which stops a search, caps the improvement steps at half of it, lets a large
//!   goal's failed clean-ups be merged with earlier stages only in its first half, and ends a
//!   large goal's plan by parts at [`SearchOptions::large_goal_improvement`] (and the dropping
//!   of its sequences' unneeded scaffold pairs at a deadline): under a tight limit on a loaded
//!   machine, those may change the outcome.
//! - Every search ends: node, time and memory budgets give `OutOfBudget`.
//!
//! **Parts.** `problem` (the goal, outcome, counters) and `options` are the vocabulary; the A*
//! core (`astar`: state key, stages, evaluation, focus, reachability cache) runs one pass under
//! one estimate of [`heuristics`] (one file each, behind the [`heuristics::Heuristic`] trait);
//! `improvement` shortens a solution by plan-space moves (`polish`) and a bounded A*; `staged`
//! plans the goal in parts; `portfolio` ([`search`]) runs the passes, the staged plan and the
//! improvement. Each depends only on those listed before it.
//!
//! [`sequence_moves`] lists variations of a sequence that keep its length (a scaffold up to two
//! cells over, the whole staircase one, an action a few places earlier or later), unchecked, for a
//! caller that judges sequences by the plans they give (see [`moves`]).

#![warn(missing_docs)]

mod astar;
pub mod heuristics;
mod improvement;
pub mod moves;
mod options;
mod polish;
mod portfolio;
mod problem;
pub mod reach;
mod staged;

pub use improvement::IMPROVEMENT_MIN_EXPANSIONS;
pub use moves::{MoveKind, SequenceMove, sequence_moves};
pub use options::{Budget, Focus, HeuristicKind, Pass, SearchMode, SearchOptions, Strategy};
pub use portfolio::{default_passes, search};
pub use problem::{Limit, Outcome, Problem, SearchStats};

use macc_world::{BlockAction, Plan, TripError, World, shortest_trip};

/// Plans a goal structure with the given options.
pub fn plan(
    dims: macc_world::Dims,
    goal: &[macc_world::Block],
    options: &SearchOptions,
) -> (Outcome, SearchStats) {
    let problem = Problem::new(dims, goal);
    search(&problem, options)
}

/// Why [`single_robot_plan`] has no plan: an action with no trip in the world the actions
/// before it leave.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("action {index}: {reason}")]
pub struct NotExecutable {
    /// The action's index in the sequence.
    pub index: usize,
    /// Why its trip search failed.
    pub reason: TripError,
}

/// A one-robot primitive plan doing `actions` in order from `start`, each by a shortest trip.
pub fn single_robot_plan(start: &World, actions: &[BlockAction]) -> Result<Plan, NotExecutable> {
    let mut world = start.clone();
    let mut primitives = Vec::new();
    for (index, action) in actions.iter().enumerate() {
        let trip =
            shortest_trip(&world, *action).map_err(|reason| NotExecutable { index, reason })?;
        primitives.extend(trip.actions);
        world.apply(action).map_err(|_| NotExecutable {
            index,
            reason: TripError::Rule {
                action: *action,
                rule: macc_world::Rule::NoSuchBlock,
            },
        })?;
    }
    Ok(Plan::new(vec![primitives]))
}
