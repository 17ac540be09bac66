//! A proved basin of a strict local minimum of U (proofs/interval-arithmetic.md §4): a
//! neighbourhood W of the minimum's orbit under the rotation about q_0 on whose boundary U
//! exceeds U(q*) by a proved amount E, and on which the named agents stay outside Ω.
//!
//! W = {p : min_φ ‖R_φ p − c‖₂ ≤ ρ}, c the proof box's centre (positions relative to q_0,
//! stacked, 2N coordinates). At the rotation φ that attains the minimum, δ = R_φ p − c is
//! orthogonal to ξ = Ac (A the rotation's generator), so on ∂W, U(p) = U(c + δ) with
//! ‖δ‖₂ = ρ and δ ⊥ ξ. Every term of U is F_t(x) of the squared length x of one 2-vector
//! a_t (p_i, or q̃_ij = p_i − p_j), which moves by e = D_tδ; with y = 2a_t·e, w = |e|² and
//! z = y + w, exactly
//!
//!   U(c + δ) = U(c) + g(c)ᵀδ + ½ δᵀH(c)δ + Σ_t r_t,  r_t = F_t(x + z) − F_t(x) − F_t′z − ½F_t″(x) y²,
//!
//! and r_t is bounded below by a quadratic form in e from one-variable enclosures of F″ and
//! F‴ over the range of x + z (`remainder_matrix`): −A_t (a_t·e)² − B_t |e|². The sphere is
//! cut into bands of its energy δᵀH(c)δ; on each, proved bounds |e| ≤ σ_t √e_max and
//! |a_t·e| ≤ τ_t √e_max (from the congruence of H(c) by its eigenvectors) shrink the ranges,
//! so that the soft directions — which move every term little in its stiff direction — pay
//! little; an S-procedure with a proved eigenvalue bound then gives U − U(c) − gᵀδ ≥ ½λ₀ρ² on
//! the band. With U(q*) ≤ U(c) + Σ_k sup|g_k| over the Krawczyk box × its radius:
//!
//!   U ≥ U(q*) + E on ∂W,  E = ½λ₀ρ² − |g(c)|ρ − (U(q*) − U(c)),
//!
//! every number an outward-rounded enclosure; what rests on a written argument (V_m
//! non-increasing by (17), the first exit from W) is said by the report.

use super::equilibrium::{ibox, Held, Symmetry};
pub use super::equilibrium::{Basin, BASIN_NORM};
use super::field::{IMatrix, Landscape};
use crate::scalar::Interval;
use nalgebra::SymmetricEigen;

/// A proved lower bound on every eigenvalue of every symmetric matrix in `m`, when it is
/// positive: the congruence QᵀmQ (Q the midpoint's eigenvectors) and the smallest lower
/// end of its Gershgorin discs l, divided by 1 + e where e bounds ‖QᵀQ − I‖₂ (Gershgorin
/// again): for x = Qy, xᵀAx = yᵀ(QᵀAQ)y ≥ l|y|² ≥ l|x|²/‖Q‖₂².
pub fn lowest_eigenvalue(m: &IMatrix) -> Result<f64, String> {
    let low = eigenvalue_floor(m)?;
    if low <= 0.0 {
        return Err(format!("the Gershgorin discs of QᵀMQ reach {low:.3e} ≤ 0"));
    }
    Ok(low)
}

/// A proved lower bound, of either sign, on every eigenvalue of every symmetric matrix in
/// `m` (as [`lowest_eigenvalue`]; a negative l is divided by 1 − e, since
/// |x|² ≥ (1 − e)|y|²).
pub fn eigenvalue_floor(m: &IMatrix) -> Result<f64, String> {
    let q = SymmetricEigen::new(m.mid()).eigenvectors;
    let (rows, _) = congruence_rows(m, &q);
    let low = rows.iter().copied().fold(f64::INFINITY, f64::min);
    let e = orthonormality_defect(&q)?;
    if low.is_nan() {
        return Err("the Gershgorin discs of QᵀMQ are not finite".into());
    }
    let floor = if low >= 0.0 {
        Interval::point(low) / (Interval::ONE + Interval::point(e))
    } else {
        Interval::point(low) / (Interval::ONE - Interval::point(e))
    };
    Ok(floor.lo)
}

