//! An explicit Runge–Kutta integrator of order 8 with embedded 5th/3rd-order error
//! estimators and Hairer's step-size control: DOP853 (Hairer, Nørsett & Wanner,
//! *Solving Ordinary Differential Equations I*, §II.10).
//!
//! Written here rather than taken from a crate because the closed loop needs what the
//! crates did not give together: a typed stop reason checked on every accepted step (a
//! barrier breach, a non-finite state), rejection of trial stages that leave the
//! potentials' domain (they evaluate to NaN), exact landing on the output grid
//! t_k = k·Δt (no accumulated output times, no interpolation error in the samples the
//! tests read), and counts of steps and evaluations. Its order of accuracy is tested on an
//! ODE with a known solution.

use super::dop853_coeffs::{A, B, BHH, C, E};
use super::rodas;
pub use super::rodas::Field;
use nalgebra::DMatrix;

/// The integration method (`simulation.method`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// DOP853 throughout.
    Dop853,
    /// RODAS4 throughout (a Jacobian and one LU factorisation per step).
    Rodas4,
    /// DOP853, switching to RODAS4 where Hairer's stiffness test finds the step limited by
    /// stability (h·|λ| above 6.1 on 15 accepted steps) and back once h·ρ(J) stays below 3
    /// on 5 RODAS4 steps, so that DOP853 could take them; only for systems of at most
    /// [`AUTO_MAX_STATES`] states (a dense Jacobian and LU per implicit step).
    Auto,
}

impl Method {
    /// The names in scenario files.
    pub const NAMES: [(&'static str, Method); 3] =
        [("dop853", Method::Dop853), ("rodas4", Method::Rodas4), ("auto", Method::Auto)];
    /// The name in scenario files.
    pub fn name(self) -> &'static str {
        Self::NAMES.iter().find(|(_, m)| *m == self).map(|(n, _)| *n).unwrap_or("dop853")
    }
}

/// The largest system [`Method::Auto`] switches to RODAS4 for.
pub const AUTO_MAX_STATES: usize = 400;

/// Why an integration stopped; `E` is what the caller's check reports.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Stop<E> {
    /// The end time was reached.
    ReachedEnd,
    /// The caller's check stopped the run at time t (a barrier breach, …).
    Event {
        /// time (s)
        t: f64,
        /// what happened
        event: E,
    },
    /// The wall-clock deadline passed before the end time was reached.
    Deadline {
        /// time reached (s)
        t: f64,
    },
    /// A state or derivative became non-finite at an accepted step.
    NonFinite {
        /// time (s)
        t: f64,
    },
    /// The step size fell below the resolution of t.
    StepSizeCollapsed {
        /// time (s)
        t: f64,
        /// the step size (s)
        h: f64,
    },
    /// The right-hand side failed and said why ([`Settings::halt`]): a control law of the
    /// library's user returned an error; the run stopped at the last accepted step.
    Failed {
        /// time of the last accepted step (s)
        t: f64,
        /// what failed, with its own time
        message: String,
    },
    /// The step budget was used up.
    StepLimit {
        /// time (s)
        t: f64,
        /// steps taken
        steps: usize,
    },
}

/// Settings of one integration.
#[derive(Debug, Clone)]
pub struct Settings {
    /// relative tolerance
    pub rtol: f64,
    /// absolute tolerance
    pub atol: f64,
    /// largest step (s)
    pub h_max: f64,
    /// step budget
    pub max_steps: usize,
    /// wall-clock deadline, checked before every attempted step (as is an interrupt,
    /// [`crate::interrupt`], which stops the run the same way)
    pub deadline: Option<std::time::Instant>,
    /// Where the right-hand side reports a failure (set once, checked before every attempted
    /// step): the run stops with [`Stop::Failed`] instead of retreating from a NaN.
    pub halt: Option<std::sync::Arc<std::sync::OnceLock<String>>>,
}

