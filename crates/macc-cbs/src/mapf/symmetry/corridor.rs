//! Corridor conflicts: two agents meeting head-on in a chain of cells whose only exits are its
//! two ends.
//!
//! Let `C` be the chain (cells with exactly two free neighbours), `k = |C|`, agent `p` heading
//! for the end `X` and agent `q` for the other end `Y`. If `p` first reaches `X` before any
//! path of `p` avoiding the move into `X` from `C` could (`bypass_p`), its last stay in `C`
//! before that ends at `X`; it began at `p`'s start (inside `C`) or at `Y`; likewise `q`. Two
//! such stays in opposite directions that overlap in time meet (a vertex or a swap conflict)
//! when one of them crosses `C` whole, or when both start in `C`, each on the other's side
//! (they cannot pass each other; the agent that gives way leaves `C` and crosses it whole
//! later). So in a conflict-free plan one agent passes first and the other reaches its end at
//! least `k` steps after the first did: either `p` is not at `X` up to
//! `min(bypass_p, earliest_q(Y) + k) - 1`, or `q` is not at `Y` up to
//! `min(bypass_q, earliest_p(X) + k) - 1`. Any lower bounds of these times keep the argument:
//! the earliest arrivals are exact under the agents' constraints at the node (so a corridor
//! conflict that comes back after a split gets later ends), the bypass times are grid
//! distances without the move into the end. Agents whose goal lies in `C` stay in it for good
//! and are left out.

use hashbrown::HashSet;

use super::{at, distances_without_move};
use crate::domain::{AgentId, NodeView, Path, Time};
use crate::mapf::{Cell, Grid, MapfConflict, MapfConstraint, MapfDomain};

/// The number of free neighbours of `cell`.
fn degree(grid: &Grid, cell: Cell) -> usize {
    grid.neighbours(cell).count()
}

/// The corridor through `cell` (a cell of degree 2): its cells in order and its two ends (the
/// first cells of another degree on either side); `None` for a cycle or ends that coincide.
fn corridor_of(grid: &Grid, cell: Cell) -> Option<(Vec<Cell>, [Cell; 2])> {
    let ns: Vec<Cell> = grid.neighbours(cell).collect();
    if ns.len() != 2 {
        return None;
    }
    let walk = |first: Cell| -> Option<(Vec<Cell>, Cell)> {
        let (mut prev, mut cur) = (cell, first);
        let mut cells = Vec::new();
        loop {
            if cur == cell {
                return None;
            }
            if degree(grid, cur) != 2 {
                return Some((cells, cur));
            }
            cells.push(cur);
            let next = grid.neighbours(cur).find(|&n| n != prev)?;
            (prev, cur) = (cur, next);
        }
    };
    let (mut chain, end0) = walk(ns[0])?;
    let (rest, end1) = walk(ns[1])?;
    if end0 == end1 {
        return None;
    }
    chain.reverse();
    chain.push(cell);
    chain.extend(rest);
    Some((chain, [end0, end1]))
}

/// The cell by which `path` leaves the corridor `inside` after `time` (it is in the corridor at
/// `time` or `time + 1`); `None` if it stays in the corridor for good.
fn exit(path: &Path<Cell>, time: Time, inside: &HashSet<Cell>) -> Option<Cell> {
    let mut t = time;
    if !inside.contains(&at(path, t)) {
        t += 1;
        if !inside.contains(&at(path, t)) {
            return None;
        }
    }
    while inside.contains(&at(path, t)) {
        if t > path.end_time() {
            return None;
        }
        t += 1;
    }
    Some(at(path, t))
}

/// Whether `path` is in `cell` at some time up to `until`.
fn visits(path: &Path<Cell>, cell: Cell, until: Time) -> bool {
    (0..=until.min(path.end_time())).any(|t| at(path, t) == cell)
}

impl MapfDomain {
    /// The corridor conflict of agents `a` and `b` meeting at time `time` on `cells` (the cell
    /// of a vertex conflict, or the two cells of an edge conflict), if one of them lies in a
    /// corridor that the two agents cross in opposite directions and the branches forbid the
    /// current plan.
    pub(in crate::mapf) fn corridor_conflict(
        &self,
        (a, b): (AgentId, AgentId),
        cells: &[Cell],
        time: Time,
        node: &NodeView<'_, Cell, MapfConstraint>,
    ) -> Option<MapfConflict> {
        let inst = self.instance();
        let grid = &inst.grid;
        let cell = cells.iter().copied().find(|&c| degree(grid, c) == 2)?;
        let (chain, ends) = corridor_of(grid, cell)?;
        let inside: HashSet<Cell> = chain.iter().copied().collect();
        let exit_a = exit(node.path(a), time, &inside)?;
        let exit_b = exit(node.path(b), time, &inside)?;
        if exit_a == exit_b {
            return None;
        }
        // Two agents starting in the corridor need not meet unless each starts on the other's
        // side (then one of them leaves it to let the other pass, and crosses it whole later).
        let position = |c: Cell| chain.iter().position(|&x| x == c);
        if let (Some(pa), Some(pb)) = (position(inst.starts[a]), position(inst.starts[b])) {
            let a_heads_to_last = exit_a == ends[1];
            if (a_heads_to_last && pa > pb) || (!a_heads_to_last && pa < pb) {
                return None;
            }
        }
        let k = chain.len() as Time;
        // The corridor cell next to each end.
        let last = |end: Cell| {
            if end == ends[0] {
                chain[0]
            } else {
                chain[chain.len() - 1]
            }
        };
        // Earliest arrivals under the agents' constraints, exact up to a time past both plans.
        let cap = node.path(a).end_time().max(node.path(b).end_time()) + k + 1;
        let earliest = |agent: AgentId, c: Cell| {
            self.earliest_arrivals(agent, &node.constraints(agent), cap)[grid.index(c)]
        };
        let bypass = |agent: AgentId, end: Cell| {
            let key = (agent, last(end), end);
            let mut cache = self
                .bypass_cache
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            let d = *cache.entry(key).or_insert_with(|| {
                distances_without_move(grid, inst.starts[agent], (key.1, end))[grid.index(end)]
            });
            Time::from(d)
        };
        let earliest_a = earliest(a, exit_a);
        let earliest_b = earliest(b, exit_b);
        let until_a = bypass(a, exit_a)
            .min(earliest_b.saturating_add(k))
            .checked_sub(1)?;
        let until_b = bypass(b, exit_b)
            .min(earliest_a.saturating_add(k))
            .checked_sub(1)?;
        if !visits(node.path(a), exit_a, until_a) || !visits(node.path(b), exit_b, until_b) {
            return None;
        }
        Some(MapfConflict::Corridor {
            a,
            b,
            exit_a,
            until_a,
            exit_b,
            until_b,
        })
    }
}
