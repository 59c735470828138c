//! Estimates of the number of abstract actions still needed.

use macc_world::{Block, Cell, Dims, Occupancy, Rotation};

/// Which estimate guides the search.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HeuristicKind {
    /// `0`: plain uniform-cost search.
    Zero,
    /// The paper's: `n_g + n_p + N(N+1)` with `N` the number of distinct levels holding an unplaced
    /// goal block whose ADD is not executable now (its access locations are unreachable).
    Paper,
    /// `n_g + n_p + 2·S`, where `S` is a column staircase estimate of the scaffolding still to
    /// build (see [`staircase_scaffolds`]); every scaffold costs an ADD and a REMOVE.
    Staircase,
    /// Ours, the default: as `Staircase`, with the climb over robot poses that respects driving
    /// axes, turning squares and carried blocks ([`pose_staircase_scaffolds`]).
    PoseStaircase,
}

/// A relaxed count of the scaffold cubes still needed to reach the unplaced goal blocks.
///
/// A robot *spot* is a column and a level `(c, k)` with the cell `(c, k)` empty now. Standing
/// there needs every cell of the column from the highest cell below `k` that is filled (now, in
/// the goal, or by a staircase already counted) up to `k − 1` filled: `cost(c, k)` cubes. Robots
/// move between horizontally adjacent spots whose levels differ by at most one, entering at the
/// boundary; spots are blocked only by placed goal blocks (scaffolds can be taken away). A
/// Dijkstra search over spots gives the cheapest climb to every spot; a goal block
/// at level `z` needs the cheapest climb to one of its access locations.
///
/// Blocks are served greedily: the block with the largest need gets its cheapest staircase, whose
/// cubes then count as present, and the others are re-estimated, until no block needs more. The
/// estimate is the total: separate high blocks need separate staircases, and a shared staircase
/// is counted once. It ignores the robot's rotation, turning squares and carried block. A block
/// that cannot be reached even so is walled in for good: the estimate is `None` (a dead end).
pub fn staircase_scaffolds(
    current: &Occupancy,
    goal_occ: &Occupancy,
    unplaced: &[Block],
) -> Option<u32> {
    StaircaseEstimator::default().estimate(current, goal_occ, unplaced, None)
}

/// [`staircase_scaffolds`] with its buffers kept between calls, and optionally the cells of the
/// staircases it counted (the scaffold cells that would serve the unplaced blocks).
#[derive(Debug, Default)]
pub struct StaircaseEstimator {
    support: Vec<bool>,
    empty_now: Vec<bool>,
    cost: Vec<u32>,
    dist: Vec<u32>,
    from: Vec<u32>,
    buckets: Vec<Vec<u32>>,
}

