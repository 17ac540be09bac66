//! A simulated run: the integration settings, the samples at the output times with the
//! quantities every consumer reads, and why the integration stopped.

use super::dop853::{self, Counts, Method};
use crate::field;
use crate::lyapunov;
use crate::model::Dynamics;
use crate::point::Point;
use crate::system::{Distances, System};
use serde::Serialize;

/// Integration settings of a scenario (`[simulation]`).
#[derive(Debug, Clone, PartialEq)]
pub struct SimSettings {
    /// end time (s)
    pub t_end: f64,
    /// relative tolerance
    pub rtol: f64,
    /// absolute tolerance
    pub atol: f64,
    /// output interval (s)
    pub output_dt: f64,
    /// integration method
    pub method: Method,
}

/// A barrier breach: the state left the potentials' domain at an accepted step.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "breach", rename_all = "snake_case")]
pub enum Breach {
    /// Neighbours reached distance R: the barrier potential (8) is infinite.
    Neighbors {
        /// the agents (1-based)
        agents: [usize; 2],
        /// their distance (m)
        distance: f64,
    },
    /// A collision pair reached distance 0.
    Collision,
}

/// Why a simulation stopped.
pub type Stop = dop853::Stop<Breach>;

/// One output sample of a simulation.
#[derive(Debug, Clone)]
pub struct Sample {
    /// the state
    pub point: Point<f64>,
    /// V_m
    pub v: f64,
    /// Σ_i P_{i,0}
    pub sum_target: f64,
    /// Σ_i Σ_{j∈H_i} P_{i,j}
    pub sum_collision: f64,
    /// pair distances
    pub dist: Distances,
    /// every agent inside Ω
    pub all_inside: bool,
    /// the states of a user's control law (N·s, agent-major; empty for a registered law)
    pub law_states: Vec<f64>,
    /// the input the plant received here when it is not the law at this state: a sampled
    /// loop's input, held since the last sample instant
    pub input: Option<Vec<[f64; 2]>>,
}

/// An extreme of a pair distance: the distance, the pair (0-based) and when (s).
pub type PairExtreme = (f64, (usize, usize), f64);

/// The extremes a run's claims are decided on, over every accepted step of the integrator
/// and, for the pair distances, over the cubic Hermite interpolant of each step's positions
/// (its endpoints' positions and velocities), where a closest approach can hide between
/// steps: never over the output grid alone, so that how often a run is written does not
/// change what it decides.
#[derive(Debug, Clone, PartialEq)]
pub struct Extremes {
    /// the smallest distance of any pair
    pub min_pair: PairExtreme,
    /// the smallest distance of a collision pair (∞ if none)
    pub min_collision_pair: PairExtreme,
    /// the largest distance of a neighbour pair (0 if none)
    pub max_neighbor: PairExtreme,
    /// the largest rise of V_m above its running minimum, relative to max(1, |V_m(0)|), and
    /// when (when the run tracked V_m: [`super::simulate_monitored`])
    pub v_rise: Option<(f64, f64)>,
}

/// (t, positions, their velocities) at one end of an accepted step.
type StepEnd = (f64, Vec<[f64; 2]>, Vec<[f64; 2]>);

/// What the integrator's check sees at each accepted step, folded into [`Extremes`].
pub(crate) struct Monitor {
    pub(crate) ext: Extremes,
    /// (t, positions, their velocities) at the last accepted step
    last: Option<StepEnd>,
    /// (V_m(0), the running minimum) when V_m is tracked
    v: Option<(f64, f64)>,
    /// where a user law's own V was not a finite number (then the run stops there as a
    /// failure of the law: an undefined V is never a V that did not rise)
    pub(crate) undefined_v: Option<crate::controller::custom::LawFailure>,
}

/// The positions q_{i,1} and their time derivatives in an integrator vector and its field.
fn positions_and_velocities(l: crate::point::Layout, y: &[f64], f: &[f64]) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
    let at = |v: &[f64], i: usize| [v[2 * l.pos(i)], v[2 * l.pos(i) + 1]];
    ((0..l.n).map(|i| at(y, i)).collect(), (0..l.n).map(|i| at(f, i)).collect())
}

impl Monitor {
    pub(crate) fn new(track_v: bool) -> Monitor {
        Monitor {
            ext: Extremes {
                min_pair: (f64::INFINITY, (0, 0), 0.0),
                min_collision_pair: (f64::INFINITY, (0, 0), 0.0),
                max_neighbor: (0.0, (0, 0), 0.0),
                v_rise: track_v.then_some((f64::NEG_INFINITY, 0.0)),
            },
            last: None,
            v: None,
            undefined_v: None,
        }
    }

