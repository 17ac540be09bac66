//! The paper-literal controller, equations (10)–(16) as printed (docs/maths.md §4), for
//! general m. What the print leaves open is read as written down in
//! proofs/paper-controller.md; in short:
//! - `(∂α/∂q)ᵀ v` and `(∂α/∂θ̂_i)ᵀ Γ_i τ` are read as the chain-rule products J v and
//!   (∂α/∂θ̂_i) Γ_i τ (the literal transposes do not match dimensions for θ̂, and for q
//!   would break the chain rule the design rests on); in (16) the neighbour term
//!   `Φ_{i,k}ᵀ (∂α_{j,ρ−1}/∂q_{i,k}) z_{j,ρ}` is read as Φ_{i,k}ᵀ (∂α_{j,ρ−1}/∂q_{i,k})ᵀ z_{j,ρ};
//!   in (12) `Γ_iᵀ Σ_l (∂α_{i,l−1}/∂θ̂_i) z_{i,l}` as Γ_i Σ_l (∂α_{i,l−1}/∂θ̂_i)ᵀ z_{i,l}.
//! - Every sum over other agents runs over j ∈ G_i only (with `collision_pairs = "sensed"`
//!   a collision partner outside G_i is therefore missing from the sums); the θ̂-derivative
//!   terms are taken for θ̂_i only.
//!
//! Per agent i, with `N[i] = {i} ∪ G_i` and β_i = Σ_{l=2}^{ρ−1} (∂α_{i,l−1}/∂θ̂_i)ᵀ z_{i,l}:
//!
//! ```text
//! G_{i,ρ} α_{i,ρ} = −κ_{i,ρ} z_{i,ρ} − G_{i,ρ−1}ᵀ e_{i,ρ−1} − Φ_{i,ρ}(θ̂_i − Γ_i β_i)
//!     + Σ_{a∈N[i]} Σ_{k<ρ} (∂α_{i,ρ−1}/∂q_{a,k}) [Φ_{a,k}(θ̂_a − Γ_a β_a) + G_{a,k} q_{a,k+1}]
//!     + Σ_j (∂α_{i,ρ−1}/∂q_0^{(j)}) q_0^{(j+1)} + (∂α_{i,ρ−1}/∂θ̂_i) Γ_i τ_{i,ρ}
//! τ_{i,ρ} = τ_{i,ρ−1} + Φ_{i,ρ}ᵀ z_{i,ρ} − Σ_{j∈N[i]} Σ_{k<ρ} Φ_{i,k}ᵀ (∂α_{j,ρ−1}/∂q_{i,k})ᵀ z_{j,ρ}
//! ```
//!
//! Step 1 (10), (15) is the same as the exact controller's. Each product is one
//! directional derivative seeded on the agents of one colour class, so agents whose
//! masks could interfere are never seeded together.

use super::structure::Structure;
use super::tower::{
    assemble_alpha, first_level, jvp, phi_column_products, theta_unit_products, z_of, Recursion, Tower,
};
use crate::model::Dynamics;
use crate::point::Point;
use crate::scalar::{v2, Scalar, P2};
use crate::system::System;

law!(
    /// The paper-literal controller (`controller = "paper"`).
    Paper = "paper",
    "equations (10)-(16) as printed (proofs/paper-controller.md)",
    Paper,
    PRODUCTS_AT_EVERY_LEVEL
);

/// N[i] = {i} ∪ G_i contains a.
fn in_closed_nbhd<M: Dynamics>(sys: &System<M>, i: usize, a: usize) -> bool {
    a == i || sys.is_neighbor(i, a)
}

impl Recursion for Paper {
    /// The paper-literal backstepping tower up to level ρ.
    ///
    /// # Panics
    /// As the exact controller's, past the compiled nesting levels.
    fn tower<M: Dynamics, D: Scalar>(&self, sys: &System<M>, st: &Structure, pt: &Point<D>, rho: usize) -> Tower<D> {
        if let Some(t) = first_level(sys, st, pt, rho) {
            return t;
        }
        let l = sys.layout();
        let n = l.n;
        let low = self.tower::<M, D>(sys, st, pt, rho - 1);
        let col = st.colorings[rho - 2].as_ref().expect("colourings are built for the paper controller");
        let z = z_of(sys, pt, &low.alpha[rho - 2], rho);
        // θ̂_a − Γ_a β_a
        let gb = sys.gamma_mul(&low.beta);
        let th_corr: Vec<D> = pt.th.iter().zip(&gb).map(|(&a, &b)| a - b).collect();

        // drift: one product per colour, seeded on N[i] of each agent i of the class
        let mut drift = vec![v2::zero::<D>(); n];
        for class in &col.classes {
            let mut d = Point::zeros(l);
            d.t = D::one();
            for &i in class {
                for a in std::iter::once(i).chain(sys.neighbors[i].iter().copied()) {
                    for k in 1..rho {
                        let qb = sys.qbar(&pt.x, a, k);
                        d.x[l.q(a, k)] = v2::add(
                            sys.model.phi_mul(k, qb, &th_corr[l.theta_range(a)]),
                            sys.model.gain_mul(k, qb, pt.x[l.q(a, k + 1)]),
                        );
                    }
                }
            }
            let jv = jvp(self, sys, st, pt, &d, rho - 1);
            for &i in class {
                drift[i] = jv[i];
            }
        }

        // τ_{i,ρ} (16)
        let mut tau = low.tau.clone();
        for i in 0..n {
            sys.model.phi_tr_mul(rho, sys.qbar(&pt.x, i, rho), z[i], &mut tau[l.theta_range(i)]);
        }
        phi_column_products(self, sys, st, pt, col, rho, |c, par, jv| {
            for &(j, i) in &col.members[c] {
                if in_closed_nbhd(sys, i, j) {
                    tau[l.theta(i, par)] -= v2::dot(z[j], jv[j]);
                }
            }
        });

        // (∂α_{i,ρ−1}/∂θ̂_i) Γ_i τ_{i,ρ}, and β_i += (∂α_{i,ρ−1}/∂θ̂_i)ᵀ z_{i,ρ}
        let gtau = sys.gamma_mul(&tau);
        let mut b_term = vec![v2::zero::<D>(); n];
        let mut beta = low.beta.clone();
        if !sys.theta_free(rho - 1) {
            for (c, class) in col.classes.iter().enumerate() {
                let mut d = Point::zeros(l);
                for &i in class {
                    d.th[l.theta_range(i)].copy_from_slice(&gtau[l.theta_range(i)]);
                }
                let jv = jvp(self, sys, st, pt, &d, rho - 1);
                for &i in class {
                    b_term[i] = jv[i];
                }
                if rho < l.m {
                    theta_unit_products(self, sys, st, pt, &col.classes, c, rho, |par, jv| {
                        for &i in class {
                            beta[l.theta(i, par)] += v2::dot(z[i], jv[i]);
                        }
                    });
                }
            }
        }
        let alpha: Vec<P2<D>> = assemble_alpha(sys, pt, rho, &z, &low.e[rho - 2], &th_corr, &drift, &b_term, true);
        low.push(alpha, z, tau, beta)
    }
}
