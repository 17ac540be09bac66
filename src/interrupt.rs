//! A request to stop, set from a signal handler (the command line installs one for SIGINT
//! and SIGTERM) and read by every long loop: the integrator checks it before each step, as
//! it checks its wall-clock deadline, and the certificate checker between and inside its
//! searches. What stopped on it says so: a simulation ends with its deadline stop, an
//! interrupted certification reports the claims it finished and the others `not_checked`.

use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// Ask every long loop to stop.
pub fn request() {
    REQUESTED.store(true, Ordering::SeqCst);
}

/// Whether a stop was asked for.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::Relaxed)
}

/// Withdraw a stop request, so that a program embedding corral (a notebook after Ctrl-C, a
/// test) can run again after an interrupted call. The command line never calls it.
pub fn reset() {
    REQUESTED.store(false, Ordering::SeqCst);
}
