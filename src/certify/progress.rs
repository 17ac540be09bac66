//! What every search shares about its limits: the progress callback it reports to, and
//! the test that stops its loop (the wall-clock limit, or a signal).

use std::time::Instant;

/// Progress callback: (claim, done, total).
pub type Progress<'a> = &'a (dyn Fn(&str, usize, usize) + Sync);

/// Whether more than `limit` seconds passed since `start`, or a stop was asked for
/// ([`crate::interrupt`]): every search loop stops on either.
pub fn elapsed_over(start: &Instant, limit: f64) -> bool {
    crate::interrupt::requested() || start.elapsed().as_secs_f64() > limit
}
