//! Every loader on random and mutated bytes: each input ends, within a few seconds, in a value or
//! an error, never a panic. What a loader accepts is checked independently: a loaded structure
//! lies inside its world, its blocks are disjoint and each stands on what is below it; a loaded
//! plan replays through the validator (to a verdict, whatever it is).
//!
//! The mutated inputs start from the repository's own files (`scenarios/`): the hand-made
//! structures, a generated suite, the heightmaps and the hand-made plans, and `.npy` encodings of
//! those structures.

use macc_world::{Block, Dims, Occupancy, Plan, Scenario, World, is_supported, validate};
use proptest::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Duration;

/// The longest a single load may take before the test calls it a hang.
const WATCHDOG: Duration = Duration::from_secs(10);

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs `f` on its own thread and fails the test if it panics or does not finish in time.
fn ends<T: Send + 'static>(what: &str, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = mpsc::channel();
    let handle = std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    match rx.recv_timeout(WATCHDOG) {
        Ok(value) => {
            handle.join().expect("the loader thread ended");
            value
        }
        Err(mpsc::RecvTimeoutError::Disconnected) => panic!("{what}: the loader panicked"),
        Err(mpsc::RecvTimeoutError::Timeout) => panic!("{what}: no answer within {WATCHDOG:?}"),
    }
}

/// A loaded structure as the rules define one: inside the world, disjoint, supported in every
/// order-independent sense (each block stands on the others, `z = 0` on the floor).
fn check_structure(s: &Scenario) {
    let world = World::with_blocks(s.dims, s.goal.iter().copied())
        .unwrap_or_else(|e| panic!("{}: accepted a structure the world rejects: {e}", s.name));
    let occ: &Occupancy = world.occupancy();
    for b in &s.goal {
        assert!(
            is_supported(occ, b),
            "{}: accepted an unsupported block {b:?}",
            s.name
        );
    }
}

/// A fresh scratch file `name` with `bytes`.
fn scratch(name: &str, bytes: &[u8]) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fuzz-loaders");
    std::fs::create_dir_all(&dir).unwrap();
    let thread =
        format!("{:?}", std::thread::current().id()).replace(|c: char| !c.is_alphanumeric(), "");
    let path = dir.join(format!("{thread}-{name}"));
    std::fs::write(&path, bytes).unwrap();
    path
}

