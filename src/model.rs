//! The plant: agents in strict-feedback form, eq. (1)–(2), behind one trait.
//!
//! ```text
//! q̇_{i,k} = Φ_{i,k}(q̄_{i,k}) θ_i + G_{i,k}(q̄_{i,k}) q_{i,k+1},   k = 1..m−1
//! q̇_{i,m} = Φ_{i,m}(q̄_{i,m}) θ_i + G_{i,m}(q̄_{i,m}) u_i
//! ```
//! A model is the same for every agent; only θ_i (data of the scenario) differs. All
//! methods are generic over [`Scalar`], so the same code yields values and exact
//! derivatives. Orders `k` are 1-based, as in the paper.

use crate::scalar::{v2, Scalar, P2};

/// A plant model in strict-feedback, linear-in-the-parameters form.
pub trait Dynamics: Send + Sync {
    /// Name used in scenario files (`dynamics.model`).
    fn name(&self) -> &str;
    /// Order m (number of plane states per agent).
    fn order(&self) -> usize;
    /// Number p of unknown parameters per agent.
    fn n_params(&self) -> usize;
    /// True when Φ_k is identically zero (a structural fact, used to skip products that
    /// vanish: with matched uncertainty, Φ_k = 0 for k < m, u_i depends on agent i and its
    /// neighbours only).
    fn phi_vanishes(&self, k: usize) -> bool;
    /// The columns of Φ_{i,k}(q̄_{i,k}) ∈ R^{2×p}: `cols[l] = Φ_{i,k} e_l`.
    /// `qbar` holds q_{i,1}..q_{i,k}.
    fn phi<D: Scalar>(&self, k: usize, qbar: &[P2<D>], cols: &mut [P2<D>]);
    /// G_{i,k}(q̄_{i,k}) ∈ R^{2×2}, stored by rows; must be invertible.
    fn gain<D: Scalar>(&self, k: usize, qbar: &[P2<D>]) -> [[D; 2]; 2];

    /// Φ_{i,k} v. Override for speed; the default builds the columns.
    fn phi_mul<D: Scalar>(&self, k: usize, qbar: &[P2<D>], v: &[D]) -> P2<D> {
        let mut cols = vec![v2::zero(); self.n_params()];
        self.phi(k, qbar, &mut cols);
        cols.iter().zip(v).fold(v2::zero(), |acc, (c, &vl)| v2::add(acc, v2::scale(vl, *c)))
    }
    /// out += Φ_{i,k}ᵀ z. Override for speed; the default builds the columns.
    fn phi_tr_mul<D: Scalar>(&self, k: usize, qbar: &[P2<D>], z: P2<D>, out: &mut [D]) {
        let mut cols = vec![v2::zero(); self.n_params()];
        self.phi(k, qbar, &mut cols);
        for (o, c) in out.iter_mut().zip(&cols) {
            *o += v2::dot(*c, z);
        }
    }
}

/// The 2×2 identity over a scalar.
pub fn identity<D: Scalar>() -> [[D; 2]; 2] {
    [[D::one(), D::zero()], [D::zero(), D::one()]]
}
