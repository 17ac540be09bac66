//! The paper-literal controller against the exact one: equal where proofs/paper-controller.md
//! says they must be, different (by more than rounding) where it says they differ, and
//! finite everywhere.

use crate::common;

use crate::common::{formation, generated, rel, state, state_in, with_controller};
use corral::certify::sampling;
use corral::lyapunov;

/// Matched uncertainty and H_i ⊂ G_i: u and θ̂̇ agree to rounding for m = 1..4.
#[test]
fn paper_equals_exact_for_matched_chains() {
    for m in 1..=4 {
        for n in [1usize, 3, 5] {
            let pos = formation(5 + m as u64 * 10 + n as u64, n, [0.0, 0.0], 0.02);
            for pot in ["smooth", "paper"] {
                let exact = generated("integrator-chain-lip", m, &pos, pot, "neighbors");
                let paper = with_controller(&exact, "paper");
                let mut checked = 0;
                let mut seed = m as u64 * 100 + n as u64;
                while checked < 10 {
                    seed += 1000;
                    let Some(pt) = state(&exact, seed) else {
                        continue;
                    };
                    checked += 1;
                    let a = lyapunov::evaluate(&exact.system, &pt);
                    let b = lyapunov::evaluate(&paper.system, &pt);
                    for i in 0..n {
                        for c in 0..2 {
                            assert!(
                                rel(a.control.u[i][c], b.control.u[i][c]) < 1e-12,
                                "m={m} n={n} u: {:?} vs {:?}",
                                a.control.u[i],
                                b.control.u[i]
                            );
                        }
                    }
                    for (x, y) in a.control.theta_hat_dot.iter().zip(&b.control.theta_hat_dot) {
                        assert!(rel(*x, *y) < 1e-12);
                    }
                    if pot == "smooth" || sampling::distance_to_switching(&exact.system, &pt) > 1e-3 {
                        assert!(b.identity_residual() < 1e-8);
                    }
                }
            }
        }
    }
}

/// Unmatched uncertainty (the vessel): the paper's controller misses cross-agent terms,
/// u differs and (17) fails by far more than rounding.
#[test]
fn paper_differs_on_vessel() {
    let exact = common::vessel();
    let paper = with_controller(&exact, "paper");
    let mut checked = 0;
    let mut seed = 9;
    while checked < 20 {
        seed += 1;
        let Some(pt) = state(&exact, seed) else { continue };
        checked += 1;
        let a = lyapunov::evaluate(&exact.system, &pt);
        let b = lyapunov::evaluate(&paper.system, &pt);
        let du = (0..4)
            .map(|i| rel(a.control.u[i][0], b.control.u[i][0]).max(rel(a.control.u[i][1], b.control.u[i][1])))
            .fold(0.0, f64::max);
        assert!(du > 1e-6, "u differs: {du}");
        assert!(a.identity_residual() < 1e-8);
        assert!(b.identity_residual() > 1e-6, "paper residual {}", b.identity_residual());
    }
}

/// With sensed collision pairs, a non-neighbour within r enters g_i but not the paper's
/// sums over G_i: u_i differs and (17) fails; with that pair outside r they agree again.
#[test]
fn paper_differs_with_sensed_non_neighbour() {
    let base = common::shipped("paper", None, None, Some("sensed"));
    let paper = with_controller(&base, "paper");
    let mut pt = base.initial.clone();
    for (k, q) in pt.x.iter_mut().enumerate() {
        if k % 3 != 0 {
            *q = [0.1 * k as f64, -0.05 * k as f64];
        }
    }
    // agent 4 (not a neighbour of agent 1) moved within r = 0.5 of agent 1
    pt.x[9] = [-2.9, 3.1];
    let a = lyapunov::evaluate(&base.system, &pt);
    let b = lyapunov::evaluate(&paper.system, &pt);
    assert!(rel(a.control.u[0][0], b.control.u[0][0]).max(rel(a.control.u[0][1], b.control.u[0][1])) > 1e-6);
    assert!(a.identity_residual() < 1e-8 && b.identity_residual() > 1e-6);
    // agent 4 back beyond r: no sensed non-neighbour, the controllers agree
    pt.x[9] = [-2.9, 4.0];
    let a = lyapunov::evaluate(&base.system, &pt);
    let b = lyapunov::evaluate(&paper.system, &pt);
    for i in 0..4 {
        assert!(rel(a.control.u[i][0], b.control.u[i][0]) < 1e-12 && rel(a.control.u[i][1], b.control.u[i][1]) < 1e-12);
    }
}

/// Outside the cases it was written for the paper's controller still returns finite numbers.
#[test]
fn paper_controller_is_finite_everywhere() {
    for k in 0..60usize {
        let vessel = k % 2 == 0;
        let (model, m) = if vessel { ("vessel", 3) } else { ("integrator-chain-lip", 1 + k % 4) };
        let pos = formation(17 + k as u64, 1 + k % 6, [0.0, 0.0], 0.02);
        let s = generated(
            model,
            m,
            &pos,
            if k % 3 == 0 { "paper" } else { "smooth" },
            if k % 4 < 2 { "sensed" } else { "neighbors" },
        );
        let p = with_controller(&s, "paper");
        let Some(pt) = state_in(&p, &corral::certify::measure::residuals::domain(0.3), k as u64) else {
            continue;
        };
        let ev = lyapunov::evaluate(&p.system, &pt);
        assert!(ev.v.is_finite() && ev.v_dot.is_finite() && ev.v_dot_claimed.is_finite());
        assert!(ev.control.u.iter().all(|u| u[0].is_finite() && u[1].is_finite()));
        assert!(ev.control.theta_hat_dot.iter().all(|x| x.is_finite()));
    }
}