/// Counters of one integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct Counts {
    /// accepted steps
    pub steps: usize,
    /// rejected steps
    pub rejected: usize,
    /// right-hand-side evaluations (the Jacobians' dual evaluations not included)
    pub rhs_evaluations: usize,
    /// accepted steps taken by RODAS4
    pub implicit_steps: usize,
    /// Jacobians evaluated (one per RODAS4 step attempted from a new state)
    pub jacobians: usize,
}

/// The outcome of [`integrate`]: states at the output times that were reached.
#[derive(Debug, Clone)]
pub struct Solution<E> {
    /// output times t_k = t0 + k·Δt (and the stop time, when a run stops between them)
    pub t: Vec<f64>,
    /// states at those times
    pub y: Vec<Vec<f64>>,
    /// why it stopped
    pub stop: Stop<E>,
    /// counters
    pub counts: Counts,
}

/// Integrate ẏ = f(t, y) from t0 to t_end with DOP853, sampling at t0 + k·dt.
///
/// `f(t, y, dy)` writes the derivative; `check(t, y, dy)` runs after every accepted step,
/// with the derivative there, and returns a reason to stop; `progress(t)` is told the time
/// after every output sample.
pub fn integrate<E>(
    f: impl FnMut(f64, &[f64], &mut [f64]),
    t0: f64,
    y0: &[f64],
    t_end: f64,
    dt: f64,
    s: &Settings,
    check: impl FnMut(f64, &[f64], &[f64]) -> Option<E>,
    progress: impl FnMut(f64),
) -> Solution<E> {
    let no_jacobian = |_: f64, _: &[f64], _: &mut DMatrix<f64>, _: &mut [f64]| unreachable!("DOP853 needs no Jacobian");
    integrate_with(Method::Dop853, f, no_jacobian, t0, y0, t_end, dt, s, check, progress)
}

/// [`integrate`] with a choice of method; `jac(t, y, J, ft)` writes J = ∂f/∂y and
/// ft = ∂f/∂t (exact) for RODAS4 steps.
///
/// The driver below is not generic: the closures reach it as trait objects, so it is
/// compiled once, in this crate, rather than again for every closure type in every crate
/// that integrates (the test binary held 75 copies of it).
#[allow(clippy::too_many_arguments)]
pub fn integrate_with<E>(
    method: Method,
    mut f: impl FnMut(f64, &[f64], &mut [f64]),
    mut jac: impl FnMut(f64, &[f64], &mut DMatrix<f64>, &mut [f64]),
    t0: f64,
    y0: &[f64],
    t_end: f64,
    dt: f64,
    s: &Settings,
    mut check: impl FnMut(f64, &[f64], &[f64]) -> Option<E>,
    mut progress: impl FnMut(f64),
) -> Solution<E> {
    let mut event = None;
    let mut stop_here = |t: f64, y: &[f64], dy: &[f64]| {
        event = check(t, y, dy);
        event.is_some()
    };
    let sol = drive(method, &mut f, &mut jac, t0, y0, t_end, dt, s, &mut stop_here, &mut progress);
    let stop = match sol.stop {
        Stop::Event { t, event: () } => {
            Stop::Event { t, event: event.expect("the check stopped the run with an event") }
        }
        Stop::ReachedEnd => Stop::ReachedEnd,
        Stop::Deadline { t } => Stop::Deadline { t },
        Stop::NonFinite { t } => Stop::NonFinite { t },
        Stop::StepSizeCollapsed { t, h } => Stop::StepSizeCollapsed { t, h },
        Stop::Failed { t, message } => Stop::Failed { t, message },
        Stop::StepLimit { t, steps } => Stop::StepLimit { t, steps },
    };
    Solution { t: sol.t, y: sol.y, stop, counts: sol.counts }
}

