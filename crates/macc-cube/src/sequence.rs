//! The high level under `macc2020`: a best-first search over heightmaps whose edges are cube
//! deliveries and pick-ups, each costing its cheapest single-robot trip in the profile's
//! convention (moves to the parking column, the block action, moves back, the exit; entering is
//! free). The sum of the trip costs is what the low level's sum of costs starts from, so the
//! search minimises that rather than the number of actions.

use crate::heights::{Columns, UNREACHABLE};
use hashbrown::HashMap;
use macc_world::{Block, BlockAction};
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::time::{Duration, Instant};

/// One pass of the portfolio: a weighted best-first search with an expansion budget.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SequencePass {
    /// `f = g + weight · h`, in tenths (10 = A*).
    pub weight_tenths: u32,
    /// Most nodes the pass expands before it gives up.
    pub max_expansions: usize,
}

/// Limits and passes of [`plan_sequence`].
#[derive(Clone, Debug)]
pub struct SequenceOptions {
    /// Tried in order; every pass that finds a sequence is kept, the cheapest one wins (ties:
    /// the earlier pass).
    pub passes: Vec<SequencePass>,
    /// Wall-clock limit over all passes.
    pub time_limit: Duration,
    /// Most search nodes held at once.
    pub max_nodes: usize,
    /// Memory budget of one pass: with a node taking its heightmap (one byte per column) and
    /// about 80 bytes of bookkeeping (node, index entry, queue entries), the node limit is also
    /// at most `max_memory_bytes / (columns + 80)`.
    pub max_memory_bytes: usize,
}

impl Default for SequenceOptions {
    fn default() -> Self {
        let pass = |weight_tenths, max_expansions| SequencePass {
            weight_tenths,
            max_expansions,
        };
        Self {
            // Measured on the six MACC structures: a high weight finds a sequence within a few
            // hundred expansions; the lower weights then look for a cheaper one below it
            // (pruned by the incumbent) within small budgets.
            passes: vec![
                pass(30, 2_000),
                pass(20, 2_000),
                pass(15, 3_000),
                pass(12, 4_000),
            ],
            time_limit: Duration::from_secs(8),
            max_nodes: 4_000_000,
            max_memory_bytes: 1 << 30,
        }
    }
}

/// A found sequence.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CubeSequence {
    /// Cube deliveries and pick-ups, executable in order by one robot.
    pub actions: Vec<BlockAction>,
    /// The sum of the actions' single-robot trip costs (macc2020 convention).
    pub trip_cost: u64,
    /// Expansions of all passes run.
    pub expansions: usize,
    /// The weight of the pass that found it, in tenths.
    pub weight_tenths: u32,
}

/// How the high level ended.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SequenceOutcome {
    /// The cheapest sequence the passes find.
    Solved(CubeSequence),
    /// Some goal cube can never get a parking column (proved on the goal's own terms).
    Infeasible {
        /// Why the goal is unreachable, in words.
        reason: String,
    },
    /// No pass found a sequence within its budget, the time or the node limit.
    OutOfBudget {
        /// Expansions of all passes run.
        expansions: usize,
        /// The limit that stopped each pass, pass by pass.
        reason: String,
    },
}

/// The search problem: goal heights, per-column caps, and the columns' geometry.
struct Problem<'a> {
    cols: &'a Columns,
    goal: Vec<u8>,
    /// Highest a column may be built: its goal height for goal columns; for the others the
    /// highest scaffold that can help some goal cube (`G(g) − manhattan(c, g)`, at most
    /// `max G − 1`), 0 in the ring.
    cap: Vec<u8>,
    top: u8,
    /// Per column, `(levels + 1)` prefix sums of `2 · trip_bound(c, z)`: the bound of placing
    /// and removing a scaffold stack up to each level.
    raise_prefix: Vec<u32>,
    /// `spot_table[(c · (levels + 1) + h) · levels + k]`: the cost of standing at level `k` on
    /// column `c` when it is `h` high (see [`Problem::spot_cost`]), precomputed for every `h`.
    spot_table: Vec<u16>,
    scratch: std::cell::RefCell<Scratch>,
}

/// See [`Problem::estimates`].
#[derive(Clone, Copy, Debug)]
struct Estimates {
    guide: u32,
    bound: u32,
}

