//! Properties 1–3 of the potentials over their whole domains (proofs/interval-arithmetic.md
//! §5): interval branch and bound proves the sign of each derivative on a compact range of
//! its argument, and the ends — where a derivative vanishes to a known order, and the
//! unbounded tails — are argued from the closed forms, which the proof names.
//!
//! With s the switching variable (s = |q̃_{i,0}|² − r_0² for the target potential,
//! s = ln(r²/|q̃|²) for the collision potential) and φ the shape, φ'(s) = sᵏ ψ(s) with k = 1,
//! ψ = 2 for the paper's shape and k = m, ψ(s) = (2s + m + 1)/(1 + s)ᵐ for the smooth one.
//! The properties follow from: ψ > 0 on [0, ∞), φ(0) = 0, φ(s) → ∞, and for the barrier
//! C'/(R² − d²) > 0 on [0, R).

use crate::potential::{Potentials, Shape};
use crate::scalar::Interval;
use serde::{Deserialize, Serialize};

/// One inequality proved by branch and bound.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Obligation {
    /// what it shows
    pub statement: String,
    /// the compact range of the argument the boxes cover
    pub range: [f64; 2],
    /// boxes of the final cover (each one's enclosure has the proved sign)
    pub boxes: usize,
    /// the smallest lower end of an enclosure over the cover
    pub least: f64,
}

/// What the proof of Properties 1–3 shows, for one scenario's potentials.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PotentialProof {
    /// the shape, "paper" or "smooth"
    pub shape: String,
    /// the inequalities proved by branch and bound
    pub obligations: Vec<Obligation>,
    /// the steps argued from the closed forms (the ends and the tails)
    pub argued: Vec<String>,
    /// the sets the properties are proved on
    pub over: String,
}

/// Prove f > 0 on [a, b] by bisection: every box's enclosure must have a positive lower
/// end; gives up after `budget` boxes and names the narrowest box that failed.
pub fn positive_on(f: &dyn Fn(Interval) -> Interval, a: f64, b: f64, budget: usize) -> Result<(usize, f64), String> {
    let mut stack = vec![Interval::new(a, b)];
    let (mut done, mut least) = (0usize, f64::INFINITY);
    while let Some(x) = stack.pop() {
        let y = f(x);
        if y.lo > 0.0 {
            done += 1;
            least = least.min(y.lo);
            continue;
        }
        let m = x.mid();
        if done + stack.len() >= budget || !(x.lo < m && m < x.hi) {
            return Err(format!("the enclosure over [{:e}, {:e}] is {:?}: not positive", x.lo, x.hi, y));
        }
        stack.push(Interval::new(m, x.hi));
        stack.push(Interval::new(x.lo, m));
    }
    Ok((done, least))
}

/// ψ(s) = φ'(s)/sᵏ over an interval of s ≥ 0, and k.
pub fn psi(shape: Shape, s: Interval) -> (Interval, u32) {
    let s = Interval::new(s.lo.max(0.0), s.hi.max(0.0));
    match shape {
        Shape::Paper => (Interval::point(2.0), 1),
        Shape::Smooth { m } => ((s * 2.0 + (m as f64 + 1.0)) / (s + 1.0).powi(m as u32), m as u32),
    }
}

const BUDGET: usize = 1 << 16;

/// Refuse gains at which the floating-point potentials — the ones the controller and every
/// run use — underflow where the real ones are positive: each potential and its slope at
/// the switching variable's value 1 (target: d² = r_0² + 1; collision: d = r e^{−1/2};
/// barrier: d = R/2) must be a normal positive f64. A proof about the real numbers says
/// nothing about code that computes 0 there.
fn underflow(pot: &Potentials, ct: f64, cc: f64, cb: f64) -> Result<(), String> {
    let d0 = (pot.r0 * pot.r0 + 1.0).sqrt();
    let dc = pot.r * (-0.5f64).exp();
    let db = 0.5 * pot.big_r;
    let g = |v: [f64; 2]| (v[0] * v[0] + v[1] * v[1]).sqrt();
    let checks = [
        ("target", "C_i", ct, d0, pot.target_with(ct, [d0, 0.0]), g(pot.target_grad_with(ct, [d0, 0.0]))),
        ("collision", "C_ij", cc, dc, pot.collision_with(cc, [dc, 0.0]), g(pot.collision_grad_with(cc, [dc, 0.0]))),
        ("barrier", "C'_ij", cb, db, pot.barrier_with(cb, [db, 0.0]), g(pot.barrier_grad_with(cb, [db, 0.0]))),
    ];
    for (what, gain, c, d, v, slope) in checks {
        if !(v.is_normal() && v > 0.0 && slope.is_normal() && slope > 0.0) {
            return Err(format!(
                "the floating-point {what} potential underflows with {gain} = {c:e}: at distance {d:.6} it evaluates to {v:e} (slope {slope:e}) where the real one is positive, so the code corral runs does not have the property the proof would show"
            ));
        }
    }
    Ok(())
}

