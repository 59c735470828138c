//! The column staircase estimate ([`crate::HeuristicKind::Staircase`], the default): the
//! scaffold cubes still needed to reach the unplaced goal blocks, counted over columns.

use super::{EstimatedState, Heuristic, neighbours_in};
use crate::options::Focus;
use macc_world::{Block, Cell, Dims, Occupancy};

/// `n_g + n_p + 2·S` with `S` = [`staircase_scaffolds`] (every scaffold costs an ADD and a
/// REMOVE); records the staircases it counted for every focus.
#[derive(Debug, Default)]
pub struct ColumnStaircase {
    estimator: StaircaseEstimator,
}

impl Heuristic for ColumnStaircase {
    fn estimate(
        &mut self,
        state: &EstimatedState<'_>,
        staircase: Option<&mut Vec<Cell>>,
    ) -> Option<u32> {
        let s = (self.estimator).estimate(state.world, state.goal, state.unplaced, staircase)?;
        Some(state.actions_left() + 2 * s)
    }

    fn records_staircase(&self, _: Focus) -> bool {
        true
    }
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
    /// Per column, its horizontal neighbours' column indices (`u32::MAX`: none), for the world
    /// `neighbours_of`.
    neighbours: Vec<[u32; 4]>,
    neighbours_of: Option<Dims>,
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
        // Spot indices equal the cells' dense indices (x fastest, then y, then level).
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
            neighbours,
            neighbours_of,
        } = self;
        if *neighbours_of != Some(dims) {
            neighbours.clear();
            for y in 0..ny {
                for x in 0..nx {
                    let mut out = [u32::MAX; 4];
                    for (slot, (a, b)) in neighbours_in(dims, x, y).enumerate() {
                        out[slot] = (b * nx + a) as u32;
                    }
                    neighbours.push(out);
                }
            }
            *neighbours_of = Some(dims);
        }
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
        let (now_words, goal_words) = (current.words(), goal_occ.words());
        for i in 0..n {
            let filled = now_words[i >> 6] >> (i & 63) & 1 == 1;
            let in_goal = goal_words[i >> 6] >> (i & 63) & 1 == 1;
            empty_now[i] = !(filled && in_goal);
            support[i] = filled || in_goal;
        }
        let mut high: Vec<&Block> = unplaced.iter().filter(|b| b.centre.z < levels).collect();
        let mut total = 0u32;
        let levels_u = levels as usize;
        let column_costs = |cost: &mut [u32], support: &[bool], c: usize| {
            let mut below = -1i32;
            for k in 0..levels_u {
                let i = k * cols + c;
                cost[i] = if empty_now[i] {
                    (k as i32 - 1 - below) as u32
                } else {
                    u32::MAX
                };
                if support[i] {
                    below = k as i32;
                }
            }
        };
        for c in 0..cols {
            column_costs(cost, support, c);
        }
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
        let mut changed_columns: Vec<usize> = Vec::new();
        while !high.is_empty() {
            if !changed_columns.is_empty() {
                // The last staircase lowered the costs of its columns only: distances can only
                // decrease, so re-seed the spots whose cost fell and continue from them.
                changed_columns.sort_unstable();
                changed_columns.dedup();
                for &c in &changed_columns {
                    let old: Vec<u32> = (0..levels_u).map(|k| cost[k * cols + c]).collect();
                    column_costs(cost, support, c);
                    for (k, &was) in old.iter().enumerate() {
                        let j = k * cols + c;
                        let cj = cost[j];
                        if cj == u32::MAX || cj >= was {
                            continue;
                        }
                        let mut best = (u32::MAX, u32::MAX);
                        if k == 0
                            && cj == 0
                            && dims.is_boundary(Cell::new(c as i32 % nx, c as i32 / nx, 0))
                        {
                            best = (0, u32::MAX);
                        }
                        let (lo, hi) = (k.saturating_sub(1), (k + 1).min(levels_u - 1));
                        for &nc in &neighbours[c] {
                            if nc == u32::MAX {
                                continue;
                            }
                            for kk in lo..=hi {
                                let i = kk * cols + nc as usize;
                                if dist[i] != u32::MAX && dist[i] + cj < best.0 {
                                    best = (dist[i] + cj, i as u32);
                                }
                            }
                        }
                        if best.0 < dist[j] {
                            dist[j] = best.0;
                            from[j] = best.1;
                            if buckets.len() <= best.0 as usize {
                                buckets.resize(best.0 as usize + 1, Vec::new());
                            }
                            buckets[best.0 as usize].push(j as u32);
                        }
                    }
                }
                changed_columns.clear();
            }
            let mut d = 0usize;
            while d < buckets.len() {
                while let Some(i) = buckets[d].pop() {
                    let i = i as usize;
                    if dist[i] as usize != d {
                        continue;
                    }
                    let (c, k) = (i % cols, i / cols);
                    let (lo, hi) = (k.saturating_sub(1), (k + 1).min(levels_u - 1));
                    for &nc in &neighbours[c] {
                        if nc == u32::MAX {
                            continue;
                        }
                        for kk in lo..=hi {
                            let j = kk * cols + nc as usize;
                            let cj = cost[j];
                            if cj == u32::MAX {
                                continue;
                            }
                            let nd = d as u32 + cj;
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
                    (b.goal_alternatives().flat_map(|b| b.access_locations()))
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
                    changed_columns.push(c);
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

#[cfg(test)]
mod tests {
    use super::*;
    use macc_world::{BlockLength, Rotation};

    fn cube(x: i32, y: i32, z: i32) -> Block {
        Block::new(BlockLength::ONE, Rotation::AlongX, Cell::new(x, y, z))
    }

    /// Towers of three cubes with the two lower cubes placed; the estimate counts the scaffold
    /// cubes to reach each top cube.
    fn towers(at: &[(i32, i32)]) -> Option<u32> {
        let dims = Dims::new(10, 10, 4).unwrap();
        let mut current = Occupancy::empty(dims);
        let mut goal_occ = Occupancy::empty(dims);
        let mut unplaced = Vec::new();
        for &(x, y) in at {
            for z in 0..3 {
                goal_occ.set_block(&cube(x, y, z), true);
            }
            current.set_block(&cube(x, y, 0), true);
            current.set_block(&cube(x, y, 1), true);
            unplaced.push(cube(x, y, 2));
        }
        staircase_scaffolds(&current, &goal_occ, &unplaced)
    }

    #[test]
    fn a_level_two_block_needs_a_staircase_of_three_cubes() {
        // Two cubes under an access location and one step next to them.
        assert_eq!(towers(&[(4, 4)]), Some(3));
    }

    #[test]
    fn separate_high_blocks_need_separate_staircases() {
        assert_eq!(towers(&[(2, 2), (7, 7)]), Some(6));
    }

    #[test]
    fn a_walled_in_block_is_a_dead_end() {
        let dims = Dims::new(5, 5, 2).unwrap();
        // A floor cube surrounded on every side by placed goal towers of two cubes over the
        // access locations of both its rotations: nothing can reach it.
        let mut current = Occupancy::empty(dims);
        let mut goal_occ = Occupancy::empty(dims);
        let target = cube(2, 2, 0);
        goal_occ.set_block(&target, true);
        for (x, y) in [(2, 1), (2, 3), (1, 2), (3, 2)] {
            for z in 0..2 {
                current.set_block(&cube(x, y, z), true);
                goal_occ.set_block(&cube(x, y, z), true);
            }
        }
        assert_eq!(staircase_scaffolds(&current, &goal_occ, &[target]), None);
    }
}
