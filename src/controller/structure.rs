//! The information structure of the controllers at one state: which pairs interact, how
//! many hops α_ρ and τ_ρ reach (the footprint of u_i), and the distance colourings with
//! which the sparse Jacobian products are compressed (Curtis–Powell–Reid).

use crate::graph::{self, Coloring};
use crate::model::Dynamics;
use crate::scalar::{Scalar, P2};
use crate::system::{Interactions, JacobianMode, System};

/// The footprint structure of the controller at one state: per backstepping level the
/// hop radius of α_ρ's dependence and the colouring used for its Jacobian products.
#[derive(Debug, Clone)]
pub struct Structure {
    /// Interactions at this state.
    pub inter: Interactions,
    /// hop radius of α_ρ (index ρ−1).
    pub h_alpha: Vec<usize>,
    /// hop radius of τ_ρ (index ρ−1).
    pub h_tau: Vec<usize>,
    /// Colouring for the products of α_ρ (index ρ−1), built where needed.
    pub colorings: Vec<Option<Coloring>>,
}

impl<M: Dynamics> System<M> {
    /// Footprint hop radii and colourings at a state (see proofs/exact-controller.md).
    pub fn structure<D: Scalar>(&self, x: &[P2<D>]) -> Structure {
        let inter = self.interactions(x);
        let m = self.m();
        let mut h_alpha = vec![1usize; m];
        let mut h_tau = vec![1usize; m];
        let mut h_beta = vec![0usize; m];
        for rho in 2..=m {
            let ha = h_alpha[rho - 2];
            let vjp_x = self.unmatched_below(rho);
            let b_terms = !self.theta_free(rho - 1);
            let w_beta = rho >= 3 && !self.theta_free(rho - 2);
            let mut ht = h_tau[rho - 2].max(ha);
            if vjp_x {
                ht = ht.max(2 * ha);
            }
            h_tau[rho - 1] = ht;
            let mut h = ha;
            if b_terms {
                h = h.max(ha + ht);
                h_beta[rho - 1] = h_beta[rho - 2].max(2 * ha);
            } else {
                h_beta[rho - 1] = h_beta[rho - 2];
            }
            if w_beta {
                h = h.max(ha + h_beta[rho - 2]);
            }
            h_alpha[rho - 1] = h;
        }
        // colourings for α_{ρ−1} where level ρ takes vector–Jacobian products
        let mut colorings = vec![None; m];
        for rho in 2..=m {
            let needs =
                self.unmatched_below(rho) || !self.theta_free(rho - 1) || self.controller.products_at_every_level();
            if needs {
                colorings[rho - 2] = Some(match self.jacobian {
                    JacobianMode::Dense => Coloring::dense(self.n),
                    JacobianMode::Colored => {
                        let h = h_alpha[rho - 2];
                        let mut search = graph::BallSearch::new(self.n);
                        let balls: Vec<Vec<usize>> = (0..self.n).map(|j| search.ball(inter.adj(), j, h)).collect();
                        Coloring::new(inter.adj(), &balls, h)
                    }
                });
            }
        }
        Structure { inter, h_alpha, h_tau, colorings }
    }

    /// The information footprint of u_i at a state: the agents whose states (or
    /// estimates) can enter u_i, sorted. A structural superset: the hop radius is an upper
    /// bound (for the vessel, h_α(2) = 3 where a direct count gives 2), never too small.
    pub fn footprint<D: Scalar>(&self, x: &[P2<D>], i: usize) -> Vec<usize> {
        let s = self.structure(x);
        graph::ball(s.inter.adj(), i, s.h_alpha[self.m() - 1])
    }
}
