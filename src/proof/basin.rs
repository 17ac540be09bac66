//! A proved basin of a strict local minimum of U (proofs/interval-arithmetic.md §4): a
//! neighbourhood W of the minimum's orbit under the rotation about q_0 on whose boundary U
//! exceeds U(q*) by a proved amount E, and on which the named agents stay outside Ω.
//!
//! W = {p : min_φ ‖R_φ p − c‖₂ ≤ ρ}, c the proof box's centre (positions relative to q_0,
//! stacked, 2N coordinates). At the rotation φ that attains the minimum, δ = R_φ p − c is
//! orthogonal to ξ = Ac (A the rotation's generator), so on ∂W, U(p) = U(c + δ) with
//! ‖δ‖₂ = ρ and δ ⊥ ξ. Taylor's theorem with the integral remainder along the segment:
//!
//!   U(c + δ) = U(c) + g(c)ᵀδ + ½ δᵀH(c)δ + ∫₀¹ (1 − s) δᵀ(H(c + sδ) − H(c))δ ds.
//!
//! Each term of U is a function of one 2-vector (p_i, or q̃_ij = p_i − p_j); for s in the
//! piece [k/K, (k+1)/K] its argument lies within (k+1)/K of c's in a box of half-width ρ
//! (p_i) or √2ρ (q̃_ij: |δ_i − δ_j| ≤ √2ρ when ‖δ‖₂ ≤ ρ), over which its Hessian differs from
//! its value at c by at most a 2×2 matrix E_tk (an interval enclosure, dominated in the
//! term's radial/tangential frame with weight κ: see `dominating`). Hence the remainder is
//! at least −½ δᵀLδ with L = Σ_t Σ_k ((1 − k/K)² − (1 − (k+1)/K)²) E_tk ⊗ (the term's
//! Laplacian: e_ie_iᵀ or (e_i − e_j)(e_i − e_j)ᵀ), and for δ ⊥ ξ, δᵀ(H(c) − L)δ = δᵀMδ with
//! M = H(c) − L + μ ξξᵀ/|ξ|² (any μ: it lifts the rotation's zero mode). A proved lower bound
//! λ₀ > 0 on M's eigenvalues (a congruence by the midpoint's eigenvectors Q and Gershgorin's
//! discs, divided by a proved bound on ‖Q‖₂² since Q is orthogonal only in floating point)
//! gives, on ∂W,
//!
//!   U ≥ U(c) − |g(c)| ρ + ½ λ₀ ρ²,
//!
//! and U(q*) ≤ U(c) + Σ_k sup|g_k| over the Krawczyk box × its radius. Every number is an
//! outward-rounded enclosure; what rests on a written argument (V_m non-increasing by (17),
//! the first exit from W) is said by the report.

use super::equilibrium::{ibox, point_times, times_point, Held, Symmetry};
pub use super::equilibrium::{Basin, BASIN_NORM};
use super::field::{IMatrix, Landscape};
use crate::scalar::Interval;
use nalgebra::SymmetricEigen;

/// A proved lower bound on every eigenvalue of every symmetric matrix in `m`, when it is
/// positive: the congruence QᵀmQ (Q the midpoint's eigenvectors) and the smallest lower
/// end of its Gershgorin discs l, divided by 1 + e where e bounds ‖QᵀQ − I‖₂ (Gershgorin
/// again): for x = Qy, xᵀAx = yᵀ(QᵀAQ)y ≥ l|y|² ≥ l|x|²/‖Q‖₂².
pub fn lowest_eigenvalue(m: &IMatrix) -> Result<f64, String> {
    let n = m.n;
    let q = SymmetricEigen::new(m.mid()).eigenvectors;
    let b = point_times(&q.transpose(), &times_point(m, &q));
    let mut low = f64::INFINITY;
    for i in 0..n {
        let r = (0..n).filter(|&j| j != i).fold(Interval::ZERO, |acc, j| acc + Interval::point(b.at(i, j).mag()));
        low = low.min((b.at(i, i) - r).lo);
    }
    if low.is_nan() || low <= 0.0 {
        return Err(format!("the Gershgorin discs of QᵀMQ reach {low:.3e} ≤ 0"));
    }
    // e ≥ ‖QᵀQ − I‖₂: the largest absolute row sum of an enclosure of QᵀQ − I
    let mut e = Interval::ZERO;
    for i in 0..n {
        let mut row = Interval::ZERO;
        for j in 0..n {
            let mut dot = Interval::ZERO;
            for k in 0..n {
                dot += Interval::point(q[(k, i)]) * Interval::point(q[(k, j)]);
            }
            let dev = if i == j { dot - Interval::ONE } else { dot };
            row += Interval::point(dev.mag());
        }
        e = Interval::new(e.lo.max(row.lo), e.hi.max(row.hi));
    }
    if e.hi.is_nan() || e.hi >= 1.0 {
        return Err(format!("the eigenvectors are too far from orthonormal (‖QᵀQ − I‖ ≤ {:.1e})", e.hi));
    }
    Ok((Interval::point(low) / (Interval::ONE + Interval::point(e.hi))).lo)
}