/// `jac(t, y, J, ft)`: J = ∂f/∂y and ft = ∂f/∂t.
pub type Jacobian<'a> = dyn FnMut(f64, &[f64], &mut DMatrix<f64>, &mut [f64]) + 'a;
/// The check after an accepted step, true to stop with an event.
type StopHere<'a> = dyn FnMut(f64, &[f64], &[f64]) -> bool + 'a;

/// [`integrate_with`] over trait objects; `check` returns true to stop with an event.
#[allow(clippy::too_many_arguments)]
fn drive(
    method: Method,
    f: &mut Field<'_>,
    jac: &mut Jacobian<'_>,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    dt: f64,
    s: &Settings,
    check: &mut StopHere<'_>,
    progress: &mut dyn FnMut(f64),
) -> Solution<()> {
    let n = y0.len();
    let auto = method == Method::Auto && n <= AUTO_MAX_STATES;
    let mut implicit = method == Method::Rodas4;
    let (mut jm, mut ft) = (DMatrix::<f64>::zeros(0, 0), Vec::new());
    if method != Method::Dop853 {
        (jm, ft) = (DMatrix::zeros(n, n), vec![0.0; n]);
    }
    let mut jac_at_y = false;
    let mut radius = f64::INFINITY;
    let mut ros = rodas::Scratch::new(if method == Method::Dop853 { 0 } else { n });
    let (mut stiff, mut nonstiff, mut explicit_ok) = (0usize, 0usize, 0usize);
    let mut counts = Counts::default();
    let mut eval = |t: f64, y: &[f64], dy: &mut [f64], counts: &mut Counts| {
        counts.rhs_evaluations += 1;
        f(t, y, dy);
    };
    let mut out_t = vec![t0];
    let mut out_y = vec![y0.to_vec()];
    let mut t = t0;
    let mut y = y0.to_vec();
    let mut k: Vec<Vec<f64>> = vec![vec![0.0; n]; 12];
    let mut ytmp = vec![0.0; n];
    let mut ynew = vec![0.0; n];
    eval(t, &y, &mut k[0], &mut counts);
    let failed = |t: f64| s.halt.as_ref().and_then(|h| h.get()).map(|m| Stop::Failed { t, message: m.clone() });
    if let Some(stop) = failed(t) {
        return Solution { t: out_t, y: out_y, stop, counts };
    }
    if !all_finite(&y) || !all_finite(&k[0]) {
        return Solution { t: out_t, y: out_y, stop: Stop::NonFinite { t }, counts };
    }
    let mut h = initial_step(&mut eval, t, &y, &k[0], s, &mut counts).min(s.h_max).min(t_end - t0);
    let mut reject = false;
    let mut next_out = 1usize;
    let out_time = |k: usize| (t0 + k as f64 * dt).min(t_end);
    let stop = loop {
        if let Some(stop) = failed(t) {
            break stop;
        }
        if counts.steps >= s.max_steps {
            break Stop::StepLimit { t, steps: counts.steps };
        }
        if s.deadline.is_some_and(|d| std::time::Instant::now() > d) || crate::interrupt::requested() {
            break Stop::Deadline { t };
        }
        if 0.1 * h.abs() <= f64::EPSILON * t.abs().max(1.0) {
            break Stop::StepSizeCollapsed { t, h };
        }
        let target = out_time(next_out);
        let mut landing = false;
        if t + 1.01 * h >= target {
            h = target - t;
            landing = true;
        }
        let (err, expo) = if implicit {
            if !jac_at_y {
                jac(t, &y, &mut jm, &mut ft);
                counts.jacobians += 1;
                jac_at_y = true;
                radius = if auto { spectral_radius(&jm) } else { f64::INFINITY };
            }
            let mut fe = |t: f64, y: &[f64], dy: &mut [f64]| eval(t, y, dy, &mut counts);
            let e = rodas::step(&mut fe, &jm, &ft, t, &y, &k[0], h, (s.rtol, s.atol), &mut ros, &mut ynew);
            (e.unwrap_or(f64::NAN), 0.25)
        } else {
            let (err5, err3) =
                rk_step(&mut |t, y, dy| eval(t, y, dy, &mut counts), t, &y, h, &mut k, &mut ytmp, &mut ynew, s);
            let mut deno = err5 + 0.01 * err3;
            if deno <= 0.0 {
                deno = 1.0;
            }
            (h.abs() * err5 * (1.0 / (deno * n as f64)).sqrt(), 0.125)
        };
        if !err.is_finite() {
            // a trial stage left the domain (NaN) or overflowed, or E was singular: retreat
            h *= 0.25;
            reject = true;
            counts.rejected += 1;
            continue;
        }
        let fac11 = err.powf(expo);
        let fac = (1.0 / 6.0_f64).max(3.0_f64.min(fac11 / 0.9));
        let mut h_new = h / fac;
        if err <= 1.0 {
            counts.steps += 1;
            counts.implicit_steps += usize::from(implicit);
            let h_taken = if landing { target - t } else { h };
            t = if landing { target } else { t + h };
            std::mem::swap(&mut y, &mut ynew);
            eval(t, &y, &mut k[0], &mut counts);
            jac_at_y = false;
            if let Some(stop) = failed(t) {
                break stop;
            }
            if !all_finite(&y) || !all_finite(&k[0]) {
                break Stop::NonFinite { t };
            }
            if auto && !implicit {
                // Hairer's stiffness test: h·|λ| ≈ h‖f(y_new) − f(Y_12)‖/‖y_new − Y_12‖
                // with Y_12 the last stage's argument (both at t + h)
                let num: f64 = k[0].iter().zip(&k[11]).map(|(a, b)| (a - b).powi(2)).sum();
                let den: f64 = y.iter().zip(&ytmp).map(|(a, b)| (a - b).powi(2)).sum();
                if den > 0.0 && h_taken * (num / den).sqrt() > 6.1 {
                    nonstiff = 0;
                    stiff += 1;
                    if stiff >= 15 {
                        (implicit, stiff, explicit_ok) = (true, 0, 0);
                    }
                } else {
                    nonstiff += 1;
                    if nonstiff >= 6 {
                        stiff = 0;
                    }
                }
            } else if auto {
                // back to DOP853 once it could take these steps: h·ρ(J) below 3 on 5 steps
                explicit_ok = if h_taken * radius < 3.0 { explicit_ok + 1 } else { 0 };
                if explicit_ok >= 5 {
                    (implicit, nonstiff, stiff) = (false, 0, 0);
                }
            }
            let event = check(t, &y, &k[0]);
            if landing || event {
                out_t.push(t);
                out_y.push(y.clone());
                if landing {
                    next_out += 1;
                    progress(t);
                }
            }
            if event {
                break Stop::Event { t, event: () };
            }
            if landing && target >= t_end {
                break Stop::ReachedEnd;
            }
            h_new = h_new.abs().min(s.h_max);
            if reject {
                h_new = h_new.min(h.abs());
            }
            reject = false;
            h = h_new;
        } else {
            h_new = h / 3.0_f64.min(fac11 / 0.9);
            reject = true;
            counts.rejected += 1;
            h = h_new;
        }
    };
    Solution { t: out_t, y: out_y, stop, counts }
}

