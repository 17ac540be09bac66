//! Right-hand-side and simulation cost: the paper scenario, the vessel, and lattice
//! swarms of N = 4 … 1000 triple integrators (cost per agent must stay flat in N); one
//! step of the equilibrium search on rings of N = 16 and 50 agents.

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

/// N agents on a ring of radius ρ = N·0.48 m / 2π (adjacent agents 0.48 m apart, inside
/// r = 0.5 and R = 0.9; the next ones beyond R + ε) around a region of radius ρ − 0.2: the setting of scenarios/ring.toml.
pub fn ring(n: usize) -> (Scenario, Vec<[f64; 2]>) {
    let rho = n as f64 * 0.48 / std::f64::consts::TAU;
    let p: Vec<[f64; 2]> = (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            [rho * a.cos(), rho * a.sin()]
        })
        .collect();
    let pos: Vec<String> = p.iter().map(|q| format!("[{}, {}]", q[0], q[1])).collect();
    let text = format!(
        r#"name = "ring{n}"
[dynamics]
model = "integrator-chain-lip"
order = 3
theta = [0.1, 0.5, 0.5]
[region]
radius = {r0}
[agents]
positions = [{pos}]
[ranges]
danger = 0.5
communication = 0.9
[gains]
target = 0.05
collision = 0.3
barrier = 0.01
kappa = [0.5, 4.0, 4.0]
gamma = 5.0
"#,
        r0 = rho - 0.2,
        pos = pos.join(", ")
    );
    (Scenario::parse(&text, &Overrides::default()).expect("ring scenario"), p)
}

fn bench_equilibrium(c: &mut Criterion) {
    use corral::certify::equilibrium::{self, EqSettings};
    let mut g = c.benchmark_group("equilibrium_step");
    g.sample_size(10);
    for n in [16usize, 50] {
        let (s, p) = ring(n);
        // one Levenberg–Marquardt step (Hessian by duals, one Clarabel QP, the checks)
        let set = EqSettings { steps: 1, ..EqSettings::default() };
        let o = equilibrium::search(&s.system, &p, &set);
        assert!(o.rejected.is_none() && o.steps == 1, "the benchmark must take a real step: {:?}", o.rejected);
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| equilibrium::search(&s.system, black_box(&p), &set))
        });
    }
    g.finish();
}

criterion_group!(benches, bench_rhs, bench_simulate, bench_equilibrium);
criterion_main!(benches);
