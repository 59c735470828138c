//! The pose staircase estimate ([`crate::HeuristicKind::PoseStaircase`]): the column
//! staircase's count over robot poses, which respects driving axes, turning squares and
//! carried blocks.

use super::{EstimatedState, Heuristic, neighbours_in};
use crate::options::Focus;
use macc_world::{Block, Cell, Occupancy, Rotation};

/// `n_g + n_p + 2·S` with `S` = [`pose_staircase_scaffolds`]; in a pass focused on its climb
/// ([`Focus::PoseStaircase`]) `S` = [`pose_staircase`] with the climb recorded, which also
/// counts what placing the climb's cubes takes (no longer a lower bound: it guides greedy
/// passes).
#[derive(Clone, Copy, Debug, Default)]
pub struct PoseStaircase;

impl Heuristic for PoseStaircase {
    fn estimate(
        &mut self,
        state: &EstimatedState<'_>,
        staircase: Option<&mut Vec<Cell>>,
    ) -> Option<u32> {
        let s = pose_staircase(state.world, state.goal, state.unplaced, staircase);
        Some(state.actions_left() + 2 * s)
    }

    fn records_staircase(&self, focus: Focus) -> bool {
        focus == Focus::PoseStaircase
    }
}

/// Like [`super::staircase_scaffolds`], but over robot poses: the climb respects the driving axis, the
/// turning squares and the carried block of each unplaced goal block, so long blocks that can
/// only be brought in along one axis are estimated much more closely.
///
/// Nodes are poses `(x, y, k, r)` carrying the goal block's length, legal in the current world
/// apart from support; entering one costs the cubes its column lacks below `k` (goal cells count
/// as present); moves go along the driving axis with `k` changing by at most one, and turns need
/// their square clear now. Sources are the entry poses on the boundary.
pub fn pose_staircase_scaffolds(
    current: &Occupancy,
    goal_occ: &Occupancy,
    unplaced: &[Block],
) -> u32 {
    pose_staircase(current, goal_occ, unplaced, None)
}

/// [`pose_staircase_scaffolds`], and when `staircase` is given, the scaffold cells of the
/// neediest block's cheapest climb (the empty cells below each pose of it) are appended to it.
///
/// With `staircase`, the climb also counts what it takes to place its cubes: a cube with a
/// single horizontal neighbour not taken by a placed goal block (a cube at the end of a trench
/// between goal blocks) can only be placed by a robot standing in that neighbour, so the cubes
/// that neighbour's column lacks are counted too (and appended). This is not a lower
/// bound, and only guides greedy passes.
pub fn pose_staircase(
    current: &Occupancy,
    goal_occ: &Occupancy,
    unplaced: &[Block],
    staircase: Option<&mut Vec<Cell>>,
) -> u32 {
    pose_climb_counted(current, goal_occ, unplaced, staircase).0
}

/// [`pose_staircase`] without the staircase, or `None` when some unplaced block above the
/// floor has no access location the climb reaches at all (which [`pose_staircase`] leaves out
/// of its count).
pub(crate) fn pose_climb(
    current: &Occupancy,
    goal_occ: &Occupancy,
    unplaced: &[Block],
) -> Option<u32> {
    let (need, unreached) = pose_climb_counted(current, goal_occ, unplaced, None);
    (!unreached).then_some(need)
}

