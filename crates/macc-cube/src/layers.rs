//! The makespan-first high level: a sequence that builds the goal layer by layer, with
//! staircases several robots can use at once.
//!
//! Layer `k` is every goal cube at level `k`: the columns `R_k` whose goal is higher than `k`,
//! all `k` high when the layer starts. A cube of the layer needs a robot at height `k` on a
//! neighbour. Inside a connected part of `R_k` the columns still `k` high serve: the part is
//! peeled from its *roots* (columns next to a column `k` high outside `R_k` — a finished goal
//! column or a staircase top) by a breadth-first search, and built from the farthest columns
//! in, each from its search parent, so that every distance class can go at once. A part with
//! fewer roots than asked for gets staircases: a non-goal column next to it raised to `k`,
//! each of its cubes placed from a neighbour one lower that is raised first when none is
//! (away from the part, towards the ring), spread over the part by distance. After the last
//! layer every scaffold cube is removed, highest first.
//!
//! Every action is checked as the heightmap search checks its own (a parking column at the
//! block's level that a robot can reach from the ring before and after the action), so the
//! sequence is executable by one robot in order, or [`plan_layers`] says it is not.

use crate::heights::{Columns, UNREACHABLE};
use macc_world::BlockAction;
use std::collections::VecDeque;

/// What [`plan_layers`] builds with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LayerOptions {
    /// Roots asked for in every connected part of a layer (staircases are added while the part
    /// has fewer and a column can take one).
    pub roots: usize,
    /// Where the staircases go in the sequence.
    pub stairs: StairTiming,
}

/// Where the staircase cubes go in a layered sequence.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StairTiming {
    /// Just before the layer that needs them.
    PerLayer,
    /// All before the first goal cube, in the same order, when the sequence stays executable
    /// that way (else as [`StairTiming::PerLayer`]): robots that plan in sequence order then
    /// find them standing early, before the layers' robots walk over their columns.
    First,
}

/// A layered sequence and its single-robot trip cost, or why none was made.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum LayerOutcome {
    /// An executable sequence from the empty world to the goal.
    Solved(Vec<BlockAction>),
    /// The construction met an action no robot could do: the column and level of the cube.
    Stuck {
        /// The column index.
        column: usize,
        /// The level of the cube.
        level: u8,
    },
}

struct Builder<'a> {
    cols: &'a Columns,
    goal: &'a [u8],
    heights: Vec<u8>,
    actions: Vec<BlockAction>,
    /// Whether each action of `actions` raises a staircase.
    stair: Vec<bool>,
    /// Whether the actions being added raise a staircase.
    raising: bool,
    top: u8,
}

impl Builder<'_> {
    /// Adds (or removes) the top cube of `c` if one robot can do it now.
    fn act(&mut self, c: usize, deliver: bool) -> Result<(), (usize, u8)> {
        let z = if deliver {
            self.heights[c]
        } else {
            self.heights[c] - 1
        };
        let before = self.cols.distances(&self.heights);
        let mut after_heights = self.heights.clone();
        after_heights[c] = if deliver { z + 1 } else { z };
        let after = self.cols.distances(&after_heights);
        let ok =
            self.cols.neighbours(c).iter().any(|&n| {
                self.heights[n] == z && before[n] != UNREACHABLE && after[n] != UNREACHABLE
            });
        if !ok {
            return Err((c, z));
        }
        self.stair.push(self.raising);
        self.actions.push(if deliver {
            BlockAction::Add(self.cols.cube(c, z))
        } else {
            BlockAction::Remove(self.cols.cube(c, z))
        });
        self.heights = after_heights;
        Ok(())
    }

    /// Whether a robot can stand on `c` now.
    fn reachable(&self, c: usize) -> bool {
        self.cols.distances(&self.heights)[c] != UNREACHABLE
    }

    /// Raises the scaffold column `s` to height `k`, each cube from a neighbour one lower,
    /// raising one (the neighbour nearest the ring, away from `avoid`) where none is.
    fn raise(&mut self, s: usize, k: u8, avoid: &[bool], depth: u8) -> Result<(), (usize, u8)> {
        while self.heights[s] < k {
            let z = self.heights[s];
            let dist = self.cols.distances(&self.heights);
            let has_parking = self
                .cols
                .neighbours(s)
                .iter()
                .any(|&n| self.heights[n] == z && dist[n] != UNREACHABLE);
            if !has_parking {
                if depth == 0 {
                    return Err((s, z));
                }
                let step = self
                    .cols
                    .neighbours(s)
                    .iter()
                    .copied()
                    .filter(|&n| {
                        !avoid[n]
                            && self.goal[n] == 0
                            && !self.cols.is_ring(n)
                            && self.heights[n] < z
                    })
                    .min_by_key(|&n| (self.cols.ring_distance(n), n))
                    .ok_or((s, z))?;
                let mut avoid2 = avoid.to_vec();
                avoid2[s] = true;
                self.raise(step, z, &avoid2, depth - 1)?;
            }
            self.act(s, true)?;
        }
        Ok(())
    }
}

