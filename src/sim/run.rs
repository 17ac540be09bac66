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
}

/// A simulated run.
#[derive(Debug, Clone)]
pub struct Run {
    /// samples at the output times
    pub samples: Vec<Sample>,
    /// why it stopped
    pub stop: Stop,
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
    Sample { point, v, sum_target: parts.target, sum_collision: parts.collision, dist, all_inside }
}