/// [`pose_staircase`], and whether some block was left out of its count as unreachable.
fn pose_climb_counted(
    current: &Occupancy,
    goal_occ: &Occupancy,
    unplaced: &[Block],
    staircase: Option<&mut Vec<Cell>>,
) -> (u32, bool) {
    let top = unplaced.iter().map(|b| b.centre.z).max().unwrap_or(0);
    if top <= 0 {
        return (0, false);
    }
    let dims = current.dims();
    let (nx, ny) = (dims.x(), dims.y());
    let levels = (top + 1).min(dims.z());
    let cols = (nx * ny) as usize;
    let access = staircase.is_some();
    let support = |c: Cell| current.is_filled(c) || goal_occ.is_filled(c);
    // The cells under `(x, y, z)` down to the first one filled now or in the goal.
    let gap_below = |x: i32, y: i32, z: i32| {
        (0..z)
            .rev()
            .take_while(|&k| !support(Cell::new(x, y, k)))
            .count() as u32
    };
    // What placing a cube at `(x, y, z)` takes beyond itself (see above): the cubes under its
    // only open neighbour, and that neighbour.
    let placing = |x: i32, y: i32, z: i32| -> Option<(u32, i32, i32)> {
        if z == 0 {
            return None;
        }
        let mut open = neighbours_in(dims, x, y).filter(|&(a, b)| {
            let c = Cell::new(a, b, z);
            !(current.is_filled(c) && goal_occ.is_filled(c))
        });
        let first = open.next()?;
        if open.next().is_some() {
            return None;
        }
        Some((gap_below(first.0, first.1, z), first.0, first.1))
    };
    // below[k][col]: the highest level < k filled now or in the goal (−1 for the floor).
    let mut column_cost = vec![u32::MAX; cols * levels as usize];
    for x in 0..nx {
        for y in 0..ny {
            let mut below = -1;
            let mut extra = 0u32;
            for k in 0..levels {
                let c = Cell::new(x, y, k);
                if !current.is_filled(c) {
                    column_cost[k as usize * cols + (y * nx + x) as usize] =
                        (k - 1 - below) as u32 + extra;
                }
                if support(c) {
                    below = k;
                    extra = 0;
                } else if access {
                    extra += placing(x, y, k).map_or(0, |p| p.0);
                }
            }
        }
    }
    let mut lengths: Vec<_> = unplaced
        .iter()
        .filter(|b| b.centre.z > 0)
        .map(|b| b.length)
        .collect();
    lengths.sort();
    lengths.dedup();
    let n = 2 * cols * levels as usize;
    let pose = |x: i32, y: i32, k: i32, r: Rotation| {
        2 * (k as usize * cols + (y * nx + x) as usize) + r.code() as usize
    };
    let mut best = 0u32;
    let mut unreached = false;
    let mut dist = vec![u32::MAX; n];
    // Predecessors, kept only when the staircase is wanted.
    let track = staircase.is_some();
    let mut from = vec![u32::MAX; if track { n } else { 0 }];
    // The neediest block's climb so far: (need, its predecessors, its access pose).
    let mut neediest: Option<(u32, Vec<u32>, usize)> = None;
    let mut buckets: Vec<Vec<u32>> = Vec::new();
    for length in lengths {
        let carry = Some(length);
        dist.iter_mut().for_each(|d| *d = u32::MAX);
        from.iter_mut().for_each(|f| *f = u32::MAX);
        buckets.clear();
        buckets.push(Vec::new());
        let enter_cost = |x: i32, y: i32, k: i32, r: Rotation| -> Option<u32> {
            let cost = column_cost[k as usize * cols + (y * nx + x) as usize];
            if cost == u32::MAX {
                return None;
            }
            let p = macc_world::Pose::new(Cell::new(x, y, k), r);
            let blocked = macc_world::robot_cells(p, carry)
                .skip(1)
                .any(|c| current.is_filled(c));
            (!blocked).then_some(cost)
        };
        for c in dims.boundary_cells() {
            for r in Rotation::BOTH {
                if enter_cost(c.x, c.y, 0, r) == Some(0) {
                    let i = pose(c.x, c.y, 0, r);
                    dist[i] = 0;
                    buckets[0].push(i as u32);
                }
            }
        }
        let mut d = 0usize;
        while d < buckets.len() {
            while let Some(i) = buckets[d].pop() {
                let i = i as usize;
                if dist[i] as usize != d {
                    continue;
                }
                let r = if i.is_multiple_of(2) {
                    Rotation::AlongX
                } else {
                    Rotation::AlongY
                };
                let cell_i = (i / 2) as i32;
                let (x, y, k) = (cell_i % nx, (cell_i / nx) % ny, cell_i / (nx * ny));
                let mut relax = |j: usize, cost: u32, buckets: &mut Vec<Vec<u32>>| {
                    let nd = d as u32 + cost;
                    if nd < dist[j] {
                        dist[j] = nd;
                        if track {
                            from[j] = i as u32;
                        }
                        if buckets.len() <= nd as usize {
                            buckets.resize(nd as usize + 1, Vec::new());
                        }
                        buckets[nd as usize].push(j as u32);
                    }
                };
                let (dx, dy) = r.drive_axis();
                for s in [-1, 1] {
                    let (a, b) = (x + s * dx, y + s * dy);
                    if a < 0 || b < 0 || a >= nx || b >= ny {
                        continue;
                    }
                    for dk in -1..=1 {
                        let kk = k + dk;
                        if kk < 0 || kk >= levels {
                            continue;
                        }
                        if let Some(cost) = enter_cost(a, b, kk, r) {
                            relax(pose(a, b, kk, r), cost, &mut buckets);
                        }
                    }
                }
                let here = macc_world::Pose::new(Cell::new(x, y, k), r);
                if macc_world::turn_is_clear(current, here, carry)
                    && enter_cost(x, y, k, r.flipped()).is_some()
                {
                    relax(pose(x, y, k, r.flipped()), 0, &mut buckets);
                }
            }
            d += 1;
        }
        for b in unplaced
            .iter()
            .filter(|b| b.centre.z > 0 && b.length == length)
        {
            let cheapest = (b.goal_alternatives().flat_map(|b| b.access_locations()))
                .filter(|a| dims.contains(a.cell) && a.cell.z < levels)
                .map(|a| {
                    let i = pose(a.cell.x, a.cell.y, a.cell.z, a.rotation);
                    (dist[i], i)
                })
                .min()
                .unwrap_or((u32::MAX, 0));
            unreached |= cheapest.0 == u32::MAX;
            if cheapest.0 != u32::MAX {
                best = best.max(cheapest.0);
                if track && neediest.as_ref().is_none_or(|n| cheapest.0 > n.0) {
                    neediest = Some((cheapest.0, from.clone(), cheapest.1));
                }
            }
        }
    }
    if let (Some(out), Some((need, from, mut at))) = (staircase, neediest)
        && need > 0
    {
        loop {
            let cell_i = (at / 2) as i32;
            let (x, y, k) = (cell_i % nx, (cell_i / nx) % ny, cell_i / (nx * ny));
            let mut z = k - 1;
            while z >= 0 {
                let c = Cell::new(x, y, z);
                if support(c) {
                    break;
                }
                if !out.contains(&c) {
                    out.push(c);
                }
                if let Some((gap, a, b)) = placing(x, y, z) {
                    for kk in z - gap as i32..z {
                        let n = Cell::new(a, b, kk);
                        if !out.contains(&n) {
                            out.push(n);
                        }
                    }
                }
                z -= 1;
            }
            if from[at] == u32::MAX {
                break;
            }
            at = from[at] as usize;
        }
    }
    (best, unreached)
}
