//! Sampled-data control (`implementation.sample_period = h`): the controller is evaluated at
//! t_k = t_0 + k·h from the state there, and its outputs — u (saturated where asked), Θ̂̇
//! and a user law's state derivative — are held on [t_k, t_{k+1}) (zero-order hold). The
//! integration runs segment by segment, each ending on the next sample instant or output
//! time, so that no step straddles a switch of the held input; the caller's check sees every
//! accepted step of every segment, as in a continuous run.

use super::dop853::{self, Counts, Method, Settings, Solution, Stop};
use super::run::Breach;
use crate::controller::custom::LawFailure;
use crate::model::Dynamics;
use crate::point::Point;
use crate::system::System;
use nalgebra::DMatrix;

/// What the controller output at the last sample instant, held until the next.
#[derive(Debug, Clone)]
pub struct Held {
    /// u_i
    pub u: Vec<[f64; 2]>,
    /// Θ̂̇
    pub theta_hat_dot: Vec<f64>,
    /// a user law's state derivative
    pub states_dot: Vec<f64>,
}

/// The controller's outputs at the state (t, y).
pub fn hold<M: Dynamics>(sys: &System<M>, t: f64, y: &[f64]) -> Result<Held, LawFailure> {
    let l = sys.layout();
    let pt = Point::from_state(l, t, y);
    match &sys.custom {
        None => {
            let c = crate::controller::control(sys, &sys.structure(&pt.x), &pt);
            Ok(Held { u: c.u, theta_hat_dot: c.theta_hat_dot, states_dot: vec![] })
        }
        Some(law) => {
            let mut o = law.control(sys, &pt, &y[l.state_len()..])?;
            sys.implementation.saturate(&mut o.u);
            Ok(Held { u: o.u, theta_hat_dot: o.theta_hat_dot, states_dot: o.states_dot })
        }
    }
}

/// The plant's field with the held outputs.
fn held_field<M: Dynamics>(sys: &System<M>, held: &Held, t: f64, y: &[f64], dy: &mut [f64]) {
    let l = sys.layout();
    let pt = Point::from_state(l, t, y);
    let xd = sys.plant_field(&pt.x, &held.u);
    for (k, v) in xd.iter().enumerate() {
        dy[2 * k] = v[0];
        dy[2 * k + 1] = v[1];
    }
    let base = l.state_len();
    dy[2 * xd.len()..base].copy_from_slice(&held.theta_hat_dot);
    dy[base..].copy_from_slice(&held.states_dot);
}

/// What a sampled integration returns: the solution, per output the input the plant
/// received there (held since the last sample instant, which is the output time itself
/// when they coincide), and where a user's law failed.
pub type Sampled = (Solution<Breach>, Vec<Vec<[f64; 2]>>, Option<LawFailure>);

/// Integrate the sampled loop from (t0, y0) to t_end, writing at t0 + j·dt.
pub fn integrate<M: Dynamics>(
    sys: &System<M>,
    period: f64,
    method: Method,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    dt: f64,
    s: &Settings,
    check: &mut impl FnMut(f64, &[f64], &[f64]) -> Option<Breach>,
    progress: &mut impl FnMut(f64),
) -> Sampled {
    let mut counts = Counts::default();
    let (mut out_t, mut out_y) = (vec![t0], vec![y0.to_vec()]);
    let (mut t, mut y) = (t0, y0.to_vec());
    let mut failure = None;
    let mut failed = |t: f64, e: LawFailure| {
        let stop = Stop::Failed { t, message: e.to_string() };
        failure = Some(e);
        stop
    };
    let mut held = match hold(sys, t, &y) {
        Ok(h) => h,
        Err(e) => {
            let stop = failed(t, e);
            return (Solution { t: out_t, y: out_y, stop, counts }, vec![vec![[f64::NAN; 2]; sys.n]], failure);
        }
    };
    let mut inputs = vec![held.u.clone()];
    let (mut k, mut j) = (1usize, 1usize);
    let stop = loop {
        let next_sample = (t0 + k as f64 * period).min(t_end);
        let next_out = (t0 + j as f64 * dt).min(t_end);
        let b = next_sample.min(next_out);
        // a sample instant and an output time that differ by rounding (100·10⁻⁴ against
        // 10⁻²) are one instant: never a segment of a few ulps
        let at_sample = next_sample - b <= 1e-9 * period;
        let at_out = next_out - b <= 1e-9 * dt;
        let sol = {
            let h = &held;
            dop853::integrate_with(
                method,
                |t, y, dy| held_field(sys, h, t, y, dy),
                |t, y, jm, ft| fd_jacobian(|t, y, dy| held_field(sys, h, t, y, dy), t, y, jm, ft),
                t,
                &y,
                b,
                b - t,
                s,
                &mut *check,
                |_| {},
            )
        };
        counts.steps += sol.counts.steps;
        counts.rejected += sol.counts.rejected;
        counts.rhs_evaluations += sol.counts.rhs_evaluations;
        counts.implicit_steps += sol.counts.implicit_steps;
        counts.jacobians += sol.counts.jacobians;
        let (last_t, last_y) = (*sol.t.last().expect("t0"), sol.y.last().expect("y0").clone());
        if sol.stop != Stop::ReachedEnd {
            if matches!(sol.stop, Stop::Event { .. }) && last_t > t {
                out_t.push(last_t);
                out_y.push(last_y);
                inputs.push(held.u.clone());
            }
            break sol.stop;
        }
        (t, y) = (b, last_y);
        if at_sample {
            k += 1;
            held = match hold(sys, t, &y) {
                Ok(h) => h,
                Err(e) => break failed(t, e),
            };
        }
        if at_out {
            j += 1;
            out_t.push(t);
            out_y.push(y.clone());
            inputs.push(held.u.clone());
            progress(t);
        }
        if b >= t_end {
            break Stop::ReachedEnd;
        }
    };
    (Solution { t: out_t, y: out_y, stop, counts }, inputs, failure)
}

/// J = ∂f/∂y and ∂f/∂t of any field by forward differences with steps √ε·max(1, |y_c|)
/// (√ε·max(1, |t|) for t).
pub fn fd_jacobian(
    mut f: impl FnMut(f64, &[f64], &mut [f64]),
    t: f64,
    y: &[f64],
    jm: &mut DMatrix<f64>,
    ft: &mut [f64],
) {
    let n = y.len();
    let (mut f0, mut f1) = (vec![0.0; n], vec![0.0; n]);
    f(t, y, &mut f0);
    let mut yc = y.to_vec();
    for c in 0..=n {
        let h;
        if c < n {
            h = f64::EPSILON.sqrt() * y[c].abs().max(1.0);
            yc[c] = y[c] + h;
            f(t, &yc, &mut f1);
            yc[c] = y[c];
        } else {
            h = f64::EPSILON.sqrt() * t.abs().max(1.0);
            f(t + h, y, &mut f1);
        }
        for r in 0..n {
            let d = (f1[r] - f0[r]) / h;
            if c < n {
                jm[(r, c)] = d;
            } else {
                ft[r] = d;
            }
        }
    }
}
