//! Closed-loop simulation: plant + controller + adaptation law, integrated by DOP853
//! ([`dop853`]), with the per-sample quantities; [`summary`] condenses a run into the
//! fields of summary.json.

pub mod dop853;
mod dop853_coeffs;
pub mod perceived;
pub mod rodas;
pub mod run;
pub mod sampled;
pub mod summary;

pub use dop853::{Counts, Method};
pub use run::{input, inputs, sample, Breach, Extremes, PairExtreme, Run, Sample, SimSettings, Stop};

pub use summary::{summarize, Summary};

use crate::controller;
use crate::controller::custom::LawFailure;
use crate::controller::structure::Structure;
use crate::model::Dynamics;
use crate::point::Point;
use crate::scalar::{Scalar, L1};
use crate::system::System;
use dop853::Settings;
use nalgebra::DMatrix;

/// The closed-loop right-hand side (Ẋ, Θ̂̇, and the derivative of a user law's own states
/// after them) at a state. Outside the potentials' domain the derivative is NaN, which makes
/// the integrator reject the trial step; where a user's law fails it is NaN too ([`field`]
/// says why).
pub fn rhs<M: Dynamics>(sys: &System<M>, t: f64, y: &[f64], dy: &mut [f64]) {
    if field(sys, t, y, dy).is_err() {
        dy.fill(f64::NAN);
    }
}

/// [`rhs`], or why a user's control law failed there.
pub fn field<M: Dynamics>(sys: &System<M>, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), LawFailure> {
    let pt = Point::from_state(sys.layout(), t, y);
    let st = sys.structure(&pt.x);
    match &sys.custom {
        None => closed_loop(sys, &st, &pt, dy),
        Some(law) => {
            let base = sys.layout().state_len();
            let mut o = law.control(sys, &pt, &y[base..])?;
            sys.implementation.saturate(&mut o.u);
            let xd = sys.plant_field(&pt.x, &o.u);
            for (k, v) in xd.iter().enumerate() {
                dy[2 * k] = v[0];
                dy[2 * k + 1] = v[1];
            }
            dy[2 * xd.len()..base].copy_from_slice(&o.theta_hat_dot);
            dy[base..].copy_from_slice(&o.states_dot);
        }
    }
    Ok(())
}

/// The closed-loop field (the scenario's own law) at a point over any scalar, written as a
/// state vector: what [`rhs`] computes in `f64`, and what the validated integrator of
/// [`crate::proof::tube`] encloses over boxes.
pub fn closed_loop<M: Dynamics, D: Scalar>(sys: &System<M>, st: &Structure, pt: &Point<D>, dy: &mut [D]) {
    let c = controller::control(sys, st, pt);
    let xd = sys.plant_field(&pt.x, &c.u);
    for (k, v) in xd.iter().enumerate() {
        dy[2 * k] = v[0];
        dy[2 * k + 1] = v[1];
    }
    dy[2 * xd.len()..].copy_from_slice(&c.theta_hat_dot);
}

/// The exact Jacobian J = ∂f/∂y of the closed loop and ft = ∂f/∂t, one dual-number
/// evaluation per column (the pair sets held at those of the state).
///
/// A user's control law is evaluated in f64 only: its closed loop's Jacobian is taken by
/// forward differences instead ([`fd_jacobian`]), which RODAS4's error control tolerates
/// as a W-method does (its steps are then of lower order).
pub fn jacobian<M: Dynamics>(sys: &System<M>, t: f64, y: &[f64], jm: &mut DMatrix<f64>, ft: &mut [f64]) {
    if sys.custom.is_some() {
        return fd_jacobian(sys, t, y, jm, ft);
    }
    let l = sys.layout();
    let pt = Point::from_state(l, t, y);
    let st = sys.structure(&pt.x);
    let n = y.len();
    let mut e = vec![0.0; n];
    let mut out = vec![L1::from(0.0); n];
    for c in 0..=n {
        let dir = if c < n {
            e[c] = 1.0;
            let d = Point::from_state(l, 0.0, &e);
            e[c] = 0.0;
            d
        } else {
            Point::from_state(l, 1.0, &e)
        };
        closed_loop(sys, &st, &pt.seed(&dir), &mut out);
        for (r, v) in out.iter().enumerate() {
            if c < n {
                jm[(r, c)] = v.eps;
            } else {
                ft[r] = v.eps;
            }
        }
    }
}

/// The Jacobian of the closed loop and ∂f/∂t by forward differences with steps
/// √ε·max(1, |y_c|) (√ε·max(1, |t|) for t).
pub fn fd_jacobian<M: Dynamics>(sys: &System<M>, t: f64, y: &[f64], jm: &mut DMatrix<f64>, ft: &mut [f64]) {
    sampled::fd_jacobian(|t, y, dy| rhs(sys, t, y, dy), t, y, jm, ft)
}

/// Simulate the closed loop from `initial` with the scenario's settings.
pub fn simulate<M: Dynamics>(
    sys: &System<M>,
    initial: &Point<f64>,
    set: &SimSettings,
    progress: impl FnMut(f64),
) -> Run {
    simulate_until(sys, initial, set, None, progress)
}

