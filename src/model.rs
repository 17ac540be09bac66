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
    /// True when G_k is the identity at every state (a structural fact, like
    /// [`Dynamics::phi_vanishes`]): the controller's solves with G_k are then skipped. The
    /// default, false, is always correct.
    fn gain_is_identity(&self, _k: usize) -> bool {
        false
    }
    /// G_{i,k} a (a itself where G_k is the identity).
    fn gain_mul<D: Scalar>(&self, k: usize, qbar: &[P2<D>], a: P2<D>) -> P2<D> {
        unless_identity(self, k, qbar, a, |g, a| v2::mat(g, a))
    }
    /// G_{i,k}ᵀ a (a itself where G_k is the identity).
    fn gain_tr_mul<D: Scalar>(&self, k: usize, qbar: &[P2<D>], a: P2<D>) -> P2<D> {
        unless_identity(self, k, qbar, a, |g, a| v2::mat_t(g, a))
    }
    /// G_{i,k}⁻¹ a (a itself where G_k is the identity).
    fn gain_solve<D: Scalar>(&self, k: usize, qbar: &[P2<D>], a: P2<D>) -> P2<D> {
        unless_identity(self, k, qbar, a, |g, a| v2::solve(g, a))
    }
    /// G_{i,k}⁻ᵀ a (a itself where G_k is the identity).
    fn gain_tr_solve<D: Scalar>(&self, k: usize, qbar: &[P2<D>], a: P2<D>) -> P2<D> {
        unless_identity(self, k, qbar, a, |g, a| v2::solve(&[[g[0][0], g[1][0]], [g[0][1], g[1][1]]], a))
    }

    /// Φ_{i,k} v. Override for speed; the default builds the columns.
    fn phi_mul<D: Scalar>(&self, k: usize, qbar: &[P2<D>], v: &[D]) -> P2<D> {
        let mut cols = vec![v2::zero(); self.n_params()];
        self.phi(k, qbar, &mut cols);
        cols.iter().zip(v).fold(v2::zero(), |acc, (c, &vl)| v2::add(acc, v2::scale(vl, *c)))
    }
    /// What makes the model non-smooth, one line each (empty for a smooth model: the
    /// exact controller assumes m-times differentiable G_k and Φ_k). Reports list them.
    fn nonsmooth(&self) -> Vec<String> {
        Vec::new()
    }

    /// Refuse a state where the plant is not defined: `q` holds one agent's q_1..q_m, `who`
    /// names it in the message. The default asks every G_k to be finite and invertible
    /// and every Φ_k finite; a model may name its own fields (`model = "expr"` names the
    /// expression).
    fn check_state(&self, q: &[[f64; 2]], who: &str) -> crate::error::Result<()> {
        let mut cols = vec![[0.0; 2]; self.n_params()];
        for k in 1..=self.order() {
            let qb = &q[..k];
            let g = self.gain(k, qb);
            let rule = if !g.iter().flatten().all(|v| v.is_finite()) {
                format!("G_{k} = {g:?} at {who}: G_k must be finite")
            } else if let Some(det) = singular(&g) {
                format!("G_{k} = {g:?} at {who}, singular (det = {det:e}): G_k must be invertible")
            } else {
                self.phi(k, qb, &mut cols);
                if cols.iter().flatten().all(|v| v.is_finite()) {
                    continue;
                }
                format!("Φ_{k} = {cols:?} at {who}: Φ_k must be finite")
            };
            return Err(crate::error::CorralError::invalid("dynamics.model", format!("\"{}\"", self.name()), rule));
        }
        Ok(())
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

/// `op(G_k, a)`, or `a` itself where the model declares G_k the identity (no G_k evaluated).
fn unless_identity<M: Dynamics + ?Sized, D: Scalar>(
    model: &M,
    k: usize,
    qbar: &[P2<D>],
    a: P2<D>,
    op: impl FnOnce(&[[D; 2]; 2], P2<D>) -> P2<D>,
) -> P2<D> {
    if model.gain_is_identity(k) {
        a
    } else {
        op(&model.gain(k, qbar), a)
    }
}

/// A model every command and check takes: a [`Dynamics`] that can be copied into the
/// variants a check builds (other options, another initial state) and printed.
pub trait Model: Dynamics + Clone + std::fmt::Debug + 'static {}

impl<T: Dynamics + Clone + std::fmt::Debug + 'static> Model for T {}

/// The determinant of a gain matrix G that counts as singular (|det| ≤ 10⁻¹² max|G|², or G
/// = 0), else `None`: the rule every model's G_k is checked by.
pub fn singular(g: &[[f64; 2]; 2]) -> Option<f64> {
    let det = g[0][0] * g[1][1] - g[0][1] * g[1][0];
    let scale = g.iter().flatten().fold(0.0_f64, |a, v| a.max(v.abs()));
    (scale == 0.0 || det.abs() <= 1e-12 * scale * scale).then_some(det)
}

/// The 2×2 identity over a scalar.
pub fn identity<D: Scalar>() -> [[D; 2]; 2] {
    [[D::one(), D::zero()], [D::zero(), D::one()]]
}
