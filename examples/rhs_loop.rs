//! A loop of closed-loop right-hand sides at a shipped scenario's start, for profilers
//! (`perf record`, `valgrind --tool=callgrind`): docs/guide/performance.md counts the
//! instructions per right-hand side with it.
//!
//! `cargo run --release --example rhs_loop -- vessel 300` evaluates the right-hand side of
//! scenarios/vessel.toml 300 times (t = 0.3 s, the initial state) and prints the mean time
//! per evaluation and the first components; run it with 0 to measure the setup alone.

use corral::scenario::{Overrides, Scenario};
use corral::sim;
use std::path::Path;

fn main() {
    let mut args = std::env::args().skip(1);
    let name = args.next().unwrap_or_else(|| "vessel".into());
    let count: usize = match args.next().map(|s| s.parse()) {
        None => 20_000,
        Some(Ok(n)) => n,
        Some(Err(e)) => {
            eprintln!("error: the count must be a whole number ({e})");
            std::process::exit(2);
        }
    };
    let path = format!("scenarios/{name}.toml");
    let s = match Scenario::load(Path::new(&path), &Overrides::default()) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    let y = s.initial.to_state();
    let mut dy = vec![0.0; y.len()];
    let start = std::time::Instant::now();
    for _ in 0..count {
        sim::rhs(&s.system, std::hint::black_box(0.3), std::hint::black_box(&y), &mut dy);
    }
    let per = start.elapsed().as_secs_f64() / count.max(1) as f64;
    println!("{path}: {count} right-hand sides, {:.2} µs each; dy[..4] = {:?}", per * 1e6, &dy[..4.min(dy.len())]);
}
