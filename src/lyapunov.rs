//! The Lyapunov function `$V_m$` of eq. (9), its derivative along the true closed loop
//! (computed independently of the controller's algebra) and the derivative claimed by eq. (17)
//! (docs/maths.md §3; steps 1–4 of the teaching path, proofs/README.md).
//!
//! ```math
//! V_m = U + \tfrac12\,\tilde\Theta^\top \Gamma^{-1} \tilde\Theta + \sum_{\rho=2}^{m} \tfrac12\,|z_\rho|^2,
//! \qquad \tilde\Theta = \hat\Theta - \Theta \qquad (9)
//! ```
//! ```math
//! \dot V_m = -\sum_i \kappa_{i,1}\,|g_i|^2 - \sum_{\rho=2}^{m} \sum_i \kappa_{i,\rho}\,|z_{i,\rho}|^2 \qquad (17)
//! ```
//!
//! [`evaluate`] takes `$\dot V_m$` as `$\nabla V_m \cdot f$`: one dual-number evaluation of
//! (9), built with the `$z_\rho$` of the controller in use, along the true field `$f$` (true
//! `$\Theta$`, `$u = \alpha_m$`, `$\dot{\hat\Theta} = \Gamma\tau_m$`). It never uses (17) or the
//! formula for `$\alpha_\rho$`. So a wrong `$\alpha_\rho$`, off by `$\delta_\rho$`, shows as the
//! term `$z_\rho^\top G_\rho \delta_\rho$`, which no later step cancels
//! (proofs/exact-controller.md §4.1).

use crate::controller::Structure;
use crate::controller::{self, Control};
use crate::field::{self, PotentialParts};
use crate::model::Dynamics;
use crate::point::Point;
use crate::scalar::{v2, Interval, Scalar, P2};
use crate::system::System;

/// V_m = U + ½ Θ̃ᵀ Γ⁻¹ Θ̃ + Σ_{ρ=2}^{m} ½ |z_ρ|², Θ̃ = Θ̂ − Θ, eq. (9).
pub fn lyapunov<M: Dynamics, D: Scalar>(sys: &System<M>, st: &Structure, pt: &Point<D>) -> D {
    let m = sys.m();
    let y0 = sys.region.centre(pt.t);
    let mut v = field::potential(sys, &st.inter, &pt.x, y0).total();
    let tt: Vec<D> = pt.th.iter().zip(&sys.theta).map(|(&a, &b)| a - b).collect();
    let gt = sys.gamma_inv_mul(&tt);
    v += tt.iter().zip(&gt).fold(D::zero(), |a, (&x, &y)| a + x * y) * D::c(0.5);
    if m >= 2 {
        // the z_ρ of the controller in use: V_m is the function its design is about
        let t = crate::controller::tower(sys, st, pt, m - 1);
        let half = D::c(0.5);
        for z in t.e.iter().skip(1) {
            v += z.iter().fold(D::zero(), |a, zi| a + v2::norm2(*zi)) * half;
        }
        let a = &t.alpha[m - 2];
        for i in 0..sys.n {
            v += v2::norm2(v2::sub(pt.x[i * m + m - 1], a[i])) * half;
        }
    }
    v
}

/// The closed-loop vector field at a state: (ṫ = 1, Ẋ with the true θ, Θ̂̇).
pub fn closed_loop_field<M: Dynamics, D: Scalar>(sys: &System<M>, pt: &Point<D>, c: &Control<D>) -> Point<D> {
    Point { t: D::one(), x: sys.plant_field(&pt.x, &c.u), th: c.theta_hat_dot.clone() }
}

/// V̇ claimed by eq. (17): −Σ κ_{i,1}|g_i|² − Σ_{ρ≥2} Σ_i κ_{i,ρ}|z_{i,ρ}|².
pub fn v_dot_claimed<M: Dynamics, D: Scalar>(sys: &System<M>, c: &Control<D>) -> D {
    claimed_terms(sys, c).iter().fold(D::zero(), |a, &b| a - b)
}

/// The magnitudes of the terms of (17), κ_{i,1}|g_i|² and κ_{i,ρ}|z_{i,ρ}|².
pub fn claimed_terms<M: Dynamics, D: Scalar>(sys: &System<M>, c: &Control<D>) -> Vec<D> {
    let mut terms: Vec<D> = c.g.iter().enumerate().map(|(i, g)| v2::norm2(*g) * sys.kappa(i, 1)).collect();
    for (k, z) in c.z.iter().enumerate() {
        terms.extend(z.iter().enumerate().map(|(i, zi)| v2::norm2(*zi) * sys.kappa(i, k + 2)));
    }
    terms
}

