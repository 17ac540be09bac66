//! Where a scenario's integration spends its right-hand sides, and what limits the step:
//! the closed loop's Jacobian spectrum (exact, by dual numbers) along the run, beside the
//! evaluations per time window.
//!
//! `cargo run --release --example stiffness -- scenarios/vessel.toml [T_END]`
//!
//! A step held by stability shows as h·|λ|max near DOP853's stability bound (≈ 6) with few
//! evaluations per unit of change in the solution; a step held by accuracy as evaluations
//! concentrated where the solution itself changes fast. README's performance section reads
//! the vessel's output.

use corral::scenario::{Overrides, Scenario};
use corral::sim::dop853::{integrate_with, Settings};
use corral::sim::{self, Method};
use std::cell::RefCell;

fn main() {
    let mut args = std::env::args().skip(1);
    let path = args.next().unwrap_or_else(|| "scenarios/vessel.toml".into());
    let s = Scenario::load(std::path::Path::new(&path), &Overrides::default()).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(2)
    });
    let t_end: f64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(s.sim.t_end.min(3.0));
    let times = RefCell::new(Vec::new());
    let set = Settings {
        rtol: s.sim.rtol,
        atol: s.sim.atol,
        h_max: sim::MAX_STEP,
        max_steps: 5_000_000,
        deadline: None,
        halt: None,
    };
    let sol = integrate_with(
        Method::Dop853,
        |t, y, dy| {
            times.borrow_mut().push(t);
            sim::rhs(&s.system, t, y, dy)
        },
        |t, y, jm, ft| sim::jacobian(&s.system, t, y, jm, ft),
        s.initial.t,
        &s.initial.to_state(),
        s.initial.t + t_end,
        s.sim.output_dt,
        &set,
        |_, _, _| None::<()>,
        |_| {},
    );
    let times = times.into_inner();
    println!(
        "{}: {} steps, {} rejected, {} right-hand sides over {t_end} s",
        s.name, sol.counts.steps, sol.counts.rejected, sol.counts.rhs_evaluations
    );
    println!("{:>7} {:>10} {:>26} {:>10} {:>8}", "t (s)", "|λ|max", "λ of largest modulus", "max Re λ", "rhs");
    let n = sol.y[0].len();
    let step = ((sol.t.len() as f64) / 30.0).ceil().max(1.0) as usize;
    for (k, (t, y)) in sol.t.iter().zip(&sol.y).enumerate().step_by(step) {
        let mut jm = nalgebra::DMatrix::zeros(n, n);
        let mut ft = vec![0.0; n];
        sim::jacobian(&s.system, *t, y, &mut jm, &mut ft);
        let ev = jm.complex_eigenvalues();
        let top = ev.iter().max_by(|a, b| a.norm().total_cmp(&b.norm())).copied().unwrap_or_default();
        let max_re = ev.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
        let next = sol.t.get(k + step).copied().unwrap_or(f64::INFINITY);
        let rhs = times.iter().filter(|&&x| x >= *t && x < next).count();
        println!("{t:7.2} {:10.1} {:>26} {max_re:10.2} {rhs:8}", top.norm(), format!("{:.1} {:+.1}i", top.re, top.im));
    }
}