/// A 2×2 matrix E ⪰ H(ζ) − H(a) for every Hessian in the enclosure `over` minus every one
/// in `at`: in the frame of the term's argument `arg` (radial u, tangential w) the
/// deviation's entries are bounded by e_uu, e_ww, e_uw, and 2|xy| e_uw ≤ e_uw (κx² + y²/κ)
/// gives E = e_uu + κ e_uw along u and e_ww + e_uw/κ along w: the cross term charged to the
/// stiff radial direction, so the soft tangential one loses little. E is returned in the
/// original coordinates with E − (over − at) proved positive semi-definite entry by entry
/// (a ≥ 0, c ≥ 0, ac ≥ b² on the enclosure).
fn dominating(
    over: &[[Interval; 2]; 2],
    at: &[[Interval; 2]; 2],
    arg: [f64; 2],
    kappa: f64,
) -> Option<[[Interval; 2]; 2]> {
    let len = (arg[0] * arg[0] + arg[1] * arg[1]).sqrt();
    let (u, w) = if len > 0.0 {
        ([arg[0] / len, arg[1] / len], [-arg[1] / len, arg[0] / len])
    } else {
        ([1.0, 0.0], [0.0, 1.0])
    };
    let mut d = [[Interval::ZERO; 2]; 2];
    for r in 0..2 {
        for c in 0..2 {
            d[r][c] = over[r][c] - at[r][c];
        }
    }
    let off = d[0][1].hull(d[1][0]);
    d[0][1] = off;
    d[1][0] = off;
    let quad = |x: [f64; 2], y: [f64; 2]| {
        let mut acc = Interval::ZERO;
        for r in 0..2 {
            for c in 0..2 {
                acc += d[r][c] * Interval::point(x[r]) * Interval::point(y[c]);
            }
        }
        acc
    };
    let (euu, eww, euw) = (quad(u, u).mag(), quad(w, w).mag(), quad(u, w).mag());
    let mut alpha = euu + kappa * euw;
    let mut beta = eww + euw / kappa;
    for _ in 0..8 {
        // E = α uuᵀ + β wwᵀ, in intervals
        let mut e = [[Interval::ZERO; 2]; 2];
        for r in 0..2 {
            for c in 0..2 {
                e[r][c] = Interval::point(alpha) * Interval::point(u[r]) * Interval::point(u[c])
                    + Interval::point(beta) * Interval::point(w[r]) * Interval::point(w[c]);
            }
        }
        let (a, b, c) = (e[0][0] - d[0][0], (e[0][1] - d[0][1]).hull(e[1][0] - d[1][0]), e[1][1] - d[1][1]);
        if a.lo >= 0.0 && c.lo >= 0.0 && (a * c - b.sqr()).lo >= 0.0 && alpha.is_finite() && beta.is_finite() {
            return Some(e);
        }
        // rounding (u, w not exactly orthonormal): widen and try again
        let slack = 1e-12 * (alpha.abs() + beta.abs()) + f64::MIN_POSITIVE;
        alpha = alpha * 1.01 + slack;
        beta = beta * 1.01 + slack;
    }
    None
}

/// One term of U: its agent, its partner (None: the target potential), whether it is a
/// barrier, its argument at the centre and its Hessian there.
type Term = (usize, Option<usize>, bool, [Interval; 2], [[Interval; 2]; 2]);

/// What a basin's proof needs at the centre whatever ρ and κ: computed once for every
/// (ρ, κ) that [`prove_basin`] tries.
struct AtCentre {
    /// the terms of U with their Hessians at c
    terms: Vec<Term>,
    /// U's Hessian at c
    hc: IMatrix,
    /// the rotation's direction A c and |A c|²
    xi: Vec<f64>,
    norm2: Interval,
    /// the lift of the rotation's direction: H(c)'s largest eigenvalue (floating point; any
    /// positive number is sound)
    mu: f64,
    /// |g(c)| (upper bound)
    gnorm: f64,
    /// U(q*) − U(c) ≤ du: Σ_k sup|g_k| over the Krawczyk box × its radius
    du: Interval,
}