/// Everything `corral eval` reports at one state (over `f64`), or encloses over a box of
/// states (over [`crate::scalar::Interval`]).
#[derive(Debug, Clone)]
pub struct Evaluation<D = f64> {
    /// Controller output.
    pub control: Control<D>,
    /// V_m
    pub v: D,
    /// ∇V_m · (true closed-loop field), by automatic differentiation of V_m.
    pub v_dot: D,
    /// V̇_m of eq. (17).
    pub v_dot_claimed: D,
    /// The scale the identity residual is measured on: 1 + Σ |terms of (17)|.
    pub scale: D,
    /// The parts of U.
    pub parts: PotentialParts<D>,
}

impl Evaluation {
    /// |V̇ − V̇_claimed| / scale.
    pub fn identity_residual(&self) -> f64 {
        (self.v_dot - self.v_dot_claimed).abs() / self.scale
    }
}

/// An enclosure of V_m at a state, in outward-rounded interval arithmetic.
pub fn enclose_v<M: Dynamics>(sys: &System<M>, pt: &Point<f64>) -> Interval {
    let b = pt.within(0.0);
    lyapunov(sys, &sys.structure(&b.x), &b)
}

/// Evaluate controller, V_m, V̇_m and (17) at a state.
pub fn evaluate<M: Dynamics>(sys: &System<M>, pt: &Point<f64>) -> Evaluation {
    evaluate_over(sys, pt)
}

/// [`evaluate`] over any scalar: over intervals, every field encloses its value at every
/// state of the box `pt` stands for (`corral eval --radius`).
pub fn evaluate_over<M: Dynamics, D: Scalar>(sys: &System<M>, pt: &Point<D>) -> Evaluation<D> {
    let st = sys.structure(&pt.x);
    let control = controller::control(sys, &st, pt);
    let field = closed_loop_field(sys, pt, &control);
    let v_lift = lyapunov(sys, &st, &pt.seed(&field));
    let (v, v_dot) = D::split(v_lift);
    let terms = claimed_terms(sys, &control);
    let scale = terms.iter().copied().sum::<D>() + 1.0;
    let v_dot_claimed = -terms.iter().copied().sum::<D>();
    let parts = field::potential(sys, &st.inter, &pt.x, sys.region.centre(pt.t));
    Evaluation { control, v, v_dot, v_dot_claimed, scale, parts }
}

/// The magnitude of the sum V̇ = ∇V_m · f that (17) is compared with: Σ_k |∂V_m/∂y_k · f_k|
/// over the state's coordinates y_k (positions, higher states, estimates) and t, each
/// ∂V_m/∂y_k by one dual evaluation. Where the products cancel — large gains, large higher
/// states, u of order 1e10 — the rounding of V̇ is a few ulps of this sum, not of (17)'s
/// terms, so a rounding-aware check of the identity compares |V̇ − (17)| with it.
pub fn v_dot_magnitude<M: Dynamics>(sys: &System<M>, pt: &Point<f64>) -> f64 {
    let st = sys.structure(&pt.x);
    let control = controller::control(sys, &st, pt);
    let field = closed_loop_field(sys, pt, &control);
    let l = sys.layout();
    let f = field.to_state();
    let mut e = vec![0.0; f.len()];
    let mut total = 0.0;
    for k in 0..=f.len() {
        let dir = if k < f.len() {
            e[k] = 1.0;
            let d = Point::from_state(l, 0.0, &e);
            e[k] = 0.0;
            d
        } else {
            Point::from_state(l, 1.0, &e)
        };
        let dv = f64::split(lyapunov(sys, &st, &pt.seed(&dir))).1;
        total += (dv * if k < f.len() { f[k] } else { 1.0 }).abs();
    }
    total
}

/// Positions of all agents at a state (real parts).
pub fn positions(x: &[P2<f64>], m: usize) -> Vec<[f64; 2]> {
    x.iter().step_by(m).copied().collect()
}

/// V̇_m (by differentiating V_m along the true field), V̇ claimed by (17) and the identity
/// scale 1 + Σ|terms of (17)|, over any scalar (so that the certificate checker can take
/// their gradients).
pub fn v_dot_parts<M: Dynamics, D: Scalar>(sys: &System<M>, st: &Structure, pt: &Point<D>) -> (D, D, D) {
    let control = controller::control(sys, st, pt);
    let field = closed_loop_field(sys, pt, &control);
    let v_dot = D::split(lyapunov(sys, st, &pt.seed(&field))).1;
    let terms = claimed_terms(sys, &control);
    let sum = terms.iter().fold(D::zero(), |a, &b| a + b);
    (v_dot, -sum, sum + D::one())
}