/// The lower ends l_k of the Gershgorin discs of B = QᵀmQ (B − diag(l) is diagonally
/// dominant with a non-negative diagonal, hence B ⪰ diag(l) for every matrix in `m`), and B.
fn congruence_rows(m: &IMatrix, q: &nalgebra::DMatrix<f64>) -> (Vec<f64>, IMatrix) {
    let n = m.n;
    let b = super::midrad::congruence(m, q);
    let rows = (0..n)
        .map(|i| {
            let r = (0..n).filter(|&j| j != i).fold(Interval::ZERO, |acc, j| acc + Interval::point(b.at(i, j).mag()));
            (b.at(i, i) - r).lo
        })
        .collect();
    (rows, b)
}

/// e ≥ ‖QᵀQ − I‖₂ ([`super::midrad::orthonormality_defect`]); an error when e ≥ 1 (Q might
/// be singular).
fn orthonormality_defect(q: &nalgebra::DMatrix<f64>) -> Result<f64, String> {
    let e = super::midrad::orthonormality_defect(q);
    if e.is_nan() || e >= 1.0 {
        return Err(format!("the eigenvectors are too far from orthonormal (‖QᵀQ − I‖ ≤ {e:.1e})"));
    }
    Ok(e)
}

/// One term of U: its agent, its partner (None: the target potential), whether it is a
/// barrier, and its argument at the centre.
type Term = (usize, Option<usize>, bool, [Interval; 2]);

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
    /// [σ_t², τ_t²] for each term: |D_t δ|² ≤ σ_t² δᵀH(c)δ and (a_t·D_t δ)² ≤ τ_t² δᵀH(c)δ
    /// for every δ ⊥ ξ (D_t δ the change of the term's argument a_t: δ_i, or δ_i − δ_j)
    sigma2: Vec<[Interval; 2]>,
    /// λ_H: δᵀH(c)δ ≥ λ_H |δ|² for every δ ⊥ ξ
    lam_h: f64,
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
        let mut terms: Vec<(usize, Option<usize>, bool)> = (0..n).map(|i| (i, None, false)).collect();
        terms.extend(land.collision.iter().map(|&(i, j)| (i, Some(j), false)));
        terms.extend(land.graph.iter().map(|&(i, j)| (i, Some(j), true)));
        let terms: Vec<Term> = terms
            .into_iter()
            .map(|(i, j, barrier)| {
                let at = match j {
                    None => pt(center[i]),
                    Some(j) => [
                        Interval::point(center[i][0]) - Interval::point(center[j][0]),
                        Interval::point(center[i][1]) - Interval::point(center[j][1]),
                    ],
                };
                (i, j, barrier, at)
            })
            .collect();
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
        let (sigma2, lam_h) = energy_reach(&lifted(&hc, &xi, norm2, mu, Interval::ONE), &terms)?;
        Ok(AtCentre { terms, hc, xi, norm2, mu, gnorm, du, sigma2, lam_h })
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

/// P = s·H + μ ξξᵀ/|ξ|² (for δ ⊥ ξ, δᵀPδ = s·δᵀHδ: the lift removes the rotation's zero
/// mode and changes nothing on the slice).
fn lifted(h: &IMatrix, xi: &[f64], norm2: Interval, mu: f64, s: Interval) -> IMatrix {
    let n = h.n;
    let mut m = IMatrix::zeros(n);
    for r in 0..n {
        for c in 0..n {
            let lift = Interval::point(xi[r]) * Interval::point(xi[c]) / norm2 * mu;
            m.a[r * n + c] = h.at(r, c) * s + lift;
        }
    }
    m
}

