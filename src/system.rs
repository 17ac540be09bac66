//! A validated closed-loop system: plant, region, potentials, gains and sets, and the
//! state it acts on.

use crate::graph::{self, Coloring};
use crate::model::Dynamics;
use crate::potential::Potentials;
use crate::region::Region;
use crate::scalar::{v2, Scalar, P2};

/// Which pairs carry a collision potential (math.md §2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CollisionPairs {
    /// H_i ⊂ G_i, as the paper: neighbours closer than r.
    Neighbors,
    /// Every agent j ≠ i within r.
    Sensed,
}

/// Which controller computes u and θ̂̇.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ControllerKind {
    /// The stacked tuning-function design of math.md §3.
    Exact,
    /// Equations (10)–(16) as printed (math.md §4).
    Paper,
    /// A planted bug for testing the checker: the exact controller with the
    /// −G_1ᵀ e_1 term of α_2 dropped (`controller = "mutant-alpha2"`). `certify` must
    /// falsify the Lyapunov identity for it.
    MutantAlpha2,
}

/// How the sparse Jacobian products of the exact controller are taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JacobianMode {
    /// One seed per colour of a distance colouring: cost per agent bounded by the
    /// neighbourhood.
    Colored,
    /// One seed per agent, footprints = all agents: the reference the colouring is
    /// tested against.
    Dense,
}

/// Everything the controller and the plant need, validated.
#[derive(Debug, Clone)]
pub struct System<M: Dynamics> {
    /// The plant model.
    pub model: M,
    /// Number of agents N.
    pub n: usize,
    /// True θ_i, flattened (agent i at `i*p..(i+1)*p`); unknown to the controller.
    pub theta: Vec<f64>,
    /// The moving region.
    pub region: Region,
    /// Potentials and ranges.
    pub pot: Potentials,
    /// κ_{·,1..m}
    pub kappa: Vec<f64>,
    /// Γ_i (p×p, row-major, symmetric positive definite), the same for every agent.
    pub gamma: Vec<f64>,
    /// Γ_i⁻¹ (p×p, row-major).
    pub gamma_inv: Vec<f64>,
    /// G_i of eq. (3), fixed from the initial positions.
    pub neighbors: Vec<Vec<usize>>,
    /// Collision-pair option.
    pub collision_pairs: CollisionPairs,
    /// Controller.
    pub controller: ControllerKind,
    /// Jacobian products: coloured (default) or dense.
    pub jacobian: JacobianMode,
}

/// A state of the closed loop: time, plant states and estimates.
#[derive(Debug, Clone, PartialEq)]
pub struct Point<D> {
    /// t (s)
    pub t: D,
    /// q_{i,k}, agent-major: index `i*m + (k−1)`.
    pub x: Vec<P2<D>>,
    /// θ̂_i, flattened: index `i*p + l`.
    pub th: Vec<D>,
}

impl<D: Scalar> Point<D> {
    /// A zero point (used for directions).
    pub fn zeros(n: usize, m: usize, p: usize) -> Self {
        Point { t: D::zero(), x: vec![v2::zero(); n * m], th: vec![D::zero(); n * p] }
    }
    /// `self + ε·dir` one level up.
    pub fn seed(&self, dir: &Point<D>) -> Point<D::Lift> {
        Point {
            t: D::seed(self.t, dir.t),
            x: self.x.iter().zip(&dir.x).map(|(a, b)| [D::seed(a[0], b[0]), D::seed(a[1], b[1])]).collect(),
            th: self.th.iter().zip(&dir.th).map(|(&a, &b)| D::seed(a, b)).collect(),
        }
    }
    /// Real parts.
    pub fn val(&self) -> Point<f64> {
        Point {
            t: self.t.val(),
            x: self.x.iter().map(|a| v2::val(*a)).collect(),
            th: self.th.iter().map(|a| a.val()).collect(),
        }
    }
}

impl Point<f64> {
    /// Constants over any scalar.
    pub fn lift<D: Scalar>(&self) -> Point<D> {
        Point {
            t: D::c(self.t),
            x: self.x.iter().map(|a| v2::c(*a)).collect(),
            th: self.th.iter().map(|&a| D::c(a)).collect(),
        }
    }
}

/// The pairs that carry potentials at one state (i < j), and the interaction graph.
#[derive(Debug, Clone)]
pub struct Interactions {
    /// Pairs of G (barrier potentials).
    pub barrier: Vec<(usize, usize)>,
    /// Pairs closer than r that carry a collision potential.
    pub collision: Vec<(usize, usize)>,
    /// Adjacency of the union of both: whose position enters whose g.
    pub adj: Vec<Vec<usize>>,
}

