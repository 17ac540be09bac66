//! Memory of reading a scenario, as a multiple of the file's size: the peak heap (a
//! counting allocator) of `Scenario::parse` on generated lattices with their pair table
//! written three ways — one shared gain, the sparse form with 100 000 listed pairs, a dense
//! 1000 × 1000 table — and on the 5600 × 5600 dense table that `read` refuses before
//! parsing. Prints one Markdown row per case (`cargo bench --bench memory`); the figures of
//! docs/guide/performance.md ("Memory") are these rows.

use corral::scenario::{generate, Scenario};
use corral::system::CollisionPairs;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};

/// The system allocator, counting the bytes live and the most that were.
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

// SAFETY: every call is forwarded to System unchanged; the counters only observe sizes.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let p = System.alloc(l);
        if !p.is_null() {
            let now = LIVE.fetch_add(l.size(), Relaxed) + l.size();
            PEAK.fetch_max(now, Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        System.dealloc(p, l);
        LIVE.fetch_sub(l.size(), Relaxed);
    }
}

#[global_allocator]
static A: Counting = Counting;

/// The lattice of `n` agents with its `collision = …` line replaced by `table`.
fn with_table(n: usize, table: &str) -> String {
    let s = generate::lattice(n, 0.8, CollisionPairs::Sensed).expect("a lattice");
    let line = s.lines().find(|l| l.starts_with("collision =")).expect("a collision gain").to_string();
    s.replace(&line, table)
}

fn dense(n: usize) -> String {
    let row = format!("[{}]", vec!["0.3"; n].join(", "));
    format!("collision = [{}]", vec![row; n].join(",\n"))
}

fn sparse(n: usize, pairs: usize) -> String {
    // pairs (i, j) spread over the swarm by a fixed stride, each once
    let mut listed = Vec::with_capacity(pairs);
    let (mut i, mut j) = (1usize, 2usize);
    while listed.len() < pairs {
        listed.push(format!("[{i}, {j}, 0.25]"));
        j += 7;
        if j > n {
            i += 1;
            j = i + 1;
        }
    }
    format!("collision = {{ default = 0.3, pairs = [{}] }}", listed.join(", "))
}

fn main() {
    println!("| scenario | file (MB) | peak heap of reading it (MB) | peak / file | result |");
    println!("|---|---:|---:|---:|---|");
    let cases = [
        ("N = 5600, one shared gain", with_table(5600, "collision = 0.3")),
        ("N = 5600, sparse form, 100 000 pairs", with_table(5600, &sparse(5600, 100_000))),
        ("N = 1000, dense 1000 × 1000 table", with_table(1000, &dense(1000))),
        ("N = 5600, dense 5600 × 5600 table", with_table(5600, &dense(5600))),
    ];
    for (name, text) in cases {
        let base = LIVE.load(Relaxed);
        PEAK.store(base, Relaxed);
        let r = Scenario::parse(&text, &Default::default());
        let peak = PEAK.load(Relaxed) - base;
        let result = match &r {
            Ok(_) => "read".to_string(),
            Err(e) => format!("refused: {}", e.to_string().chars().take(60).collect::<String>()),
        };
        drop(r);
        let mb = |b: usize| b as f64 / 1e6;
        println!(
            "| {name} | {:.1} | {:.1} | {:.0} | {result} |",
            mb(text.len()),
            mb(peak),
            peak as f64 / text.len() as f64
        );
    }
}