/// σ_t² for every term and λ_H (see [`AtCentre`]), from P = H + μξξᵀ/|ξ|²: with Q P's
/// floating-point eigenvectors and δ = Qy, δᵀPδ = yᵀ(QᵀPQ)y ≥ Σ_k l_k y_k² (the Gershgorin
/// lower ends, all positive), and D_t δ = W y with W = D_t Q, so
/// |D_t δ|² ≤ λ_max(W diag(l)⁻¹ Wᵀ) Σ_k l_k y_k²; |δ|² ≤ (1 + e)|y|² gives λ_H = min l/(1 + e).
fn energy_reach(p: &IMatrix, terms: &[Term]) -> Result<(Vec<[Interval; 2]>, f64), String> {
    let q = SymmetricEigen::new(p.mid()).eigenvectors;
    let (l, _) = congruence_rows(p, &q);
    let low = l.iter().copied().fold(f64::INFINITY, f64::min);
    if low.is_nan() || low <= 0.0 {
        return Err(format!("U's Hessian at the centre is not proved positive on the slice (Gershgorin {low:.3e})"));
    }
    let e = orthonormality_defect(&q)?;
    let lam_h = (Interval::point(low) / (Interval::ONE + Interval::point(e))).lo;
    let n = p.n;
    let reach = terms
        .iter()
        .map(|&(i, j, _, a)| {
            let w = |c: usize, k: usize| match j {
                None => Interval::point(q[(2 * i + c, k)]),
                Some(j) => Interval::point(q[(2 * i + c, k)]) - Interval::point(q[(2 * j + c, k)]),
            };
            let mut s = [[Interval::ZERO; 2]; 2];
            let mut along = Interval::ZERO;
            for k in 0..n {
                let (w0, w1, lk) = (w(0, k), w(1, k), Interval::point(l[k]));
                s[0][0] += w0.sqr() / lk;
                s[1][1] += w1.sqr() / lk;
                s[0][1] += w0 * w1 / lk;
                along += (a[0] * w0 + a[1] * w1).sqr() / lk;
            }
            // the larger eigenvalue of the symmetric 2×2 s
            let half = (s[0][0] - s[1][1]) * 0.5;
            [(s[0][0] + s[1][1]) * 0.5 + (half.sqr() + s[0][1].sqr()).sqrt(), along]
        })
        .collect::<Vec<[Interval; 2]>>();
    if reach.iter().flatten().any(|v| !v.is_finite()) {
        return Err("a term's reach per unit of δᵀHδ has no finite bound".into());
    }
    Ok((reach, lam_h))
}

/// Enclosures of F″_t, and of F‴_t when F″_t is Lipschitz there, over `x`: the hulls over
/// SUB equal pieces of it.
fn curvatures_over(
    land: &Landscape,
    term: (usize, Option<usize>, bool),
    x: Interval,
) -> Result<(Interval, Option<Interval>), String> {
    let mut f2: Option<Interval> = None;
    let mut f3 = Some(None::<Interval>);
    for piece in pieces(x) {
        let (v2, v3) = land.term_curvatures(term.0, term.1, term.2, piece).map_err(|e| format!("over W: {e}"))?;
        f2 = Some(f2.map_or(v2, |h| h.hull(v2)));
        f3 = match (f3, v3) {
            (Some(h), Some(v)) => Some(Some(h.map_or(v, |h| h.hull(v)))),
            _ => None,
        };
    }
    Ok((f2.ok_or("no piece")?, f3.flatten()))
}

/// SUB pieces covering `x`.
fn pieces(x: Interval) -> impl Iterator<Item = Interval> {
    let step = (Interval::point(x.hi) - Interval::point(x.lo)) / Interval::point(SUB as f64);
    (0..SUB).map(move |k| {
        let lo = if k == 0 { x.lo } else { (Interval::point(x.lo) + step * (k as f64)).lo.max(x.lo) };
        let hi = if k + 1 == SUB { x.hi } else { (Interval::point(x.lo) + step * ((k + 1) as f64)).hi.min(x.hi) };
        Interval::new(lo, hi)
    })
}

