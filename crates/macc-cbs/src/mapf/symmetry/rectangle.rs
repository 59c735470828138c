//! Rectangle conflicts: two agents crossing an area of the grid on shortest paths, one from
//! one side to the opposite side and the other across.
//!
//! Coordinates are mirrored so that both agents move towards growing `X` and `Y` in the
//! rectangle `R = [X0, X1] × [Y0, Y1]`, and `τ(c) = τ0 + (X - X0) + (Y - Y0)` is the time at
//! which the conflict puts them at `c`. Let `d_i` be agent `i`'s earliest arrival time at each
//! cell under its constraints at the node, a lower bound of its time there in every plan that
//! keeps them (and so in every plan below the node). If `d_i(c) ≥ τ(c)`
//! on `R`, an agent at `c ∈ R` at `τ(c)` came from the cell below or to the left of `c` at
//! `τ(c) - 1`, or from outside `R`. Agent `v` (bottom to top) may come from outside only through
//! the bottom row: its earliest arrival at every other neighbour of `R` (left of the left column,
//! right of the right column, above the top row, corners of the bottom row excepted) is at
//! least the `τ` of the cell it touches. Agent `h` (left to right) likewise through the left
//! column. Then `v` on the top row at its `τ` has crossed `R` from the bottom row on time, `h` on
//! the right column at its `τ` has crossed it from the left column on time, and two such paths
//! share a cell at the same time. So every conflict-free plan keeps `v` off the top row at its
//! times or `h` off the right column at its times: the two barrier constraints. The agents need
//! not start or end in `R`, and an agent delayed by its constraints still counts as on time.

use super::at;
use crate::domain::{AgentId, NodeView, Path, Time};
use crate::mapf::{Barrier, Cell, MapfConflict, MapfConstraint, MapfDomain};

/// Mirrored coordinates.
type Point = (i64, i64);

/// The longest stretch of `path` around `time` that is a shortest path on an empty grid (no
/// waits, no turning back): its first and last cells.
fn segment(path: &Path<Cell>, time: Time) -> (Cell, Cell) {
    let c = at(path, time);
    let mut first = time;
    while first > 0 && manhattan(at(path, first - 1), c) == time - first + 1 {
        first -= 1;
    }
    let s = at(path, first);
    let mut last = time;
    while last < path.end_time() && manhattan(s, at(path, last + 1)) == last + 1 - first {
        last += 1;
    }
    (s, at(path, last))
}

fn manhattan(p: Cell, q: Cell) -> Time {
    Time::from(p.x.abs_diff(q.x) + p.y.abs_diff(q.y))
}

/// The common direction (`1` or `-1`) of two moves along one axis, `None` if they are opposite.
fn direction(a: (u32, u32), b: (u32, u32)) -> Option<i64> {
    let sign = |(from, to): (u32, u32)| (i64::from(to) - i64::from(from)).signum();
    let (da, db) = (sign(a), sign(b));
    if da * db < 0 {
        return None;
    }
    Some(if da != 0 {
        da
    } else if db != 0 {
        db
    } else {
        1
    })
}

/// A rectangle in mirrored coordinates with its time function.
struct Rectangle {
    /// Mirroring of x and y (`1` or `-1`).
    sx: i64,
    sy: i64,
    /// The corner the agents enter at (`X0`, `Y0`) and the one they leave at (`X1`, `Y1`).
    rs: Point,
    rg: Point,
    /// `τ` at `rs`.
    t0: i64,
}

impl Rectangle {
    fn tau(&self, p: Point) -> i64 {
        self.t0 + (p.0 - self.rs.0) + (p.1 - self.rs.1)
    }

    /// The grid cell of a mirrored point, `None` off the grid.
    fn cell(&self, p: Point, width: u32, height: u32) -> Option<Cell> {
        let (x, y) = (self.sx * p.0, self.sy * p.1);
        ((0..i64::from(width)).contains(&x) && (0..i64::from(height)).contains(&y))
            .then(|| Cell::new(x as u32, y as u32))
    }

    /// The barrier along mirrored points `from` → `to` (times growing by one per cell).
    fn barrier(&self, from: Point, to: Point, width: u32, height: u32) -> Option<Barrier> {
        Some(Barrier {
            start: self.cell(from, width, height)?,
            end: self.cell(to, width, height)?,
            time: Time::try_from(self.tau(from)).ok()?,
        })
    }
}

