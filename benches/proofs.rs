//! The interval proofs' cost (proofs/interval-arithmetic.md): one equilibrium proof on the
//! 16-agent ring (smooth potentials: a strict local minimum; the paper's: a saddle of
//! index 9) and on the 48-agent ring of scenarios/ring48.toml, side by side with one
//! floating-point classification of the same equilibrium (the dual-number Hessian and its
//! eigenvalues), and the proof of Properties 1–3; one validated step of the tube
//! (proofs/validated-integration.md) on the paper scenario from a point and from a box, side
//! by side with one interval evaluation of the field and its Jacobian over the box.

#[path = "../tests/it/common/mod.rs"]
mod common;

use common::shipped;
use corral::certify::search::{classify as equilibrium, lm};
use corral::certify::spec::EqSettings;
use corral::proof;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn bench_proofs(c: &mut Criterion) {
    let mut g = c.benchmark_group("proof");
    g.sample_size(20);
    for (name, pot) in [("ring", "smooth"), ("ring", "paper"), ("ring48", "smooth")] {
        let s = shipped(name, None, Some(pot), None);
        let m = s.system.m();
        let c0 = s.system.region.centre(0.0);
        let start: Vec<[f64; 2]> = s.initial.x.iter().step_by(m).map(|q| [q[0] - c0[0], q[1] - c0[1]]).collect();
        let p = lm::search(&s.system, &start, &EqSettings::default()).found.expect("the ring's equilibrium").positions;
        let sys = equilibrium::system_for(&s.system, &p);
        let land = proof::landscape(&sys);
        g.bench_function(format!("equilibrium/{name}-{pot}"), |b| {
            b.iter(|| proof::prove(&land, black_box(&p)).unwrap())
        });
        g.bench_function(format!("classify/{name}-{pot}"), |b| b.iter(|| equilibrium::classify(&sys, black_box(&p))));
    }
    for pot in ["paper", "smooth"] {
        let s = shipped("paper", None, Some(pot), None);
        g.bench_function(format!("potentials/{pot}"), |b| {
            b.iter(|| proof::potentials::prove_potentials(black_box(&s.system.pot)).unwrap())
        });
    }
    g.finish();
}

fn bench_tube(c: &mut Criterion) {
    use corral::proof::tube::{self, Field};
    use corral::scalar::Interval;
    let mut g = c.benchmark_group("tube");
    g.sample_size(10);
    let s = shipped("paper", None, Some("smooth"), Some("sensed"));
    let f = tube::ClosedLoop::new(&s.system).expect("the scenario's own law");
    let y = s.initial.to_state();
    for rho in [0.0, 1e-6] {
        let set = tube::Set::from_box(0.0, &y, rho);
        g.bench_function(format!("step/paper-smooth-sensed/rho={rho:e}"), |b| {
            // a step of 1e-4 s from t = 0
            b.iter(|| tube::step::step(&f, black_box(&set), 1e-4).expect("a step of 1e-4 is validated"))
        });
    }
    let boxed: Vec<Interval> = y.iter().map(|&c| Interval::around(c, 1e-6)).collect();
    let tt = Interval::new(0.0, 1e-4);
    g.bench_function("field/paper-smooth-sensed", |b| b.iter(|| f.value(tt, black_box(&boxed))));
    g.bench_function("jacobian/paper-smooth-sensed", |b| b.iter(|| f.jacobian(tt, black_box(&boxed))));
    g.finish();
}

criterion_group!(benches, bench_proofs, bench_tube);
criterion_main!(benches);
