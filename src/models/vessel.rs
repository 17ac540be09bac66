//! `vessel`: a marine vessel with unknown current strength, drag and actuator lag.

use crate::model::{identity, Dynamics};
use crate::scalar::{v2, Scalar, P2};

/// m = 3, p = 3:
/// q̇_1 = q_2 + θ_1 c(q_1), c(q) = (cos(q_y/2), sin(q_x/2));
/// q̇_2 = −θ_2 q_2 + q_3;  q̇_3 = −θ_3 q_3 + u.
/// Uncertainty enters at every order, so the cross-agent terms of the tuning functions
/// (docs/maths.md §3) do not vanish.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Vessel;

impl Vessel {
    /// The current field c(q).
    pub fn current<D: Scalar>(q: P2<D>) -> P2<D> {
        let half = D::c(0.5);
        [(q[1] * half).cos(), (q[0] * half).sin()]
    }
}

impl Dynamics for Vessel {
    fn name(&self) -> &str {
        "vessel"
    }
    fn order(&self) -> usize {
        3
    }
    fn n_params(&self) -> usize {
        3
    }
    fn phi_vanishes(&self, _k: usize) -> bool {
        false
    }
    fn phi<D: Scalar>(&self, k: usize, qbar: &[P2<D>], cols: &mut [P2<D>]) {
        for c in cols.iter_mut() {
            *c = v2::zero();
        }
        match k {
            1 => cols[0] = Self::current(qbar[0]),
            2 => cols[1] = v2::scale(-D::one(), qbar[1]),
            _ => cols[2] = v2::scale(-D::one(), qbar[2]),
        }
    }
    fn gain<D: Scalar>(&self, _k: usize, _qbar: &[P2<D>]) -> [[D; 2]; 2] {
        identity()
    }
    fn gain_is_identity(&self, _k: usize) -> bool {
        true
    }
    fn phi_mul<D: Scalar>(&self, k: usize, qbar: &[P2<D>], v: &[D]) -> P2<D> {
        match k {
            1 => v2::scale(v[0], Self::current(qbar[0])),
            2 => v2::scale(-v[1], qbar[1]),
            _ => v2::scale(-v[2], qbar[2]),
        }
    }
    fn phi_tr_mul<D: Scalar>(&self, k: usize, qbar: &[P2<D>], z: P2<D>, out: &mut [D]) {
        match k {
            1 => out[0] += v2::dot(Self::current(qbar[0]), z),
            2 => out[1] -= v2::dot(qbar[1], z),
            _ => out[2] -= v2::dot(qbar[2], z),
        }
    }
}

impl super::builtin::Builtin for Vessel {
    const NAME: &'static str = "vessel";
    fn with_order(m: usize) -> std::result::Result<Self, String> {
        if m == 3 {
            Ok(Vessel)
        } else {
            Err("the vessel model has order 3".into())
        }
    }
}
