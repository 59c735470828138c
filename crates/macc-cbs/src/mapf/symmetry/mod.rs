//! Symmetry reasoning of the MAPF domain: rectangle conflicts (`rectangle`) and corridor
//! conflicts (`corridor`), both built on lower bounds of the agents' arrival times (grid
//! distances from their starts, which no constraint can shorten).

mod corridor;
mod rectangle;

use std::collections::VecDeque;

use super::{Cell, Grid};
use crate::domain::{Path, Time};

/// The cell of `path` at `time` (its start before it, its goal after its end).
fn at(path: &Path<Cell>, time: Time) -> Cell {
    *path.state_at(time).unwrap_or(&path.states[0])
}

/// Grid distances from `from` to every cell when the single move `forbidden` (from, to) is
/// removed; `u32::MAX` where unreachable. A lower bound on the arrival time of an agent starting
/// at `from` at time 0 on any path that never makes that move.
fn distances_without_move(grid: &Grid, from: Cell, forbidden: (Cell, Cell)) -> Vec<u32> {
    let mut dist = vec![u32::MAX; grid.free.len()];
    let mut queue = VecDeque::new();
    dist[grid.index(from)] = 0;
    queue.push_back(from);
    while let Some(c) = queue.pop_front() {
        let d = dist[grid.index(c)];
        for n in grid.neighbours(c) {
            if (c, n) == forbidden {
                continue;
            }
            let i = grid.index(n);
            if dist[i] == u32::MAX {
                dist[i] = d + 1;
                queue.push_back(n);
            }
        }
    }
    dist
}

impl super::MapfDomain {
    /// The earliest time `agent` can be in each cell under `constraints`, for times up to
    /// `until` (`until + 1` for cells it cannot reach by then), by cell index. A lower bound of
    /// the agent's time at any cell in every plan that keeps its constraints.
    pub(super) fn earliest_arrivals(
        &self,
        agent: crate::domain::AgentId,
        constraints: &[super::MapfConstraint],
        until: Time,
    ) -> Vec<Time> {
        use crate::domain::Domain;
        let grid = &self.instance().grid;
        let relevant: Vec<super::MapfConstraint> = constraints
            .iter()
            .filter(|c| matters_by(c, until))
            .copied()
            .collect();
        let static_dist = &self.start_dist[agent];
        if relevant.is_empty() {
            return static_dist
                .iter()
                .map(|&d| Time::from(d).min(until + 1))
                .collect();
        }
        let mut earliest = vec![until + 1; grid.free.len()];
        let start = self.instance().starts[agent];
        earliest[grid.index(start)] = 0;
        let mut layer = vec![start];
        let mut seen = vec![Time::MAX; grid.free.len()];
        let mut next = Vec::new();
        for t in 0..until {
            next.clear();
            for &c in &layer {
                for n in std::iter::once(c).chain(grid.neighbours(c)) {
                    let i = grid.index(n);
                    if seen[i] == t || !self.transition_allowed(agent, &c, &n, t, &relevant) {
                        continue;
                    }
                    seen[i] = t;
                    earliest[i] = earliest[i].min(t + 1);
                    next.push(n);
                }
            }
            std::mem::swap(&mut layer, &mut next);
            if layer.is_empty() {
                break;
            }
        }
        earliest
    }
}

/// Whether constraint `c` can forbid a state at a time up to `until` (or a move into one).
fn matters_by(c: &super::MapfConstraint, until: Time) -> bool {
    use super::MapfConstraint as C;
    match *c {
        C::Vertex { time, .. } | C::AvoidFrom { time, .. } => time <= until,
        C::Edge { time, .. } | C::FinishBy { time } => time < until,
        C::Barrier(b) => b.time <= until,
        C::AvoidUntil { .. } => true,
        C::FinishAfter { .. } => false,
    }
}
