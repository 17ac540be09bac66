//! The exact controller of math.md §3: adaptive backstepping with tuning functions on
//! the stacked system, for any order m and any number of agents.
//!
//! Step 1:  e_1 = g,  α_1 = G_1⁻¹(−Φ_1 Θ̂ + 1⊗y_1 − K_1 g),  τ_1 = Φ_1ᵀ g.
//! Step ρ = 2..m:  z_ρ = X_ρ − α_{ρ−1},  w_ρ = Φ_ρ − Σ_{k<ρ} A_k Φ_k,  τ_ρ = τ_{ρ−1} + w_ρᵀ z_ρ,
//!
//! ```text
//! G_ρ α_ρ = −K_ρ z_ρ − G_{ρ−1}ᵀ e_{ρ−1} − w_ρ Θ̂ + Σ_{k<ρ} A_k G_k X_{k+1} + Σ_{j<ρ} C_j y_{j+1}
//!           + B_{ρ−1} Γ τ_ρ + Σ_{k=2}^{ρ−1} w_ρ Γ B_{k−1}ᵀ z_k
//! ```
//!
//! with A_k = ∂α_{ρ−1}/∂X_k, B_l = ∂α_l/∂Θ̂, C_j = ∂α_{ρ−1}/∂y_j. Every Jacobian enters as a
//! product, and each product is one directional derivative (a dual-number evaluation of
//! α_{ρ−1} one level up):
//! - −w_ρ Θ̂ + Σ A_k G_k X_{k+1} + Σ C_j y_{j+1} = −Φ_ρ Θ̂ + Dα_{ρ−1}·(1, (Φ_k Θ̂ + G_k X_{k+1})_k, 0):
//!   one product along the estimated drift (time enters only through y_j(t), so the
//!   t-component of the seed gives the C_j terms exactly);
//! - B_{ρ−1} Γ τ_ρ: one product along Θ̂-direction Γ τ_ρ;
//! - w_ρ Γ β_{ρ−1} with β_ρ = Σ_{k=2}^{ρ} B_{k−1}ᵀ z_k: one product along X-direction
//!   (Φ_k Γβ_{ρ−1})_k;
//! - the vector–Jacobian products w_ρᵀ z_ρ and B_{ρ−1}ᵀ z_ρ: one product per colour of a
//!   distance colouring and per parameter index (compressed Jacobians), split back per
//!   agent with the footprint balls.
//!
//! Products that vanish structurally (Φ_k ≡ 0) are skipped: with matched uncertainty
//! (Φ_k = 0 for k < m) only the drift product remains and u_i depends on agent i and its
//! neighbours only.

use crate::model::Dynamics;
use crate::scalar::{v2, Scalar, MAX_LEVEL, P2};
use crate::system::{ControllerKind, Point, Structure, System};

/// The backstepping quantities up to level ρ at one state.
#[derive(Debug, Clone)]
pub struct Tower<D> {
    /// α_1 … α_ρ (index k−1), each per agent.
    pub alpha: Vec<Vec<P2<D>>>,
    /// e_1 = g, e_k = z_k for k = 2..ρ (index k−1).
    pub e: Vec<Vec<P2<D>>>,
    /// τ_ρ, flattened per agent.
    pub tau: Vec<D>,
    /// β_ρ = Σ_{k=2}^{ρ} B_{k−1}ᵀ z_k, flattened per agent (zero where α is Θ̂-free).
    pub beta: Vec<D>,
}

impl<D: Scalar> Tower<D> {
    /// Split a tower computed one level up into its real parts and the ε part of its top α.
    pub(crate) fn split(t: Tower<D::Lift>) -> (Tower<D>, Vec<P2<D>>) {
        let sp = |v: &P2<D::Lift>| {
            let (a, da) = D::split(v[0]);
            let (b, db) = D::split(v[1]);
            ([a, b], [da, db])
        };
        let re_vec = |v: &[P2<D::Lift>]| v.iter().map(|x| sp(x).0).collect::<Vec<_>>();
        let eps = t.alpha.last().map(|a| a.iter().map(|x| sp(x).1).collect()).unwrap_or_default();
        let tower = Tower {
            alpha: t.alpha.iter().map(|a| re_vec(a)).collect(),
            e: t.e.iter().map(|a| re_vec(a)).collect(),
            tau: t.tau.iter().map(|&x| D::split(x).0).collect(),
            beta: t.beta.iter().map(|&x| D::split(x).0).collect(),
        };
        (tower, eps)
    }
}

