//! Enclosures of matrix products computed in floating point (midpoint–radius arithmetic,
//! as in Rump's INTLAB): a product of n-term dot products computed in any order, with or
//! without fused multiply–adds, is within γ_n |A||B| of the exact one, γ_n = nu/(1 − nu)
//! and u = 2⁻⁵³ (Higham, *Accuracy and Stability of Numerical Algorithms*, §3.5), plus
//! what underflow adds (at most n·2⁻¹⁰⁷⁴ an entry). The congruence QᵀMQ of an n × n
//! interval matrix by a point matrix then costs a few dense products instead of n³ interval
//! operations: proofs/interval-arithmetic.md §1.

use super::field::IMatrix;
use crate::scalar::Interval;
use nalgebra::DMatrix;

/// γ for dot products of length `n`, rounded up generously: 2(n + 2)u covers γ_n and the
/// rounding of the error terms' own products and sums.
fn gamma(n: usize) -> f64 {
    2.0 * (n as f64 + 2.0) * f64::EPSILON * 0.5
}

/// What underflow can add to an entry of a product of length-n dot products, and more.
const TINY: f64 = 1e-290;

/// An enclosure of QᵀMQ for every matrix M in `m`: with M = M_c ± M_r (midpoints and
/// radii), C₁ = fl(M_c Q) and C₂ = fl(QᵀC₁), |C₂ − QᵀM_cQ| ≤ γ(|Q|ᵀ|C₁| + |Q|ᵀ|M_c||Q|) and
/// |QᵀMQ − QᵀM_cQ| ≤ |Q|ᵀM_r|Q|; the nonnegative products are rounded up by the factor
/// (1 + 4γ). An entry is (−∞, ∞) where anything is not finite.
pub fn congruence(m: &IMatrix, q: &DMatrix<f64>) -> IMatrix {
    let n = m.n;
    let mc = DMatrix::from_fn(n, n, |i, j| m.at(i, j).mid());
    let mr = DMatrix::from_fn(n, n, |i, j| {
        let (x, c) = (m.at(i, j), Interval::point(mc[(i, j)]));
        (Interval::point(x.hi) - c).hi.max((c - Interval::point(x.lo)).hi)
    });
    let c1 = &mc * q;
    let c2 = q.transpose() * &c1;
    let aq = q.abs();
    let aqt = aq.transpose();
    let g = gamma(n);
    let err = &aqt * c1.abs() + &aqt * (mc.abs() * &aq);
    let spread = &aqt * (mr * &aq);
    let mut out = IMatrix::zeros(n);
    for i in 0..n {
        for j in 0..n {
            let rad = (spread[(i, j)] + g * err[(i, j)]) * (1.0 + 4.0 * g) + TINY;
            out.a[i * n + j] = if rad.is_finite() && c2[(i, j)].is_finite() {
                Interval::around(c2[(i, j)], rad)
            } else {
                Interval::ENTIRE
            };
        }
    }
    out
}

/// An upper bound on ‖QᵀQ − I‖₂: the largest absolute row sum of fl(QᵀQ) − I plus
/// γ|Q|ᵀ|Q|, rounded up; NaN when anything is not finite.
pub fn orthonormality_defect(q: &DMatrix<f64>) -> f64 {
    let n = q.ncols();
    let g = gamma(q.nrows());
    let c = q.transpose() * q;
    let aq = q.abs();
    let bound = aq.transpose() * &aq;
    let mut worst = 0.0_f64;
    for i in 0..n {
        let mut row = 0.0;
        for j in 0..n {
            let dev = if i == j { c[(i, j)] - 1.0 } else { c[(i, j)] };
            row += dev.abs() + g * bound[(i, j)];
        }
        let row = row * (1.0 + 4.0 * gamma(n)) + TINY;
        if !row.is_finite() {
            return f64::NAN;
        }
        worst = worst.max(row);
    }
    worst
}
