//! Symmetry reasoning of the MAPF domain: rectangle conflicts (`rectangle`) and corridor
//! conflicts (`corridor`), both built on lower bounds of the agents' arrival times: their
//! earliest arrivals under their constraints (cached per agent and constraint set), and grid
//! distances, which no constraint can shorten.

mod corridor;
mod rectangle;

use std::collections::VecDeque;

use std::sync::Arc;

use hashbrown::HashMap;

use super::{Cell, Grid, MapfConstraint, MapfDomain};
use crate::domain::{AgentId, Domain, Path, Time};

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

/// The most earliest-arrival tables the domain keeps (beyond it, the cache starts over).
const ARRIVAL_CACHE_ENTRIES: usize = 2048;

/// Earliest-arrival tables by (agent, its constraints that matter): the time they are exact up
/// to, and the table.
pub(in crate::mapf) type ArrivalCache =
    HashMap<(AgentId, Vec<MapfConstraint>), (Time, Arc<Vec<Time>>)>;

impl MapfDomain {
    /// The earliest time `agent` can be in each cell under `constraints`, exact for times up to
    /// `until` at least (later or unreachable cells get a larger value), by cell index. A lower
    /// bound of the agent's time at the cell in every plan that keeps its constraints.
    pub(super) fn earliest_arrivals(
        &self,
        agent: AgentId,
        constraints: &[MapfConstraint],
        until: Time,
    ) -> Arc<Vec<Time>> {
        let relevant: Vec<MapfConstraint> = constraints
            .iter()
            .filter(|c| matters_by(c, until))
            .copied()
            .collect();
        if relevant.is_empty() {
            return Arc::clone(&self.start_arrivals[agent]);
        }
        let key = (agent, relevant);
        {
            let cache = self.lock_arrivals();
            if let Some((exact, table)) = cache.get(&key)
                && *exact >= until
            {
                return Arc::clone(table);
            }
        }
        let table = Arc::new(self.layered_arrivals(agent, &key.1, until));
        let mut cache = self.lock_arrivals();
        if cache.len() >= ARRIVAL_CACHE_ENTRIES {
            cache.clear();
        }
        cache.insert(key, (until, Arc::clone(&table)));
        table
    }

    fn lock_arrivals(&self) -> std::sync::MutexGuard<'_, ArrivalCache> {
        self.arrival_cache
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// Earliest arrivals by a breadth-first search over time layers `0..=until` under
    /// `constraints`; `until + 1` for cells not reached by then.
    fn layered_arrivals(
        &self,
        agent: AgentId,
        constraints: &[MapfConstraint],
        until: Time,
    ) -> Vec<Time> {
        let grid = &self.instance().grid;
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
                    if seen[i] == t || !self.transition_allowed(agent, &c, &n, t, constraints) {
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
fn matters_by(c: &MapfConstraint, until: Time) -> bool {
    use MapfConstraint as C;
    match *c {
        C::Vertex { time, .. } | C::AvoidFrom { time, .. } => time <= until,
        C::Edge { time, .. } | C::FinishBy { time } => time < until,
        C::Barrier(b) => b.time <= until,
        C::AvoidUntil { .. } => true,
        C::FinishAfter { .. } => false,
    }
}
