//! Reachability of robot poses from the depot, for one carried length, maintained
//! incrementally as blocks appear and disappear.
//!
//! A [`ReachForest`] is a spanning forest of the poses reachable from the depot: every reachable
//! pose has a parent (a neighbouring pose, or the depot for an entry pose at a boundary cell).
//! After a block action changes cells `K`, [`ReachForest::updated`] repairs the forest locally:
//!
//! 1. Only poses near `K` can change legality or lose a turning edge (the *affected* poses: the
//!    cells of `K`, the cells on top of them, and the `(2h+1)²` square one level below each cell
//!    of `K`, which holds every pose whose carried block or turning square reaches into `K`).
//! 2. Affected poses of the forest that became illegal, or whose edge to their parent broke, are
//!    cut; everything hanging below them is orphaned.
//! 3. Orphans and affected poses that are legal now are re-attached when they touch the kept
//!    forest, and a breadth-first search grows the forest from every re-attached pose, which also
//!    reaches regions the change opened up.
//!
//! The result answers exactly as a breadth-first search from scratch (property-tested): any
//! reachable pose outside the kept forest has, on its path from the depot, a first pose outside
//! it, and that pose is an orphan or an affected pose next to the kept forest.

use macc_world::{
    Carry, Cell, Dims, Occupancy, Pose, entry_poses, is_legal, motions, turn_is_clear,
};

const NONE: u32 = u32::MAX;
const DEPOT: u32 = u32::MAX - 1;

/// The poses reachable from the depot while carrying `carry`, with a spanning forest.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ReachForest {
    dims: Dims,
    carry: Carry,
    /// Per pose index: its parent pose index, [`DEPOT`] for entry poses, [`NONE`] if unreachable.
    parent: Vec<u32>,
}

/// Scratch space reused between queries, so that queries allocate nothing.
#[derive(Debug, Default)]
pub struct ReachScratch {
    stamp: Vec<u32>,
    generation: u32,
    pub(crate) queue: Vec<u32>,
    status: Vec<u8>,
}

impl ReachScratch {
    /// Starts a query over `n` poses: nothing marked, the queue empty.
    pub(crate) fn begin(&mut self, n: usize) {
        if self.stamp.len() != n {
            self.stamp = vec![0; n];
            self.generation = 0;
        }
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.stamp.iter_mut().for_each(|s| *s = 0);
            self.generation = 1;
        }
        self.queue.clear();
    }

    /// Marks pose `i`; `false` when it was marked already in this query.
    pub(crate) fn mark(&mut self, i: usize) -> bool {
        if self.stamp[i] == self.generation {
            false
        } else {
            self.stamp[i] = self.generation;
            true
        }
    }
}

impl ReachForest {
    /// Breadth-first search from the depot.
    pub fn from_scratch(occ: &Occupancy, carry: Carry) -> Self {
        let dims = occ.dims();
        let mut parent = vec![NONE; 2 * dims.cell_count()];
        let mut queue = Vec::new();
        for p in entry_poses(occ, carry) {
            let i = p.index(dims).expect("entry poses lie in the world");
            parent[i] = DEPOT;
            queue.push(i as u32);
        }
        let mut head = 0;
        while head < queue.len() {
            let pi = queue[head] as usize;
            head += 1;
            for (_, q) in motions(occ, Pose::from_index(dims, pi), carry) {
                let qi = q.index(dims).expect("legal poses lie in the world");
                if parent[qi] == NONE {
                    parent[qi] = pi as u32;
                    queue.push(qi as u32);
                }
            }
        }
        Self {
            dims,
            carry,
            parent,
        }
    }

    /// What the robots of this forest carry.
    pub fn carry(&self) -> Carry {
        self.carry
    }

    /// The world's size.
    pub fn dims(&self) -> Dims {
        self.dims
    }

    /// The pose is reachable from the depot (and back: motions are reversible).
    #[inline]
    pub fn contains(&self, pose: Pose) -> bool {
        pose.index(self.dims)
            .is_some_and(|i| self.parent[i] != NONE)
    }

    /// Number of reachable poses.
    pub fn len(&self) -> usize {
        self.parent.iter().filter(|&&p| p != NONE).count()
    }

    /// No pose is reachable.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The reachable poses as a bit vector over pose indices (for comparisons in tests).
    pub fn reachable_indices(&self) -> Vec<bool> {
        self.parent.iter().map(|&p| p != NONE).collect()
    }

    /// Whether the edge from pose `i` to its parent is still usable in `occ`, given that both
    /// endpoints are legal there. Moves need only legal endpoints; a turn needs its square.
    fn edge_ok(&self, occ: &Occupancy, i: usize) -> bool {
        let p = self.parent[i];
        if p == DEPOT || p == NONE {
            return true;
        }
        let (a, b) = (
            Pose::from_index(self.dims, i),
            Pose::from_index(self.dims, p as usize),
        );
        a.cell != b.cell || turn_is_clear(occ, b, self.carry)
    }

