//! Estimates of the number of abstract actions still needed.

use macc_world::{Block, Cell, Dims, Occupancy};

/// Which estimate guides the search.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HeuristicKind {
    /// `0`: plain uniform-cost search.
    Zero,
    /// The paper's: `n_g + n_p + N(N+1)` with `N` the number of distinct levels holding an unplaced
    /// goal block whose ADD is not executable now (its access locations are unreachable).
    Paper,
    /// Ours: `n_g + n_p + 2·S`, where `S` is a staircase estimate of the scaffolding still to
    /// build (see [`staircase_scaffolds`]); every scaffold costs an ADD and a REMOVE.
    Staircase,
}

/// A relaxed count of the scaffold cubes still needed to reach the unplaced goal blocks.
///
/// A robot *spot* is a column and a level `(c, k)` with the cell `(c, k)` empty now. Standing
/// there needs every cell of the column from the highest cell below `k` that is filled now or in
/// the goal (goal blocks will be there anyway and serve as steps; the floor is level `−1`) up to
/// `k − 1` filled: `cost(c, k)` cubes. Robots move between horizontally adjacent spots whose
/// levels differ by at most one, starting anywhere on the floor. A Dijkstra search over spots
/// gives `f(c, k)`, the least number of cubes along any such climb. A goal block at level `z` needs
/// `min f(a, z)` over its access locations `a`; the estimate is the largest need over the unplaced
/// goal blocks (one staircase may serve several blocks, so the largest, not the sum).
///
/// It ignores the robot's rotation, turning squares and carried block, and counts a column's
/// cubes again when a climb passes it twice.
pub fn staircase_scaffolds(current: &Occupancy, goal_occ: &Occupancy, unplaced: &[Block]) -> u32 {
    let top = unplaced.iter().map(|b| b.centre.z).max().unwrap_or(0);
    if top <= 0 {
        return 0;
    }
    let dims = current.dims();
    let (nx, ny) = (dims.x(), dims.y());
    let levels = (top + 1).min(dims.z());
    let spot = |x: i32, y: i32, k: i32| ((k * ny + y) * nx + x) as usize;
    let n = (nx * ny * levels) as usize;
    // cost of standing at each spot, u32::MAX where the cell is filled now.
    let mut cost = vec![u32::MAX; n];
    for x in 0..nx {
        for y in 0..ny {
            let mut below = -1; // highest level filled now or in the goal, under the current k
            for k in 0..levels {
                let c = Cell::new(x, y, k);
                if !current.is_filled(c) {
                    cost[spot(x, y, k)] = (k - 1 - below) as u32;
                }
                if current.is_filled(c) || goal_occ.is_filled(c) {
                    below = k;
                }
            }
        }
    }
    // Dijkstra with a bucket queue (costs are small integers).
    let mut dist = vec![u32::MAX; n];
    let mut buckets: Vec<Vec<u32>> = vec![Vec::new()];
    for x in 0..nx {
        for y in 0..ny {
            let i = spot(x, y, 0);
            if cost[i] == 0 {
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
            let (x, y, k) = ((i as i32) % nx, (i as i32 / nx) % ny, i as i32 / (nx * ny));
            for (a, b) in neighbours(dims, x, y) {
                for dk in -1..=1 {
                    let kk = k + dk;
                    if kk < 0 || kk >= levels {
                        continue;
                    }
                    let j = spot(a, b, kk);
                    if cost[j] == u32::MAX {
                        continue;
                    }
                    let nd = d as u32 + cost[j];
                    if nd < dist[j] {
                        dist[j] = nd;
                        if buckets.len() <= nd as usize {
                            buckets.resize(nd as usize + 1, Vec::new());
                        }
                        buckets[nd as usize].push(j as u32);
                    }
                }
            }
        }
        d += 1;
    }
    let mut best = 0u32;
    for b in unplaced.iter().filter(|b| b.centre.z > 0) {
        let cheapest = b
            .access_locations()
            .iter()
            .filter(|a| dims.contains(a.cell) && a.cell.z < levels)
            .map(|a| dist[spot(a.cell.x, a.cell.y, a.cell.z)])
            .min()
            .unwrap_or(u32::MAX);
        if cheapest != u32::MAX {
            best = best.max(cheapest);
        }
    }
    best
}
fn neighbours(dims: Dims, x: i32, y: i32) -> impl Iterator<Item = (i32, i32)> {
    [(1, 0), (-1, 0), (0, 1), (0, -1)]
        .into_iter()
        .map(move |(dx, dy)| (x + dx, y + dy))
        .filter(move |&(a, b)| a >= 0 && b >= 0 && a < dims.x() && b < dims.y())
}
