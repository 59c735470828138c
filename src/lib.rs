//! Support for the workspace-level end-to-end tests and benchmarks.
//!
//! The public benchmark data lives in `../shared` beside the repository (RULES.md, the suites,
//! the anchors, the MAPF data). It is never copied into the repository; tests that need it ask
//! [`shared_dir`] and report clearly when it is absent.

use std::path::PathBuf;

/// The `shared/` folder that sits beside the repository, if it exists.
///
/// `MACC_SHARED` overrides the location.
pub fn shared_dir() -> Option<PathBuf> {
    if let Some(dir) = std::env::var_os("MACC_SHARED") {
        let dir = PathBuf::from(dir);
        return dir.is_dir().then_some(dir);
    }
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared");
    dir.is_dir().then_some(dir)
}

/// The `shared/` folder, or a panic whose message says it is missing and where it was looked for.
///
/// Tests over the published data call this: a missing `shared/` is a failed precondition that must
/// be visible, not a silently skipped test.
pub fn require_shared_dir() -> PathBuf {
    shared_dir().unwrap_or_else(|| {
        panic!(
            "../shared (the public benchmark data) is absent: expected it beside the repository \
             at {}/../shared, or set MACC_SHARED",
            env!("CARGO_MANIFEST_DIR")
        )
    })
}