    /// Whether `pose` is reachable in `occ` (the world after changing cells `changed`), given that
    /// `self` is the forest of the world before. First follows the forest's path to the depot; if
    /// the change broke it, searches `occ` from `pose` until it meets the depot or an intact path.
    pub fn reachable_after(
        &self,
        occ: &Occupancy,
        changed: &[Cell],
        pose: Pose,
        scratch: &mut ReachScratch,
    ) -> bool {
        if !is_legal(occ, pose, self.carry) {
            return false;
        }
        let dims = self.dims;
        let n = self.parent.len();
        scratch.begin(n);
        let start = pose.index(dims).expect("legal poses lie in the world");
        scratch.mark(start);
        scratch.queue.push(start as u32);
        let mut head = 0;
        while head < scratch.queue.len() {
            let pi = scratch.queue[head] as usize;
            head += 1;
            if self.path_intact(occ, changed, pi) {
                return true;
            }
            let p = Pose::from_index(dims, pi);
            if dims.is_boundary(p.cell) {
                // A legal boundary pose is an entry pose.
                return true;
            }
            for (_, q) in motions(occ, p, self.carry) {
                let qi = q.index(dims).expect("legal poses lie in the world");
                if scratch.mark(qi) {
                    scratch.queue.push(qi as u32);
                }
            }
        }
        false
    }

    /// The forest's path from pose `i` to the depot exists and is still valid in `occ`.
    fn path_intact(&self, occ: &Occupancy, changed: &[Cell], mut i: usize) -> bool {
        if self.parent[i] == NONE {
            return false;
        }
        loop {
            let pose = Pose::from_index(self.dims, i);
            if near_change(pose.cell, changed, self.carry)
                && (!is_legal(occ, pose, self.carry) || !self.edge_ok(occ, i))
            {
                return false;
            }
            match self.parent[i] {
                DEPOT => return true,
                p => i = p as usize,
            }
        }
    }

    /// The forest of the world `occ`, which differs from this forest's world in the cells
    /// `changed` only.
    pub fn updated(
        &self,
        occ: &Occupancy,
        changed: &[Cell],
        scratch: &mut ReachScratch,
    ) -> ReachForest {
        let dims = self.dims;
        let n = self.parent.len();
        let affected = affected_poses(dims, changed, self.carry);

        // Cut: affected forest poses that are illegal now or lost the edge to their parent.
        let mut next = self.clone();
        let mut cut_any = false;
        scratch.status.clear();
        scratch.status.resize(n, 0); // 0 unknown, 1 kept, 2 orphaned
        for &i in &affected {
            if self.parent[i] != NONE {
                let pose = Pose::from_index(dims, i);
                if !is_legal(occ, pose, self.carry) || !self.edge_ok(occ, i) {
                    scratch.status[i] = 2;
                    cut_any = true;
                }
            }
        }
        let mut candidates: Vec<usize> = Vec::new();
        if cut_any {
            // Orphan every pose whose path to the depot runs through a cut pose.
            let mut chain = Vec::new();
            for start in 0..n {
                if self.parent[start] == NONE || scratch.status[start] != 0 {
                    continue;
                }
                let mut i = start;
                let verdict = loop {
                    if scratch.status[i] != 0 {
                        break scratch.status[i];
                    }
                    chain.push(i);
                    match self.parent[i] {
                        DEPOT => break 1,
                        p => i = p as usize,
                    }
                };
                for j in chain.drain(..) {
                    scratch.status[j] = verdict;
                }
            }
            for i in 0..n {
                if scratch.status[i] == 2 {
                    next.parent[i] = NONE;
                    candidates.push(i);
                }
            }
        }
        candidates.extend(affected.iter().copied().filter(|&i| next.parent[i] == NONE));
        candidates.sort_unstable();
        candidates.dedup();

        // Re-attach candidates that touch the kept forest, then grow from them.
        let mut queue: Vec<u32> = Vec::new();
        for &i in &candidates {
            if next.parent[i] != NONE {
                continue;
            }
            let pose = Pose::from_index(dims, i);
            if !is_legal(occ, pose, self.carry) {
                continue;
            }
            let attach = if dims.is_boundary(pose.cell) {
                Some(DEPOT)
            } else {
                motions(occ, pose, self.carry)
                    .map(|(_, q)| q.index(dims).expect("legal") as u32)
                    .find(|&qi| next.parent[qi as usize] != NONE)
            };
            if let Some(p) = attach {
                next.parent[i] = p;
                queue.push(i as u32);
            }
        }
        let mut head = 0;
        while head < queue.len() {
            let pi = queue[head] as usize;
            head += 1;
            for (_, q) in motions(occ, Pose::from_index(dims, pi), self.carry) {
                let qi = q.index(dims).expect("legal poses lie in the world");
                if next.parent[qi] == NONE {
                    next.parent[qi] = if dims.is_boundary(q.cell) {
                        DEPOT
                    } else {
                        pi as u32
                    };
                    queue.push(qi as u32);
                }
            }
        }
        next
    }
}

/// Whether a pose at `cell` can be influenced by a change of the cells `changed` (its own cell,
/// the cell below it, its carried cells or its turning square).
fn near_change(cell: Cell, changed: &[Cell], carry: Carry) -> bool {
    let h = carry.map_or(0, |l| l.half());
    changed.iter().any(|k| {
        (k.x == cell.x && k.y == cell.y && (k.z == cell.z || k.z == cell.z - 1))
            || (k.z == cell.z + 1
                && carry.is_some()
                && (k.x - cell.x).abs() <= h
                && (k.y - cell.y).abs() <= h)
    })
}

/// Pose indices whose legality or turning edge may depend on the cells `changed`, sorted.
fn affected_poses(dims: Dims, changed: &[Cell], carry: Carry) -> Vec<usize> {
    let h = carry.map_or(0, |l| l.half());
    let mut out = Vec::new();
    let mut push = |c: Cell| {
        if let Some(ci) = dims.index(c) {
            out.push(2 * ci);
            out.push(2 * ci + 1);
        }
    };
    for &k in changed {
        push(k);
        push(k.above());
        if carry.is_some() {
            for dx in -h..=h {
                for dy in -h..=h {
                    push(k.offset(dx, dy, -1));
                }
            }
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}
