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
use super::tower::{
    assemble_alpha, first_level, jvp, level1, phi_column_products, theta_unit_products, z_of, Recursion, Tower,
};
use crate::model::Dynamics;
use crate::point::Point;
use crate::scalar::{v2, Scalar, P2};
use crate::system::System;

law!(
    /// The exact controller (`controller = "exact"`).
    Exact = "exact",
    "the stacked tuning-function design (proofs/exact-controller.md)",
    Terms::ALL
);

law!(
    /// The exact controller with the products through α_1 taken as at the levels above, by
    /// one seeded evaluation per colour and parameter (`controller = "exact-seeded"`): the
    /// same law as [`Exact`] to rounding, without the closed forms of `tower::level1`
    /// (proofs/exact-controller.md §4.1); the reference they are checked and timed against.
    ExactSeeded = "exact-seeded",
    "the exact controller without the closed-form level-2 products (a cross-check; slower)",
    Terms { level1_closed_form: false, ..Terms::ALL }
);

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
    /// the products through α_1 in closed form (`tower::level1` (proofs/exact-controller.md §4.1): B_1 block-diagonal,
    /// (∂α_1/∂X_1)ᵀ z through the symmetric ∇²U); false: by one seeded evaluation per
    /// colour and parameter, as at the levels above (kept as a cross-check of the closed form)
    pub level1_closed_form: bool,
    /// the sums over receiving agents j in the vector–Jacobian products of τ_ρ and β_ρ
    /// (Σ_j z_{ρ,j}ᵀ ∂α_{ρ−1,j}/∂q_i, Σ_j z_{ρ,j}ᵀ ∂α_{ρ−1,j}/∂θ̂_i); false: only j = i, as if
    /// each agent's tuning function saw its own errors alone (a planted bug; it needs
    /// `level1_closed_form = false`, whose closed forms sum over j by construction)
    pub cross_agent_sums: bool,
}

impl Terms {
    /// Every term: the exact controller.
    pub const ALL: Terms = Terms {
        coupling_alpha2: true,
        b_gamma_tau: true,
        tau_sign: true,
        level1_closed_form: true,
        cross_agent_sums: true,
    };
}

impl Recursion for Terms {
    /// The backstepping tower up to level ρ (1 ≤ ρ ≤ m) at `pt`, over scalar `D`.
    ///
    /// # Panics
    /// When `D::LEVEL + ρ − 1` exceeds the nesting levels compiled in
    /// ([`crate::scalar::MAX_LEVEL`]); a
    /// scenario of order above [`crate::scalar::MAX_ORDER`] is refused before this is reached.
    fn tower<M: Dynamics, D: Scalar>(&self, sys: &System<M>, st: &Structure, pt: &Point<D>, rho: usize) -> Tower<D> {
        if let Some(t) = first_level(sys, st, pt, rho) {
            return t;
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
                dir.x[l.q(i, k)] =
                    v2::add(sys.model.phi_mul(k, qb, th_i(i)), sys.model.gain_mul(k, qb, pt.x[l.q(i, k + 1)]));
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
        let closed = rho == 2 && self.level1_closed_form;
        debug_assert!(self.cross_agent_sums || !self.level1_closed_form, "the own-agent mutant takes seeded products");
        let counted = |j: usize, i: usize| self.cross_agent_sums || j == i;
        if closed && sys.unmatched_below(rho) {
            let r = level1::alpha1_vjp(sys, st, pt, &low.e[0], &z);
            for i in 0..n {
                sys.model.phi_tr_mul(1, sys.qbar(&pt.x, i, 1), v2::scale(-D::one(), r[i]), &mut wz[l.theta_range(i)]);
            }
        } else if sys.unmatched_below(rho) {
            let col = coloring.expect("colouring built for unmatched levels");
            phi_column_products(self, sys, st, pt, col, rho, |c, par, jv| {
                for &(j, i) in col.members[c].iter().filter(|&&(j, i)| counted(j, i)) {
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
            if self.b_gamma_tau && closed {
                for (e, j) in extra.iter_mut().zip(&level1::b1_mul(sys, pt, &d.th)) {
                    *e = v2::add(*e, *j);
                }
            } else if self.b_gamma_tau {
                let jv = jvp(self, sys, st, pt, &d, rho - 1);
                for (e, j) in extra.iter_mut().zip(&jv) {
                    *e = v2::add(*e, *j);
                }
            }
            // β_ρ = β_{ρ−1} + B_{ρ−1}ᵀ z_ρ, needed by the levels above
            if rho < l.m && closed {
                level1::b1_tr_mul(sys, pt, &z, &mut beta);
            } else if rho < l.m {
                let col = coloring.expect("colouring built for Θ̂-dependent levels");
                for c in 0..col.classes.len() {
                    theta_unit_products(self, sys, st, pt, &col.classes, c, rho, |par, jv| {
                        for &(j, i) in col.members[c].iter().filter(|&&(j, i)| counted(j, i)) {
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
