//! The MAPF domain's conflict scan against its pairwise conflicts: the contract of
//! `ConflictDetection::Pairwise` on which the engine's incremental conflicts rest.

use macc_cbs::mapf::{Cell, Grid, MapfConflict, MapfDomain, MapfInstance};
use macc_cbs::{ConflictDetection, Domain, Path};
use proptest::prelude::*;

fn open_grid(w: u32, h: u32) -> Grid {
    Grid::new(w, h, vec![true; (w * h) as usize]).unwrap()
}

fn path(cells: &[(u32, u32)]) -> Path<Cell> {
    Path {
        start_time: 0,
        states: cells.iter().map(|&(x, y)| Cell::new(x, y)).collect(),
        cost: cells.len() as u64 - 1,
    }
}

fn sorted(conflicts: &[MapfConflict]) -> Vec<String> {
    let mut v: Vec<String> = conflicts.iter().map(|c| format!("{c:?}")).collect();
    v.sort();
    v
}

fn pairwise(domain: &MapfDomain, paths: &[&Path<Cell>]) -> Vec<MapfConflict> {
    let mut out = Vec::new();
    for a in 0..paths.len() {
        for b in a + 1..paths.len() {
            domain
                .pair_conflicts(a, paths[a], b, paths[b], &mut out)
                .unwrap();
        }
    }
    out
}

#[test]
fn three_agents_in_one_cell_make_three_conflicts() {
    let agents = [
        (Cell::new(1, 2), Cell::new(3, 2)),
        (Cell::new(2, 1), Cell::new(2, 3)),
        (Cell::new(3, 2), Cell::new(1, 2)),
    ];
    let domain = MapfDomain::new(MapfInstance::new(open_grid(5, 5), &agents).unwrap());
    assert_eq!(domain.conflict_detection(), ConflictDetection::Pairwise);
    let paths = [
        path(&[(1, 2), (2, 2), (3, 2)]),
        path(&[(2, 1), (2, 2), (2, 3)]),
        path(&[(3, 2), (2, 2), (1, 2)]),
    ];
    let refs: Vec<&Path<Cell>> = paths.iter().collect();
    let mut found = Vec::new();
    domain.conflicts(&refs, &mut found);
    let vertex: Vec<(usize, usize)> = found
        .iter()
        .filter_map(|c| match *c {
            MapfConflict::Vertex { a, b, time: 1, .. } => Some((a, b)),
            _ => None,
        })
        .collect();
    assert_eq!(vertex, vec![(0, 1), (0, 2), (1, 2)]);
    assert_eq!(sorted(&found), sorted(&pairwise(&domain, &refs)));
}

/// A random walk of `len` moves on a `w × h` open grid from `start`, one direction per step
/// (0 waits).
fn walk(w: u32, h: u32, start: (u32, u32), dirs: &[u8]) -> Path<Cell> {
    let mut cells = vec![start];
    let (mut x, mut y) = start;
    for &d in dirs {
        match d % 5 {
            1 if x + 1 < w => x += 1,
            2 if x > 0 => x -= 1,
            3 if y + 1 < h => y += 1,
            4 if y > 0 => y -= 1,
            _ => {}
        }
        cells.push((x, y));
    }
    path(&cells)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn the_joint_scan_is_the_union_of_the_pairs(
        walks in prop::collection::vec(prop::collection::vec(0u8..5, 0..8), 2..7),
    ) {
        let (w, h) = (4, 3);
        let n = walks.len();
        // Distinct starts and goals: agent `a` starts at cell `a`, its goal is where it ends.
        let paths: Vec<Path<Cell>> = walks
            .iter()
            .enumerate()
            .map(|(a, d)| walk(w, h, (a as u32 % w, a as u32 / w), d))
            .collect();
        let agents: Vec<(Cell, Cell)> = (0..n)
            .map(|a| (paths[a].states[0], *paths[a].states.last().unwrap()))
            .collect();
        // Agents sharing a goal would conflict at every time after both park there, which the
        // joint scan reports up to the last arrival of all agents; such instances are
        // infeasible and rejected before any search.
        let mut goals: Vec<Cell> = agents.iter().map(|g| g.1).collect();
        goals.sort();
        goals.dedup();
        if goals.len() < n {
            return Ok(());
        }
        let Ok(instance) = MapfInstance::new(open_grid(w, h), &agents) else {
            return Ok(());
        };
        let domain = MapfDomain::new(instance);
        let refs: Vec<&Path<Cell>> = paths.iter().collect();
        let mut found = Vec::new();
        domain.conflicts(&refs, &mut found);
        prop_assert_eq!(sorted(&found), sorted(&pairwise(&domain, &refs)));
    }
}