/// One DOP853 step of size h from (t, y) with k[0] = f(t, y) given: writes the 8th-order
/// solution into `ynew` and returns the squared scaled norms of the 5th- and 3rd-order
/// error estimates (Hairer's err and err2).
#[allow(clippy::too_many_arguments)]
fn rk_step(
    f: &mut impl FnMut(f64, &[f64], &mut [f64]),
    t: f64,
    y: &[f64],
    h: f64,
    k: &mut [Vec<f64>],
    ytmp: &mut [f64],
    ynew: &mut [f64],
    s: &Settings,
) -> (f64, f64) {
    let n = y.len();
    for st in 1..12 {
        for i in 0..n {
            let mut acc = 0.0;
            for j in 0..st {
                acc += A[st - 1][j] * k[j][i];
            }
            ytmp[i] = y[i] + h * acc;
        }
        f(t + C[st] * h, ytmp, &mut k[st]);
    }
    let (mut err5, mut err3) = (0.0, 0.0);
    for i in 0..n {
        let mut sol = 0.0;
        let mut e5 = 0.0;
        for j in 0..12 {
            sol += B[j] * k[j][i];
            e5 += E[j] * k[j][i];
        }
        ynew[i] = y[i] + h * sol;
        let e3 = sol - BHH[0] * k[0][i] - BHH[1] * k[8][i] - BHH[2] * k[11][i];
        let sc = s.atol + s.rtol * y[i].abs().max(ynew[i].abs());
        err5 += (e5 / sc).powi(2);
        err3 += (e3 / sc).powi(2);
    }
    (err5, err3)
}

