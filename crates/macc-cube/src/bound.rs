//! A lower bound of the makespan under `macc2020`: the earliest conceivable time of every
//! placement and of every robot position, from a relaxation that keeps only what a cube and a
//! robot need to get anywhere (the staircase below them) and forgets every other robot.
//!
//! # The relaxation
//!
//! For a column `q` and a height `k` let `a(q, k)` be a lower bound of the first time any robot
//! stands on `q` at height `k`, and for a non-ring column `c` and a level `z` let `e(c, z)` be a
//! lower bound of the first step at which the cube at level `z` of `c` is placed. In every valid
//! plan from the empty world (robots at the depot at time 0) the first such times satisfy:
//!
//! 1. a robot on a ring column at height 0 entered at step 0 or later, so `a(ring, 0) ≥ 1`;
//!    ring columns never hold a cube (no other height there);
//! 2. a robot stands on `q` at height `k ≥ 1` only on the cube at level `k − 1` of `q`; it
//!    got there by a move whose end state is legal in the world before the step too, so that
//!    cube was placed at least two steps before: `a(q, k) ≥ e(q, k − 1) + 2`;
//! 3. a robot first at `(q, k)` at time `t` came there by entering (1) or by a move at step
//!    `t − 1` from a four-neighbour `q'` at height `k' ∈ {k − 1, k, k + 1}` (a column's height
//!    never changes under a robot standing on it: placing or picking up needs the cell above
//!    the block empty), so `a(q, k) ≥ 1 + min a(q', k')` over those;
//! 4. the cube at level `z` of `c` is placed by a robot standing at height `z` on a
//!    four-neighbour `p` of `c` (the profile's access locations), on a column `c` of height
//!    `z`: `e(c, z) ≥ min_p a(p, z)`, and for `z ≥ 1`, `e(c, z) ≥ e(c, z − 1) + 1`.
//!
//! So the true first times are a pre-fixpoint (`x ≥ f(x)`) of the monotone map `f` whose
//! right-hand sides are these inequalities, over the naturals with infinity (a position never
//! reached). Every pre-fixpoint lies above the least fixpoint, and the Kleene iterates
//! `f⁰(0) ≤ f¹(0) ≤ …` from all zeros lie below it (by induction: `fⁿ(0) ≤ fⁿ(lfp) = lfp`), so
//! every iterate — in particular the one where the iteration stops, stable or not — is a lower
//! bound of the true first times.
//!
//! # The makespan bound
//!
//! Every goal cube `(c, z)` is placed (for the last time) at some step `s` by a robot standing
//! at height `z` on a neighbour `p` of `c`, so `s ≥ max(e(c, z), a(p, z))`. After a block
//! action at step `s'` a robot `m` moves from the ring at the floor needs `m + 1` more steps
//! (the moves, then the `exit` after which the makespan is counted): the makespan is at least
//! `s' + 2 + m`. Three robots give such bounds:
//! - the placing robot, on `p` at height `z`: `m ≥ max(z, ring_distance(p))`;
//! - if `p` is to be higher in the goal (`goal(p) > z`), the robot placing the cube at level
//!   `z` of `p`, which can come only after the first robot has stepped off `p` (the cell above
//!   a handled block must be empty), at step `s + 2` or later, from a neighbour of `p`:
//!   `m ≥ max(z, ring_distance(p) − 1)`;
//! - if `p` is to be lower (`goal(p) < z`: its cube at level `z − 1` is scaffolding), the robot
//!   removing that cube, likewise at step `s + 2` or later: `m ≥ max(z − 1, ring_distance(p) − 1)`.
//!
//! The bound of `(c, z)` is the least over its neighbours `p` of the largest of these, and the
//! makespan bound is the largest over the goal cubes (0 for an empty goal). Every robot but
//! these few, and every conflict between robots, only adds to it.

use crate::heights::Columns;

/// The relaxation's first times ([module docs](self)): `a(q, k)` and `e(c, z)` for every column
/// and height below the world's top.
#[derive(Clone, Debug)]
pub struct EarliestTimes {
    levels: usize,
    /// `a[q · levels + k]`.
    stand: Vec<u32>,
    /// `e[c · levels + z]` (`UNREACHED` on the ring).
    place: Vec<u32>,
}

/// A first time the iteration never reached (the position is impossible in the relaxation).
const UNREACHED: u32 = u32::MAX / 4;

impl EarliestTimes {
    /// Iterates the relaxation from zero (in place, which keeps every iterate below the least
    /// fixpoint too) until it is stable, at most `2 · columns · levels + 5` rounds. A finite
    /// least-fixpoint value is derived along a chain of distinct positions, each adding at most
    /// one, so it is at most `2 · columns · levels + 1`: values above the cap are infinite.
    pub fn new(cols: &Columns) -> Self {
        let levels = usize::try_from(cols.dims().z()).unwrap_or(0);
        let n = cols.len();
        let mut stand = vec![0u32; n * levels];
        let mut place = vec![0u32; n * levels];
        let cap = (2 * n * levels + 4) as u32;
        let bounded = |v: u32| if v > cap { UNREACHED } else { v };
        for _ in 0..=(2 * n * levels + 4) {
            let mut changed = false;
            for q in 0..n {
                for k in 0..levels {
                    let v = if cols.is_ring(q) {
                        if k == 0 { 1 } else { UNREACHED }
                    } else {
                        let mut from = UNREACHED;
                        for &m in cols.neighbours(q) {
                            for k2 in k.saturating_sub(1)..=(k + 1).min(levels - 1) {
                                from = from.min(stand[m * levels + k2].saturating_add(1));
                            }
                        }
                        let below = if k == 0 {
                            0
                        } else {
                            place[q * levels + k - 1].saturating_add(2)
                        };
                        bounded(from.max(below))
                    };
                    if v != stand[q * levels + k] {
                        stand[q * levels + k] = v;
                        changed = true;
                    }
                }
            }
            for c in 0..n {
                for z in 0..levels {
                    let v = if cols.is_ring(c) {
                        UNREACHED
                    } else {
                        let park = cols
                            .neighbours(c)
                            .iter()
                            .map(|&p| stand[p * levels + z])
                            .min()
                            .unwrap_or(UNREACHED);
                        let below = if z == 0 {
                            0
                        } else {
                            place[c * levels + z - 1].saturating_add(1)
                        };
                        bounded(park.max(below))
                    };
                    if v != place[c * levels + z] {
                        place[c * levels + z] = v;
                        changed = true;
                    }
                }
            }
            if !changed {
                break;
            }
        }
        Self {
            levels,
            stand,
            place,
        }
    }

