//! Progress of the long commands on stderr: on a terminal a bar with the quantity and its
//! unit ("t = 5.3/20.0 s", "1 200/3 000 states") and an ETA; with no terminal (a log, a
//! batch job) a heartbeat line at most every 5 s, the first after 5 s, so that short runs
//! print nothing, and at least every 30 s whatever the work reports (a watchdog thread
//! repeats the last state, saying for how long nothing new was reported). Lines carry an
//! estimate of the time left once it means something: 5 % of the stage done and 10 s spent
//! in it.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// How often a heartbeat line may be written without a terminal.
const HEARTBEAT: Duration = Duration::from_secs(5);
/// The longest a log goes without a line while work runs.
const QUIET: Duration = Duration::from_secs(30);
/// How often the bar is updated on a terminal: the simulation reports every integrator
/// step, and nothing is formatted between updates.
const REDRAW: Duration = Duration::from_millis(100);

/// What was last reported, for the heartbeat.
struct Last {
    /// the last bar update or heartbeat line
    printed: Instant,
    /// the stage's label, when it started, and its last message and fraction
    label: String,
    stage_start: Instant,
    what: String,
    fraction: f64,
    /// when the work last reported
    reported: Instant,
}

/// A progress display; thread-safe (the certificate checker reports from worker threads).
pub struct Progress {
    bar: Option<indicatif::ProgressBar>,
    start: Instant,
    last: Arc<Mutex<Last>>,
    stop: Arc<AtomicBool>,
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

/// The time left at `fraction` of a stage that has run for `spent`, by linear
/// extrapolation; none before 5 % of the stage and 10 s in it, where it means nothing.
fn eta(fraction: f64, spent: Duration) -> Option<Duration> {
    (fraction.is_finite() && (0.05..1.0).contains(&fraction) && spent >= Duration::from_secs(10))
        .then(|| spent.mul_f64((1.0 - fraction) / fraction))
}

/// One heartbeat line: the stage, what it did, how far, the time elapsed, the estimate of
/// the time left when there is one, and how long nothing new was reported when it is long.
fn line(label: &str, what: &str, fraction: f64, elapsed: Duration, spent: Duration, quiet: Duration) -> String {
    let left = eta(fraction, spent).map(|d| format!(", about {} left (estimate)", duration(d))).unwrap_or_default();
    let silent = if quiet >= QUIET { format!("; nothing new reported for {}", duration(quiet)) } else { String::new() };
    format!("{label}: {what} ({:.0} %, {} elapsed{left}){silent}", 100.0 * fraction, duration(elapsed))
}

impl Progress {
    /// A new display (a bar on a terminal, heartbeats otherwise, with their watchdog).
    pub fn new() -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let pb = indicatif::ProgressBar::new(1000);
            pb.set_style(
                indicatif::ProgressStyle::with_template("{prefix} [{bar:30}] {msg} ({elapsed}, ETA {eta})")
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            pb
        });
        let now = Instant::now();
        let last = Arc::new(Mutex::new(Last {
            printed: now,
            label: String::new(),
            stage_start: now,
            what: String::new(),
            fraction: 0.0,
            reported: now,
        }));
        let stop = Arc::new(AtomicBool::new(false));
        if bar.is_none() {
            let (last, stop) = (last.clone(), stop.clone());
            // the watchdog: a line at least every QUIET while a stage is under way
            let _ = std::thread::Builder::new().name("heartbeat".into()).spawn(move || {
                while !stop.load(Ordering::Relaxed) {
                    std::thread::sleep(Duration::from_secs(1));
                    let mut l = last.lock().unwrap_or_else(|e| e.into_inner());
                    if stop.load(Ordering::Relaxed) || l.label.is_empty() || l.printed.elapsed() < QUIET {
                        continue;
                    }
                    l.printed = Instant::now();
                    eprintln!(
                        "{}",
                        line(
                            &l.label,
                            &l.what,
                            l.fraction,
                            now.elapsed(),
                            l.stage_start.elapsed(),
                            l.reported.elapsed()
                        )
                    );
                }
            });
        }
        Progress { bar, start: now, last, stop }
    }

    /// Say that `label` has done `what()` (formatted with its unit, only when shown) of its
    /// work, `fraction` of it (0 to 1; the ETA of the bar and the heartbeat is from it).
    pub fn set(&self, label: &str, what: impl FnOnce() -> String, fraction: f64) {
        let every = if self.bar.is_some() { REDRAW } else { HEARTBEAT };
        let fraction = if fraction.is_finite() { fraction.clamp(0.0, 1.0) } else { 0.0 };
        let mut last = self.last.lock().unwrap_or_else(|e| e.into_inner());
        let new_stage = last.label != label;
        let now = Instant::now();
        if new_stage {
            last.label = label.to_string();
            last.stage_start = now;
        }
        last.fraction = fraction;
        last.reported = now;
        let due = last.printed.elapsed() >= every;
        if !(due || (new_stage && self.bar.is_some())) {
            // the watchdog shows the latest message if nothing else is printed
            if self.bar.is_none() && last.printed.elapsed() + Duration::from_secs(2) >= QUIET {
                last.what = what();
            }
            return;
        }
        last.printed = now;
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
                last.what = what();
                eprintln!(
                    "{}",
                    line(label, &last.what, fraction, self.start.elapsed(), last.stage_start.elapsed(), Duration::ZERO)
                );
            }
        }
    }

    /// Simulated time `t` of `t_end`, with the decimals a short horizon needs (a tenth
    /// of a second for t_end ≥ 1 s, three significant digits of t_end below).
    pub fn time(&self, label: &str, t: f64, t_end: f64) {
        let digits = if t_end >= 1.0 || t_end <= 0.0 { 1 } else { (2.0 - t_end.log10().floor()) as usize };
        self.set(label, || format!("t = {t:.digits$}/{t_end:.digits$} s"), t / t_end);
    }

    /// `done` of `total` items named `unit` ("runs", "states").
    pub fn count(&self, label: &str, done: usize, total: usize, unit: &str) {
        let frac = if total == 0 { 1.0 } else { done as f64 / total as f64 };
        self.set(label, || format!("{}/{} {unit}", grouped(done.min(total)), grouped(total)), frac);
    }

    /// Remove the bar and stop the heartbeat.
    pub fn finish(&self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(pb) = &self.bar {
            pb.finish_and_clear();
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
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

    #[test]
    fn the_estimate_of_the_time_left_appears_once_it_means_something() {
        let s = Duration::from_secs;
        assert_eq!(eta(0.01, s(60)), None, "before 5 % of the stage");
        assert_eq!(eta(0.5, s(5)), None, "before 10 s in the stage");
        assert_eq!(eta(f64::NAN, s(60)), None);
        assert_eq!(eta(1.0, s(60)), None, "done");
        assert_eq!(eta(0.25, s(60)), Some(s(180)));
        let l = line("certify trajectories", "16/201 runs", 16.0 / 201.0, s(138), s(120), Duration::ZERO);
        assert_eq!(l, "certify trajectories: 16/201 runs (8 %, 2 min 18 s elapsed, about 23 min 07 s left (estimate))");
        let quiet = line("certify trajectories", "16/201 runs", 16.0 / 201.0, s(200), s(180), s(65));
        assert!(quiet.ends_with("; nothing new reported for 1 min 05 s"), "{quiet}");
        assert!(!line("x", "y", 0.5, s(1), s(1), s(29)).contains("nothing new"));
    }
}
