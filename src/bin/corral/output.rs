//! What the commands print and the exit status they ask for.

/// Print a line on stdout; a closed stdout (`corral … | head`) ends the output quietly
/// instead of panicking.
#[macro_export]
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write;
        let mut out = std::io::stdout().lock();
        if let Err(e) = writeln!(out, $($arg)*) {
            if e.kind() != std::io::ErrorKind::BrokenPipe {
                eprintln!("error: stdout: {e}");
            }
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
