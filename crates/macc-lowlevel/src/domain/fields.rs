//! Relaxed views of the worlds (surely and possibly filled cells) and their distance fields,
//! remembered per thread: the heuristics of the round searches and of trip re-planning.

use super::*;
use macc_world::motion::{OUTSIDE, move_targets};

/// The maybe-view of a world for one agent: surely and possibly filled cells.
#[derive(Clone, Debug)]
pub(crate) struct View {
    pub(crate) sure: Occupancy,
    pub(crate) poss: Occupancy,
}

impl View {
    /// [`macc_world::is_legal`] with "can stand" read in `poss` and the robot's cells in `sure`.
    pub(crate) fn legal(&self, pose: Pose, carry: Carry) -> bool {
        let c = pose.cell;
        self.sure.dims().contains(c)
            && (c.z == 0 || self.poss.is_filled(c.below()))
            && macc_world::robot_cells_clear(&self.sure, pose, carry)
    }
    pub(super) fn turn_clear(&self, pose: Pose, carry: Carry) -> bool {
        macc_world::turn_is_clear(&self.sure, pose, carry)
    }
    pub(super) fn supported(&self, b: &Block) -> bool {
        macc_world::is_supported(&self.poss, b)
    }
    /// Maybe-feasible block action (Def. 18) in this view.
    pub(super) fn feasible(&self, action: &BlockAction, present: bool) -> bool {
        let b = action.block();
        let dims = self.sure.dims();
        let above_clear = b.cells().all(|c| !self.sure.is_filled(c.above()));
        match action {
            BlockAction::Add(_) => {
                above_clear
                    && self.supported(&b)
                    && b.cells()
                        .all(|c| dims.contains(c) && !self.sure.is_filled(c))
            }
            BlockAction::Remove(_) => above_clear && present,
        }
    }
}

