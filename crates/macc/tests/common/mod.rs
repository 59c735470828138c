//! Helpers shared by the binary's integration tests.

use std::path::PathBuf;
use std::process::{Command, Output};

/// Runs the `macc` binary from the repository root, without a `RUST_LOG` from outside.
pub fn macc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_macc"))
        .args(args)
        .current_dir(root())
        .env_remove("RUST_LOG")
        .output()
        .expect("the macc binary runs")
}

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A fresh, empty directory `name` of the test binary `suite`.
#[allow(dead_code)] // not every test binary makes files
pub fn scratch_dir(suite: &str, name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(suite)
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Asserts the exit code and that stderr is exactly one line `macc: …` (or empty on success).
pub fn expect(o: &Output, code: i32) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(code), "stderr: {err}");
    if code == 0 {
        assert!(err.is_empty(), "stderr on success: {err}");
    } else {
        assert_eq!(err.lines().count(), 1, "one line on stderr: {err:?}");
        assert!(err.starts_with("macc: "), "{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    err
}