/// Reused buffers of [`Problem::scaffold_needs`].
#[derive(Default)]
struct Scratch {
    best: Vec<u16>,
    buckets: Vec<Vec<usize>>,
    /// Cost of standing at each spot (`u16::MAX`: impossible).
    spot: Vec<u16>,
}

impl<'a> Problem<'a> {
    fn new(cols: &'a Columns, goal: Vec<u8>) -> Self {
        let max_goal = goal.iter().copied().max().unwrap_or(0);
        let top = u8::try_from(cols.dims().z()).unwrap_or(u8::MAX);
        let cap = (0..cols.len())
            .map(|c| {
                if goal[c] > 0 {
                    goal[c]
                } else if cols.is_ring(c) {
                    0
                } else {
                    (0..cols.len())
                        .filter(|&g| goal[g] > 0)
                        .map(|g| i32::from(goal[g]) - i32::from(cols.manhattan(c, g)))
                        .max()
                        .unwrap_or(0)
                        .clamp(0, i32::from(max_goal.saturating_sub(1)))
                        .min(i32::from(top) - 1) as u8
                }
            })
            .collect();
        let mut problem = Self {
            cols,
            goal,
            cap,
            top,
            raise_prefix: Vec::new(),
            spot_table: Vec::new(),
            scratch: Default::default(),
        };
        let levels = usize::from(top);
        for c in 0..cols.len() {
            let mut sum = 0;
            problem.raise_prefix.push(0);
            for z in 0..levels {
                sum += 2 * problem.trip_bound(c, z as u8);
                problem.raise_prefix.push(sum);
            }
        }
        for c in 0..cols.len() {
            for h in 0..=levels {
                for k in 0..levels {
                    let cost = problem.spot_cost(c, h as u8, k as u8);
                    problem.spot_table.push(cost);
                }
            }
        }
        problem
    }

    /// The scaffold cost of standing at level `k` on column `c` when it is `h` high: free on
    /// the ring at the floor, free on a goal column between its height and its goal height
    /// (those cubes are needed anyway), the placement and removal bounds of the cubes raising a
    /// scaffold column to `k` (lowering costs removals the estimate counts already);
    /// `u16::MAX` where no robot may ever stand.
    fn spot_cost(&self, c: usize, h: u8, k: u8) -> u16 {
        let levels = usize::from(self.top);
        if self.cols.is_ring(c) {
            return if k == 0 { 0 } else { u16::MAX };
        }
        if self.goal[c] > 0 {
            return if k >= h && k <= self.goal[c] {
                0
            } else {
                u16::MAX
            };
        }
        if k > self.cap[c].max(h) {
            return u16::MAX;
        }
        let prefix = &self.raise_prefix[c * (levels + 1)..];
        let h = usize::from(h).min(levels);
        (prefix[usize::from(k).max(h)] - prefix[h]) as u16
    }

    fn is_goal(&self, h: &[u8]) -> bool {
        h == self.goal.as_slice()
    }

    /// The cheapest trip cost of the action that turns `h` into `after` at column `c` with the
    /// block at level `z`, or `None` when no parking column works before and after.
    fn trip_cost(&self, c: usize, z: u8, h: &[u8], before: &[u16], after: &[u16]) -> Option<u32> {
        self.cols
            .neighbours(c)
            .iter()
            .filter(|&&n| h[n] == z && before[n] != UNREACHABLE && after[n] != UNREACHABLE)
            .map(|&n| u32::from(before[n]) + u32::from(after[n]) + 2)
            .min()
    }

    /// Lower bound of one trip for the cube at level `z` of column `c`: the parking column is
    /// at least `ring_distance − 1` moves from the ring and at least `z` moves up, both ways,
    /// plus the block action and the exit.
    fn trip_bound(&self, c: usize, z: u8) -> u32 {
        let reach = u32::from(self.cols.ring_distance(c).saturating_sub(1)).max(u32::from(z));
        2 * reach + 2
    }

    /// The estimate of the remaining cost, or `None` for a dead end (a missing goal cube that
    /// no column can ever serve as a parking place).
    fn estimate(&self, h: &[u8]) -> Option<u32> {
        self.estimates(h).map(|e| e.guide)
    }

