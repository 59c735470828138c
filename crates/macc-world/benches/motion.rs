//! The depot distance field, by hand (`DistanceField::from_depot_in`: a breadth-first search
//! over a flat array indexed by pose) against the same search written with `pathfinding`'s
//! generic `bfs_reach` and `dijkstra_all` over the same motions, on the finished structures of
//! the repository's suites. It is the measurement behind `docs/ARCHITECTURE.md`'s reason to keep
//! the hot-path searches hand-written.

use divan::{Bencher, black_box};
use macc_world::{DistanceField, Occupancy, Pose, Profile, Scenario, motions};
use pathfinding::prelude::{bfs_reach, dijkstra_all};
use std::path::{Path, PathBuf};

fn main() {
    divan::main();
}

const STRUCTURES: [&str; 2] = [
    "random-10x10x5-15/random_10x10x5_15block_s1_n0.ron",
    "scale-200-32x32x10/random_32x32x10_200block_s28_n0.ron",
];

fn goal(structure: &str) -> Occupancy {
    let path: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/suites")
        .join(structure);
    Scenario::load(&path, None)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .goal_occupancy()
}

/// `None` is the depot: a virtual source whose successors are the entry poses.
fn successors(occ: &Occupancy, node: Option<Pose>) -> Vec<Option<Pose>> {
    match node {
        None => Profile::Cuboid
            .entry_poses(occ, None)
            .into_iter()
            .map(Some)
            .collect(),
        Some(p) => motions(occ, p, None).map(|(_, q)| Some(q)).collect(),
    }
}

#[divan::bench(args = STRUCTURES)]
fn by_hand(bencher: Bencher, structure: &str) {
    let occ = goal(structure);
    bencher.bench(|| DistanceField::from_depot_in(Profile::Cuboid, black_box(&occ), None));
}

#[divan::bench(args = STRUCTURES)]
fn pathfinding_bfs_reach(bencher: Bencher, structure: &str) {
    let occ = goal(structure);
    let expected = DistanceField::from_depot_in(Profile::Cuboid, &occ, None);
    let reached = bfs_reach(None, |&n| successors(&occ, n)).count() - 1;
    let dims = occ.dims();
    let by_hand = (0..dims.cell_count())
        .map(|i| dims.cell(i))
        .flat_map(|c| macc_world::Rotation::BOTH.map(|r| Pose::new(c, r)))
        .filter(|&p| expected.is_reachable(p))
        .count();
    assert_eq!(reached, by_hand, "both searches reach the same poses");
    bencher.bench(|| bfs_reach(None, |&n| successors(black_box(&occ), n)).count());
}

#[divan::bench(args = STRUCTURES)]
fn pathfinding_dijkstra_all(bencher: Bencher, structure: &str) {
    let occ = goal(structure);
    bencher.bench(|| {
        dijkstra_all(&None, |&n| {
            successors(black_box(&occ), n)
                .into_iter()
                .map(|q| (q, 1u32))
        })
    });
}