/// The pieces the range of a term's squared length is cut into (see [`curvatures_over`]).
const SUB: usize = 32;

/// The ε tried for the split z² ≤ (1 + ε)y² + (1 + 1/ε)w² (see [`remainder_matrix`]).
const SPLITS: [f64; 6] = [0.03, 0.06, 0.12, 0.25, 0.5, 1.0];

/// What one band needs of a term, whatever κ: the bounds r ≥ |e| and h ≥ |a·e| on its
/// argument's change, F″ at the centre (f0) and over x + z (f), and when F″ is Lipschitz
/// there the rate D ≥ 0 at which it can fall away from x (f3).
#[derive(Clone, Copy)]
struct Reach {
    r: Interval,
    h: Interval,
    f0: Interval,
    f: Interval,
    f3: Option<f64>,
}

/// [`Reach`] of every term for the band's bounds `reach` ([r, h] per term); `None` for a
/// term that vanishes on the whole band.
fn band_reach(land: &Landscape, at: &AtCentre, reach: &[[Interval; 2]]) -> Result<Vec<Option<Reach>>, String> {
    at.terms
        .iter()
        .zip(reach)
        .map(|(&(i, j, barrier, a), &[r, h])| {
            let x = a[0].sqr() + a[1].sqr();
            let (r, h) = (Interval::point(r.hi), Interval::point(h.hi));
            // x + z, z = 2a·e + |e|² ∈ [−2h, 2h + r²]: inwards and outwards of x
            let inner = Interval::new((x - h * 2.0).lo, x.hi);
            let outer = Interval::new(x.lo, (x + h * 2.0 + r.sqr()).hi);
            let f0 = land.term_curvatures(i, j, barrier, x).map_err(|e| format!("at the centre: {e}"))?.0;
            let (f_in, f3_in) = curvatures_over(land, (i, j, barrier), inner)?;
            let (f_out, f3_out) = curvatures_over(land, (i, j, barrier), outer)?;
            let f = f_in.hull(f_out);
            if f == Interval::ZERO && f0 == Interval::ZERO {
                return Ok(None);
            }
            // the rate at which F″ can fall from F″₀ moving away from x: F‴ > 0 inwards,
            // F‴ < 0 outwards
            let f3 = f3_in.zip(f3_out).map(|(a, b)| a.hi.max(0.0).max((-b.lo).max(0.0)));
            Ok(Some(Reach { r, h, f0, f, f3 }))
        })
        .collect()
}

