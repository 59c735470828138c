//! Helpers shared by the binary's integration tests.

use std::process::Output;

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
