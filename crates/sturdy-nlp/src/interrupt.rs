//! A process-wide request to stop every running solve, for a command line's Ctrl-C: each solve
//! ends at its next iteration with [`crate::Status::UserStop`] and its last iterate, so that
//! an interrupted run can still write what it reached. Only the caller of [`request_stop`]
//! decides when: the library never installs a signal handler itself.

use std::sync::atomic::{AtomicBool, Ordering};

static STOP: AtomicBool = AtomicBool::new(false);

/// Asks every running solve (and every solve started later, until
/// [`clear_stop_request`]) to stop at its next iteration.
pub fn request_stop() {
    STOP.store(true, Ordering::Relaxed);
}

/// Whether a stop was requested.
pub fn stop_requested() -> bool {
    STOP.load(Ordering::Relaxed)
}

/// Withdraws a stop request: solves started afterwards run normally.
pub fn clear_stop_request() {
    STOP.store(false, Ordering::Relaxed);
}