    /// Both estimates of the remaining cost: `guide` orders the search, `bound` is a lower bound
    /// (every remaining trip's bound plus the dearest single staircase) used to prune against
    /// an incumbent.
    fn estimates(&self, h: &[u8]) -> Option<Estimates> {
        let mut bound = 0;
        let mut needs = Vec::new();
        for (c, (&hc, &gc)) in h.iter().zip(&self.goal).enumerate() {
            if gc > 0 {
                bound += (hc..gc).map(|z| self.trip_bound(c, z)).sum::<u32>();
                needs.extend((hc..gc).map(|z| (c, z)));
            } else {
                bound += (0..hc).map(|z| self.trip_bound(c, z)).sum::<u32>();
            }
        }
        let costs = self.scaffold_needs(h, &needs)?;
        // Per column the dearest of its missing cubes; summed over columns (not admissible when
        // columns share a staircase, but much better informed than the maximum).
        let mut scaffold = 0;
        let mut dearest = 0;
        let mut i = 0;
        while i < needs.len() {
            let c = needs[i].0;
            let mut need = 0;
            while i < needs.len() && needs[i].0 == c {
                need = need.max(u32::from(costs[i]));
                i += 1;
            }
            scaffold += need;
            dearest = dearest.max(need);
        }
        Some(Estimates {
            guide: bound + scaffold,
            bound: bound + dearest,
        })
    }

    /// For each `(column, level)` of `needs`: a lower bound of the trip costs of the scaffold
    /// changes (cubes added to, and later removed from, non-goal columns) that let a robot stand
    /// on a neighbour at that level, walking from the ring over (column, level) spots whose
    /// levels differ by at most one. Goal columns may be built up to their goal height for free
    /// (those cubes are needed anyway) but never lowered; lowering a scaffold column costs its
    /// removals, which [`Problem::estimate`] counts already. `None` when some need can never be
    /// met.
    fn scaffold_needs(&self, h: &[u8], needs: &[(usize, u8)]) -> Option<Vec<u16>> {
        let levels = usize::from(self.top);
        let n = h.len();
        let answer = |best: &[u16], (c, z): (usize, u8)| -> u16 {
            self.cols
                .neighbours(c)
                .iter()
                .map(|&m| best[m * levels + usize::from(z)])
                .min()
                .unwrap_or(u16::MAX)
        };
        let mut scratch = self.scratch.borrow_mut();
        let Scratch {
            best,
            buckets,
            spot,
        } = &mut *scratch;
        best.clear();
        best.resize(n * levels, u16::MAX);
        spot.clear();
        for (c, &hc) in h.iter().enumerate() {
            let row = (c * (levels + 1) + usize::from(hc)) * levels;
            spot.extend_from_slice(&self.spot_table[row..row + levels]);
        }
        // Dial's algorithm: costs are small integers, so a bucket per cost value.
        for b in buckets.iter_mut() {
            b.clear();
        }
        if buckets.is_empty() {
            buckets.push(Vec::new());
        }
        for c in 0..n {
            if self.cols.is_ring(c) && h[c] == 0 {
                best[c * levels] = 0;
                buckets[0].push(c * levels);
            }
        }
        let mut unresolved: Vec<usize> = (0..needs.len()).collect();
        let mut d = 0usize;
        while d < buckets.len() && !unresolved.is_empty() {
            let mut i = 0;
            while i < buckets[d].len() {
                let s = buckets[d][i];
                i += 1;
                if usize::from(best[s]) != d {
                    continue;
                }
                let (c, k) = (s / levels, (s % levels) as u8);
                for &m in self.cols.neighbours(c) {
                    for k2 in [k.wrapping_sub(1), k, k + 1] {
                        if usize::from(k2) >= levels {
                            continue;
                        }
                        let extra = spot[m * levels + usize::from(k2)];
                        if extra == u16::MAX {
                            continue;
                        }
                        let nd = (d as u16).saturating_add(extra);
                        let t = m * levels + usize::from(k2);
                        if nd < best[t] {
                            best[t] = nd;
                            let nd = usize::from(nd);
                            if buckets.len() <= nd {
                                buckets.resize(nd + 1, Vec::new());
                            }
                            buckets[nd].push(t);
                        }
                    }
                }
            }
            // Every spot of cost <= d is final now: stop once every need is met.
            unresolved.retain(|&i| usize::from(answer(best, needs[i])) > d);
            if unresolved.is_empty() {
                break;
            }
            d += 1;
        }
        if !unresolved.is_empty() {
            return None;
        }
        Some(needs.iter().map(|&p| answer(best, p)).collect())
    }

