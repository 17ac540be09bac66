//! The vector field a tube encloses, over boxes of (t, y): its value and the directional
//! derivatives the validated step needs, each from one evaluation over interval duals.

use crate::model::Dynamics;
use crate::point::Point;
use crate::scalar::{Interval, Scalar, I1};
use crate::system::System;

/// An ODE ẏ = f(t, y) written once over any [`Scalar`], so that one formula gives its
/// value at a point, its enclosure over a box and (over interval duals) enclosures of its
/// derivatives.
pub trait Field {
    /// The dimension of y.
    fn dim(&self) -> usize;
    /// f(t, y).
    fn eval<D: Scalar>(&self, t: D, y: &[D]) -> Vec<D>;

    /// An enclosure of f over the box (t, y).
    fn value(&self, t: Interval, y: &[Interval]) -> Vec<Interval> {
        self.eval(t, y)
    }

    /// Enclosures of f and of Df·v, v = (v_t, v_y), over the box (t, y) and every v in
    /// the box (v_t, v_y).
    fn along(&self, t: Interval, y: &[Interval], vt: Interval, vy: &[Interval]) -> (Vec<Interval>, Vec<Interval>) {
        let ys: Vec<_> = y.iter().zip(vy).map(|(&a, &b)| Interval::seed(a, b)).collect();
        let out = self.eval(Interval::seed(t, vt), &ys);
        out.into_iter().map(Interval::split).unzip()
    }

    /// Enclosures of f, Df·v and D²f[v, v] over the box (t, y) and every v in (v_t, v_y)
    /// (the two directions of D² taken independently in that box, which holds v = v).
    fn along2(&self, t: Interval, y: &[Interval], vt: Interval, vy: &[Interval]) -> [Vec<Interval>; 3] {
        let lift = |a: Interval, v: Interval| I1::seed(Interval::seed(a, v), Interval::seed(v, Interval::ZERO));
        let ys: Vec<_> = y.iter().zip(vy).map(|(&a, &b)| lift(a, b)).collect();
        let out = self.eval(lift(t, vt), &ys);
        let mut parts = [Vec::new(), Vec::new(), Vec::new()];
        for o in out {
            let (re, eps2) = I1::split(o);
            let (f, d1) = Interval::split(re);
            parts[0].push(f);
            parts[1].push(d1);
            parts[2].push(Interval::split(eps2).1);
        }
        parts
    }

    /// The Jacobian ∂f/∂y over the box (t, y), row-major: column c from one evaluation
    /// along the unit vector e_c.
    fn jacobian(&self, t: Interval, y: &[Interval]) -> Vec<Interval> {
        let n = self.dim();
        let mut jm = vec![Interval::ZERO; n * n];
        let mut e = vec![Interval::ZERO; n];
        for c in 0..n {
            e[c] = Interval::ONE;
            let (_, col) = self.along(t, y, Interval::ZERO, &e);
            e[c] = Interval::ZERO;
            for (r, v) in col.into_iter().enumerate() {
                jm[r * n + c] = v;
            }
        }
        jm
    }
}

/// The closed loop of a scenario with its own law (plant, controller, adaptation law):
/// y = (X, Θ̂) as in the integrator ([`crate::sim::rhs`]).
pub struct ClosedLoop<'a, M: Dynamics> {
    sys: &'a System<M>,
}

impl<'a, M: Dynamics> ClosedLoop<'a, M> {
    /// The closed loop of `sys`; `None` for a user's law (evaluated at points only).
    pub fn new(sys: &'a System<M>) -> Option<Self> {
        sys.custom.is_none().then_some(ClosedLoop { sys })
    }
    /// The system.
    pub fn system(&self) -> &'a System<M> {
        self.sys
    }
}

impl<M: Dynamics> Field for ClosedLoop<'_, M> {
    fn dim(&self) -> usize {
        self.sys.layout().state_len()
    }
    fn eval<D: Scalar>(&self, t: D, y: &[D]) -> Vec<D> {
        let mut d = Vec::with_capacity(y.len() + 1);
        d.push(t);
        d.extend_from_slice(y);
        let pt = Point::from_decision(self.sys.layout(), &d);
        // over a box, every pair that can come within r anywhere in it carries its term
        let st = self.sys.structure(&pt.x);
        let mut dy = vec![D::zero(); y.len()];
        crate::sim::closed_loop(self.sys, &st, &pt, &mut dy);
        dy
    }
}
