//! RODAS4: Hairer and Wanner's 6-stage, order-4(3), L-stable, stiffly accurate
//! Rosenbrock method (*Solving Ordinary Differential Equations II*, 2nd ed., §IV.7;
//! coefficients of their code `rodas.f`), in the transformed form that needs one LU
//! factorisation of E = I/(hγ) − J per step and no Newton iteration:
//!
//! ```text
//! E k_i = f(t + c_i h, y + Σ_{j<i} a_ij k_j) + Σ_{j<i} (c_ij / h) k_j + h d_i ∂f/∂t,
//! y_new = y + Σ_{j≤4} a_5j k_j + k_5 + k_6,   error estimate k_6.
//! ```
//!
//! J = ∂f/∂y and ∂f/∂t must be exact (a Rosenbrock method's order rests on it): the
//! caller provides them, corral from a dual-number evaluation of the closed loop.

use nalgebra::{DMatrix, DVector};

/// γ, the diagonal of the method.
pub const GAMMA: f64 = 0.25;
/// Stage times c_i.
pub const C: [f64; 6] = [0.0, 0.386, 0.21, 0.63, 1.0, 1.0];
/// Coefficients of ∂f/∂t per stage (d_i = Σ_j γ_ij).
pub const D: [f64; 6] = [0.25, -0.1043, 0.1035, -0.0362, 0.0, 0.0];
/// a_ij (transformed), rows 2..6; row 6 is row 5 with a_65 = 1 (stiffly accurate).
pub const A: [[f64; 5]; 5] = [
    [1.544, 0.0, 0.0, 0.0, 0.0],
    [0.9466785280815826, 0.2557011698983284, 0.0, 0.0, 0.0],
    [3.314825187068521, 2.896124015972201, 0.9986419139977817, 0.0, 0.0],
    [1.221224509226641, 6.019134481288629, 12.53708332932087, -0.687886036105895, 0.0],
    [1.221224509226641, 6.019134481288629, 12.53708332932087, -0.687886036105895, 1.0],
];
/// c_ij (transformed), rows 2..6.
pub const CC: [[f64; 5]; 5] = [
    [-5.6688, 0.0, 0.0, 0.0, 0.0],
    [-2.430093356833875, -0.2063599157091915, 0.0, 0.0, 0.0],
    [-0.1073529058151375, -9.594562251023355, -20.47028614809616, 0.0, 0.0],
    [7.496443313967647, -10.24680431464352, -33.99990352819905, 11.7089089320616, 0.0],
    [8.083246795921522, -7.981132988064893, -31.52159432874371, 16.31930543123136, -6.058818238834054],
];

/// Scratch of one RODAS4 step.
#[derive(Debug, Clone)]
pub struct Scratch {
    k: Vec<DVector<f64>>,
    arg: Vec<f64>,
    fy: Vec<f64>,
}

impl Scratch {
    /// For a system of n states.
    pub fn new(n: usize) -> Self {
        Scratch { k: vec![DVector::zeros(n); 6], arg: vec![0.0; n], fy: vec![0.0; n] }
    }
}

/// A right-hand side `f(t, y, dy)` as the integrators' driver takes it (a trait object: the
/// driver is compiled once, whatever closure it is given).
pub type Field<'a> = dyn FnMut(f64, &[f64], &mut [f64]) + 'a;

/// One RODAS4 step of size h from (t, y), with f0 = f(t, y), J = ∂f/∂y and ft = ∂f/∂t
/// there: writes y_new and returns the scaled RMS norm of the error estimate k_6, or
/// `None` when E is singular (the caller shrinks h).
#[allow(clippy::too_many_arguments)]
pub fn step(
    f: &mut Field<'_>,
    jac: &DMatrix<f64>,
    ft: &[f64],
    t: f64,
    y: &[f64],
    f0: &[f64],
    h: f64,
    (rtol, atol): (f64, f64),
    sc: &mut Scratch,
    ynew: &mut [f64],
) -> Option<f64> {
    let n = y.len();
    let mut e = -jac.clone();
    for i in 0..n {
        e[(i, i)] += 1.0 / (h * GAMMA);
    }
    let lu = e.lu();
    for st in 0..6 {
        // the stage argument and f there (stage 1 uses f0)
        if st == 0 {
            sc.fy.copy_from_slice(f0);
        } else {
            for i in 0..n {
                let mut acc = y[i];
                for j in 0..st {
                    acc += A[st - 1][j] * sc.k[j][i];
                }
                sc.arg[i] = acc;
            }
            f(t + C[st] * h, &sc.arg, &mut sc.fy);
        }
        let mut rhs = DVector::from_column_slice(&sc.fy);
        for i in 0..n {
            let mut acc = h * D[st] * ft[i];
            if st > 0 {
                for j in 0..st {
                    acc += CC[st - 1][j] / h * sc.k[j][i];
                }
            }
            rhs[i] += acc;
        }
        if !lu.solve_mut(&mut rhs) {
            return None;
        }
        sc.k[st] = rhs;
    }
    let mut err = 0.0;
    for i in 0..n {
        ynew[i] = sc.arg[i] + sc.k[5][i];
        let s = atol + rtol * y[i].abs().max(ynew[i].abs());
        err += (sc.k[5][i] / s).powi(2);
    }
    Some((err / n as f64).sqrt())
}