/// Where a relaxed distance field starts: the legal boundary poses at 1, pose indices all at
/// one distance, or pose indices each at its own.
#[derive(Clone, Copy, Debug)]
pub(crate) enum FieldFrom<'s> {
    Boundary(&'s [Pose]),
    Poses(&'s [usize], u32),
    Weighted(&'s [(usize, u32)]),
}

/// A remembered field's inputs: view, carry, and its start (`None`: the boundary, which is
/// the same for every caller of one world size).
type FieldKey = (View, Carry, u8, Option<Vec<(usize, u32)>>);

/// How many relaxed distance fields each thread keeps ([`relaxed_field`]; 4 KiB each in a
/// 10x10x5 world).
const FIELD_CACHE: usize = 128;

thread_local! {
    /// The last [`FIELD_CACHE`] fields computed on this thread, oldest first. Per thread, so
    /// that threads need no lock; the fields do not depend on the thread.
    static FIELDS: std::cell::RefCell<std::collections::VecDeque<(FieldKey, Rc<Vec<u32>>)>> =
        const { std::cell::RefCell::new(std::collections::VecDeque::new()) };
}

/// Whether a field is the only one of its view and carry, or other fields of the same view and
/// carry will follow (then they share one [`MotionGraph`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum FieldUse {
    Alone,
    Shared,
}

/// A relaxed distance field, remembered: consecutive tasks and rounds, the three plans and
/// the trips re-planned again after a change elsewhere mostly have the same relaxed views.
pub(crate) fn relaxed_field(
    dims: Dims,
    view: &View,
    carry: Carry,
    from: FieldFrom,
    usage: FieldUse,
) -> Rc<Vec<u32>> {
    let (kind, sources): (u8, Option<Vec<(usize, u32)>>) = match from {
        FieldFrom::Boundary(_) => (0, None),
        FieldFrom::Poses(p, d0) => (1, Some(p.iter().map(|&i| (i, d0)).collect())),
        FieldFrom::Weighted(w) => (2, Some(w.to_vec())),
    };
    FIELDS.with_borrow_mut(|fields| {
        let hit = fields.iter().find(|((v, c, k, s), _)| {
            *c == carry && *k == kind && *s == sources && v.sure == view.sure && v.poss == view.poss
        });
        if let Some((_, d)) = hit {
            return Rc::clone(d);
        }
        let d = Rc::new(field_of(dims, view, carry, from, usage));
        if fields.len() == FIELD_CACHE {
            fields.pop_front();
        }
        fields.push_back(((view.clone(), carry, kind, sources), Rc::clone(&d)));
        d
    })
}

/// The relaxed motion graph of one view and carry: whether each pose is legal, and its
/// neighbours (its legal moves, read from [`move_targets`], and its turn) in compressed rows. The
/// fields of one view and carry (from the depot, to the action, the heuristic) share it, so a
/// pose's legality and turn are worked out once for all of them.
struct MotionGraph {
    legal: Vec<bool>,
    offsets: Vec<u32>,
    targets: Vec<u32>,
}

impl MotionGraph {
    fn new(dims: Dims, view: &View, carry: Carry) -> Self {
        let poses = 2 * dims.cell_count();
        // The poses in index order (x fastest, then y, then z; each cell's two rotations),
        // made without dividing indices back into cells.
        let mut all_poses = Vec::with_capacity(poses);
        for z in 0..dims.z() {
            for y in 0..dims.y() {
                for x in 0..dims.x() {
                    for r in Rotation::BOTH {
                        all_poses.push(Pose::new(Cell::new(x, y, z), r));
                    }
                }
            }
        }
        let legal: Vec<bool> = all_poses.iter().map(|&p| view.legal(p, carry)).collect();
        let mut offsets = Vec::with_capacity(poses + 1);
        let mut targets = Vec::with_capacity(poses * 3);
        offsets.push(0);
        for (i, &p) in all_poses.iter().enumerate() {
            debug_assert_eq!(p.index(dims), Some(i));
            for q in move_targets(dims, p) {
                if q != OUTSIDE && legal[q as usize] {
                    targets.push(q);
                }
            }
            // The turn: the same cell, the other rotation (pose index `i ^ 1`).
            if legal[i ^ 1] && view.turn_clear(p, carry) {
                targets.push((i ^ 1) as u32);
            }
            offsets.push(targets.len() as u32);
        }
        MotionGraph {
            legal,
            offsets,
            targets,
        }
    }

    fn neighbours(&self, i: usize) -> &[u32] {
        &self.targets[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }

    /// Unit-cost distances from pose indices each at its own initial distance (buckets by
    /// distance: Dijkstra's distances, without a heap).
    fn distances(&self, sources: impl Iterator<Item = (usize, u32)>) -> Vec<u32> {
        let mut dist = vec![INF; self.legal.len()];
        let mut buckets: Vec<Vec<u32>> = Vec::new();
        for (i, d) in sources {
            if d < dist[i] {
                dist[i] = d;
                let d = d as usize;
                if buckets.len() <= d {
                    buckets.resize_with(d + 1, Vec::new);
                }
                buckets[d].push(i as u32);
            }
        }
        let mut level = 0;
        while level < buckets.len() {
            let frontier = std::mem::take(&mut buckets[level]);
            let next = level as u32 + 1;
            for &i in &frontier {
                let i = i as usize;
                if dist[i] != level as u32 {
                    continue;
                }
                for &q in self.neighbours(i) {
                    let q = q as usize;
                    if next < dist[q] {
                        dist[q] = next;
                        if buckets.len() <= next as usize {
                            buckets.resize_with(next as usize + 1, Vec::new);
                        }
                        buckets[next as usize].push(q as u32);
                    }
                }
            }
            level += 1;
        }
        dist
    }
}

/// How many motion graphs each thread keeps (about 17 KiB each in a 10x10x5 world).
const GRAPH_CACHE: usize = 64;

/// Motion graphs with their view and carry.
type GraphEntry = ((View, Carry), Rc<MotionGraph>);

thread_local! {
    /// The last [`GRAPH_CACHE`] motion graphs built on this thread, oldest first.
    static GRAPHS: std::cell::RefCell<std::collections::VecDeque<GraphEntry>> =
        const { std::cell::RefCell::new(std::collections::VecDeque::new()) };
}

fn motion_graph(dims: Dims, view: &View, carry: Carry) -> Rc<MotionGraph> {
    GRAPHS.with_borrow_mut(|graphs| {
        let hit = graphs
            .iter()
            .find(|((v, c), _)| *c == carry && v.sure == view.sure && v.poss == view.poss);
        if let Some((_, g)) = hit {
            return Rc::clone(g);
        }
        let g = Rc::new(MotionGraph::new(dims, view, carry));
        if graphs.len() == GRAPH_CACHE {
            graphs.pop_front();
        }
        graphs.push_back(((view.clone(), carry), Rc::clone(&g)));
        g
    })
}

/// Distances from the depot (enter = 1) in a relaxed view.
pub(crate) fn relaxed_bfs(dims: Dims, view: &View, carry: Carry, boundary: &[Pose]) -> Vec<u32> {
    let sources: Vec<usize> = boundary
        .iter()
        .filter(|p| view.legal(**p, carry))
        .map(|p| p.index(dims).expect("in world"))
        .collect();
    relaxed_bfs_from(dims, view, carry, &sources, 1)
}

/// Unit-cost distances from pose indices `sources`, all at distance `d0` (breadth-first; the
/// same as [`relaxed_dijkstra`] with equal initial values, faster).
pub(crate) fn relaxed_bfs_from(
    dims: Dims,
    view: &View,
    carry: Carry,
    sources: &[usize],
    d0: u32,
) -> Vec<u32> {
    let mut dist = vec![INF; 2 * dims.cell_count()];
    let mut queue = std::collections::VecDeque::new();
    for &i in sources {
        if dist[i] == INF {
            dist[i] = d0;
            queue.push_back(i);
        }
    }
    // Whether each pose is legal in the view, worked out once (0: not yet, 1: yes, 2: no).
    let mut legal = vec![0u8; dist.len()];
    let mut is_legal = |q: Pose| -> Option<usize> {
        let qi = q.index(dims)?;
        if legal[qi] == 0 {
            legal[qi] = if view.legal(q, carry) { 1 } else { 2 };
        }
        (legal[qi] == 1).then_some(qi)
    };
    while let Some(i) = queue.pop_front() {
        let d = dist[i];
        let p = Pose::from_index(dims, i);
        let mut next = [None; 7];
        let mut n = 0;
        for flat in p.drive_neighbours() {
            for dz in [0, 1, -1] {
                next[n] = is_legal(Pose::new(flat.offset(0, 0, dz), p.rotation));
                n += 1;
            }
        }
        // The turn (the same cell, the other rotation: pose index `i ^ 1`).
        if dist[i ^ 1] == INF && view.turn_clear(p, carry) {
            next[n] = is_legal(Pose::new(p.cell, p.rotation.flipped()));
        }
        for qi in next.into_iter().flatten() {
            if dist[qi] == INF {
                dist[qi] = d + 1;
                queue.push_back(qi);
            }
        }
    }
    dist
}

/// Unit-cost distances in a relaxed view: from the legal `boundary` poses at 1 (the depot's
/// distances, enter = 1), from pose indices all at one distance, or from pose indices each at
/// its own (the relaxed motion graph is symmetric, so these are also distances *to* them).
pub(super) fn field_of(
    dims: Dims,
    view: &View,
    carry: Carry,
    from: FieldFrom,
    usage: FieldUse,
) -> Vec<u32> {
    let shared = usage == FieldUse::Shared;
    // A field alone in its view is cheaper by a search that checks only the poses it reaches.
    match from {
        FieldFrom::Boundary(boundary) if !shared => {
            return relaxed_bfs(dims, view, carry, boundary);
        }
        FieldFrom::Poses(p, d0) if !shared => return relaxed_bfs_from(dims, view, carry, p, d0),
        _ => {}
    }
    let graph = motion_graph(dims, view, carry);
    match from {
        FieldFrom::Boundary(boundary) => graph.distances(
            boundary
                .iter()
                .filter_map(|p| p.index(dims))
                .filter(|&i| graph.legal[i])
                .map(|i| (i, 1)),
        ),
        FieldFrom::Poses(p, d0) => graph.distances(p.iter().map(|&i| (i, d0))),
        FieldFrom::Weighted(w) => graph.distances(w.iter().copied()),
    }
}
