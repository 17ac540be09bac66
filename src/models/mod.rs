//! Built-in plant models and the enum the scenario file selects them with.

mod chain;
mod vessel;

pub use chain::IntegratorChainLip;
pub use vessel::Vessel;

use crate::model::Dynamics;
use crate::scalar::{Scalar, P2};

/// The models a scenario file can name.
#[derive(Debug, Clone, PartialEq)]
pub enum BuiltinModel {
    /// `integrator-chain-lip`
    Chain(IntegratorChainLip),
    /// `vessel`
    Vessel(Vessel),
}

impl BuiltinModel {
    /// The names a scenario may use in `dynamics.model`.
    pub const NAMES: [&'static str; 2] = ["integrator-chain-lip", "vessel"];
}

macro_rules! dispatch {
    ($self:ident, $m:ident => $e:expr) => {
        match $self {
            BuiltinModel::Chain($m) => $e,
            BuiltinModel::Vessel($m) => $e,
        }
    };
}

impl Dynamics for BuiltinModel {
    fn name(&self) -> &str {
        dispatch!(self, m => m.name())
    }
    fn order(&self) -> usize {
        dispatch!(self, m => m.order())
    }
    fn n_params(&self) -> usize {
        dispatch!(self, m => m.n_params())
    }
    fn phi_vanishes(&self, k: usize) -> bool {
        dispatch!(self, m => m.phi_vanishes(k))
    }
    fn phi<D: Scalar>(&self, k: usize, qbar: &[P2<D>], cols: &mut [P2<D>]) {
        dispatch!(self, m => m.phi(k, qbar, cols))
    }
    fn gain<D: Scalar>(&self, k: usize, qbar: &[P2<D>]) -> [[D; 2]; 2] {
        dispatch!(self, m => m.gain(k, qbar))
    }
    fn phi_mul<D: Scalar>(&self, k: usize, qbar: &[P2<D>], v: &[D]) -> P2<D> {
        dispatch!(self, m => m.phi_mul(k, qbar, v))
    }
    fn phi_tr_mul<D: Scalar>(&self, k: usize, qbar: &[P2<D>], z: P2<D>, out: &mut [D]) {
        dispatch!(self, m => m.phi_tr_mul(k, qbar, z, out))
    }
}