impl AtCentre {
    fn new(land: &Landscape, center: &[[f64; 2]], box_radius: f64, held: &[Held]) -> Result<AtCentre, String> {
        let n = land.n;
        if let Some(h) = held.iter().find(|h| h.symmetry != Symmetry::Rotation) {
            return Err(format!(
                "the slice also holds agent {}'s swing: W would cover only small swing angles, and U ≥ c on ∂W fails at the swing's ends",
                h.agent + 1
            ));
        }
        if center.len() != n || center.iter().flatten().any(|v| !v.is_finite()) {
            return Err("the centre must be N finite positions".into());
        }
        let pt = |v: [f64; 2]| [Interval::point(v[0]), Interval::point(v[1])];
        let zero = [[Interval::ZERO; 2]; 2];
        let mut terms: Vec<(usize, Option<usize>, bool)> = (0..n).map(|i| (i, None, false)).collect();
        terms.extend(land.collision.iter().map(|&(i, j)| (i, Some(j), false)));
        terms.extend(land.graph.iter().map(|&(i, j)| (i, Some(j), true)));
        let terms = terms
            .into_iter()
            .map(|(i, j, barrier)| {
                let at = match j {
                    None => pt(center[i]),
                    Some(j) => [
                        Interval::point(center[i][0]) - Interval::point(center[j][0]),
                        Interval::point(center[i][1]) - Interval::point(center[j][1]),
                    ],
                };
                let h_at =
                    land.term_hessian(i, j, barrier, at).map_err(|e| format!("at the centre: {e}"))?.unwrap_or(zero);
                Ok((i, j, barrier, at, h_at))
            })
            .collect::<Result<Vec<Term>, String>>()?;
        let cbox: Vec<[Interval; 2]> = center.iter().map(|&c| pt(c)).collect();
        let hc = land.hessian(&cbox).map_err(|e| format!("at the centre: {e}"))?;
        let xi: Vec<f64> = center.iter().flat_map(|q| [-q[1], q[0]]).collect();
        let norm2 = xi.iter().fold(Interval::ZERO, |a, &v| a + Interval::point(v).sqr());
        let mu =
            SymmetricEigen::new(hc.mid()).eigenvalues.iter().copied().fold(0.0_f64, f64::max).max(f64::MIN_POSITIVE);
        let g = land.gradient(&cbox).map_err(|e| format!("at the centre: {e}"))?;
        let gnorm = g.iter().fold(Interval::ZERO, |a, v| a + Interval::point(v.mag()).sqr()).sqrt().hi;
        let kbox = ibox(center, box_radius, held);
        let gk = land.gradient(&kbox).map_err(|e| format!("over the proof's box: {e}"))?;
        let free = (0..2 * n).filter(|&k| !held.iter().any(|h| 2 * h.agent + h.axis == k));
        let du = free.fold(Interval::ZERO, |a, k| a + Interval::point(gk[k].mag()) * box_radius);
        Ok(AtCentre { terms, hc, xi, norm2, mu, gnorm, du })
    }
}

/// Verify the basin of radius `rho` about the orbit of `center` (a proved strict local
/// minimum on a slice holding only the rotation), with the equilibrium proved in the box
/// (`center`, `box_radius`, `held`). Every number in the result is computed here.
pub fn verify_basin(
    land: &Landscape,
    center: &[[f64; 2]],
    box_radius: f64,
    held: &[Held],
    rho: f64,
    kappa: f64,
) -> Result<Basin, String> {
    let at = AtCentre::new(land, center, box_radius, held)?;
    basin_at(land, center, &at, rho, kappa)
}

