//! Long Rust calls that Ctrl-C can interrupt: the work runs on a thread of its own while the
//! calling Python thread waits with the GIL released, looking for signals every few
//! milliseconds. On Ctrl-C the caller gets `KeyboardInterrupt` at once; the work, which the
//! driver cannot stop half-way, finishes in the background within its own time limit and its
//! result is dropped.

use crate::errors::MaccError;
use pyo3::prelude::*;
use std::sync::mpsc::{RecvTimeoutError, channel};
use std::time::Duration;

/// How often a waiting call looks for Ctrl-C.
pub const SIGNAL_POLL: Duration = Duration::from_millis(20);

/// Runs `work` on its own thread and returns its result, or the pending signal's exception
/// (`KeyboardInterrupt`) as soon as one arrives.
pub fn run_interruptible<T, F>(py: Python<'_>, work: F) -> PyResult<T>
where
    T: Send + 'static,
    F: FnOnce() -> T + Send + 'static,
{
    let (sender, receiver) = channel();
    std::thread::Builder::new()
        .name("macc-solve".to_string())
        .spawn(move || {
            // The caller is gone after Ctrl-C: the result is dropped.
            let _ = sender.send(work());
        })
        .map_err(|e| MaccError::new_err(format!("cannot start a planning thread: {e}")))?;
    let mut receiver = receiver;
    loop {
        // The receiver is not `Sync`: it goes into the GIL-free closure and comes back.
        let (got, back) = py.detach(move || (receiver.recv_timeout(SIGNAL_POLL), receiver));
        receiver = back;
        match got {
            Ok(result) => return Ok(result),
            Err(RecvTimeoutError::Timeout) => py.check_signals()?,
            Err(RecvTimeoutError::Disconnected) => {
                return Err(MaccError::new_err(
                    "internal error: the planning thread ended without a result",
                ));
            }
        }
    }
}