impl StaircaseEstimator {
    /// The estimate, or `None` when some unplaced goal block cannot be reached even in this
    /// relaxation (walled in by placed goal blocks, which stay forever): a dead end.
    pub fn estimate(
        &mut self,
        current: &Occupancy,
        goal_occ: &Occupancy,
        unplaced: &[Block],
        mut staircase: Option<&mut Vec<Cell>>,
    ) -> Option<u32> {
        let top = unplaced.iter().map(|b| b.centre.z).max().unwrap_or(0);
        let dims = current.dims();
        let (nx, ny) = (dims.x(), dims.y());
        let levels = (top + 1).min(dims.z());
        let cols = (nx * ny) as usize;
        let spot = |x: i32, y: i32, k: i32| k as usize * cols + (y * nx + x) as usize;
        let n = cols * levels as usize;
        // Spots are blocked only by placed goal blocks (scaffolds can be taken away); cells count as
        // present for support: now, in the goal, or on a counted staircase.
        let Self {
            support,
            empty_now,
            cost,
            dist,
            from,
            buckets,
        } = self;
        support.clear();
        support.resize(n, false);
        empty_now.clear();
        empty_now.resize(n, false);
        cost.clear();
        cost.resize(n, u32::MAX);
        dist.clear();
        dist.resize(n, u32::MAX);
        from.clear();
        from.resize(n, u32::MAX);
        for k in 0..levels {
            for y in 0..ny {
                for x in 0..nx {
                    let c = Cell::new(x, y, k);
                    let i = spot(x, y, k);
                    let filled = current.is_filled(c);
                    empty_now[i] = !(filled && goal_occ.is_filled(c));
                    support[i] = filled || goal_occ.is_filled(c);
                }
            }
        }
        let mut high: Vec<&Block> = unplaced.iter().filter(|b| b.centre.z < levels).collect();
        let mut total = 0u32;
        while !high.is_empty() {
            for x in 0..nx {
                for y in 0..ny {
                    let mut below = -1;
                    for k in 0..levels {
                        let i = spot(x, y, k);
                        cost[i] = if empty_now[i] {
                            (k - 1 - below) as u32
                        } else {
                            u32::MAX
                        };
                        if support[i] {
                            below = k;
                        }
                    }
                }
            }
            dist.iter_mut().for_each(|d| *d = u32::MAX);
            buckets.iter_mut().for_each(Vec::clear);
            if buckets.is_empty() {
                buckets.push(Vec::new());
            }
            // Robots enter at the boundary.
            for c in dims.boundary_cells() {
                let i = spot(c.x, c.y, 0);
                if cost[i] == 0 {
                    dist[i] = 0;
                    from[i] = u32::MAX;
                    buckets[0].push(i as u32);
                }
            }
            let mut d = 0usize;
            while d < buckets.len() {
                while let Some(i) = buckets[d].pop() {
                    let i = i as usize;
                    if dist[i] as usize != d {
                        continue;
                    }
                    let (x, y, k) = (
                        (i % cols) as i32 % nx,
                        (i % cols) as i32 / nx,
                        (i / cols) as i32,
                    );
                    for (a, b) in neighbours(dims, x, y) {
                        for kk in (k - 1).max(0)..=(k + 1).min(levels - 1) {
                            let j = spot(a, b, kk);
                            if cost[j] == u32::MAX {
                                continue;
                            }
                            let nd = d as u32 + cost[j];
                            if nd < dist[j] {
                                dist[j] = nd;
                                from[j] = i as u32;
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
            // The neediest block, and the access spot of its cheapest climb.
            let needs: Vec<(u32, usize)> = high
                .iter()
                .map(|b| {
                    b.access_locations()
                        .iter()
                        .filter(|a| dims.contains(a.cell))
                        .map(|a| {
                            let i = spot(a.cell.x, a.cell.y, a.cell.z);
                            (dist[i], i)
                        })
                        .min()
                        .unwrap_or((u32::MAX, 0))
                })
                .collect();
            if needs.iter().any(|n| n.0 == u32::MAX) {
                return None;
            }
            let worst = (0..high.len()).max_by_key(|&i| (needs[i].0, std::cmp::Reverse(i)));
            let Some(w) = worst else { break };
            let (need, mut at) = needs[w];
            if need == 0 {
                break;
            }
            total += need;
            // Count the staircase's cubes as present from now on.
            loop {
                let (k, c) = ((at / cols) as i32, at % cols);
                let mut z = k - 1;
                while z >= 0 && !support[z as usize * cols + c] {
                    support[z as usize * cols + c] = true;
                    if let Some(out) = staircase.as_deref_mut()
                        && !current.is_filled(Cell::new(c as i32 % nx, c as i32 / nx, z))
                    {
                        out.push(Cell::new(c as i32 % nx, c as i32 / nx, z));
                    }
                    z -= 1;
                }
                if from[at] == u32::MAX {
                    break;
                }
                at = from[at] as usize;
            }
            high.remove(w);
        }
        Some(total)
    }
}

/// Like [`staircase_scaffolds`], but over robot poses: the climb respects the driving axis, the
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
    let top = unplaced.iter().map(|b| b.centre.z).max().unwrap_or(0);
    if top <= 0 {
        return 0;
    }
    let dims = current.dims();
    let (nx, ny) = (dims.x(), dims.y());
    let levels = (top + 1).min(dims.z());
    let cols = (nx * ny) as usize;
    // below[k][col]: the highest level < k filled now or in the goal (−1 for the floor).
    let mut column_cost = vec![u32::MAX; cols * levels as usize];
    for x in 0..nx {
        for y in 0..ny {
            let mut below = -1;
            for k in 0..levels {
                let c = Cell::new(x, y, k);
                if !current.is_filled(c) {
                    column_cost[k as usize * cols + (y * nx + x) as usize] = (k - 1 - below) as u32;
                }
                if current.is_filled(c) || goal_occ.is_filled(c) {
                    below = k;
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
    let mut dist = vec![u32::MAX; n];
    let mut buckets: Vec<Vec<u32>> = Vec::new();
    for length in lengths {
        let carry = Some(length);
        dist.iter_mut().for_each(|d| *d = u32::MAX);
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
            let cheapest = b
                .access_locations()
                .iter()
                .filter(|a| dims.contains(a.cell) && a.cell.z < levels)
                .map(|a| dist[pose(a.cell.x, a.cell.y, a.cell.z, a.rotation)])
                .min()
                .unwrap_or(u32::MAX);
            if cheapest != u32::MAX {
                best = best.max(cheapest);
            }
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
