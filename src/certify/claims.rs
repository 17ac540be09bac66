//! The pointwise claims as functions of a state: each returns a violation (> threshold
//! means falsified) over any scalar, so that SCP can take exact gradients.

use crate::lyapunov;
use crate::model::Dynamics;
use crate::scalar::{v2, Scalar};
use crate::system::{JacobianMode, Point, System};

/// The stacked decision vector x = (t, X, Θ̂) of a point.
pub fn to_vec(pt: &Point<f64>) -> Vec<f64> {
    let mut v = vec![pt.t];
    v.extend(crate::sim::pack(pt));
    v
}

/// The point of a decision vector.
pub fn from_vec<M: Dynamics, D: Scalar>(sys: &System<M>, x: &[D]) -> Point<D> {
    let nx = sys.n * sys.m();
    Point { t: x[0], x: (0..nx).map(|k| [x[1 + 2 * k], x[2 + 2 * k]]).collect(), th: x[1 + 2 * nx..].to_vec() }
}

/// Which pointwise claim.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pointwise {
    /// |V̇ − V̇_claimed| / scale
    Identity,
    /// V̇ / scale
    Decrease,
    /// |Σ g − Σ ∇P_0| / (1 + Σ|g|)
    Cancellation,
}

impl Pointwise {
    /// The property name.
    pub fn name(&self) -> &'static str {
        match self {
            Pointwise::Identity => "lyapunov_identity",
            Pointwise::Decrease => "lyapunov_decrease",
            Pointwise::Cancellation => "pair_cancellation",
        }
    }
    /// Whether gradients pay (the cancellation is exact algebra: sampling only).
    pub fn smooth(&self) -> bool {
        !matches!(self, Pointwise::Cancellation)
    }
}

/// The violation of a claim at a point.
pub fn violation<M: Dynamics, D: Scalar>(sys: &System<M>, claim: Pointwise, pt: &Point<D>) -> D {
    let st = sys.structure(&pt.x);
    match claim {
        Pointwise::Identity => {
            let (vd, cl, sc) = lyapunov::v_dot_parts(sys, &st, pt);
            (vd - cl).abs() / sc
        }
        Pointwise::Decrease => {
            let (vd, _, sc) = lyapunov::v_dot_parts(sys, &st, pt);
            vd / sc
        }
        Pointwise::Cancellation => {
            let c = sys.region.centre(pt.t);
            let g = crate::field::gradient(sys, &st.inter, &pt.x, c);
            let m = sys.m();
            let mut s = v2::zero::<D>();
            let mut scale = D::one();
            for i in 0..sys.n {
                let t = sys.pot.target_grad(v2::sub(pt.x[i * m], c));
                s = v2::add(s, v2::sub(g[i], t));
                scale += g[i][0].abs() + g[i][1].abs();
            }
            (s[0].abs() + s[1].abs()) / scale
        }
    }
}

/// Value and exact gradient (forward mode, one dual evaluation per coordinate).
pub fn value_and_gradient<M: Dynamics>(sys: &System<M>, claim: Pointwise, x: &[f64]) -> (f64, Vec<f64>) {
    let mut g = vec![0.0; x.len()];
    let mut v = f64::NAN;
    for j in 0..x.len() {
        let xd: Vec<crate::scalar::L1> =
            x.iter().enumerate().map(|(k, &a)| f64::seed(a, if k == j { 1.0 } else { 0.0 })).collect();
        let (re, eps) = f64::split(violation(sys, claim, &from_vec(sys, &xd)));
        v = re;
        g[j] = eps;
    }
    (v, g)
}

/// The independent re-check of a V̇ claim: V̇ by Richardson-extrapolated central finite
/// differences of V_m along the true field, with dense Jacobian products (no colouring,
/// no AD of V_m), against (17). Returns (violation, its error bound).
pub fn recheck_v_dot<M: Dynamics + Clone>(sys: &System<M>, claim: Pointwise, pt: &Point<f64>) -> (f64, f64) {
    let mut dense = sys.clone();
    dense.jacobian = JacobianMode::Dense;
    let st = dense.structure(&pt.x);
    let c = crate::controller::control(&dense, &st, pt);
    let field = lyapunov::closed_loop_field(&dense, pt, &c);
    let terms = lyapunov::claimed_terms(&dense, &c);
    let claimed = -terms.iter().sum::<f64>();
    let scale = 1.0 + terms.iter().sum::<f64>();
    let norm =
        field.x.iter().map(|q| q[0].abs() + q[1].abs()).chain(field.th.iter().map(|a| a.abs())).fold(1.0, f64::max);
    let at = |s: f64| {
        let q = Point {
            t: pt.t + s,
            x: pt.x.iter().zip(&field.x).map(|(a, b)| [a[0] + s * b[0], a[1] + s * b[1]]).collect(),
            th: pt.th.iter().zip(&field.th).map(|(a, b)| a + s * b).collect(),
        };
        lyapunov::lyapunov(&dense, &st, &q)
    };
    let d = |h: f64| (at(h) - at(-h)) / (2.0 * h);
    let h = 1e-4 / norm;
    let (d1, d2) = (d(h), d(h / 2.0));
    let rich = (4.0 * d2 - d1) / 3.0;
    let err = (d2 - d1).abs() + 1e-10 * scale;
    let v = match claim {
        Pointwise::Identity => (rich - claimed).abs() / scale,
        Pointwise::Decrease => rich / scale,
        Pointwise::Cancellation => violation(&dense, claim, pt),
    };
    (v, err / scale)
}