/// The spectral radius of a square matrix (its eigenvalues' largest modulus).
fn spectral_radius(m: &DMatrix<f64>) -> f64 {
    let r = m.clone().complex_eigenvalues().iter().map(|z| z.norm()).fold(0.0, f64::max);
    if r.is_finite() {
        r
    } else {
        f64::INFINITY
    }
}

/// Integrate with `steps` equal steps of the 8th-order formula and no error control:
/// the order-of-accuracy test uses this (the adaptive driver shares its step function).
pub fn fixed_steps(
    mut f: impl FnMut(f64, &[f64], &mut [f64]),
    t0: f64,
    y0: &[f64],
    t_end: f64,
    steps: usize,
) -> Vec<f64> {
    let n = y0.len();
    let s = Settings { rtol: 1.0, atol: 1.0, h_max: f64::INFINITY, max_steps: steps, deadline: None, halt: None };
    let h = (t_end - t0) / steps as f64;
    let mut y = y0.to_vec();
    let mut k = vec![vec![0.0; n]; 12];
    let (mut ytmp, mut ynew) = (vec![0.0; n], vec![0.0; n]);
    for step in 0..steps {
        let t = t0 + step as f64 * h;
        f(t, &y, &mut k[0]);
        rk_step(&mut f, t, &y, h, &mut k, &mut ytmp, &mut ynew, &s);
        std::mem::swap(&mut y, &mut ynew);
    }
    y
}

fn all_finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// Hairer's starting step for an order-8 method.
fn initial_step(
    eval: &mut impl FnMut(f64, &[f64], &mut [f64], &mut Counts),
    t: f64,
    y: &[f64],
    f0: &[f64],
    s: &Settings,
    counts: &mut Counts,
) -> f64 {
    let n = y.len() as f64;
    let sc: Vec<f64> = y.iter().map(|v| s.atol + s.rtol * v.abs()).collect();
    let dnf = f0.iter().zip(&sc).map(|(f, c)| (f / c).powi(2)).sum::<f64>();
    let dny = y.iter().zip(&sc).map(|(v, c)| (v / c).powi(2)).sum::<f64>();
    let mut h = if dnf <= 1e-10 || dny <= 1e-10 { 1e-6 } else { (dny / dnf).sqrt() * 0.01 };
    h = h.min(s.h_max);
    let y1: Vec<f64> = y.iter().zip(f0).map(|(v, f)| v + h * f).collect();
    let mut f1 = vec![0.0; y.len()];
    eval(t + h, &y1, &mut f1, counts);
    let der2 = (f1.iter().zip(f0).zip(&sc).map(|((a, b), c)| ((a - b) / c).powi(2)).sum::<f64>() / n).sqrt() / h;
    let der12 = der2.max((dnf / n).sqrt());
    let h1 = if der12 <= 1e-15 { (h * 1e-3).max(1e-6) } else { (0.01 / der12).powf(1.0 / 8.0) };
    let h = (100.0 * h).min(h1).min(s.h_max);
    if h.is_finite() && h > 0.0 {
        h
    } else {
        1e-6
    }
}