    /// The earliest step at which the cube at level `z` of column `c` can be placed, or `None`
    /// where the relaxation never places it.
    pub fn placement(&self, c: usize, z: u8) -> Option<u32> {
        if usize::from(z) >= self.levels {
            return None;
        }
        let v = *self.place.get(c * self.levels + usize::from(z))?;
        (v < UNREACHED).then_some(v)
    }

    /// The earliest time a robot can stand on column `q` at height `k`, or `None` where the
    /// relaxation never gets one there.
    pub fn standing(&self, q: usize, k: u8) -> Option<u32> {
        if usize::from(k) >= self.levels {
            return None;
        }
        let v = *self.stand.get(q * self.levels + usize::from(k))?;
        (v < UNREACHED).then_some(v)
    }
}

/// The makespan bound of the [module docs](self) for the goal heights `goal` (indexed like
/// [`Columns`]), or `None` when some goal cube is never placed in the relaxation (the goal is
/// infeasible).
pub fn makespan_lower_bound(cols: &Columns, goal: &[u8]) -> Option<u64> {
    let times = EarliestTimes::new(cols);
    let mut bound = 0u32;
    for (c, &g) in goal.iter().enumerate() {
        for z in 0..g {
            let e = times.placement(c, z)?;
            let mut best: Option<u32> = None;
            for &p in cols.neighbours(c) {
                let Some(stand) = times.standing(p, z) else {
                    continue;
                };
                let s = e.max(stand);
                let dp = u32::from(cols.ring_distance(p));
                let z32 = u32::from(z);
                let own = z32.max(dp);
                let after = match goal[p].cmp(&z) {
                    std::cmp::Ordering::Greater => 2 + z32.max(dp.saturating_sub(1)),
                    std::cmp::Ordering::Less => 2 + (z32 - 1).max(dp.saturating_sub(1)),
                    std::cmp::Ordering::Equal => 0,
                };
                let v = s + 2 + own.max(after);
                best = Some(best.map_or(v, |b| b.min(v)));
            }
            bound = bound.max(best?);
        }
    }
    Some(u64::from(bound))
}

#[cfg(test)]
mod tests {
    use super::*;
    use macc_world::Dims;

    fn one_column(height: u8) -> (Columns, Vec<u8>) {
        let cols = Columns::new(Dims::new(7, 7, i64::from(height) + 1).unwrap());
        let mut goal = vec![0; cols.len()];
        goal[cols.index(3, 3)] = height;
        (cols, goal)
    }

    #[test]
    fn one_cube_three_columns_in_is_seven_steps() {
        // Enter at step 0, two moves, the place at step 3, two moves back, the exit at step 6.
        let (cols, goal) = one_column(1);
        let times = EarliestTimes::new(&cols);
        assert_eq!(times.standing(cols.index(0, 3), 0), Some(1));
        assert_eq!(times.standing(cols.index(2, 3), 0), Some(3));
        assert_eq!(times.placement(cols.index(3, 3), 0), Some(3));
        assert_eq!(makespan_lower_bound(&cols, &goal), Some(7));
    }

    #[test]
    fn a_tower_of_three_waits_for_its_staircase() {
        // By hand: a level-1 spot two columns in is first stood on at time 4 (its cube placed
        // at step 2), the tower's second cube at step 4; a level-2 spot next to the tower at
        // time 5, the top cube at step 5; then the scaffold below that spot is removed from a
        // neighbour at level 1, one column further out, at step 7 or later: 7 + 2 + 1 = 10.
        let (cols, goal) = one_column(3);
        let times = EarliestTimes::new(&cols);
        let tower = cols.index(3, 3);
        assert_eq!(times.placement(tower, 0), Some(3));
        assert_eq!(times.placement(tower, 1), Some(4));
        assert_eq!(times.standing(cols.index(2, 3), 1), Some(4));
        assert_eq!(times.standing(cols.index(2, 3), 2), Some(5));
        assert_eq!(times.placement(tower, 2), Some(5));
        assert_eq!(makespan_lower_bound(&cols, &goal), Some(10));
    }

    #[test]
    fn the_ring_holds_no_cube_and_an_empty_goal_costs_nothing() {
        let (cols, goal) = one_column(1);
        let goal: Vec<u8> = goal.iter().map(|_| 0).collect();
        let times = EarliestTimes::new(&cols);
        assert_eq!(times.placement(cols.index(0, 3), 0), None);
        assert_eq!(times.standing(cols.index(0, 3), 1), None);
        assert_eq!(makespan_lower_bound(&cols, &goal), Some(0));
    }
}