/// The basin of radius `rho` with weight `kappa`, from what [`AtCentre`] holds.
fn basin_at(land: &Landscape, center: &[[f64; 2]], at: &AtCentre, rho: f64, kappa: f64) -> Result<Basin, String> {
    let n = land.n;
    if !(kappa.is_finite() && kappa > 0.0) {
        return Err(format!("the weight κ = {kappa} must be finite and positive"));
    }
    if !(rho.is_finite() && rho > 0.0 && rho <= 1.0) {
        return Err(format!("radius {rho} must be finite, positive and at most 1 m"));
    }
    let r1 = Interval::point(rho);
    let r2 = Interval::point(rho) * Interval::point(2.0).sqrt();
    let widen = |v: [Interval; 2], r: Interval| [v[0] + Interval::new(-r.hi, r.hi), v[1] + Interval::new(-r.hi, r.hi)];
    // each term's Hessian over W against its value at c
    let mut lap = IMatrix::zeros(2 * n);
    let mut worst = 0.0_f64;
    for &(i, j, barrier, at_c, h_at) in &at.terms {
        let reach = if j.is_none() { r1 } else { r2 };
        let arg = [at_c[0].mid(), at_c[1].mid()];
        // piece k of the segment, s ∈ [k/K, (k+1)/K]: the term's argument lies within
        // (k+1)/K of the full reach; its weight is 2∫(1 − s) ds over the piece
        for k in 0..PIECES {
            let (s0, s1) = (
                Interval::point(k as f64) / Interval::point(PIECES as f64),
                Interval::point((k + 1) as f64) / Interval::point(PIECES as f64),
            );
            let weight = ((Interval::ONE - s0).sqr() - (Interval::ONE - s1).sqr()).hi;
            let over = widen(at_c, reach * s1);
            let h_over = match land.term_hessian(i, j, barrier, over).map_err(|e| format!("over W: {e}"))? {
                Some(h) => h,
                None => continue,
            };
            let e = dominating(&h_over, &h_at, arg, kappa).ok_or("a term's Hessian has no finite enclosure over W")?;
            worst = worst.max(e[0][0].hi.max(e[1][1].hi));
            for a in 0..2 {
                for b in 0..2 {
                    let v = e[a][b] * weight;
                    lap.add_to(2 * i + a, 2 * i + b, v);
                    if let Some(j) = j {
                        lap.add_to(2 * j + a, 2 * j + b, v);
                        lap.add_to(2 * i + a, 2 * j + b, -v);
                        lap.add_to(2 * j + a, 2 * i + b, -v);
                    }
                }
            }
        }
    }
    // M = H(c) − L + μ ξξᵀ/|ξ|², ξ = A c the rotation's direction
    let mut m = IMatrix::zeros(2 * n);
    for r in 0..2 * n {
        for c in 0..2 * n {
            let lift = Interval::point(at.xi[r]) * Interval::point(at.xi[c]) / at.norm2 * at.mu;
            m.a[r * 2 * n + c] = at.hc.at(r, c) - lap.at(r, c) + lift;
        }
    }
    let lambda = lowest_eigenvalue(&m)
        .map_err(|e| format!("U's Hessian over W is not proved positive across the orbit: {e}"))?;
    let gnorm = at.gnorm;
    let du = at.du;
    let energy = Interval::point(lambda) * r1.sqr() * 0.5 - Interval::point(gnorm) * r1 - du;
    if energy.lo.is_nan() || energy.lo <= 0.0 {
        return Err(format!(
            "½λ₀ρ² = {:.3e} does not exceed |g(c)|ρ + the proof box's U range ({:.3e})",
            (Interval::point(lambda) * r1.sqr() * 0.5).lo,
            (Interval::point(gnorm) * r1 + du).hi
        ));
    }
    // |R_φ p_k| = |p_k| ≥ |c_k| − ρ on W: the agents outside on the whole of W
    let r0 = Interval::point(land.pot.r0);
    let outside: Vec<(usize, f64)> = center
        .iter()
        .enumerate()
        .filter_map(|(k, c)| {
            let d = (Interval::point(c[0]).sqr() + Interval::point(c[1]).sqr()).sqrt() - r1 - r0;
            (d.lo > 0.0).then_some((k, d.lo))
        })
        .collect();
    if outside.is_empty() {
        return Err(format!("no agent stays outside Ω on all of W (ρ = {rho:.3e} m)"));
    }
    Ok(Basin {
        radius: rho,
        energy: energy.lo,
        norm: BASIN_NORM.into(),
        min_eigenvalue: lambda,
        hessian_change: worst,
        gradient_norm: gnorm,
        outside,
        kappa,
    })
}

/// The pieces the segment from c to c + δ is cut into for the integral remainder.
const PIECES: usize = 8;

/// The weights κ tried for charging each term's cross deviation (see `dominating`).
const KAPPAS: [f64; 4] = [1.0, 10.0, 100.0, 1000.0];

/// The largest basin [`verify_basin`] proves: radii from 0.95 of the largest distance of
/// an agent outside Ω at the centre (beyond it W would let every agent in), down by
/// factors of 0.8 to 10⁻⁹ m, each with the weights κ = 1, 10, 100, 1000; the reason of
/// the last failure otherwise.
pub fn prove_basin(land: &Landscape, center: &[[f64; 2]], box_radius: f64, held: &[Held]) -> Result<Basin, String> {
    let r0 = land.pot.r0;
    let margin = center.iter().map(|c| (c[0] * c[0] + c[1] * c[1]).sqrt() - r0).fold(f64::NEG_INFINITY, f64::max);
    if margin.is_nan() || margin <= 0.0 {
        return Err("no agent is outside Ω at the centre".into());
    }
    // what does not depend on (ρ, κ), once
    let at = AtCentre::new(land, center, box_radius, held)?;
    let mut rho = 0.95 * margin;
    let mut last = String::from("no radius tried");
    while rho >= 1e-9 {
        for kappa in KAPPAS {
            match basin_at(land, center, &at, rho, kappa) {
                Ok(b) => return Ok(b),
                Err(e) => last = format!("{e} (at ρ = {rho:.3e} m)"),
            }
        }
        rho *= 0.8;
    }
    Err(last)
}