/// Prove Properties 1–3 of the scenario's potentials (the smallest gain of each kind:
/// the properties hold for one positive gain exactly when for every one).
pub fn prove_potentials(pot: &Potentials) -> Result<PotentialProof, String> {
    let (ct, cc, cb) = (pot.c_target.min(), pot.c_collision.min(), pot.c_barrier.min());
    if !(ct > 0.0 && cc > 0.0 && cb > 0.0) {
        return Err("a gain is not positive".into());
    }
    underflow(pot, ct, cc, cb)?;
    let shape = pot.shape;
    let mut obligations = Vec::new();
    let r0 = Interval::point(pot.r0);
    // target: dP_0/dd = C φ'(f) d = C fᵏ ψ(f) d, f = d² − r_0² > 0 for d > r_0
    let d_max = 10.0 * pot.r0 + 10.0;
    let target = |d: Interval| {
        let f = d.sqr() - r0.sqr();
        psi(shape, f).0 * d * ct
    };
    let (boxes, least) = positive_on(&target, pot.r0, d_max, BUDGET).map_err(|e| format!("target potential: {e}"))?;
    obligations.push(Obligation {
        statement: "C_i ψ(d² − r_0²) d > 0: P_{i,0} increases with d = |q̃_{i,0}| beyond r_0".into(),
        range: [pot.r0, d_max],
        boxes,
        least,
    });
    // collision: dP/dd = −(C/d) φ'(s) = −(C/d) sᵏ ψ(s), s = ln(r²/d²) > 0 for d < r;
    // in s (d = r e^{−s/2}): C ψ(s) e^{s/2} / r > 0
    let s_max = 80.0;
    let rr = Interval::point(pot.r);
    let collision = |s: Interval| psi(shape, s).0 * (s * 0.5).exp() / rr * cc;
    let (boxes, least) =
        positive_on(&collision, 0.0, s_max, BUDGET).map_err(|e| format!("collision potential: {e}"))?;
    obligations.push(Obligation {
        statement: "C_ij ψ(s) e^{s/2}/r > 0, s = ln(r²/d²): P_ij increases as d falls below r (d = r e^{−s/2}, down to r e^{−40})".into(),
        range: [0.0, s_max],
        boxes,
        least,
    });
    // barrier: dQ/dd = C' d / (R² − d²); in u = d²/R² ∈ [0, 1): C'/(R² (1 − u)) > 0
    let big = Interval::point(pot.big_r).sqr();
    let barrier = |u: Interval| Interval::point(cb) / (big * (Interval::ONE - u));
    let u_max = 1.0 - 1e-12;
    let (boxes, least) = positive_on(&barrier, 0.0, u_max, BUDGET).map_err(|e| format!("barrier potential: {e}"))?;
    obligations.push(Obligation {
        statement: "C'_ij / (R² − d²) > 0: Q_ij increases with d on (0, R) (u = d²/R² up to 1 − 1e-12)".into(),
        range: [0.0, u_max],
        boxes,
        least,
    });
    let (zero, _) = super::field::phi_derivatives(shape, Interval::ZERO);
    if zero != Interval::ZERO {
        return Err(format!("φ'(0) is not 0: {zero:?}"));
    }
    let k = psi(shape, Interval::ZERO).1;
    let smooth_order = match shape {
        Shape::Paper => "C¹: φ'(s) = 2s → 0 and φ'' jumps from 2 to 0 at s = 0 (the paper's potentials are not C² there)".to_string(),
        Shape::Smooth { m } => format!(
            "C^{m}: φ(s) = s^{{{}}} w(s) with w(s) = (1 + s)^{{−{}}} analytic on s > −1, so by Leibniz's rule each derivative of order j ≤ {m} is s^{{{}−j}} times an analytic function and tends to 0 as s → 0⁺, matching the zero branch",
            m + 1,
            m - 1,
            m + 1
        ),
    };
    let argued = vec![
        "Property 1 (i), 2 (i): φ(0) = 0 and max(·, 0) make P_{i,0} = 0 for d ≤ r_0 and P_ij = 0 for d ≥ r; the strictly positive slopes (proved) give P > 0 beyond the switching point, since P is 0 there and increases".into(),
        format!("the ends: φ'(s) = s^{k} ψ(s), so the slopes are the proved positive function times s^{k} > 0 for s > 0 (f = d² − r_0² and s = ln(r²/d²) are positive exactly beyond the switching point)"),
        format!("the tails: beyond d = {d_max} (target) and below d = r e^{{−40}} (collision), ψ(s) > 0 because its numerator and denominator are positive for s ≥ 0; for the barrier 1 − u > 0 on [0, 1)"),
        "unboundedness (Properties 1 (ii), 2 (ii), 3 (ii)): φ(s) ≥ s² for the paper's shape and φ(s) ≥ s²/2^{m−1} for s ≥ 1 (s/(1+s) ≥ ½) for the smooth one, so P_{i,0} → ∞ as d → ∞ and P_ij → ∞ as d → 0 (s → ∞); Q_ij = (C'/2) ln(R²/(R² − d²)) → ∞ as d → R; Q_ij(0) = (C'/2) ln 1 = 0".into(),
        format!("differentiability (Properties 1–2 (iii)) across the switching surfaces: φ'(0) = 0 (evaluated), and the potentials are {smooth_order}; Q_ij is analytic on [0, R)"),
    ];
    Ok(PotentialProof {
        shape: shape.name().into(),
        obligations,
        argued,
        over: format!(
            "every q̃_{{i,0}} ∈ ℝ² (Property 1), every q̃_ij ≠ 0 (Property 2, with (i) read as |q̃_ij| < r ⇒ P_ij > 0: at |q̃_ij| = r exactly P_ij = 0), every |q̃_ij| < R (Property 3), for the scenario's gains r_0 = {}, r = {}, R = {}",
            pot.r0, pot.r, pot.big_r
        ),
    })
}
