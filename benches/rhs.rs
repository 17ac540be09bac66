//! Right-hand-side and simulation cost: the paper scenario, the vessel, and lattice
//! swarms of N = 4 … 1000 triple integrators (cost per agent must stay flat in N).

use corral::scenario::{Overrides, Scenario};
use corral::sim;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::hint::black_box;

fn load(path: &str) -> Scenario {
    Scenario::load(path.as_ref(), &Overrides::default()).expect("scenario")
}

/// N agents on a square lattice of spacing 0.8 m (R = 1: four neighbours inside),
/// in a region big enough for them.
pub fn lattice(n: usize) -> Scenario {
    let side = (n as f64).sqrt().ceil() as usize;
    let pos: Vec<String> =
        (0..n).map(|k| format!("[{}, {}]", 0.8 * (k % side) as f64, 0.8 * (k / side) as f64)).collect();
    let r0 = 0.8 * side as f64 + 2.0;
    let text = format!(
        r#"name = "lattice"
[dynamics]
model = "integrator-chain-lip"
order = 3
theta = [0.1, 0.5, 0.5]
[region]
radius = {r0}
x = {{ poly = [-20.0, 1.0] }}
y = {{ sin = [{{ amp = 1.0, freq = 1.0 }}] }}
[agents]
positions = [{}]
[ranges]
danger = 0.5
communication = 1.0
[gains]
target = 0.05
collision = 0.3
barrier = 0.01
kappa = [0.5, 4.0, 4.0]
gamma = 5.0
"#,
        pos.join(", ")
    );
    Scenario::parse(&text, &Overrides::default()).expect("lattice scenario")
}

fn bench_rhs(c: &mut Criterion) {
    for (name, path) in [("paper", "scenarios/paper.toml"), ("vessel", "scenarios/vessel.toml")] {
        let s = load(path);
        let y = sim::pack(&s.initial);
        let mut dy = vec![0.0; y.len()];
        c.bench_function(&format!("rhs/{name}"), |b| {
            b.iter(|| sim::rhs(&s.system, black_box(0.3), black_box(&y), &mut dy))
        });
    }
    let mut g = c.benchmark_group("rhs_lattice");
    for n in [4usize, 50, 200, 1000] {
        let s = lattice(n);
        let y = sim::pack(&s.initial);
        let mut dy = vec![0.0; y.len()];
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| sim::rhs(&s.system, black_box(0.3), black_box(&y), &mut dy))
        });
    }
    g.finish();
}

fn bench_simulate(c: &mut Criterion) {
    let s = load("scenarios/paper.toml");
    let mut g = c.benchmark_group("simulate");
    g.sample_size(10);
    g.bench_function("paper", |b| b.iter(|| sim::simulate(&s.system, &s.initial, &s.sim, |_| {})));
    g.finish();
}

criterion_group!(benches, bench_rhs, bench_simulate);
criterion_main!(benches);