/// The footprint structure of the exact controller at one state: per backstepping level
/// the hop radius of α_ρ's dependence and the colouring used for its Jacobian products.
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
    /// Order m.
    pub fn m(&self) -> usize {
        self.model.order()
    }
    /// Parameters per agent p.
    pub fn p(&self) -> usize {
        self.model.n_params()
    }

    /// Γ v for the stacked Γ = diag(Γ_i).
    pub fn gamma_mul<D: Scalar>(&self, v: &[D]) -> Vec<D> {
        self.block_mul(&self.gamma, v)
    }
    /// Γ⁻¹ v for the stacked Γ.
    pub fn gamma_inv_mul<D: Scalar>(&self, v: &[D]) -> Vec<D> {
        self.block_mul(&self.gamma_inv, v)
    }
    fn block_mul<D: Scalar>(&self, mat: &[f64], v: &[D]) -> Vec<D> {
        let p = self.p();
        let mut out = vec![D::zero(); v.len()];
        for (o, vi) in out.chunks_mut(p).zip(v.chunks(p)) {
            for (a, oa) in o.iter_mut().enumerate() {
                for (b, &vb) in vi.iter().enumerate() {
                    *oa += vb * mat[a * p + b];
                }
            }
        }
        out
    }

    /// q̄_{i,k} = (q_{i,1}, …, q_{i,k}).
    #[inline]
    pub fn qbar<'a, D>(&self, x: &'a [P2<D>], i: usize, k: usize) -> &'a [P2<D>] {
        let m = self.m();
        &x[i * m..i * m + k]
    }

    /// Positions q_{i,1} (real parts).
    pub fn positions<D: Scalar>(&self, x: &[P2<D>]) -> Vec<[f64; 2]> {
        let m = self.m();
        (0..self.n).map(|i| v2::val(x[i * m])).collect()
    }

    /// The potential-carrying pairs at a state.
    pub fn interactions<D: Scalar>(&self, x: &[P2<D>]) -> Interactions {
        let pos = self.positions(x);
        let barrier: Vec<(usize, usize)> =
            (0..self.n).flat_map(|i| self.neighbors[i].iter().filter(move |&&j| j > i).map(move |&j| (i, j))).collect();
        let r2 = self.pot.r * self.pot.r;
        let close = |&(i, j): &(usize, usize)| {
            let (a, b) = (pos[i], pos[j]);
            (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) < r2
        };
        let collision: Vec<(usize, usize)> = match self.collision_pairs {
            CollisionPairs::Neighbors => barrier.iter().copied().filter(close).collect(),
            CollisionPairs::Sensed => graph::pairs_within(&pos, self.pot.r, false),
        };
        let mut all = barrier.clone();
        all.extend_from_slice(&collision);
        let adj = graph::adjacency(self.n, &all);
        Interactions { barrier, collision, adj }
    }

    /// True when α_ρ does not depend on Θ̂ (Φ_1 … Φ_ρ all vanish); ρ = 0 is always true.
    pub fn theta_free(&self, rho: usize) -> bool {
        (1..=rho).all(|k| self.model.phi_vanishes(k))
    }
    /// True when some Φ_k, k < ρ, is not identically zero (then w_ρ has Jacobian terms).
    pub fn unmatched_below(&self, rho: usize) -> bool {
        !(1..rho).all(|k| self.model.phi_vanishes(k))
    }

    /// Footprint hop radii and colourings at a state (see math.md §3 and proofs/).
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
                self.unmatched_below(rho) || !self.theta_free(rho - 1) || self.controller == ControllerKind::Paper;
            if needs {
                colorings[rho - 2] = Some(match self.jacobian {
                    JacobianMode::Dense => Coloring::dense(self.n),
                    JacobianMode::Colored => {
                        let h = h_alpha[rho - 2];
                        let balls: Vec<Vec<usize>> = (0..self.n).map(|j| graph::ball(&inter.adj, j, h)).collect();
                        Coloring::new(&inter.adj, &balls, h)
                    }
                });
            }
        }
        Structure { inter, h_alpha, h_tau, colorings }
    }

    /// The information footprint of u_i at a state: the agents whose states (or
    /// estimates) can enter u_i, sorted. A structural superset: the hop radius is an upper
    /// bound (for the vessel, h_α(2) = 3 where a direct count gives 2), never too small.
    pub fn footprint(&self, x: &[P2<f64>], i: usize) -> Vec<usize> {
        let s = self.structure(x);
        graph::ball(&s.inter.adj, i, s.h_alpha[self.m() - 1])
    }

    /// The true closed-loop plant field Ẋ for input u (true θ), eq. (1).
    pub fn plant_field<D: Scalar>(&self, x: &[P2<D>], u: &[P2<D>]) -> Vec<P2<D>> {
        let m = self.m();
        let p = self.p();
        let theta: Vec<D> = self.theta.iter().map(|&a| D::c(a)).collect();
        let mut out = vec![v2::zero(); x.len()];
        for i in 0..self.n {
            let th = &theta[i * p..(i + 1) * p];
            for k in 1..=m {
                let qb = self.qbar(x, i, k);
                let next = if k < m { x[i * m + k] } else { u[i] };
                let gk = self.model.gain(k, qb);
                out[i * m + k - 1] = v2::add(self.model.phi_mul(k, qb, th), v2::mat(&gk, next));
            }
        }
        out
    }
}