    /// The actions possible from `h`: `(column, delivery?, child heights, trip cost)`.
    fn successors(&self, h: &[u8]) -> Vec<(usize, bool, Vec<u8>, u32)> {
        let before = self.cols.distances(h);
        let mut out = Vec::new();
        for c in 0..h.len() {
            if self.cols.is_ring(c) {
                continue;
            }
            let mut options = Vec::with_capacity(2);
            if h[c] < self.cap[c] && (self.goal[c] > 0 || h[c] < self.top) {
                options.push(true);
            }
            if self.goal[c] == 0 && h[c] > 0 {
                options.push(false);
            }
            for deliver in options {
                let z = if deliver { h[c] } else { h[c] - 1 };
                // Some neighbour must already stand at the block's level and be reachable.
                if !self
                    .cols
                    .neighbours(c)
                    .iter()
                    .any(|&n| h[n] == z && before[n] != UNREACHABLE)
                {
                    continue;
                }
                let mut child = h.to_vec();
                child[c] = if deliver { h[c] + 1 } else { h[c] - 1 };
                let after = self.cols.distances(&child);
                if let Some(cost) = self.trip_cost(c, z, h, &before, &after) {
                    out.push((c, deliver, child, cost));
                }
            }
        }
        out
    }
}

struct Node {
    heights: Box<[u8]>,
    parent: u32,
    /// Column and kind of the action that led here (`u32::MAX` at the root).
    column: u32,
    deliver: bool,
    g: u32,
    /// The estimate, once computed (children are queued with their parent's and evaluated
    /// when first popped: most are never popped).
    h: Option<u32>,
    closed: bool,
}

/// Plans a cube sequence from the empty world to the goal heightmap (`goal[c]` cubes on column
/// `c`, indices of [`Columns`]).
pub fn plan_sequence(cols: &Columns, goal: &[u8], options: &SequenceOptions) -> SequenceOutcome {
    let start = Instant::now();
    let problem = Problem::new(cols, goal.to_vec());
    let empty = vec![0u8; goal.len()];
    if problem.estimate(&empty).is_none() {
        return SequenceOutcome::Infeasible {
            reason: "some goal cube has no column a robot could ever stand on beside it"
                .to_string(),
        };
    }
    let mut best: Option<CubeSequence> = None;
    let mut expansions = 0;
    let mut reasons = Vec::new();
    for pass in &options.passes {
        let deadline = start + options.time_limit;
        let incumbent = best.as_ref().map(|b| b.trip_cost as u32);
        match run_pass(
            &problem,
            &empty,
            *pass,
            options
                .max_nodes
                .min(options.max_memory_bytes / (cols.len() + 80)),
            deadline,
            incumbent,
        ) {
            PassResult::Found(actions, cost, used) => {
                expansions += used;
                let better = best.as_ref().is_none_or(|b| u64::from(cost) < b.trip_cost);
                if better {
                    best = Some(CubeSequence {
                        actions,
                        trip_cost: u64::from(cost),
                        expansions: 0,
                        weight_tenths: pass.weight_tenths,
                    });
                }
            }
            PassResult::Exhausted(used, reason) => {
                expansions += used;
                reasons.push(format!("weight {}: {reason}", pass.weight_tenths));
            }
        }
        if Instant::now() >= deadline {
            break;
        }
    }
    match best {
        Some(mut s) => {
            s.expansions = expansions;
            SequenceOutcome::Solved(s)
        }
        None => SequenceOutcome::OutOfBudget {
            expansions,
            reason: reasons.join("; "),
        },
    }
}

enum PassResult {
    Found(Vec<BlockAction>, u32, usize),
    Exhausted(usize, String),
}

