//! Support for the workspace-level end-to-end tests and benchmarks.
//!
//! The tests of this package run on the repository's own data ([`repo_root`]`/scenarios`). The
//! published benchmark data (the paper's suites, the published planner's figures, the MAPF maps
//! with known optima) are not part of the repository: the tests over them form the second tier,
//! built with the `published-data` feature, and find the data with [`require_shared_dir`].

use std::path::PathBuf;

/// The repository root (the folder of the workspace's `Cargo.toml`).
pub fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The folder of the published data, if it exists: `MACC_SHARED`, else `shared/` beside the
/// repository.
pub fn shared_dir() -> Option<PathBuf> {
    if let Some(dir) = std::env::var_os("MACC_SHARED") {
        let dir = PathBuf::from(dir);
        return dir.is_dir().then_some(dir);
    }
    let dir = repo_root().join("../shared");
    dir.is_dir().then_some(dir)
}

/// The folder of the published data, or a panic whose message says it is missing and where it
/// was looked for.
///
/// The `published-data` tests call this: a missing folder is a failed precondition that must be
/// visible, not a silently skipped test.
pub fn require_shared_dir() -> PathBuf {
    shared_dir().unwrap_or_else(|| {
        panic!(
            "the published data are absent: expected them at {}/../shared, or in the folder \
             MACC_SHARED names (see docs/data.md)",
            repo_root().display()
        )
    })
}
