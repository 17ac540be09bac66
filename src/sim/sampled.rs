//! Sampled-data control (`implementation.sample_period = h`): the controller is evaluated at
//! t_k = t_0 + k·h from what each agent reads there ([`super::perceived`]), and its outputs —
//! u (saturated where asked), Θ̂̇ and a user law's state derivative — are held on
//! [t_k, t_{k+1}) (zero-order hold); and the continuous loop with a delay. The integration
//! runs segment by segment, each ending on the next sample instant (or multiple of the
//! delay) or output time, so that no step straddles a switch of the held input or reads
//! the history it is computing; the caller's check sees every accepted step of every
//! segment, as in a continuous run.

use super::dop853::{self, Counts, Method, Settings, Solution, Stop};
use super::perceived::Perception;
pub use super::perceived::{hold, Held};
use super::run::Breach;
use crate::controller::custom::LawFailure;
use crate::model::Dynamics;
use crate::point::Point;
use crate::system::System;
use nalgebra::DMatrix;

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

/// What a segmented integration returns: the solution, per output the input the plant
/// received there (held since the last sample instant, which is the output time itself
/// when they coincide), and where a user's law failed.
pub type Sampled = (Solution<Breach>, Vec<Vec<[f64; 2]>>, Option<LawFailure>);

/// The fewest steps a delayed run takes per delay.
pub const STEPS_PER_DELAY: f64 = 20.0;

/// The check after every accepted step: a breach stops the run.
pub type BreachCheck<'a> = dyn FnMut(f64, &[f64], &[f64]) -> Option<Breach> + 'a;

/// Integrate the loop segment by segment from (t0, y0) to t_end, writing at t0 + j·dt:
/// sampled (`implementation.sample_period`), its outputs held between sample instants, or
/// continuous with a delay, segments ending on every multiple of the delay (the method of
/// steps: a step never reads the history it is computing, and the field's kinks
/// propagated from the start fall on segment ends). Delay, noise and loss reach the
/// controller through [`Perception`].
pub fn integrate<M: Dynamics>(
    sys: &System<M>,
    method: Method,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    dt: f64,
    s: &Settings,
    check: &mut BreachCheck<'_>,
    progress: &mut dyn FnMut(f64),
) -> Sampled {
    let imp = &sys.implementation;
    let (period, sampled) = match (imp.sample_period, imp.delay) {
        (Some(h), _) => (h, true),
        (None, Some(d)) => (d, false),
        (None, None) => (t_end - t0, false),
    };
    // the history between accepted points is cubic Hermite (error O(h⁴)): with a delay,
    // steps of at most d/STEPS_PER_DELAY keep it near the integrator's own accuracy
    let capped;
    let s = match imp.delay {
        Some(d) => {
            capped = Settings { h_max: s.h_max.min(d / STEPS_PER_DELAY), ..s.clone() };
            &capped
        }
        None => s,
    };
    let mut counts = Counts::default();
    let (mut out_t, mut out_y) = (vec![t0], vec![y0.to_vec()]);
    let (mut t, mut y) = (t0, y0.to_vec());
    let failure = std::cell::RefCell::new(None);
    let failed = |t: f64, e: LawFailure| {
        let stop = Stop::Failed { t, message: e.to_string() };
        *failure.borrow_mut() = Some(e);
        stop
    };
    let no_input = || vec![vec![[f64::NAN; 2]; sys.n]];
    let links = std::cell::RefCell::new(Perception::new(sys, t0, y0));
    // the controller at t0: a sample instant, or the delayed field (every view the initial state)
    let first = if sampled { links.borrow_mut().sample(sys, t, &y) } else { links.borrow().field(sys, t, &y) };
    let mut held = match first {
        Ok(h) => h,
        Err(e) => {
            let stop = failed(t, e);
            return (Solution { t: out_t, y: out_y, stop, counts }, no_input(), failure.into_inner());
        }
    };
    let mut inputs = vec![held.u.clone()];
    let delayed_field = |t: f64, y: &[f64], dy: &mut [f64]| match links.borrow().field(sys, t, y) {
        Ok(h) => held_field(sys, &h, t, y, dy),
        Err(e) => {
            if let Some(halt) = &s.halt {
                let _ = halt.set(e.to_string());
            }
            failure.borrow_mut().get_or_insert(e);
            dy.fill(f64::NAN);
        }
    };
    let (mut k, mut j) = (1usize, 1usize);
    let stop = loop {
        let next_sample = (t0 + k as f64 * period).min(t_end);
        let next_out = (t0 + j as f64 * dt).min(t_end);
        let b = next_sample.min(next_out);
        // a sample instant and an output time that differ by rounding (100·10⁻⁴ against
        // 10⁻²) are one instant: never a segment of a few ulps
        let at_sample = next_sample - b <= 1e-9 * period;
        let at_out = next_out - b <= 1e-9 * dt;
        let mut f = vec![0.0; y.len()];
        if sampled {
            held_field(sys, &held, t, &y, &mut f);
        } else {
            delayed_field(t, &y, &mut f);
        }
        if let Some(h) = links.borrow_mut().history.as_mut() {
            h.restart(&f);
        }
        let mut record = |t: f64, y: &[f64], f: &[f64]| {
            if let Some(h) = links.borrow_mut().history.as_mut() {
                h.push(t, y, f);
            }
            check(t, y, f)
        };
        let sol = {
            let h = &held;
            let field = |t: f64, y: &[f64], dy: &mut [f64]| {
                if sampled {
                    held_field(sys, h, t, y, dy)
                } else {
                    delayed_field(t, y, dy)
                }
            };
            dop853::integrate_with(
                method,
                field,
                |t, y, jm, ft| fd_jacobian(field, t, y, jm, ft),
                t,
                &y,
                b,
                b - t,
                s,
                &mut record,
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
                inputs.push(if sampled { held.u.clone() } else { input_now(sys, &links.borrow(), last_t, &last_y) });
                out_t.push(last_t);
                out_y.push(last_y);
            }
            break sol.stop;
        }
        (t, y) = (b, last_y);
        if at_sample {
            k += 1;
            if sampled {
                let next = links.borrow_mut().sample(sys, t, &y);
                held = match next {
                    Ok(h) => h,
                    Err(e) => break failed(t, e),
                };
            }
        }
        if at_out {
            j += 1;
            out_t.push(t);
            out_y.push(y.clone());
            inputs.push(if sampled { held.u.clone() } else { input_now(sys, &links.borrow(), t, &y) });
            progress(t);
        }
        if b >= t_end {
            break Stop::ReachedEnd;
        }
    };
    let failure = failure.into_inner();
    (Solution { t: out_t, y: out_y, stop, counts }, inputs, failure)
}

/// The input of a continuous delayed loop at (t, y) (NaN where the law fails).
fn input_now<M: Dynamics>(sys: &System<M>, links: &Perception, t: f64, y: &[f64]) -> Vec<[f64; 2]> {
    links.field(sys, t, y).map_or_else(|_| vec![[f64::NAN; 2]; sys.n], |h| h.u)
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