/// [`simulate`], stopped ([`dop853::Stop::Deadline`]) once the wall clock passes `deadline`.
pub fn simulate_until<M: Dynamics>(
    sys: &System<M>,
    initial: &Point<f64>,
    set: &SimSettings,
    deadline: Option<std::time::Instant>,
    mut progress: impl FnMut(f64),
) -> Run {
    integrate(sys, initial, set, deadline, false, &mut progress)
}

/// [`simulate_until`], tracking V_m at every accepted step too ([`Extremes::v_rise`]): what
/// the trajectory claims are decided on.
pub fn simulate_monitored<M: Dynamics>(
    sys: &System<M>,
    initial: &Point<f64>,
    set: &SimSettings,
    deadline: Option<std::time::Instant>,
) -> Run {
    integrate(sys, initial, set, deadline, true, &mut |_| {})
}

/// The largest step of an integration (s), whatever the output interval: what a run
/// decides does not depend on how often it is written.
pub const MAX_STEP: f64 = 0.1;

fn integrate<M: Dynamics>(
    sys: &System<M>,
    initial: &Point<f64>,
    set: &SimSettings,
    deadline: Option<std::time::Instant>,
    track_v: bool,
    progress: &mut dyn FnMut(f64),
) -> Run {
    let start = std::time::Instant::now();
    let halt = std::sync::Arc::new(std::sync::OnceLock::new());
    let failure = std::sync::OnceLock::new();
    let settings = Settings {
        rtol: set.rtol,
        atol: set.atol,
        h_max: MAX_STEP,
        max_steps: 5_000_000,
        deadline,
        halt: Some(halt.clone()),
    };
    let mut y0 = initial.to_state();
    let layout = sys.layout();
    if let Some(law) = &sys.custom {
        match law.initial_states(sys, initial) {
            Ok(s) => y0.extend(s),
            Err(e) => {
                return Run {
                    samples: vec![sample(sys, initial.clone())],
                    extremes: run::Monitor::new(track_v).ext,
                    stop: Stop::Failed { t: initial.t, message: e.to_string() },
                    failure: Some(e),
                    counts: Counts::default(),
                    method: set.method,
                    wall_seconds: start.elapsed().as_secs_f64(),
                }
            }
        }
    }
    let mut monitor = run::Monitor::new(track_v);
    {
        let mut f0 = vec![0.0; y0.len()];
        rhs(sys, initial.t, &y0, &mut f0);
        monitor.observe(sys, initial.t, &y0, &f0, &sys.distances(&initial.x));
        if let Some(f) = monitor.undefined_v.take() {
            let _ = halt.set(f.to_string());
            let _ = failure.set(f);
        }
    }
    let mut check = |t: f64, y: &[f64], f: &[f64]| {
        let pt = Point::from_state(layout, t, y);
        let d = sys.distances(&pt.x);
        monitor.observe(sys, t, y, f, &d);
        if let Some(f) = monitor.undefined_v.take() {
            let _ = halt.set(f.to_string());
            let _ = failure.set(f);
        }
        if d.max_neighbor >= sys.pot.big_r {
            let (i, j) = d.max_neighbor_agents;
            return Some(Breach::Neighbors { agents: [i + 1, j + 1], distance: d.max_neighbor });
        }
        if d.min_collision_pair <= 0.0 {
            return Some(Breach::Collision);
        }
        None
    };
    let (sol, held, sampled_failure) = match sys.implementation.segmented() {
        false => {
            let sol = dop853::integrate_with(
                set.method,
                |t, y, dy| {
                    if let Err(e) = field(sys, t, y, dy) {
                        let _ = halt.set(e.to_string());
                        let _ = failure.set(e);
                        dy.fill(f64::NAN);
                    }
                },
                |t, y, jm, ft| jacobian(sys, t, y, jm, ft),
                initial.t,
                &y0,
                initial.t + set.t_end,
                set.output_dt,
                &settings,
                &mut check,
                progress,
            );
            (sol, None, None)
        }
        true => {
            let (t0, t1) = (initial.t, initial.t + set.t_end);
            let (sol, inputs, failure) =
                sampled::integrate(sys, set.method, t0, &y0, t1, set.output_dt, &settings, &mut check, progress);
            (sol, Some(inputs), failure)
        }
    };
    let base = layout.state_len();
    let samples = sol
        .t
        .iter()
        .zip(&sol.y)
        .enumerate()
        .map(|(k, (&t, y))| Sample {
            law_states: y[base..].to_vec(),
            input: held.as_ref().and_then(|h| h.get(k).cloned()),
            ..sample(sys, Point::from_state(layout, t, y))
        })
        .collect();
    Run {
        samples,
        extremes: monitor.ext,
        failure: failure.into_inner().or(sampled_failure),
        stop: sol.stop,
        counts: sol.counts,
        method: set.method,
        wall_seconds: start.elapsed().as_secs_f64(),
    }
}