impl MapfDomain {
    /// The rectangle conflict of agents `a` and `b` both in `cell` at `time`, if their paths
    /// cross there as described in the module comment and the barriers forbid the current plan.
    pub(in crate::mapf) fn rectangle_conflict(
        &self,
        (a, b): (AgentId, AgentId),
        cell: Cell,
        time: Time,
        node: &NodeView<'_, Cell, MapfConstraint>,
    ) -> Option<MapfConflict> {
        let (pa, pb) = (node.path(a), node.path(b));
        if time == 0 || time >= pa.end_time() || time >= pb.end_time() {
            return None;
        }
        let (sa, ga) = segment(pa, time);
        let (sb, gb) = segment(pb, time);
        let sx = direction((sa.x, ga.x), (sb.x, gb.x))?;
        let sy = direction((sa.y, ga.y), (sb.y, gb.y))?;
        let m = |c: Cell| (sx * i64::from(c.x), sy * i64::from(c.y));
        let (sa, ga, sb, gb, c) = (m(sa), m(ga), m(sb), m(gb), m(cell));
        let rs = (sa.0.max(sb.0), sa.1.max(sb.1));
        let rg = (ga.0.min(gb.0), ga.1.min(gb.1));
        if rs.0 >= rg.0 || rs.1 >= rg.1 {
            return None;
        }
        let t0 = time as i64 - (c.0 - rs.0) - (c.1 - rs.1);
        if t0 < 0 {
            return None;
        }
        let rect = Rectangle { sx, sy, rs, rg, t0 };
        let (w, h) = (self.instance().grid.width, self.instance().grid.height);
        let until = rect.tau(rg) as Time + 1;
        let ea = self.earliest_arrivals(a, &node.constraints(a), until);
        let eb = self.earliest_arrivals(b, &node.constraints(b), until);
        for ((v, ev), (hz, eh)) in [((a, &ea), (b, &eb)), ((b, &eb), (a, &ea))] {
            if !self.crosses(&rect, (v, ev), (hz, eh)) {
                continue;
            }
            let barrier_v = rect.barrier((rs.0, rg.1), rg, w, h)?;
            let barrier_h = rect.barrier((rg.0, rs.1), rg, w, h)?;
            if on_barrier(node.path(v), &barrier_v) && on_barrier(node.path(hz), &barrier_h) {
                return Some(MapfConflict::Rectangle {
                    a: v,
                    b: hz,
                    barrier_a: barrier_v,
                    barrier_b: barrier_h,
                });
            }
        }
        None
    }

    /// Whether, by the agents' earliest arrival times `ev` and `eh`, `v` can be on `rect`'s top
    /// row at its `τ` only by crossing it from the bottom row on time, and `h` on its right
    /// column only by crossing it from the left column on time.
    fn crosses(
        &self,
        rect: &Rectangle,
        (v, ev): (AgentId, &[Time]),
        (h, eh): (AgentId, &[Time]),
    ) -> bool {
        let grid = &self.instance().grid;
        let (w, ht) = (grid.width, grid.height);
        // Agent `agent` cannot be at mirrored point `p` by time `t - 1`.
        let late = |agent: AgentId, p: Point, t: i64| match rect.cell(p, w, ht) {
            Some(c) if grid.is_free(c) => {
                let earliest = if agent == v { ev } else { eh };
                t <= 0 || earliest[grid.index(c)] >= t as Time
            }
            _ => true,
        };
        let (rs, rg) = (rect.rs, rect.rg);
        for x in rs.0..=rg.0 {
            for y in rs.1..=rg.1 {
                let t = rect.tau((x, y));
                if !late(v, (x, y), t) || !late(h, (x, y), t) {
                    return false;
                }
            }
        }
        // `v` enters by the bottom row only.
        for y in rs.1 + 1..=rg.1 {
            if !late(v, (rs.0 - 1, y), rect.tau((rs.0, y)))
                || !late(v, (rg.0 + 1, y), rect.tau((rg.0, y)))
            {
                return false;
            }
        }
        for x in rs.0..=rg.0 {
            if !late(v, (x, rg.1 + 1), rect.tau((x, rg.1))) {
                return false;
            }
        }
        // `h` enters by the left column only.
        for x in rs.0 + 1..=rg.0 {
            if !late(h, (x, rs.1 - 1), rect.tau((x, rs.1)))
                || !late(h, (x, rg.1 + 1), rect.tau((x, rg.1)))
            {
                return false;
            }
        }
        for y in rs.1..=rg.1 {
            if !late(h, (rg.0 + 1, y), rect.tau((rg.0, y))) {
                return false;
            }
        }
        true
    }
}

/// Whether `path` is on some cell of `barrier` at that cell's time.
fn on_barrier(path: &Path<Cell>, barrier: &Barrier) -> bool {
    let (s, e) = (barrier.start, barrier.end);
    let n = s.x.abs_diff(e.x) + s.y.abs_diff(e.y);
    (0..=n).any(|i| {
        let step = |from: u32, to: u32| {
            if to >= from {
                from + i.min(to - from)
            } else {
                from - i.min(from - to)
            }
        };
        let c = Cell::new(step(s.x, e.x), step(s.y, e.y));
        at(path, barrier.time + Time::from(i)) == c
    })
}