/// Builds the goal layer by layer (module docs).
pub fn plan_layers(cols: &Columns, goal: &[u8], options: LayerOptions) -> LayerOutcome {
    let top = u8::try_from(cols.dims().z()).unwrap_or(u8::MAX);
    let mut b = Builder {
        cols,
        goal,
        heights: vec![0; cols.len()],
        actions: Vec::new(),
        stair: Vec::new(),
        raising: false,
        top,
    };
    if let Err((column, level)) = build(&mut b, options) {
        return LayerOutcome::Stuck { column, level };
    }
    if options.stairs == StairTiming::First {
        let (stairs, rest): (Vec<_>, Vec<_>) = b
            .actions
            .iter()
            .zip(&b.stair)
            .partition(|(_, is_stair)| **is_stair);
        let moved: Vec<BlockAction> = stairs.into_iter().chain(rest).map(|(a, _)| *a).collect();
        if is_executable_in_order(cols, &moved) {
            return LayerOutcome::Solved(moved);
        }
    }
    LayerOutcome::Solved(b.actions)
}

/// Whether one robot can do `actions` in order from the empty world
/// ([`Columns::is_executable`] for each, at its block's level).
pub(crate) fn is_executable_in_order(cols: &Columns, actions: &[BlockAction]) -> bool {
    let mut h = vec![0u8; cols.len()];
    for a in actions {
        let b = a.block();
        let c = cols.index(b.centre.x, b.centre.y);
        let z = b.centre.z as u8;
        let deliver = matches!(a, BlockAction::Add(_));
        let level_ok = if deliver { h[c] == z } else { h[c] == z + 1 };
        if !level_ok || !cols.is_executable(&h, c, deliver) {
            return false;
        }
        h[c] = if deliver { z + 1 } else { z };
    }
    true
}

fn build(b: &mut Builder, options: LayerOptions) -> Result<(), (usize, u8)> {
    let cols = b.cols;
    let n = cols.len();
    let max_goal = b.goal.iter().copied().max().unwrap_or(0);
    for k in 0..max_goal {
        let in_layer: Vec<bool> = (0..n).map(|c| b.goal[c] > k).collect();
        // Connected parts of the layer.
        let mut part = vec![usize::MAX; n];
        let mut parts: Vec<Vec<usize>> = Vec::new();
        for c in 0..n {
            if !in_layer[c] || part[c] != usize::MAX {
                continue;
            }
            let id = parts.len();
            let mut members = vec![c];
            part[c] = id;
            let mut i = 0;
            while i < members.len() {
                let m = members[i];
                i += 1;
                for &q in cols.neighbours(m) {
                    if in_layer[q] && part[q] == usize::MAX {
                        part[q] = id;
                        members.push(q);
                    }
                }
            }
            parts.push(members);
        }
        let mut order: Vec<(u32, usize)> = Vec::new();
        for members in &parts {
            let is_root = |b: &Builder, c: usize| {
                cols.neighbours(c)
                    .iter()
                    .any(|&q| !in_layer[q] && b.heights[q] == k && b.reachable(q))
            };
            let mut roots: Vec<usize> =
                members.iter().copied().filter(|&c| is_root(b, c)).collect();
            // Staircases while the part has fewer roots than asked for.
            while roots.len() < options.roots.max(1) {
                let spread = |c: usize| {
                    roots
                        .iter()
                        .map(|&r| cols.manhattan(r, c))
                        .min()
                        .unwrap_or(u16::MAX)
                };
                let mut best: Option<(usize, usize)> = None;
                let mut best_key = None;
                for &c in members {
                    for &s in cols.neighbours(c) {
                        if in_layer[s] || b.goal[s] > 0 || cols.is_ring(s) || b.heights[s] > k {
                            continue;
                        }
                        let key = (
                            std::cmp::Reverse(spread(c)),
                            cols.ring_distance(s),
                            k - b.heights[s],
                            s,
                        );
                        if best_key.as_ref().is_none_or(|bk| key < *bk) {
                            best_key = Some(key);
                            best = Some((c, s));
                        }
                    }
                }
                let Some((c, s)) = best else {
                    break;
                };
                if roots.contains(&c) && !roots.is_empty() {
                    break;
                }
                b.raising = true;
                let raised = b.raise(s, k, &in_layer, b.top);
                b.raising = false;
                raised?;
                if !roots.contains(&c) {
                    roots.push(c);
                }
            }
            if roots.is_empty() {
                return Err((members[0], k));
            }
            // Breadth-first distances from the roots over the part.
            let mut dist = vec![u32::MAX; n];
            let mut queue = VecDeque::new();
            for &r in &roots {
                dist[r] = 0;
                queue.push_back(r);
            }
            while let Some(c) = queue.pop_front() {
                for &q in cols.neighbours(c) {
                    if in_layer[q] && dist[q] == u32::MAX {
                        dist[q] = dist[c] + 1;
                        queue.push_back(q);
                    }
                }
            }
            order.extend(members.iter().map(|&c| (dist[c], c)));
        }
        // Farthest first over all parts, so that each distance class can go at once.
        order.sort_by_key(|&(d, c)| (std::cmp::Reverse(d), c));
        for (_, c) in order {
            b.act(c, true)?;
        }
    }
    // Scaffolding off, highest first (each column's top), nearest the structure first.
    loop {
        let mut left: Vec<usize> = (0..n).filter(|&c| b.heights[c] > b.goal[c]).collect();
        if left.is_empty() {
            return Ok(());
        }
        left.sort_by_key(|&c| {
            (
                std::cmp::Reverse(b.heights[c]),
                std::cmp::Reverse(cols.ring_distance(c)),
                c,
            )
        });
        let mut done = false;
        for &c in &left {
            if b.act(c, false).is_ok() {
                done = true;
                break;
            }
        }
        if !done {
            let c = left[0];
            return Err((c, b.heights[c] - 1));
        }
    }
}
