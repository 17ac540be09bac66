//! The moving target region Ω, eq. (4): a disc of radius r_0 centred at q_0(t).

use crate::scalar::{Scalar, P2};
use serde::{Deserialize, Serialize};

/// One sinusoid amp·sin(freq·t + phase).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sinusoid {
    /// Amplitude (m).
    pub amp: f64,
    /// Angular frequency (rad/s).
    pub freq: f64,
    /// Phase (rad).
    #[serde(default)]
    pub phase: f64,
}

/// One axis of q_0(t): a polynomial plus sinusoids; absent both, the axis is 0.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    /// c0 + c1 t + c2 t² + …
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub poly: Vec<f64>,
    /// Σ amp·sin(freq·t + phase)
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub sin: Vec<Sinusoid>,
}

impl Axis {
    /// The j-th time derivative at t, exact, over any scalar (so that a dual t carries
    /// all higher derivatives too).
    pub fn derivative<D: Scalar>(&self, t: D, j: usize) -> D {
        let mut acc = D::zero();
        // polynomial: d^j/dt^j Σ c_n t^n = Σ_{n≥j} c_n n!/(n−j)! t^{n−j}
        for (n, &c) in self.poly.iter().enumerate().skip(j) {
            let falling: f64 = ((n - j + 1)..=n).map(|v| v as f64).product();
            acc += t.powi((n - j) as i32) * (c * falling);
        }
        for s in &self.sin {
            // d^j/dt^j sin(ωt + φ) = ω^j sin(ωt + φ + jπ/2)
            let shift = j as f64 * std::f64::consts::FRAC_PI_2;
            acc += (t * s.freq + D::c(s.phase + shift)).sin() * (s.amp * s.freq.powi(j as i32));
        }
        acc
    }
}

/// The target region Ω(t) = {q : |q − q_0(t)| ≤ r_0}.
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    /// r_0
    pub radius: f64,
    /// x(t)
    pub x: Axis,
    /// y(t)
    pub y: Axis,
}

impl Region {
    /// q_0^{(j)}(t).
    pub fn derivative<D: Scalar>(&self, t: D, j: usize) -> P2<D> {
        [self.x.derivative(t, j), self.y.derivative(t, j)]
    }
    /// q_0(t).
    pub fn centre<D: Scalar>(&self, t: D) -> P2<D> {
        self.derivative(t, 0)
    }
}
