//! Right-hand-side and simulation cost: the paper scenario, the vessel (compiled and as
//! expressions), the hovercraft, and lattice
//! swarms of N = 4 … 10⁴ triple integrators (cost per agent must stay flat in N); the 20 s
//! runs of the paper scenario and the vessel; 1 s of
//! the generated lattice at N = 64 and 1024; one step of the equilibrium search on rings
//! of N = 16, 50, 256 and 1024 agents.

#[path = "../tests/it/common/mod.rs"]
mod common;

use common::{lattice, ring_of, shipped};
use corral::sim;
use criterion::{criterion_group, BenchmarkId, Criterion, Throughput};
use std::hint::black_box;

fn bench_rhs(c: &mut Criterion) {
    // the vessel with the level-2 products in closed form (exact) and seeded per colour
    // (exact-seeded), side by side
    for (name, law) in [("paper", "exact"), ("vessel", "exact"), ("vessel", "exact-seeded")] {
        let s = shipped(name, Some(law), None, None);
        let name = if law == "exact" { name.to_string() } else { format!("{name}-{law}") };
        let y = s.initial.to_state();
        let mut dy = vec![0.0; y.len()];
        c.bench_function(&format!("rhs/{name}"), |b| {
            b.iter(|| sim::rhs(&s.system, black_box(0.3), black_box(&y), &mut dy))
        });
    }
    // the vessel written as expressions (model = "expr") beside the compiled one above,
    // and the hovercraft (an expression model of order 2)
    for (name, s) in [("vessel-expr", common::as_expr(&common::vessel())), ("hovercraft", common::hovercraft())] {
        let y = s.initial.to_state();
        let mut dy = vec![0.0; y.len()];
        c.bench_function(&format!("rhs/{name}"), |b| {
            b.iter(|| sim::rhs(&s.system, black_box(0.3), black_box(&y), &mut dy))
        });
    }
    let mut g = c.benchmark_group("rhs_lattice");
    for n in [4usize, 50, 200, 1000, 10_000] {
        let s = lattice(n);
        let y = s.initial.to_state();
        let mut dy = vec![0.0; y.len()];
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| sim::rhs(&s.system, black_box(0.3), black_box(&y), &mut dy))
        });
    }
    g.finish();
}

/// The 20 s runs of scenarios/paper.toml and scenarios/vessel.toml side by side (the
/// vessel's close-approach transient against the paper's run: README's "Speed and scale").
fn bench_simulate(c: &mut Criterion) {
    let mut g = c.benchmark_group("simulate");
    g.sample_size(10);
    for (name, s) in [("paper", common::paper()), ("vessel", common::vessel())] {
        g.bench_function(name, |b| b.iter(|| sim::simulate(&s.system, &s.initial, &s.sim, |_| {})));
    }
    g.finish();
}

/// 1 s of the generated lattice (`corral generate lattice --n N`) at N = 64 and 1024, side
/// by side: criterion's throughput is agents × simulated seconds per second, so the ratio
/// of the two is the growth of the cost per agent and simulated second.
/// The same with neighbour-only collision pairs (`corral generate lattice --pairs
/// neighbors`): the group `simulate_lattice_neighbors`.
fn bench_simulate_lattice(c: &mut Criterion) {
    use corral::scenario::{generate, Overrides, Scenario};
    use corral::system::CollisionPairs;
    for (group, pairs) in
        [("simulate_lattice", CollisionPairs::Sensed), ("simulate_lattice_neighbors", CollisionPairs::Neighbors)]
    {
        let mut g = c.benchmark_group(group);
        g.sample_size(10);
        for n in [64usize, 1024] {
            let text = generate::lattice(n, 0.8, pairs).unwrap().replace("t_end = 20.0", "t_end = 1.0");
            let s = Scenario::parse(&text, &Overrides::default()).unwrap();
            g.throughput(Throughput::Elements(n as u64));
            g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
                b.iter(|| sim::simulate(&s.system, &s.initial, &s.sim, |_| {}))
            });
        }
        g.finish();
    }
}

fn bench_equilibrium(c: &mut Criterion) {
    use corral::certify::search::lm;
    use corral::certify::spec::EqSettings;
    let mut g = c.benchmark_group("equilibrium_step");
    g.sample_size(10);
    // 256 and 1024: the dense Hessian, H² and its Cholesky factor that the step still uses
    for n in [16usize, 50, 256, 1024] {
        let (s, p) = ring_of(n);
        // one Levenberg–Marquardt step (Hessian by duals, one Clarabel QP, the checks)
        let set = EqSettings { steps: 1, ..EqSettings::default() };
        let o = lm::search(&s.system, &p, &set);
        assert!(o.rejected.is_none() && o.steps == 1, "the benchmark must take a real step: {:?}", o.rejected);
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| lm::search(&s.system, black_box(&p), &set))
        });
    }
    g.finish();
}

criterion_group!(benches, bench_rhs, bench_simulate, bench_simulate_lattice, bench_equilibrium);

// criterion_main!, with the allocator set as the corral binary sets it (corral::alloc)
fn main() {
    corral::alloc::keep_freed_memory();
    benches();
    Criterion::default().configure_from_args().final_summary();
}