fn run_pass(
    problem: &Problem,
    start: &[u8],
    pass: SequencePass,
    max_nodes: usize,
    deadline: Instant,
    incumbent: Option<u32>,
) -> PassResult {
    let w = pass.weight_tenths;
    let mut nodes: Vec<Node> = Vec::new();
    let mut index: HashMap<Box<[u8]>, u32> = HashMap::new();
    // (f, deeper first, older first, node)
    let mut open: BinaryHeap<(Reverse<u64>, u32, Reverse<u32>, u32)> = BinaryHeap::new();
    let h0 = problem.estimate(start).unwrap_or(0);
    nodes.push(Node {
        heights: start.into(),
        parent: u32::MAX,
        column: u32::MAX,
        deliver: false,
        g: 0,
        h: Some(h0),
        closed: false,
    });
    index.insert(start.into(), 0);
    open.push((Reverse(u64::from(w) * u64::from(h0)), 0, Reverse(0), 0));
    let mut expansions = 0;
    while let Some((_, _, _, id)) = open.pop() {
        let id = id as usize;
        if nodes[id].closed {
            continue;
        }
        if nodes[id].h.is_none() {
            // Deferred evaluation: queue again with the real estimate.
            match problem.estimates(&nodes[id].heights) {
                None => nodes[id].closed = true,
                Some(e) => {
                    let h = e.guide;
                    nodes[id].h = Some(h);
                    let g = nodes[id].g;
                    if incumbent.is_none_or(|best| g + e.bound < best) {
                        let f = 10 * u64::from(g) + u64::from(w) * u64::from(h);
                        open.push((Reverse(f), g, Reverse(id as u32), id as u32));
                    }
                }
            }
            continue;
        }
        nodes[id].closed = true;
        if problem.is_goal(&nodes[id].heights) {
            return PassResult::Found(
                reconstruct(problem.cols, &nodes, id),
                nodes[id].g,
                expansions,
            );
        }
        if expansions >= pass.max_expansions {
            return PassResult::Exhausted(expansions, "expansion budget".to_string());
        }
        if expansions % 64 == 0 && Instant::now() >= deadline {
            return PassResult::Exhausted(expansions, "time limit".to_string());
        }
        expansions += 1;
        let g = nodes[id].g;
        let parent_h = nodes[id].h.unwrap_or(0);
        let heights = nodes[id].heights.clone();
        for (c, deliver, child, cost) in problem.successors(&heights) {
            let g2 = g + cost;
            let child: Box<[u8]> = child.into();
            let existing = index.get(&child).copied();
            if let Some(e) = existing {
                let e = e as usize;
                if nodes[e].closed || nodes[e].g <= g2 {
                    continue;
                }
            }
            if incumbent.is_some_and(|best| g2 >= best) {
                continue;
            }
            // The parent's estimate less this step's cost: a guess until the child is popped.
            let h2 = parent_h.saturating_sub(cost);
            let node = Node {
                heights: child.clone(),
                parent: id as u32,
                column: c as u32,
                deliver,
                g: g2,
                h: None,
                closed: false,
            };
            let nid = match existing {
                Some(e) => {
                    nodes[e as usize] = node;
                    e
                }
                None => {
                    if nodes.len() >= max_nodes {
                        return PassResult::Exhausted(expansions, "node limit".to_string());
                    }
                    nodes.push(node);
                    let nid = (nodes.len() - 1) as u32;
                    index.insert(child, nid);
                    nid
                }
            };
            let f = 10 * u64::from(g2) + u64::from(w) * u64::from(h2);
            open.push((Reverse(f), g2, Reverse(nid), nid));
        }
    }
    PassResult::Exhausted(expansions, "search space exhausted".to_string())
}

fn reconstruct(cols: &Columns, nodes: &[Node], mut id: usize) -> Vec<BlockAction> {
    let mut actions = Vec::new();
    while nodes[id].parent != u32::MAX {
        let node = &nodes[id];
        let parent = &nodes[node.parent as usize];
        let c = node.column as usize;
        let action = if node.deliver {
            BlockAction::Add(cols.cube(c, parent.heights[c]))
        } else {
            BlockAction::Remove(cols.cube(c, node.heights[c]))
        };
        actions.push(action);
        id = node.parent as usize;
    }
    actions.reverse();
    actions
}

/// The goal heightmap of a cube structure, indexed like [`Columns`]. The blocks must be cubes
/// in stacks (the scenario loader's support check guarantees stacks for cubes).
pub fn goal_heights(cols: &Columns, goal: &[Block]) -> Vec<u8> {
    let mut h = vec![0u8; cols.len()];
    for b in goal {
        let c = cols.index(b.centre.x, b.centre.y);
        h[c] = h[c].max(u8::try_from(b.centre.z + 1).unwrap_or(u8::MAX));
    }
    h
}
