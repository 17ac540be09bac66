//! `integrator-chain-lip`: the paper's example (24) for any order m.

use crate::model::{identity, Dynamics};
use crate::scalar::{v2, Scalar, P2};

/// q̇_k = q_{k+1} (k < m), q̇_m = [q_1 … q_m] θ + u, with p = m parameters.
/// Φ_k = 0 for k < m (matched uncertainty); m = 3 is eq. (24).
#[derive(Debug, Clone, PartialEq)]
pub struct IntegratorChainLip {
    /// Order m ≥ 1.
    pub m: usize,
}

impl Dynamics for IntegratorChainLip {
    fn name(&self) -> &str {
        "integrator-chain-lip"
    }
    fn order(&self) -> usize {
        self.m
    }
    fn n_params(&self) -> usize {
        self.m
    }
    fn phi_vanishes(&self, k: usize) -> bool {
        k < self.m
    }
    fn phi<D: Scalar>(&self, k: usize, qbar: &[P2<D>], cols: &mut [P2<D>]) {
        for (l, c) in cols.iter_mut().enumerate() {
            *c = if k == self.m { qbar[l] } else { v2::zero() };
        }
    }
    fn gain<D: Scalar>(&self, _k: usize, _qbar: &[P2<D>]) -> [[D; 2]; 2] {
        identity()
    }
    fn gain_is_identity(&self, _k: usize) -> bool {
        true
    }
    fn phi_mul<D: Scalar>(&self, k: usize, qbar: &[P2<D>], v: &[D]) -> P2<D> {
        if k < self.m {
            return v2::zero();
        }
        qbar.iter().zip(v).fold(v2::zero(), |acc, (q, &vl)| v2::add(acc, v2::scale(vl, *q)))
    }
    fn phi_tr_mul<D: Scalar>(&self, k: usize, qbar: &[P2<D>], z: P2<D>, out: &mut [D]) {
        if k < self.m {
            return;
        }
        for (o, q) in out.iter_mut().zip(qbar) {
            *o += v2::dot(*q, z);
        }
    }
}

impl super::builtin::Builtin for IntegratorChainLip {
    const NAME: &'static str = "integrator-chain-lip";
    fn with_order(m: usize) -> std::result::Result<Self, String> {
        Ok(IntegratorChainLip { m })
    }
}