/// 2L for one band: Σ_t 2E_t ⊗ (the term's Laplacian: e_ieᵢᵀ, or (e_i − e_j)(e_i − e_j)ᵀ),
/// with r_t(e) ≥ −eᵀE_t e for every change e of the term's argument a with |e| ≤ `reach[t]`
/// (see [`basin_at`]); and the largest eigenvalue of an E_t (upper bound).
fn remainder_matrix(
    land: &Landscape,
    at: &AtCentre,
    band: &[Option<Reach>],
    kappa: f64,
) -> Result<(IMatrix, f64), String> {
    let n = land.n;
    let mut lap = IMatrix::zeros(2 * n);
    let mut worst = 0.0_f64;
    for (t, &(i, j, _, a)) in at.terms.iter().enumerate() {
        let Some(Reach { r, h, f0, f, f3 }) = band[t] else { continue };
        let x = a[0].sqr() + a[1].sqr();
        let [s2, t2] = at.sigma2[t];
        // κ_t = κ σ_t/τ_t: any positive weight is sound; this one balances the energy that
        // (a·e)² and |e|² cost (τ_t² and σ_t² per unit of δᵀHδ)
        let kt = Interval::point(kappa) * Interval::point((s2 / t2).sqrt().mid().max(f64::MIN_POSITIVE));
        // (A) F″ bounded: r_t = ½(F″(ζ) − F″₀)y² + F″(ζ)yw + ½F″(ζ)w², with
        //     2|a·e||e|² ≤ r(κ_t(a·e)² + |e|²/κ_t)
        let drop = Interval::point((f0.hi - f.lo).max(0.0));
        let big = Interval::point(f.mag());
        let neg = Interval::point((-f.lo).max(0.0));
        let form_a = (drop * 2.0 + big * r * kt, big * r / kt + neg * r.sqr() * 0.5);
        // (B) F″ Lipschitz: with D the rate at which F″ can fall (F‴'s upper bound inwards of
        //     x, minus its lower bound outwards, each clipped at 0), F(x + z) − F(x) − F′z −
        //     ½F″₀z² = ∫₀^z (z − t)(F″(x + t) − F″(x)) dt ≥ −D|z|³/6, so
        //     r_t ≥ −D|z|³/6 + F″₀yw + ½F″₀w², and |z|³ ≤ Z z² ≤ Z((1 + ε)y² + (1 + 1/ε)w²),
        //     Z = 2h + r² ≥ |z|
        let cost = |(ca, cb): (Interval, Interval)| (ca * t2 + cb * s2).hi;
        let form_b = f3.map(|f3| {
            let c3 = Interval::point(f3) * (h * 2.0 + r.sqr()) / 6.0;
            let (f0m, f0neg) = (Interval::point(f0.mag()), Interval::point((-f0.lo).max(0.0)));
            let with = |eps: f64| {
                (
                    c3 * (4.0 * (1.0 + eps)) + f0m * r * kt,
                    c3 * (1.0 + 1.0 / eps) * r.sqr() + f0m * r / kt + f0neg * r.sqr() * 0.5,
                )
            };
            SPLITS.iter().map(|&eps| with(eps)).min_by(|x, y| cost(*x).total_cmp(&cost(*y))).unwrap_or(with(1.0))
        });
        let (coef_a, coef_b) = match form_b {
            Some(b) if cost(b) <= cost(form_a) => b,
            _ => form_a,
        };
        let (ca, cb) = (Interval::point(coef_a.hi), Interval::point(coef_b.hi));
        worst = worst.max((ca * x + cb).hi);
        for p in 0..2 {
            for q in 0..2 {
                let mut v = ca * a[p] * a[q];
                if p == q {
                    v += cb;
                }
                let v = v * 2.0;
                lap.add_to(2 * i + p, 2 * i + q, v);
                if let Some(j) = j {
                    lap.add_to(2 * j + p, 2 * j + q, v);
                    lap.add_to(2 * i + p, 2 * j + q, -v);
                    lap.add_to(2 * j + p, 2 * i + q, -v);
                }
            }
        }
    }
    Ok((lap, worst))
}

/// The band's bound max over α ∈ [0, 1) of α e_lo + β(α) ρ², β(α) a proved lower bound on
/// the eigenvalues of (1 − α)H − 2L + μξξᵀ/|ξ|²: α chosen by a golden-section search on
/// the midpoint matrix's smallest eigenvalue (v is concave in α), then proved at the α
/// found (every α is sound; the search only picks one); the proof's error otherwise.
fn band_bound(at: &AtCentre, lap: &IMatrix, e_lo: Interval, r1: Interval) -> Result<f64, String> {
    let matrix = |alpha: f64| {
        let mut m = lifted(&at.hc, &at.xi, at.norm2, at.mu, Interval::ONE - Interval::point(alpha));
        for (v, l) in m.a.iter_mut().zip(&lap.a) {
            *v -= *l;
        }
        m
    };
    // the search in floating point: (1 − α)H_c + lift − 2L at the midpoints
    let (h_mid, rest) = (at.hc.mid(), lifted(&at.hc, &at.xi, at.norm2, at.mu, Interval::ZERO).mid() - lap.mid());
    let float = |alpha: f64| {
        let ev = (&h_mid * (1.0 - alpha) + &rest).symmetric_eigenvalues();
        alpha * e_lo.mid() + ev.iter().copied().fold(f64::INFINITY, f64::min) * r1.mid() * r1.mid()
    };
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (0.0, ALPHA_MAX);
    let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
    let (mut fc, mut fd) = (float(c), float(d));
    for _ in 0..GOLDEN_STEPS {
        if fc >= fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = float(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = float(d);
        }
    }
    let alpha = 0.5 * (a + b);
    let beta = eigenvalue_floor(&matrix(alpha))?;
    Ok((Interval::point(alpha) * e_lo + Interval::point(beta) * r1.sqr()).lo)
}

