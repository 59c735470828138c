//! The conflicts and constraints of the MAPF domain.

use super::Cell;
use crate::domain::{AgentId, Time};

/// A conflict of two agents in a joint plan (`a < b` for vertex and edge conflicts).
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
    /// `a` and `b` cross a rectangle of open cells on shortest paths from their starts, `a`
    /// from one side to the opposite one and `b` across (rectangle conflict, Li et al. 2019):
    /// if both cross the rectangle's far border on time they meet inside it, so either `a` is
    /// not on `barrier_a` on time or `b` is not on `barrier_b` on time.
    Rectangle {
        /// The first agent.
        a: AgentId,
        /// The second agent.
        b: AgentId,
        /// The border `a` leaves the rectangle by, with its times.
        barrier_a: Barrier,
        /// The border `b` leaves the rectangle by, with its times.
        barrier_b: Barrier,
    },
    /// `a` and `b` meet head-on in a corridor, `a` heading for its end `exit_a` and `b` for the
    /// other end `exit_b` (corridor conflict, Li et al. 2020): one of them passes first, so
    /// either `a` is not at `exit_a` up to `until_a` or `b` is not at `exit_b` up to
    /// `until_b` (the times before which the other could have cleared the corridor, or the
    /// agent could have gone around it).
    Corridor {
        /// The first agent.
        a: AgentId,
        /// The second agent.
        b: AgentId,
        /// The corridor end `a` leaves by.
        exit_a: Cell,
        /// The last time `a` may not be at `exit_a`.
        until_a: Time,
        /// The corridor end `b` leaves by.
        exit_b: Cell,
        /// The last time `b` may not be at `exit_b`.
        until_b: Time,
    },
}

/// A straight segment of cells, each forbidden at its own time: `start` at `time`, the next
/// cell towards `end` at `time + 1`, and so on up to `end` (a barrier constraint of rectangle
/// reasoning).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Barrier {
    /// The first cell.
    pub start: Cell,
    /// The last cell (in the same row or column as `start`).
    pub end: Cell,
    /// The time at which `start` is forbidden.
    pub time: Time,
}

impl Barrier {
    /// The time at which `cell` is forbidden, if it lies on the barrier.
    pub fn time_at(&self, cell: Cell) -> Option<Time> {
        let (s, e) = (self.start, self.end);
        let on = if s.x == e.x {
            cell.x == s.x && cell.y >= s.y.min(e.y) && cell.y <= s.y.max(e.y)
        } else {
            cell.y == s.y && cell.x >= s.x.min(e.x) && cell.x <= s.x.max(e.x)
        };
        on.then(|| self.time + Time::from(s.x.abs_diff(cell.x) + s.y.abs_diff(cell.y)))
    }

    /// The time at which `end` is forbidden (the last time the barrier forbids anything).
    pub fn end_time(&self) -> Time {
        self.time
            + Time::from(self.start.x.abs_diff(self.end.x) + self.start.y.abs_diff(self.end.y))
    }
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
    /// The agent may not be on any cell of the barrier at that cell's time (rectangle
    /// reasoning).
    Barrier(Barrier),
    /// The agent may not be in `cell` at any time from 0 to `time` (corridor reasoning).
    AvoidUntil {
        /// The cell.
        cell: Cell,
        /// The last forbidden time step.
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
            | MapfConstraint::FinishAfter { time }
            | MapfConstraint::AvoidUntil { time, .. } => time + 1,
            MapfConstraint::Barrier(b) => b.end_time() + 1,
        }
    }

    /// Whether the constraint forbids being in `cell` at `time`.
    pub(crate) fn forbids_vertex(&self, cell: Cell, time: Time) -> bool {
        match *self {
            MapfConstraint::Vertex { cell: c, time: t } => c == cell && t == time,
            MapfConstraint::Edge { .. } | MapfConstraint::FinishAfter { .. } => false,
            MapfConstraint::AvoidFrom { cell: c, time: t } => c == cell && time >= t,
            MapfConstraint::FinishBy { time: t } => time > t,
            MapfConstraint::Barrier(b) => b.time_at(cell) == Some(time),
            MapfConstraint::AvoidUntil { cell: c, time: t } => c == cell && time <= t,
        }
    }
}