    /// Fold in the accepted state (t, y) with field f and its distances `d`.
    pub(crate) fn observe<M: Dynamics>(&mut self, sys: &System<M>, t: f64, y: &[f64], f: &[f64], d: &Distances) {
        let l = sys.layout();
        let (q, v) = positions_and_velocities(l, y, f);
        let e = &mut self.ext;
        let less = |a: f64, b: f64| a < b || (a.is_nan() && !b.is_nan());
        if less(d.min_pair, e.min_pair.0) {
            e.min_pair = (d.min_pair, d.min_pair_agents, t);
        }
        if less(d.min_collision_pair, e.min_collision_pair.0) {
            e.min_collision_pair = (d.min_collision_pair, d.min_collision_pair_agents, t);
        }
        if less(-d.max_neighbor, -e.max_neighbor.0) {
            e.max_neighbor = (d.max_neighbor, d.max_neighbor_agents, t);
        }
        // inside the step: the pairs extreme at this step's end, along the Hermite cubic
        if let Some((t0, q0, v0)) = &self.last {
            let h = t - t0;
            let along = |i: usize, j: usize, tau: f64| {
                let (h00, h10, h01, h11) = (
                    2.0 * tau.powi(3) - 3.0 * tau * tau + 1.0,
                    tau.powi(3) - 2.0 * tau * tau + tau,
                    -2.0 * tau.powi(3) + 3.0 * tau * tau,
                    tau.powi(3) - tau * tau,
                );
                let p = |k: usize, c: usize| h00 * q0[k][c] + h10 * h * v0[k][c] + h01 * q[k][c] + h11 * h * v[k][c];
                crate::geometry::dist([p(i, 0), p(i, 1)], [p(j, 0), p(j, 1)])
            };
            for k in 1..8 {
                let tau = k as f64 / 8.0;
                let at = t0 + tau * h;
                let (i, j) = d.min_pair_agents;
                if i != j {
                    let x = along(i, j, tau);
                    if x < e.min_pair.0 {
                        e.min_pair = (x, (i, j), at);
                    }
                }
                let (i, j) = d.min_collision_pair_agents;
                if i != j && d.min_collision_pair.is_finite() {
                    let x = along(i, j, tau);
                    if x < e.min_collision_pair.0 {
                        e.min_collision_pair = (x, (i, j), at);
                    }
                }
                let (i, j) = d.max_neighbor_agents;
                if i != j {
                    let x = along(i, j, tau);
                    if x > e.max_neighbor.0 {
                        e.max_neighbor = (x, (i, j), at);
                    }
                }
            }
        }
        self.last = Some((t, q, v));
        if let Some(r) = &mut e.v_rise {
            let pt = Point::from_state(l, t, y);
            // the law's own V where a user's law states one, V_m otherwise
            let value = match &sys.custom {
                // a law that states no V has nothing tracked (lyapunov_along_runs is then
                // not_applicable); one that does must give a number at every state
                Some(law) => match law.0.lyapunov(sys, &pt, &y[l.state_len()..]) {
                    None => f64::NAN,
                    Some(v) => {
                        if !v.is_finite() && self.undefined_v.is_none() {
                            self.undefined_v = Some(crate::controller::custom::LawFailure {
                                law: law.name().to_string(),
                                t,
                                message: format!(
                                    "its Lyapunov function is {v} here: V must be a finite number along the run"
                                ),
                            });
                        }
                        v
                    }
                },
                None => lyapunov::lyapunov(sys, &sys.structure(&pt.x), &pt),
            };
            // V_m not finite: the state left the plant's or the potentials' domain, an
            // outcome of the run (it stops there), not a rise of V_m
            if value.is_finite() {
                let (v0, low) = self.v.get_or_insert((value, value));
                *low = low.min(value);
                let rise = (value - *low) / v0.abs().max(1.0);
                if rise > r.0 {
                    *r = (rise, t);
                }
            }
        }
    }
}

/// A simulated run.
#[derive(Debug, Clone)]
pub struct Run {
    /// samples at the output times
    pub samples: Vec<Sample>,
    /// the extremes over every accepted step, from the initial state on
    pub extremes: Extremes,
    /// why it stopped
    pub stop: Stop,
    /// where a user's control law failed ([`Stop::Failed`]), as data
    pub failure: Option<crate::controller::custom::LawFailure>,
    /// integrator counters
    pub counts: Counts,
    /// the method it was integrated with
    pub method: Method,
    /// wall-clock time (s)
    pub wall_seconds: f64,
}

/// Evaluate the sample quantities at a state.
pub fn sample<M: Dynamics>(sys: &System<M>, point: Point<f64>) -> Sample {
    let st = sys.structure(&point.x);
    let v = lyapunov::lyapunov(sys, &st, &point);
    let c = sys.region.centre(point.t);
    let parts = field::potential(sys, &st.inter, &point.x, c);
    let dist = sys.distances(&point.x);
    let l = sys.layout();
    let all_inside =
        (0..sys.n).all(|i| sys.pot.target_function([point.x[l.pos(i)][0] - c[0], point.x[l.pos(i)][1] - c[1]]) <= 0.0);
    Sample {
        point,
        v,
        sum_target: parts.target,
        sum_collision: parts.collision,
        dist,
        all_inside,
        law_states: vec![],
        input: None,
    }
}

/// The control input u_i (i = 0..N) the plant receives at a state: the closed loop's own
/// evaluation, as [`super::rhs`] makes it. `law_states`: a user law's own states there
/// (empty for a registered law); where a user's law fails, u is NaN.
pub fn input<M: Dynamics>(sys: &System<M>, pt: &Point<f64>, law_states: &[f64]) -> Vec<[f64; 2]> {
    match &sys.custom {
        None => crate::controller::control(sys, &sys.structure(&pt.x), pt).u,
        Some(law) => law.control(sys, pt, law_states).map_or_else(
            |_| vec![[f64::NAN; 2]; sys.n],
            |mut o| {
                sys.implementation.saturate(&mut o.u);
                o.u
            },
        ),
    }
}

/// The control input at every output sample of `run` (sample-major, then agent).
pub fn inputs<M: Dynamics>(sys: &System<M>, run: &Run) -> Vec<Vec<[f64; 2]>> {
    run.samples.iter().map(|s| s.input.clone().unwrap_or_else(|| input(sys, &s.point, &s.law_states))).collect()
}