/// Dα_ρ(pt)·dir: the directional derivative of α_ρ at `pt` along `dir`.
fn jvp<M: Dynamics, D: Scalar>(
    sys: &System<M>,
    st: &Structure,
    pt: &Point<D>,
    dir: &Point<D>,
    rho: usize,
) -> Vec<P2<D>> {
    Tower::<D>::split(tower::<M, D::Lift>(sys, st, &pt.seed(dir), rho)).1
}

/// Step 1 of the design.
pub(crate) fn step1<M: Dynamics, D: Scalar>(sys: &System<M>, st: &Structure, pt: &Point<D>) -> Tower<D> {
    let (n, p) = (sys.n, sys.p());
    let y0 = sys.region.centre(pt.t);
    let y1 = sys.region.derivative(pt.t, 1);
    let g = crate::field::gradient(sys, &st.inter, &pt.x, y0);
    let k1 = D::c(sys.kappa[0]);
    let mut alpha = Vec::with_capacity(n);
    let mut tau = vec![D::zero(); n * p];
    for i in 0..n {
        let qb = sys.qbar(&pt.x, i, 1);
        let th = &pt.th[i * p..(i + 1) * p];
        let rhs = v2::sub(v2::sub(y1, v2::scale(k1, g[i])), sys.model.phi_mul(1, qb, th));
        alpha.push(v2::solve(&sys.model.gain(1, qb), rhs));
        sys.model.phi_tr_mul(1, qb, g[i], &mut tau[i * p..(i + 1) * p]);
    }
    Tower { alpha: vec![alpha], e: vec![g], tau, beta: vec![D::zero(); n * p] }
}