/// The largest α the search tries, and its steps (see [`band_bound`]).
const ALPHA_MAX: f64 = 0.995;
const GOLDEN_STEPS: usize = 14;

/// The basin of radius `rho` with weight `kappa`, from what [`AtCentre`] holds.
///
/// The sphere |δ| = ρ, δ ⊥ ξ is cut into bands of its energy e = δᵀH(c)δ, from
/// e₀ = λ_H ρ² up by factors of BAND; on the band [e_k, e_{k+1}] each term's argument moves
/// by at most min(cap_t, σ_t √e_{k+1}) (cap_t = ρ for a target term, √2ρ for a pair), so its
/// own L_k is smaller than the whole sphere's where e is small — the soft directions, which
/// move every pair little. On the band, for any α ∈ [0, 1),
/// δᵀ(H − L_k)δ = α δᵀHδ + δᵀ((1 − α)H − L_k)δ ≥ α e_k + β ρ², β a proved lower bound on
/// the eigenvalues of (1 − α)H − L_k + μξξᵀ/|ξ|²; the last band, where every reach is its
/// cap, runs to ∞. The band's bound, the best over ALPHAS, must exceed 2(|g(c)|ρ + du).
fn basin_at(land: &Landscape, center: &[[f64; 2]], at: &AtCentre, rho: f64, kappa: f64) -> Result<Basin, String> {
    if !(kappa.is_finite() && kappa > 0.0) {
        return Err(format!("the weight κ = {kappa} must be finite and positive"));
    }
    if !(rho.is_finite() && rho > 0.0 && rho <= 1.0) {
        return Err(format!("radius {rho} must be finite, positive and at most 1 m"));
    }
    let r1 = Interval::point(rho);
    let caps: Vec<Interval> =
        at.terms.iter().map(|t| if t.1.is_none() { r1 } else { r1 * Interval::point(2.0).sqrt() }).collect();
    let need = (Interval::point(at.gnorm) * r1 + at.du) * 2.0;
    let mut e_lo = Interval::point(at.lam_h) * r1.sqr();
    let mut lambda = f64::INFINITY;
    let mut worst = 0.0_f64;
    for count in 1.. {
        let e_hi = e_lo * BAND;
        // [|e| ≤ R_t, |a_t·e| ≤ h_t] on the band; after MAX_BANDS bands the caps, to ∞
        let capped = count >= MAX_BANDS;
        let mut last = true;
        let reach: Vec<[Interval; 2]> = caps
            .iter()
            .zip(&at.sigma2)
            .zip(&at.terms)
            .map(|((&cap, &[s2, t2]), term)| {
                let len = (term.3[0].sqr() + term.3[1].sqr()).sqrt();
                let (r, h) = ((s2 * e_hi).sqrt(), (t2 * e_hi).sqrt());
                let r = if r.hi < cap.hi && !capped { r } else { cap };
                let h_cap = len * r;
                let h = if h.hi < h_cap.hi && !capped { h } else { h_cap };
                last &= r.hi >= cap.hi && h.hi >= h_cap.hi;
                [r, h]
            })
            .collect();
        // each band's bound stands alone: its weight is the best of κ·BAND_KAPPAS
        let band = band_reach(land, at, &reach)?;
        let mut best: Result<(f64, f64), String> = Err("no weight tried".into());
        for k in BAND_KAPPAS {
            let (lap, w) = remainder_matrix(land, at, &band, kappa * k)?;
            match band_bound(at, &lap, e_lo, r1) {
                Ok(b) if best.as_ref().map_or(true, |&(x, _)| b > x) => best = Ok((b, w)),
                Err(e) if best.is_err() => best = Err(e),
                _ => {}
            }
            if matches!(best, Ok((x, _)) if x > need.hi) {
                break;
            }
        }
        let (best, why) = match best {
            Ok((b, w)) => {
                worst = worst.max(w);
                (b, None)
            }
            Err(e) => (f64::NEG_INFINITY, Some(e)),
        };
        if best.is_nan() || best <= need.hi {
            let bound = why.unwrap_or_else(|| format!("{best:.3e}"));
            return Err(format!(
                "U − U(c) is not proved above |g(c)|ρ + the proof box's U range on the band δᵀHδ ∈ [{:.3e}, {}] of ∂W: twice the quadratic bound {bound} against {:.3e}",
                e_lo.lo,
                if last { "∞)".to_string() } else { format!("{:.3e}]", e_hi.hi) },
                need.hi
            ));
        }
        lambda = lambda.min((Interval::point(best) / r1.sqr()).lo);
        if last {
            break;
        }
        e_lo = Interval::new(e_hi.lo, e_hi.lo);
    }
    let energy = Interval::point(lambda) * r1.sqr() * 0.5 - Interval::point(at.gnorm) * r1 - at.du;
    if energy.lo.is_nan() || energy.lo <= 0.0 {
        return Err(format!("the proved energy {:.3e} is not positive", energy.lo));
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
        gradient_norm: at.gnorm,
        outside,
        kappa,
    })
}

