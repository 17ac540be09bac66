//! The information structure of the controllers at one state: which pairs interact, how
//! many hops α_ρ and τ_ρ reach (the footprint of u_i), and the distance colourings with
//! which the sparse Jacobian products are compressed (Curtis–Powell–Reid).

use crate::graph::{self, Coloring};
use crate::model::Dynamics;
use crate::scalar::{Scalar, P2};
use crate::system::{Interactions, JacobianMode, System};
use std::cell::RefCell;
use std::sync::Arc;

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
    pub colorings: Vec<Option<Arc<Coloring>>>,
}

/// What the colourings of a state are a function of: the agents, the interacting pairs,
/// and per level whether a colouring is built and of which hop radius (None: dense).
#[derive(PartialEq)]
struct ColoringKey {
    n: usize,
    barrier: Vec<(usize, usize)>,
    collision: Vec<(usize, usize)>,
    levels: Vec<Option<Option<usize>>>,
}

/// A state's colourings with what they were built from.
type Remembered = Option<(ColoringKey, Vec<Option<Arc<Coloring>>>)>;

thread_local! {
    /// The colourings of the last state this thread built them for. An integrator's
    /// stages and steps mostly keep the same pairs, and a colouring costs breadth-first
    /// searches of 2h_α hops from every agent: rebuilt only when the key changes.
    static LAST_COLORINGS: RefCell<Remembered> = const { RefCell::new(None) };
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
        // colourings for α_{ρ−1} where level ρ takes vector–Jacobian products: per level,
        // None (none needed), Some(None) (dense) or Some(Some(h)) (distance colouring)
        let levels: Vec<Option<Option<usize>>> = (2..=m)
            .map(|rho| {
                let needs =
                    self.unmatched_below(rho) || !self.theta_free(rho - 1) || self.controller.products_at_every_level();
                needs.then(|| match self.jacobian {
                    JacobianMode::Dense => None,
                    JacobianMode::Colored => Some(h_alpha[rho - 2]),
                })
            })
            .collect();
        let colorings = if levels.iter().all(Option::is_none) {
            vec![None; m]
        } else {
            let key =
                ColoringKey { n: self.n, barrier: inter.barrier.clone(), collision: inter.collision.clone(), levels };
            LAST_COLORINGS.with(|last| {
                let mut last = last.borrow_mut();
                if let Some((_, c)) = last.as_ref().filter(|(k, _)| *k == key) {
                    return c.clone();
                }
                let mut colorings = vec![None; m];
                for (at, level) in key.levels.iter().enumerate() {
                    colorings[at] = level.map(|h| {
                        Arc::new(match h {
                            None => Coloring::dense(self.n),
                            Some(h) => {
                                let mut search = graph::BallSearch::new(self.n);
                                let balls: Vec<Vec<usize>> =
                                    (0..self.n).map(|j| search.ball(inter.adj(), j, h)).collect();
                                Coloring::new(inter.adj(), &balls, h)
                            }
                        })
                    });
                }
                *last = Some((key, colorings.clone()));
                colorings
            })
        };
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