/// The backstepping tower up to level ρ (1 ≤ ρ ≤ m) at `pt`, over scalar `D`.
///
/// # Panics
/// When `D::LEVEL + ρ − 1` exceeds the nesting levels compiled in ([`MAX_LEVEL`]); a
/// scenario of order above [`crate::scalar::MAX_ORDER`] is refused before this is reached.
pub fn tower<M: Dynamics, D: Scalar>(sys: &System<M>, st: &Structure, pt: &Point<D>, rho: usize) -> Tower<D> {
    assert!(D::LEVEL + rho - 1 <= MAX_LEVEL, "order too high for the nesting levels compiled in");
    if rho == 1 {
        return step1(sys, st, pt);
    }
    let (n, m, p) = (sys.n, sys.m(), sys.p());
    let th_i = |i: usize| &pt.th[i * p..(i + 1) * p];

    // The estimated drift of (t, X̄_{ρ−1}): (1, Φ_k Θ̂ + G_k X_{k+1}).
    let mut dir = Point::zeros(n, m, p);
    dir.t = D::one();
    for i in 0..n {
        for k in 1..rho {
            let qb = sys.qbar(&pt.x, i, k);
            let gk = sys.model.gain(k, qb);
            dir.x[i * m + k - 1] = v2::add(sys.model.phi_mul(k, qb, th_i(i)), v2::mat(&gk, pt.x[i * m + k]));
        }
    }
    let (low, drift) = Tower::<D>::split(tower::<M, D::Lift>(sys, st, &pt.seed(&dir), rho - 1));
    let a_prev = &low.alpha[rho - 2];
    let z: Vec<P2<D>> = (0..n).map(|i| v2::sub(pt.x[i * m + rho - 1], a_prev[i])).collect();

    // w_ρᵀ z_ρ = Φ_ρᵀ z_ρ − Σ_{k<ρ} Φ_kᵀ A_kᵀ z_ρ
    let mut wz = vec![D::zero(); n * p];
    for i in 0..n {
        sys.model.phi_tr_mul(rho, sys.qbar(&pt.x, i, rho), z[i], &mut wz[i * p..(i + 1) * p]);
    }
    let coloring = st.colorings[rho - 2].as_ref();
    if sys.unmatched_below(rho) {
        let col = coloring.expect("colouring built for unmatched levels");
        let mut cols = vec![v2::zero(); p];
        for (c, class) in col.classes.iter().enumerate() {
            for l in 0..p {
                let mut d = Point::zeros(n, m, p);
                for &i in class {
                    for k in 1..rho {
                        sys.model.phi(k, sys.qbar(&pt.x, i, k), &mut cols);
                        d.x[i * m + k - 1] = cols[l];
                    }
                }
                // Φ_k e_l ≡ 0 for every k < ρ (e.g. a parameter entering only higher orders):
                // the product vanishes, skip it
                if d.x.iter().all(|q| q[0] == D::zero() && q[1] == D::zero()) {
                    continue;
                }
                let jv = jvp(sys, st, pt, &d, rho - 1);
                for &(j, i) in &col.members[c] {
                    wz[i * p + l] -= v2::dot(z[j], jv[j]);
                }
            }
        }
    }
    let tau: Vec<D> = low.tau.iter().zip(&wz).map(|(&a, &b)| a + b).collect();

    let mut extra = vec![v2::zero::<D>(); n];
    let mut beta = low.beta.clone();
    if !sys.theta_free(rho - 1) {
        // B_{ρ−1} Γ τ_ρ
        let mut d = Point::zeros(n, m, p);
        d.th = sys.gamma_mul(&tau);
        let jv = jvp(sys, st, pt, &d, rho - 1);
        for (e, j) in extra.iter_mut().zip(&jv) {
            *e = v2::add(*e, *j);
        }
        // β_ρ = β_{ρ−1} + B_{ρ−1}ᵀ z_ρ, needed by the levels above
        if rho < m {
            let col = coloring.expect("colouring built for Θ̂-dependent levels");
            for (c, class) in col.classes.iter().enumerate() {
                for l in 0..p {
                    let mut d = Point::zeros(n, m, p);
                    for &i in class {
                        d.th[i * p + l] = D::one();
                    }
                    let jv = jvp(sys, st, pt, &d, rho - 1);
                    for &(j, i) in &col.members[c] {
                        beta[i * p + l] += v2::dot(z[j], jv[j]);
                    }
                }
            }
        }
    }
    if rho >= 3 && !sys.theta_free(rho - 2) {
        // Σ_{k=2}^{ρ−1} w_ρ Γ B_{k−1}ᵀ z_k = w_ρ (Γ β_{ρ−1}),  w_ρ v = Φ_ρ v − Σ_k A_k Φ_k v
        let v = sys.gamma_mul(&low.beta);
        let mut d = Point::zeros(n, m, p);
        for i in 0..n {
            for k in 1..rho {
                d.x[i * m + k - 1] = sys.model.phi_mul(k, sys.qbar(&pt.x, i, k), &v[i * p..(i + 1) * p]);
            }
        }
        let jv = jvp(sys, st, pt, &d, rho - 1);
        for i in 0..n {
            let wv = v2::sub(sys.model.phi_mul(rho, sys.qbar(&pt.x, i, rho), &v[i * p..(i + 1) * p]), jv[i]);
            extra[i] = v2::add(extra[i], wv);
        }
    }

    let kr = D::c(sys.kappa[rho - 1]);
    let alpha: Vec<P2<D>> = (0..n)
        .map(|i| {
            let qb = sys.qbar(&pt.x, i, rho);
            let g_prev = sys.model.gain(rho - 1, sys.qbar(&pt.x, i, rho - 1));
            let mut rhs = v2::scale(-kr, z[i]);
            if !(rho == 2 && sys.controller == ControllerKind::MutantAlpha2) {
                rhs = v2::sub(rhs, v2::mat_t(&g_prev, low.e[rho - 2][i]));
            }
            rhs = v2::sub(rhs, sys.model.phi_mul(rho, qb, th_i(i)));
            rhs = v2::add(rhs, v2::add(drift[i], extra[i]));
            v2::solve(&sys.model.gain(rho, qb), rhs)
        })
        .collect();

    let mut t = low;
    t.alpha.push(alpha);
    t.e.push(z);
    t.tau = tau;
    t.beta = beta;
    t
}
