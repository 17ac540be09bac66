//! `corral::sim::rodas`, tested from outside the library (moved from its source file: the
//! library is compiled once for the tests).

use corral::sim::rodas::*;
use nalgebra::DMatrix;

/// The transcribed coefficients are those of one method: with Γ⁻¹ = I/γ − (c_ij) and
/// (α_ij) = (a_ij) Γ, the stage times are the row sums of α and d_i those of Γ.
#[test]
fn coefficients_are_consistent() {
    let mut gi = DMatrix::<f64>::identity(6, 6) / GAMMA;
    let mut a = DMatrix::<f64>::zeros(6, 6);
    for r in 1..6 {
        for c in 0..r {
            gi[(r, c)] -= CC[r - 1][c];
            a[(r, c)] = A[r - 1][c];
        }
    }
    let g = gi.try_inverse().unwrap();
    let alpha = &a * &g;
    for i in 0..6 {
        let d: f64 = g.row(i).sum();
        let c: f64 = alpha.row(i).sum();
        assert!((d - D[i]).abs() < 1e-12, "d_{i}: {d} vs {}", D[i]);
        assert!((c - C[i]).abs() < 1e-12, "c_{i}: {c} vs {}", C[i]);
    }
}

/// Order 4 on a non-autonomous linear problem, y' = −2y + t² + cos t (every stage and
/// the ∂f/∂t terms enter): halving h divides the global error by 2⁴ within 15 %.
#[test]
fn order_four() {
    let f = |t: f64, y: &[f64], dy: &mut [f64]| dy[0] = -2.0 * y[0] + t * t + t.cos();
    let exact = |t: f64| {
        // particular solution a t² + b t + c + p cos t + q sin t, plus C e^{-2t}
        let (a, b, c) = (0.5, -0.5, 0.25);
        let (p, q) = (0.4, 0.2);
        let part = |t: f64| a * t * t + b * t + c + p * t.cos() + q * t.sin();
        part(t) + (1.0 - part(0.0)) * (-2.0 * t).exp()
    };
    let run = |steps: usize| {
        let h = 1.0 / steps as f64;
        let mut y = vec![1.0];
        let mut sc = Scratch::new(1);
        let mut f = f;
        for s in 0..steps {
            let t = s as f64 * h;
            let mut f0 = [0.0];
            f(t, &y, &mut f0);
            let jac = DMatrix::from_element(1, 1, -2.0);
            let ft = [2.0 * t - t.sin()];
            let mut yn = [0.0];
            step(&mut f, &jac, &ft, t, &y, &f0, h, (1.0, 1.0), &mut sc, &mut yn).unwrap();
            y[0] = yn[0];
        }
        (y[0] - exact(1.0)).abs()
    };
    let (e1, e2) = (run(20), run(40));
    let ratio = e1 / e2;
    assert!((ratio / 16.0 - 1.0).abs() < 0.15, "error ratio {ratio} for halved h ({e1:e}, {e2:e})");
}

/// L-stability: on y' = λy with hλ = −10⁶ one step leaves |y| ≪ 1.
#[test]
fn damps_the_stiff_limit() {
    let lam = -1e6;
    let mut f = |_t: f64, y: &[f64], dy: &mut [f64]| dy[0] = lam * y[0];
    let mut sc = Scratch::new(1);
    let mut yn = [0.0];
    let jac = DMatrix::from_element(1, 1, lam);
    step(&mut f, &jac, &[0.0], 0.0, &[1.0], &[lam], 1.0, (1e-6, 1e-6), &mut sc, &mut yn).unwrap();
    assert!(yn[0].abs() < 1e-5, "y after one step: {}", yn[0]);
}
