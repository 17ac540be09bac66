//! The one state layout of the closed loop: a [`Point`] (t, X, Θ̂) and the [`Layout`] that
//! says where agent i's order-k state and parameter l sit in it and in its flat encodings.
//!
//! - plant states `x`, agent-major: q_{i,k} at `x[layout.q(i, k)]`, k = 1..m (1-based, as
//!   in the paper); the position q_{i,1} at `x[layout.pos(i)]`;
//! - estimates `th`, flattened: θ̂_{i,l} at `th[layout.theta(i, l)]`, l = 0..p;
//! - the integrator's vector ([`Point::to_state`]): the plant states' coordinates, then Θ̂;
//! - the decision vector of the pointwise searches ([`Point::to_decision`]): t, then the
//!   integrator's vector ([`Layout::decision_q`], [`Layout::decision_theta`]).

use crate::scalar::{v2, Interval, Scalar, P2};

/// The sizes of a state: N agents of order m with p parameters each.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    /// agents N
    pub n: usize,
    /// order m
    pub m: usize,
    /// parameters per agent p
    pub p: usize,
}

impl Layout {
    /// Index of q_{i,k} (k = 1..m) in the plant states.
    #[inline]
    pub fn q(&self, i: usize, k: usize) -> usize {
        i * self.m + k - 1
    }
    /// Index of the position q_{i,1} in the plant states.
    #[inline]
    pub fn pos(&self, i: usize) -> usize {
        i * self.m
    }
    /// The range of θ̂_i in the flattened estimates.
    #[inline]
    pub fn theta_range(&self, i: usize) -> std::ops::Range<usize> {
        i * self.p..(i + 1) * self.p
    }
    /// Index of θ̂_{i,l} in the flattened estimates.
    #[inline]
    pub fn theta(&self, i: usize, l: usize) -> usize {
        i * self.p + l
    }
    /// Length of the integrator vector of a point ([`Point::to_state`]): 2·N·m + N·p.
    #[inline]
    pub fn state_len(&self) -> usize {
        2 * self.plane_states() + self.n * self.p
    }
    /// Number of plane states N·m.
    #[inline]
    pub fn plane_states(&self) -> usize {
        self.n * self.m
    }
    /// Index of coordinate c of q_{i,k} in the decision vector (t first).
    #[inline]
    pub fn decision_q(&self, i: usize, k: usize, c: usize) -> usize {
        1 + 2 * self.q(i, k) + c
    }
    /// Index of the flattened estimate `l` (= [`Layout::theta`]) in the decision vector.
    #[inline]
    pub fn decision_theta(&self, l: usize) -> usize {
        1 + 2 * self.plane_states() + l
    }
}

/// A state of the closed loop: time, plant states and estimates.
#[derive(Debug, Clone, PartialEq)]
pub struct Point<D> {
    /// t (s)
    pub t: D,
    /// q_{i,k}, agent-major: index [`Layout::q`].
    pub x: Vec<P2<D>>,
    /// θ̂_i, flattened: index [`Layout::theta`].
    pub th: Vec<D>,
}

impl<D: Scalar> Point<D> {
    /// A zero point (used for directions).
    pub fn zeros(l: Layout) -> Self {
        Point { t: D::zero(), x: vec![v2::zero(); l.plane_states()], th: vec![D::zero(); l.n * l.p] }
    }
    /// `self + ε·dir` one level up.
    pub fn seed(&self, dir: &Point<D>) -> Point<D::Lift> {
        Point {
            t: D::seed(self.t, dir.t),
            x: self.x.iter().zip(&dir.x).map(|(a, b)| [D::seed(a[0], b[0]), D::seed(a[1], b[1])]).collect(),
            th: self.th.iter().zip(&dir.th).map(|(&a, &b)| D::seed(a, b)).collect(),
        }
    }
    /// Real parts.
    pub fn val(&self) -> Point<f64> {
        Point {
            t: self.t.val(),
            x: self.x.iter().map(|a| v2::val(*a)).collect(),
            th: self.th.iter().map(|a| a.val()).collect(),
        }
    }
    /// The point of a decision vector (t, X, Θ̂).
    pub fn from_decision(l: Layout, d: &[D]) -> Point<D> {
        let nx = l.plane_states();
        Point { t: d[0], x: (0..nx).map(|k| [d[1 + 2 * k], d[2 + 2 * k]]).collect(), th: d[1 + 2 * nx..].to_vec() }
    }
}

impl Point<f64> {
    /// The box of states within `rho` of this one in every coordinate (positions, higher
    /// states, estimates; t exact), as intervals rounded outwards.
    pub fn within(&self, rho: f64) -> Point<Interval> {
        let b = |c: f64| Interval::around(c, rho);
        Point {
            t: Interval::point(self.t),
            x: self.x.iter().map(|q| [b(q[0]), b(q[1])]).collect(),
            th: self.th.iter().map(|&a| b(a)).collect(),
        }
    }
    /// Constants over any scalar.
    pub fn lift<D: Scalar>(&self) -> Point<D> {
        Point {
            t: D::c(self.t),
            x: self.x.iter().map(|a| v2::c(*a)).collect(),
            th: self.th.iter().map(|&a| D::c(a)).collect(),
        }
    }
    /// The integrator's vector: the plant states' coordinates, then Θ̂.
    pub fn to_state(&self) -> Vec<f64> {
        let mut y: Vec<f64> = self.x.iter().flat_map(|q| [q[0], q[1]]).collect();
        y.extend_from_slice(&self.th);
        y
    }
    /// The point at time t of an integrator vector (the numbers after Θ̂, the states of a
    /// user's control law, are not the point's).
    pub fn from_state(l: Layout, t: f64, y: &[f64]) -> Point<f64> {
        let nx = l.plane_states();
        Point { t, x: (0..nx).map(|k| [y[2 * k], y[2 * k + 1]]).collect(), th: y[2 * nx..2 * nx + l.n * l.p].to_vec() }
    }
    /// The decision vector (t, X, Θ̂) of the pointwise searches.
    pub fn to_decision(&self) -> Vec<f64> {
        let mut v = vec![self.t];
        v.extend(self.to_state());
        v
    }
    /// The positions q_{i,1}.
    pub fn positions(&self, l: Layout) -> Vec<[f64; 2]> {
        (0..l.n).map(|i| self.x[l.pos(i)]).collect()
    }
}