/// The most energy bands of one radius (the last runs to ∞ with every reach at its cap).
const MAX_BANDS: usize = 400;

/// The factor between the ends of an energy band.
const BAND: f64 = 1.15;

/// The weights κ tried for charging each term's cross deviation (see `dominating`).
const KAPPAS: [f64; 2] = [1.0, 10.0];

/// The multiples of κ each band tries (see [`basin_at`]).
const BAND_KAPPAS: [f64; 3] = [1.0, 0.3, 3.0];

/// The largest basin [`verify_basin`] proves: radii from 0.95 of the largest distance of
/// an agent outside Ω at the centre (beyond it W would let every agent in), down by
/// factors of 0.8 to 10⁻⁹ m, each with the weights κ of KAPPAS, then REFINE bisections
/// towards the radius that failed; the reason of the last failure otherwise.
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
    let attempt = |rho: f64| {
        let mut last = Err(String::from("no weight tried"));
        for kappa in KAPPAS {
            last = basin_at(land, center, &at, rho, kappa);
            if last.is_ok() {
                break;
            }
        }
        last
    };
    while rho >= 1e-9 {
        match attempt(rho) {
            Ok(mut b) => {
                // the largest radius below the one that failed (and 0.95 of the margin):
                // bisection in ln ρ
                let (mut lo, mut hi) = (rho, (rho / 0.8).min(0.95 * margin));
                for _ in 0..REFINE {
                    if hi <= lo * (1.0 + 1e-9) {
                        break;
                    }
                    let mid = (lo * hi).sqrt();
                    match attempt(mid) {
                        Ok(better) => {
                            b = better;
                            lo = mid;
                        }
                        Err(_) => hi = mid,
                    }
                }
                return Ok(b);
            }
            Err(e) => last = format!("{e} (at ρ = {rho:.3e} m)"),
        }
        rho *= 0.8;
    }
    Err(last)
}

/// The bisection steps of [`prove_basin`] after its first proved radius.
const REFINE: usize = 4;
