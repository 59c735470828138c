//! The conflicts and constraints of the MAPF domain.

use super::Cell;
use crate::domain::{AgentId, Time};

/// A conflict of two agents `a < b` in a joint plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum MapfConflict {
    /// `a` and `b` are both in `cell` at `time`.
    Vertex {
        /// The first agent.
        a: AgentId,
        /// The second agent.
        b: AgentId,
        /// The shared cell.
        cell: Cell,
        /// The time step.
        time: Time,
    },
    /// `a` moves `from` → `to` while `b` moves `to` → `from`, between `time` and `time + 1`.
    Edge {
        /// The first agent.
        a: AgentId,
        /// The second agent.
        b: AgentId,
        /// `a`'s cell at `time`.
        from: Cell,
        /// `a`'s cell at `time + 1`.
        to: Cell,
        /// The departure time.
        time: Time,
    },
    /// `passer` is in `cell` at `time`, the goal where `finished` already stays (target conflict,
    /// Li et al. 2020): either `finished` ends its plan after `time`, or it ends it by `time` and
    /// `passer` keeps out of `cell` from `time` on (disjoint branches).
    Target {
        /// The agent passing through the other's goal.
        passer: AgentId,
        /// The agent staying at its goal.
        finished: AgentId,
        /// The goal of `finished`.
        cell: Cell,
        /// The time step.
        time: Time,
    },
}

/// A constraint on one agent.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum MapfConstraint {
    /// The agent may not be in `cell` at `time`.
    Vertex {
        /// The cell.
        cell: Cell,
        /// The time step.
        time: Time,
    },
    /// The agent may not move `from` → `to` between `time` and `time + 1`.
    Edge {
        /// The cell at `time`.
        from: Cell,
        /// The cell at `time + 1`.
        to: Cell,
        /// The departure time.
        time: Time,
    },
    /// The agent may not be in `cell` at any time from `time` on (an interval constraint).
    AvoidFrom {
        /// The cell.
        cell: Cell,
        /// The first forbidden time step.
        time: Time,
    },
    /// The agent must have arrived at its goal for the last time by `time` (a positive
    /// constraint: its plan has no state later than `time`).
    FinishBy {
        /// The latest accepted arrival time.
        time: Time,
    },
    /// The agent's plan must end (its last arrival at its goal) after `time`.
    FinishAfter {
        /// The latest time at which the plan may not yet end.
        time: Time,
    },
}

impl MapfConstraint {
    /// The time from which this constraint no longer depends on time (it restricts nothing
    /// later, or restricts every later time alike).
    pub(crate) fn settled_time(&self) -> Time {
        match *self {
            MapfConstraint::Vertex { time, .. } => time + 1,
            MapfConstraint::Edge { time, .. } => time + 2,
            MapfConstraint::AvoidFrom { time, .. }
            | MapfConstraint::FinishBy { time }
            | MapfConstraint::FinishAfter { time } => time + 1,
        }
    }

    /// Whether the constraint forbids being in `cell` at `time`.
    pub(crate) fn forbids_vertex(&self, cell: Cell, time: Time) -> bool {
        match *self {
            MapfConstraint::Vertex { cell: c, time: t } => c == cell && t == time,
            MapfConstraint::Edge { .. } | MapfConstraint::FinishAfter { .. } => false,
            MapfConstraint::AvoidFrom { cell: c, time: t } => c == cell && time >= t,
            MapfConstraint::FinishBy { time: t } => time > t,
        }
    }
}