/// A version 1.0 `.npy` file of `int64` rows `(1, L, r, x, y, z)` for a structure.
fn npy_of(goal: &[Block]) -> Vec<u8> {
    let dict = format!(
        "{{'descr': '<i8', 'fortran_order': False, 'shape': ({}, 6), }}",
        goal.len()
    );
    let mut header = dict.into_bytes();
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(b' ');
    }
    header.push(b'\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(&header);
    for b in goal {
        let c = b.centre;
        let row = [
            1,
            i64::from(b.length.get()),
            i64::from(b.rotation.code()),
            i64::from(c.x),
            i64::from(c.y),
            i64::from(c.z),
        ];
        for v in row {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    out
}

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The repository's structure files (RON), heightmaps and plans, read once.
struct Seeds {
    ron: Vec<Vec<u8>>,
    npy: Vec<(Vec<u8>, Dims)>,
    heightmaps: Vec<Vec<u8>>,
    plans: Vec<Vec<u8>>,
}

fn seeds() -> &'static Seeds {
    static SEEDS: std::sync::OnceLock<Seeds> = std::sync::OnceLock::new();
    SEEDS.get_or_init(|| {
        let files = |dir: &str, ext: &str| -> Vec<PathBuf> {
            let mut v: Vec<PathBuf> = std::fs::read_dir(repo().join(dir))
                .unwrap()
                .map(|e| e.unwrap().path())
                .filter(|p| p.extension().is_some_and(|e| e == ext))
                .collect();
            v.sort();
            v
        };
        let mut ron_files = files("scenarios", "ron");
        ron_files.extend(files("scenarios/suites/random-8x8x4-10", "ron"));
        let scenarios: Vec<Scenario> = ron_files
            .iter()
            .map(|p| Scenario::load(p, None).unwrap())
            .collect();
        Seeds {
            ron: ron_files.iter().map(|p| read(p)).collect(),
            npy: scenarios
                .iter()
                .map(|s| (npy_of(&s.goal), s.dims))
                .collect(),
            heightmaps: files("scenarios/heightmaps", "txt")
                .iter()
                .map(|p| read(p))
                .collect(),
            plans: files("scenarios/plans", "json")
                .iter()
                .map(|p| read(p))
                .collect(),
        }
    })
}

/// One edit of a byte string.
#[derive(Debug, Clone)]
enum Mutation {
    Flip { at: usize, bit: u8 },
    Set { at: usize, byte: u8 },
    Insert { at: usize, bytes: Vec<u8> },
    Delete { at: usize, len: usize },
    Truncate { at: usize },
    Duplicate { at: usize, len: usize },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let at = any::<usize>();
    prop_oneof![
        (at, 0u8..8).prop_map(|(at, bit)| Mutation::Flip { at, bit }),
        (
            at,
            prop_oneof![
                any::<u8>(),
                Just(b'('),
                Just(b')'),
                Just(b','),
                Just(b'-'),
                Just(b'9'),
                Just(b'"')
            ]
        )
            .prop_map(|(at, byte)| Mutation::Set { at, byte }),
        (at, prop::collection::vec(any::<u8>(), 1..12))
            .prop_map(|(at, bytes)| Mutation::Insert { at, bytes }),
        (at, 1usize..40).prop_map(|(at, len)| Mutation::Delete { at, len }),
        at.prop_map(|at| Mutation::Truncate { at }),
        (at, 1usize..400).prop_map(|(at, len)| Mutation::Duplicate { at, len }),
    ]
}

fn mutate(mut bytes: Vec<u8>, edits: &[Mutation]) -> Vec<u8> {
    for m in edits {
        let n = bytes.len().max(1);
        match m {
            Mutation::Flip { at, bit } => {
                if let Some(b) = bytes.get_mut(at % n) {
                    *b ^= 1 << bit;
                }
            }
            Mutation::Set { at, byte } => {
                if let Some(b) = bytes.get_mut(at % n) {
                    *b = *byte;
                }
            }
            Mutation::Insert { at, bytes: new } => {
                let at = at % (bytes.len() + 1);
                bytes.splice(at..at, new.iter().copied());
            }
            Mutation::Delete { at, len } => {
                let at = at % n;
                let end = (at + len).min(bytes.len());
                if at < end {
                    bytes.drain(at..end);
                }
            }
            Mutation::Truncate { at } => bytes.truncate(at % n),
            Mutation::Duplicate { at, len } => {
                let at = at % n;
                let end = (at + len).min(bytes.len());
                let copy: Vec<u8> = bytes.get(at..end).unwrap_or_default().to_vec();
                bytes.splice(at..at, copy);
            }
        }
    }
    bytes
}

fn load_structure(name: &'static str, bytes: Vec<u8>, world: Option<Dims>) {
    let path = scratch(name, &bytes);
    let loaded = ends(name, move || Scenario::load(&path, world));
    if let Ok(s) = loaded {
        check_structure(&s);
    }
}

fn load_plan(name: &'static str, bytes: Vec<u8>) {
    let path = scratch(name, &bytes);
    let loaded = ends(name, move || Plan::load(&path));
    if let Ok(plan) = loaded {
        // The tower's world and goal: the verdict may be anything, but it is a verdict.
        let tower = Scenario::load(&repo().join("scenarios/tower_5x5x4.ron"), None).unwrap();
        ends("validate", move || {
            let _ = validate(&World::empty(tower.dims), &tower.goal, &plan);
        });
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 192, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_never_crash_a_loader(bytes in prop::collection::vec(any::<u8>(), 0..600)) {
        let dims = Dims::new(10, 10, 5).unwrap();
        load_structure("random.ron", bytes.clone(), None);
        load_structure("random.npy", bytes.clone(), Some(dims));
        load_structure("random.txt", bytes.clone(), None);
        load_plan("random.json", bytes.clone());
        load_plan("random.ron", bytes);
    }

    #[test]
    fn random_bytes_after_a_valid_prefix_never_crash_a_loader(
        cut in any::<usize>(),
        tail in prop::collection::vec(any::<u8>(), 0..200),
    ) {
        let s = seeds();
        let splice = |seed: &[u8]| {
            let mut v = seed[..cut % (seed.len() + 1)].to_vec();
            v.extend_from_slice(&tail);
            v
        };
        load_structure("prefix.ron", splice(&s.ron[cut % s.ron.len()]), None);
        let (npy, dims) = &s.npy[cut % s.npy.len()];
        load_structure("prefix.npy", splice(npy), Some(*dims));
        load_structure("prefix.txt", splice(&s.heightmaps[cut % s.heightmaps.len()]), None);
        load_plan("prefix.json", splice(&s.plans[cut % s.plans.len()]));
    }

    #[test]
    fn mutated_files_never_crash_a_loader(
        pick in any::<usize>(),
        edits in prop::collection::vec(mutation(), 1..6),
    ) {
        let s = seeds();
        load_structure("mutated.ron", mutate(s.ron[pick % s.ron.len()].clone(), &edits), None);
        let (npy, dims) = &s.npy[pick % s.npy.len()];
        load_structure("mutated.npy", mutate(npy.clone(), &edits), Some(*dims));
        load_structure(
            "mutated.txt",
            mutate(s.heightmaps[pick % s.heightmaps.len()].clone(), &edits),
            None,
        );
        load_plan("mutated.json", mutate(s.plans[pick % s.plans.len()].clone(), &edits));
    }
}

/// The unmutated seeds load: the mutations start from valid files, and the `.npy` encoder above
/// writes what the loader reads.
#[test]
fn the_seeds_themselves_load() {
    let s = seeds();
    for (bytes, dims) in &s.npy {
        let path = scratch("seed.npy", bytes);
        let loaded = Scenario::load(&path, Some(*dims)).unwrap();
        check_structure(&loaded);
    }
    for bytes in &s.heightmaps {
        let path = scratch("seed.txt", bytes);
        check_structure(&Scenario::load(&path, None).unwrap());
    }
    for bytes in &s.plans {
        let path = scratch("seed.json", bytes);
        Plan::load(&path).unwrap();
    }
}
