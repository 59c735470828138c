//! The MovingAI loaders on random and mutated bytes: every input ends, within a few seconds, in
//! a value or an error naming the file, never a panic. Mutations start from the repository's
//! hand-checked instance (`scenarios/mapf/pocket-7x3`); what loads is solved under tight limits
//! to an explicit outcome.

use macc_cbs::mapf::{MapfError, load_instance, read_map, read_scen, solve_mapf};
use macc_cbs::{CbsConfig, Limits};
use proptest::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Duration;

/// The longest one load (and a tightly limited solve) may take before the test calls it a hang.
const WATCHDOG: Duration = Duration::from_secs(10);

fn repo_file(name: &str) -> Vec<u8> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/mapf")
        .join(name);
    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn scratch(name: &str, bytes: &[u8]) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fuzz-movingai");
    std::fs::create_dir_all(&dir).unwrap();
    let thread =
        format!("{:?}", std::thread::current().id()).replace(|c: char| !c.is_alphanumeric(), "");
    let path = dir.join(format!("{thread}-{name}"));
    std::fs::write(&path, bytes).unwrap();
    path
}

/// Runs `f` on its own thread; fails the test if it panics or does not finish in time.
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

/// An error names the file it is about.
fn names_the_file(e: &MapfError, path: &Path) {
    let text = e.to_string();
    let name = path.file_name().unwrap().to_string_lossy();
    assert!(
        text.contains(name.as_ref()),
        "the error does not name {name}: {text}"
    );
}

/// Loads the pair and, when it loads, solves it with tight limits.
fn load_pair(map: Vec<u8>, scen: Vec<u8>) {
    let map_path = scratch("fuzz.map", &map);
    let scen_path = scratch("fuzz.scen", &scen);
    let (m, s) = (map_path.clone(), scen_path.clone());
    let (map_result, scen_result, instance) = ends("load", move || {
        (
            read_map(&m).map(|_| ()),
            read_scen(&s).map(|e| e.len()),
            load_instance(&m, &s, 2),
        )
    });
    if let Err(e) = &map_result {
        names_the_file(e, &map_path);
    }
    if let Err(e) = &scen_result {
        names_the_file(e, &scen_path);
    }
    if let Ok(instance) = instance {
        let config = CbsConfig {
            limits: Limits {
                time: Some(Duration::from_secs(1)),
                max_nodes: Some(2_000),
                ..Limits::default()
            },
            ..CbsConfig::default()
        };
        ends("solve", move || {
            let _ = solve_mapf(&instance, &config);
        });
    }
}

#[derive(Debug, Clone)]
enum Mutation {
    Set { at: usize, byte: u8 },
    Insert { at: usize, bytes: Vec<u8> },
    Delete { at: usize, len: usize },
    Truncate { at: usize },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (
            any::<usize>(),
            prop_oneof![
                any::<u8>(),
                Just(b'.'),
                Just(b'@'),
                Just(b'\t'),
                Just(b'\n'),
                Just(b'9'),
                Just(b'-')
            ]
        )
            .prop_map(|(at, byte)| Mutation::Set { at, byte }),
        (any::<usize>(), prop::collection::vec(any::<u8>(), 1..10))
            .prop_map(|(at, bytes)| Mutation::Insert { at, bytes }),
        (any::<usize>(), 1usize..20).prop_map(|(at, len)| Mutation::Delete { at, len }),
        any::<usize>().prop_map(|at| Mutation::Truncate { at }),
    ]
}

fn mutate(mut bytes: Vec<u8>, edits: &[Mutation]) -> Vec<u8> {
    for m in edits {
        let n = bytes.len().max(1);
        match m {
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
        }
    }
    bytes
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_never_crash_the_loaders(
        map in prop::collection::vec(any::<u8>(), 0..300),
        scen in prop::collection::vec(any::<u8>(), 0..300),
    ) {
        load_pair(map, scen);
    }

    #[test]
    fn mutated_files_never_crash_the_loaders(
        map_edits in prop::collection::vec(mutation(), 0..4),
        scen_edits in prop::collection::vec(mutation(), 0..4),
    ) {
        let map = mutate(repo_file("pocket-7x3.map"), &map_edits);
        let scen = mutate(repo_file("pocket-7x3.scen"), &scen_edits);
        load_pair(map, scen);
    }

    #[test]
    fn huge_or_negative_sizes_are_errors(
        width in prop_oneof![Just(0i64), Just(-1), Just(1 << 40), 0i64..100_000],
        height in prop_oneof![Just(0i64), Just(-1), Just(1 << 40), 0i64..100_000],
    ) {
        let map = format!("type octile\nheight {height}\nwidth {width}\nmap\n.......\n");
        let path = scratch("sizes.map", map.as_bytes());
        let p = path.clone();
        let result = ends("sizes", move || read_map(&p).map(|_| ()));
        // Only a 7x1 map matches its one row of seven cells.
        if (width, height) != (7, 1) {
            let e = result.expect_err("a header that does not match the rows is an error");
            names_the_file(&e, &path);
        }
    }
}

/// The unmutated files load: the mutations start from a valid pair.
#[test]
fn the_seed_pair_loads() {
    let map = scratch("seed.map", &repo_file("pocket-7x3.map"));
    let scen = scratch("seed.scen", &repo_file("pocket-7x3.scen"));
    let instance = load_instance(&map, &scen, 2).unwrap();
    assert_eq!(instance.num_agents(), 2);
}
