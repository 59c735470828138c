//! Test inputs and checkers shared by the tests and the benchmark: the published data, a
//! greedy sequencer, the manual Brooklyn-bridge sequence, random topological orders and a
//! replay of an order that checks every rule.
#![allow(dead_code)]

use macc_adg::ActionGraph;
use macc_world::{
    Block, BlockAction, BlockLength, Cell, Dims, RobotState, Rotation, Scenario, World,
    apply_action, legality, shortest_trip,
};
use rand::Rng;
use std::path::{Path, PathBuf};

/// The published data (the `published-data` test tier): `MACC_SHARED`, else `shared/` beside the
/// repository; a panic saying they are absent.
pub fn shared() -> PathBuf {
    let dir = std::env::var_os("MACC_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared")));
    assert!(
        dir.join("suites").is_dir(),
        "the published data are absent: expected the directory {}/suites \
         (beside the repository root, or MACC_SHARED; see docs/data.md)",
        dir.display()
    );
    dir
}

/// The files with extension `ext` of a folder, sorted by name; panics if the folder is missing
/// or holds none.
fn files_in(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", dir.display()))
        .map(|e| e.expect("directory entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no .{ext} files in {}", dir.display());
    files
}

/// The `.npy` files of a published suite, sorted by name.
pub fn suite_files(suite: &str) -> Vec<PathBuf> {
    files_in(&shared().join("suites").join(suite), "npy")
}

/// The `.ron` structures of a folder of the repository's `scenarios/` (`""` for the hand-made
/// ones at its top), sorted by name.
pub fn project_files(folder: &str) -> Vec<PathBuf> {
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios")).join(folder);
    files_in(&dir, "ron")
}

/// The world a published structure runs in: from its file name (`bridge_7x7x4`), else 10x10x5.
/// A `.ron` file carries its own world.
pub fn world_for(path: &Path) -> Dims {
    let name = path.file_stem().unwrap().to_string_lossy();
    let last = name.rsplit('_').next().unwrap_or("");
    Dims::parse(last).unwrap_or_else(|_| Dims::new(10, 10, 5).unwrap())
}

pub fn load(path: &Path) -> Scenario {
    let world = (path.extension().is_some_and(|e| e == "npy")).then(|| world_for(path));
    Scenario::load(path, world).unwrap_or_else(|e| panic!("{e}"))
}

/// Greedy sequencer: repeatedly ADD the first goal block (file order) whose ADD is executable
/// in the current world. `None` when it gets stuck before placing every block.
pub fn greedy_sequence(scenario: &Scenario) -> Option<Vec<BlockAction>> {
    let (seq, complete) = greedy_prefix(scenario);
    complete.then_some(seq)
}

/// What [`greedy_sequence`] places before it stops, and whether that is the whole goal. The
/// prefix is an executable sequence in its own right (its final world is a partial structure).
pub fn greedy_prefix(scenario: &Scenario) -> (Vec<BlockAction>, bool) {
    let mut world = World::empty(scenario.dims);
    let mut left: Vec<Block> = scenario.goal.clone();
    let mut seq = Vec::with_capacity(left.len());
    while let Some(k) = left
        .iter()
        .position(|&b| shortest_trip(&world, BlockAction::Add(b)).is_ok())
    {
        let b = left.remove(k);
        world.apply(&BlockAction::Add(b)).expect("executable add");
        seq.push(BlockAction::Add(b));
    }
    (seq, left.is_empty())
}

/// A random executable sequence of `len` actions from the empty world: each step tries, until
/// one is executable, either a REMOVE of a present block or an ADD of a random block (length 1,
/// 3 or 5, random rotation) on top of a random column. `None` if 10 000 tries are not enough.
pub fn random_sequence(dims: Dims, len: usize, rng: &mut impl Rng) -> Option<Vec<BlockAction>> {
    let mut world = World::empty(dims);
    let mut seq = Vec::with_capacity(len);
    let mut tries = 0;
    while seq.len() < len {
        tries += 1;
        if tries > 10_000 {
            return None;
        }
        let present: Vec<Block> = world.blocks().copied().collect();
        let action = if !present.is_empty() && rng.random_bool(0.25) {
            BlockAction::Remove(present[rng.random_range(0..present.len())])
        } else {
            let length = BlockLength::new([1, 1, 3, 5][rng.random_range(0..4)]).unwrap();
            let rotation = Rotation::from_code(rng.random_range(0..2)).unwrap();
            let (x, y) = (rng.random_range(0..dims.x()), rng.random_range(0..dims.y()));
            let z = (0..dims.z())
                .find(|&z| !world.occupancy().is_filled(Cell::new(x, y, z)))
                .unwrap_or(dims.z());
            BlockAction::Add(Block::new(length, rotation, Cell::new(x, y, z)))
        };
        if shortest_trip(&world, action).is_ok() {
            world.apply(&action).expect("executable");
            seq.push(action);
        }
    }
    Some(seq)
}

/// The hand-made 74-action Brooklyn bridge sequence, rows `(±1, L, r, x, y, z)`, and its world.
pub fn manual_brooklyn() -> (Dims, Vec<BlockAction>) {
    let path =
        shared().join("suites/dars24-custom/manual-solution_length74_brooklyn_bridge_12x18x6.npy");
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    (world_for(&path), npy_sequence(&bytes))
}

/// Parses an `N × 6` int64 sequence file (C or Fortran order) into block actions.
pub fn npy_sequence(bytes: &[u8]) -> Vec<BlockAction> {
    let npy = npyz::NpyFile::new(bytes).expect("a readable .npy file");
    let shape = npy.shape().to_vec();
    assert!(shape.len() == 2 && shape[1] == 6, "shape {shape:?}");
    let fortran = npy.order() == npyz::Order::Fortran;
    let n = shape[0] as usize;
    let data: Vec<i64> = npy.into_vec().expect("int64 data");
    assert_eq!(data.len(), n * 6);
    let at = |i: usize, j: usize| {
        if fortran {
            data[j * n + i]
        } else {
            data[i * 6 + j]
        }
    };
    (0..n)
        .map(|i| {
            let block = Block::new(
                BlockLength::new(at(i, 1)).expect("odd length"),
                Rotation::from_code(at(i, 2) as u8).expect("rotation 0 or 1"),
                Cell::new(at(i, 3) as i32, at(i, 4) as i32, at(i, 5) as i32),
            );
            match at(i, 0) {
                1 => BlockAction::Add(block),
                -1 => BlockAction::Remove(block),
                k => panic!("row {i}: first column {k}"),
            }
        })
        .collect()
}

/// A uniformly random ready node at each step of Kahn's algorithm.
pub fn random_topological_order(g: &ActionGraph, rng: &mut impl Rng) -> Vec<usize> {
    let n = g.len();
    let mut indegree: Vec<usize> = (0..n).map(|i| g.predecessors(i).len()).collect();
    let mut ready: Vec<usize> = (0..n).filter(|&i| indegree[i] == 0).collect();
    let mut order = Vec::with_capacity(n);
    while !ready.is_empty() {
        let k = rng.random_range(0..ready.len());
        let a = ready.swap_remove(k);
        order.push(a);
        for s in g.successors(a) {
            indegree[s] -= 1;
            if indegree[s] == 0 {
                ready.push(s);
            }
        }
    }
    assert_eq!(order.len(), n, "the graph has a cycle");
    order
}

/// Kahn's algorithm always taking the highest-indexed ready node: as far from the original
/// sequence as the graph allows.
pub fn latest_first_order(g: &ActionGraph) -> Vec<usize> {
    let n = g.len();
    let mut indegree: Vec<usize> = (0..n).map(|i| g.predecessors(i).len()).collect();
    let mut ready: std::collections::BTreeSet<usize> =
        (0..n).filter(|&i| indegree[i] == 0).collect();
    let mut order = Vec::with_capacity(n);
    while let Some(a) = ready.pop_last() {
        order.push(a);
        for s in g.successors(a) {
            indegree[s] -= 1;
            if indegree[s] == 0 {
                ready.insert(s);
            }
        }
    }
    order
}

/// Replays the actions of `g` in `order` from its start world. For each action checks that
/// `shortest_trip` succeeds in the current world, and that the original trip `g.trips()[a]`
/// is still valid primitive by primitive (every rule of RULES.md §2–3, before and after its
/// block action). Returns the final world, or a description of the first failure.
pub fn replay(g: &ActionGraph, order: &[usize]) -> Result<World, String> {
    let mut world = g.start_world().clone();
    for (pos, &a) in order.iter().enumerate() {
        let action = g.actions()[a];
        shortest_trip(&world, action)
            .map_err(|e| format!("position {pos}: action {a} not executable: {e}"))?;
        check_trip(&world, &g.trips()[a])
            .map_err(|e| format!("position {pos}: action {a}'s original trip breaks: {e}"))?;
        world
            .apply(&action)
            .map_err(|e| format!("position {pos}: action {a}: {e}"))?;
        if let Some(b) = world.unsupported_blocks().next() {
            return Err(format!(
                "position {pos}: after action {a}, {b} is unsupported"
            ));
        }
    }
    Ok(world)
}

/// Replays one trip in `world` with the world crate's rule functions: each primitive is checked
/// against the world it happens in, and each end state's legality against the world after it.
pub fn check_trip(world: &World, trip: &macc_world::Trip) -> Result<(), String> {
    let mut current = world.clone();
    let mut state = RobotState::Depot;
    for (step, prim) in trip.actions.iter().enumerate() {
        let next = apply_action(current.occupancy(), |b| current.contains(b), state, prim)
            .map_err(|rule| format!("step {step} ({prim}): {rule}"))?;
        if let Some(change) = prim.block_change() {
            match change {
                macc_world::BlockChange::Added(b) => current.add(b),
                macc_world::BlockChange::Removed(b) => current.remove(&b),
            }
            .map_err(|e| format!("step {step} ({prim}): {e}"))?;
        }
        if let RobotState::InWorld { pose, carry } = next {
            legality(current.occupancy(), pose, carry)
                .map_err(|rule| format!("step {step} ({prim}) end state: {rule}"))?;
        }
        state = next;
    }
    if state != RobotState::Depot {
        return Err("the trip does not end at the depot".into());
    }
    Ok(())
}
