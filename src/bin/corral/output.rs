//! What the commands print and the exit status they ask for.

use std::sync::atomic::{AtomicBool, Ordering};

/// Set when a write to stdout failed for a reason other than a closed pipe (a full disk,
/// `> /dev/full`): the command then ends with exit 2.
pub static STDOUT_FAILED: AtomicBool = AtomicBool::new(false);

/// Report a failed write to stdout: a closed pipe (`corral … | head`) ends the output
/// quietly; any other error is said once and makes the exit status 2.
pub fn stdout_error(e: std::io::Error) {
    if e.kind() != std::io::ErrorKind::BrokenPipe && !STDOUT_FAILED.swap(true, Ordering::Relaxed) {
        eprintln!("error: stdout: {e}");
    }
}

/// Print a line on stdout (see [`stdout_error`] for what a failed write does).
#[macro_export]
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write;
        let mut out = std::io::stdout().lock();
        if let Err(e) = writeln!(out, $($arg)*).and_then(|_| out.flush()) {
            $crate::output::stdout_error(e);
        }
    }};
}

/// What a command ended with, beyond success: the exit status it asks for.
pub enum Outcome {
    /// exit 0
    Success,
    /// exit 1: a claim falsified (certify) or a witness not confirmed (replay)
    Fails,
    /// exit 3 (certify): nothing falsified, but some claim could not be decided
    Undecided,
}
