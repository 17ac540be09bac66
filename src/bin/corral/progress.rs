//! Progress of the long commands on stderr: on a terminal a bar with the quantity and its
//! unit ("t = 5.3/20.0 s", "1 200/3 000 states") and an ETA; with no terminal (a log, a
//! batch job) a heartbeat line at most every 5 s, the first after 5 s, so that short runs
//! print nothing.

use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// How often a heartbeat line may be written without a terminal.
const HEARTBEAT: Duration = Duration::from_secs(5);
/// How often the bar is updated on a terminal: the simulation reports every integrator
/// step, and nothing is formatted between updates.
const REDRAW: Duration = Duration::from_millis(100);

/// A progress display; thread-safe (the certificate checker reports from worker threads).
pub struct Progress {
    bar: Option<indicatif::ProgressBar>,
    start: Instant,
    /// the last bar update or heartbeat line
    last: Mutex<Instant>,
}

/// "1 200" for 1200: thousands apart, as a reader counts them.
fn grouped(n: usize) -> String {
    let s = n.to_string();
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i > 0 && (s.len() - i).is_multiple_of(3) {
            out.push(' ');
        }
        out.push(c);
    }
    out
}

/// "12 s", "3 min 05 s"
fn duration(d: Duration) -> String {
    let s = d.as_secs();
    if s < 60 {
        format!("{s} s")
    } else {
        format!("{} min {:02} s", s / 60, s % 60)
    }
}

impl Progress {
    /// A new display (a bar on a terminal, heartbeats otherwise).
    pub fn new() -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let pb = indicatif::ProgressBar::new(1000);
            pb.set_style(
                indicatif::ProgressStyle::with_template("{prefix} [{bar:30}] {msg} ({elapsed}, ETA {eta})")
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            pb
        });
        Progress { bar, start: Instant::now(), last: Mutex::new(Instant::now()) }
    }

    /// Say that `label` has done `what()` (formatted with its unit, only when shown) of its
    /// work, `fraction` of it (0 to 1; the ETA of the bar and the heartbeat is from it).
    pub fn set(&self, label: &str, what: impl FnOnce() -> String, fraction: f64) {
        let every = if self.bar.is_some() { REDRAW } else { HEARTBEAT };
        {
            let mut last = self.last.lock().unwrap_or_else(|e| e.into_inner());
            let new_stage = self.bar.as_ref().is_some_and(|pb| pb.prefix() != label);
            if last.elapsed() < every && !new_stage {
                return;
            }
            *last = Instant::now();
        }
        let fraction = if fraction.is_finite() { fraction.clamp(0.0, 1.0) } else { 0.0 };
        match &self.bar {
            Some(pb) => {
                if pb.prefix() != label {
                    // a new stage: its own ETA
                    pb.reset();
                    pb.set_prefix(label.to_string());
                }
                pb.set_position((fraction * 1000.0).round() as u64);
                pb.set_message(what());
            }
            None => {
                eprintln!("{label}: {} ({:.0} %, {} elapsed)", what(), 100.0 * fraction, duration(self.start.elapsed()))
            }
        }
    }

    /// Simulated time `t` of `t_end`.
    pub fn time(&self, label: &str, t: f64, t_end: f64) {
        self.set(label, || format!("t = {t:.1}/{t_end:.1} s"), t / t_end);
    }

    /// `done` of `total` items named `unit` ("runs", "states").
    pub fn count(&self, label: &str, done: usize, total: usize, unit: &str) {
        let frac = if total == 0 { 1.0 } else { done as f64 / total as f64 };
        self.set(label, || format!("{}/{} {unit}", grouped(done.min(total)), grouped(total)), frac);
    }

    /// Remove the bar.
    pub fn finish(&self) {
        if let Some(pb) = &self.bar {
            pb.finish_and_clear();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_read_as_a_reader_counts() {
        assert_eq!(grouped(0), "0");
        assert_eq!(grouped(999), "999");
        assert_eq!(grouped(1200), "1 200");
        assert_eq!(grouped(1_234_567), "1 234 567");
        assert_eq!(duration(Duration::from_secs(185)), "3 min 05 s");
    }
}
