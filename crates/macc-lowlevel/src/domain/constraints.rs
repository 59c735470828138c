//! The constraints a CBS branch puts on one agent.

use super::*;

/// A constraint on one agent (the domain's own type; the engine only collects them).
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Constraint {
    /// `cell` not in the robot's or its carried block's cells at any time in `lo..=hi`.
    /// (Constraining cells rather than states keeps an agent from dodging a conflict by
    /// merely turning or changing phase on the same cell.)
    Occupy { cell: Cell, lo: Time, hi: Time },
    /// `cell` not in the swept cells of step `time`.
    Sweep { cell: Cell, time: Time },
    /// Not standing on `cell` (the cell below the robot) at any time in `lo..=hi`.
    Stand { cell: Cell, lo: Time, hi: Time },
    /// No turn whose square holds `cell` in any step in `lo..=hi`.
    Turn { cell: Cell, lo: Time, hi: Time },
    /// The block action not in any step in `lo..=hi`.
    Action { lo: Time, hi: Time },
}

impl Constraint {
    pub(super) fn latest_time(&self) -> Time {
        match *self {
            Constraint::Sweep { time, .. } => time,
            Constraint::Occupy { lo, hi, .. }
            | Constraint::Stand { lo, hi, .. }
            | Constraint::Turn { lo, hi, .. }
            | Constraint::Action { lo, hi } => {
                if hi == Time::MAX {
                    lo
                } else {
                    hi
                }
            }
        }
    }
}
