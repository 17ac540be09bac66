//! The exact controller of docs/maths.md §3: adaptive backstepping with tuning functions on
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

use super::structure::Structure;
use super::tower::{assemble_alpha, jvp, phi_column_products, step1, theta_unit_products, z_of, Recursion, Tower};
use super::Law;
use crate::model::Dynamics;
use crate::point::Point;
use crate::scalar::{v2, Scalar, MAX_LEVEL, P2};
use crate::system::System;

/// The exact controller (`controller = "exact"`).
#[derive(Debug, Clone, Copy, Default)]
pub struct Exact;

impl Law for Exact {
    const NAME: &'static str = "exact";
    const ABOUT: &'static str = "the stacked tuning-function design (proofs/exact-controller.md)";
    fn tower<M: Dynamics, D: Scalar>(sys: &System<M>, st: &Structure, pt: &Point<D>, rho: usize) -> Tower<D> {
        Terms::ALL.tower(sys, st, pt, rho)
    }
}

/// Which terms of the design are computed: all of them for the exact controller; the
/// planted bugs of [`super::mutants`] leave one out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Terms {
    /// −G_1ᵀ e_1 in α_2 (the coupling of step 2 to step 1).
    pub coupling_alpha2: bool,
    /// B_{ρ−1} Γ τ_ρ in α_ρ (the tuning function's correction for the update law).
    pub b_gamma_tau: bool,
    /// the sign of w_ρᵀ z_ρ in τ_ρ = τ_{ρ−1} + w_ρᵀ z_ρ (ρ ≥ 2); false: the sign error
    /// τ_ρ = τ_{ρ−1} − w_ρᵀ z_ρ
    pub tau_sign: bool,
}

impl Terms {
    /// Every term: the exact controller.
    pub const ALL: Terms = Terms { coupling_alpha2: true, b_gamma_tau: true, tau_sign: true };
}

impl Recursion for Terms {
    /// The backstepping tower up to level ρ (1 ≤ ρ ≤ m) at `pt`, over scalar `D`.
    ///
    /// # Panics
    /// When `D::LEVEL + ρ − 1` exceeds the nesting levels compiled in ([`MAX_LEVEL`]); a
    /// scenario of order above [`crate::scalar::MAX_ORDER`] is refused before this is reached.
    fn tower<M: Dynamics, D: Scalar>(&self, sys: &System<M>, st: &Structure, pt: &Point<D>, rho: usize) -> Tower<D> {
        assert!(D::LEVEL + rho - 1 <= MAX_LEVEL, "order too high for the nesting levels compiled in");
        if rho == 1 {
            return step1(sys, st, pt);
        }
        let l = sys.layout();
        let (n, p) = (l.n, l.p);
        let th_i = |i: usize| &pt.th[l.theta_range(i)];

        // The estimated drift of (t, X̄_{ρ−1}): (1, Φ_k Θ̂ + G_k X_{k+1}).
        let mut dir = Point::zeros(l);
        dir.t = D::one();
        for i in 0..n {
            for k in 1..rho {
                let qb = sys.qbar(&pt.x, i, k);
                let gk = sys.model.gain(k, qb);
                dir.x[l.q(i, k)] = v2::add(sys.model.phi_mul(k, qb, th_i(i)), v2::mat(&gk, pt.x[l.q(i, k + 1)]));
            }
        }
        let (low, drift) = Tower::<D>::split(self.tower::<M, D::Lift>(sys, st, &pt.seed(&dir), rho - 1));
        let z = z_of(sys, pt, &low.alpha[rho - 2], rho);

        // w_ρᵀ z_ρ = Φ_ρᵀ z_ρ − Σ_{k<ρ} Φ_kᵀ A_kᵀ z_ρ
        let mut wz = vec![D::zero(); n * p];
        for i in 0..n {
            sys.model.phi_tr_mul(rho, sys.qbar(&pt.x, i, rho), z[i], &mut wz[l.theta_range(i)]);
        }
        let coloring = st.colorings[rho - 2].as_ref();
        if sys.unmatched_below(rho) {
            let col = coloring.expect("colouring built for unmatched levels");
            phi_column_products(self, sys, st, pt, col, rho, |c, par, jv| {
                for &(j, i) in &col.members[c] {
                    wz[l.theta(i, par)] -= v2::dot(z[j], jv[j]);
                }
            });
        }
        let tau: Vec<D> = low.tau.iter().zip(&wz).map(|(&a, &b)| if self.tau_sign { a + b } else { a - b }).collect();

        let mut extra = vec![v2::zero::<D>(); n];
        let mut beta = low.beta.clone();
        if !sys.theta_free(rho - 1) {
            // B_{ρ−1} Γ τ_ρ
            let mut d = Point::zeros(l);
            d.th = sys.gamma_mul(&tau);
            if self.b_gamma_tau {
                let jv = jvp(self, sys, st, pt, &d, rho - 1);
                for (e, j) in extra.iter_mut().zip(&jv) {
                    *e = v2::add(*e, *j);
                }
            }
            // β_ρ = β_{ρ−1} + B_{ρ−1}ᵀ z_ρ, needed by the levels above
            if rho < l.m {
                let col = coloring.expect("colouring built for Θ̂-dependent levels");
                for c in 0..col.classes.len() {
                    theta_unit_products(self, sys, st, pt, &col.classes, c, rho, |par, jv| {
                        for &(j, i) in &col.members[c] {
                            beta[l.theta(i, par)] += v2::dot(z[j], jv[j]);
                        }
                    });
                }
            }
        }
        if rho >= 3 && !sys.theta_free(rho - 2) {
            // Σ_{k=2}^{ρ−1} w_ρ Γ B_{k−1}ᵀ z_k = w_ρ (Γ β_{ρ−1}),  w_ρ v = Φ_ρ v − Σ_k A_k Φ_k v
            let v = sys.gamma_mul(&low.beta);
            let mut d = Point::zeros(l);
            for i in 0..n {
                for k in 1..rho {
                    d.x[l.q(i, k)] = sys.model.phi_mul(k, sys.qbar(&pt.x, i, k), &v[l.theta_range(i)]);
                }
            }
            let jv = jvp(self, sys, st, pt, &d, rho - 1);
            for i in 0..n {
                let wv = v2::sub(sys.model.phi_mul(rho, sys.qbar(&pt.x, i, rho), &v[l.theta_range(i)]), jv[i]);
                extra[i] = v2::add(extra[i], wv);
            }
        }

        let coupling = rho != 2 || self.coupling_alpha2;
        let alpha: Vec<P2<D>> = assemble_alpha(sys, pt, rho, &z, &low.e[rho - 2], &pt.th, &drift, &extra, coupling);
        low.push(alpha, z, tau, beta)
    }
}
