//! Built-in plant models, registered once: the `models!` list below is the only table of
//! model names (the scenario reads `dynamics.model` through it). To add a model, write a
//! file with a type that implements [`Dynamics`] and [`Builtin`], and add one line there.

pub mod builtin;
mod chain;
pub mod expr;
mod vessel;

pub use builtin::Builtin;

pub use chain::IntegratorChainLip;
pub use expr::{ExprModel, RawLevel};
pub use vessel::Vessel;

use crate::error::{CorralError, Result};
use crate::model::Dynamics;
use crate::scalar::{Scalar, P2};

macro_rules! models {
    ($($variant:ident => $model:ty),* $(,)?) => {
        /// The models a scenario file can name.
        #[derive(Debug, Clone, PartialEq)]
        pub enum BuiltinModel {
            $(#[doc = concat!("[`", stringify!($model), "`]")] $variant($model)),*
        }

        impl BuiltinModel {
            /// The names a scenario may use in `dynamics.model`.
            pub const NAMES: &'static [&'static str] = &[$(<$model as Builtin>::NAME),*];

            /// The model `name` of order m.
            pub fn from_name(name: &str, m: usize) -> Result<BuiltinModel> {
                $(if name == <$model as Builtin>::NAME {
                    return <$model as Builtin>::with_order(m)
                        .map(BuiltinModel::$variant)
                        .map_err(|rule| CorralError::invalid("dynamics.order", m, rule));
                })*
                Err(CorralError::invalid(
                    "dynamics.model",
                    format!("\"{name}\""),
                    format!("must be one of {}", Self::NAMES.join(", ")),
                ))
            }
        }

        impl Dynamics for BuiltinModel {
            fn name(&self) -> &str {
                match self { $(BuiltinModel::$variant(m) => m.name()),* }
            }
            fn order(&self) -> usize {
                match self { $(BuiltinModel::$variant(m) => m.order()),* }
            }
            fn n_params(&self) -> usize {
                match self { $(BuiltinModel::$variant(m) => m.n_params()),* }
            }
            fn phi_vanishes(&self, k: usize) -> bool {
                match self { $(BuiltinModel::$variant(m) => m.phi_vanishes(k)),* }
            }
            fn phi<D: Scalar>(&self, k: usize, qbar: &[P2<D>], cols: &mut [P2<D>]) {
                match self { $(BuiltinModel::$variant(m) => m.phi(k, qbar, cols)),* }
            }
            fn gain<D: Scalar>(&self, k: usize, qbar: &[P2<D>]) -> [[D; 2]; 2] {
                match self { $(BuiltinModel::$variant(m) => m.gain(k, qbar)),* }
            }
            fn gain_is_identity(&self, k: usize) -> bool {
                match self { $(BuiltinModel::$variant(m) => m.gain_is_identity(k)),* }
            }
            fn phi_mul<D: Scalar>(&self, k: usize, qbar: &[P2<D>], v: &[D]) -> P2<D> {
                match self { $(BuiltinModel::$variant(m) => m.phi_mul(k, qbar, v)),* }
            }
            fn phi_tr_mul<D: Scalar>(&self, k: usize, qbar: &[P2<D>], z: P2<D>, out: &mut [D]) {
                match self { $(BuiltinModel::$variant(m) => m.phi_tr_mul(k, qbar, z, out)),* }
            }
            fn nonsmooth(&self) -> Vec<String> {
                match self { $(BuiltinModel::$variant(m) => m.nonsmooth()),* }
            }
            fn check_state(&self, q: &[[f64; 2]], who: &str) -> Result<()> {
                match self { $(BuiltinModel::$variant(m) => m.check_state(q, who)),* }
            }
        }
    };
}

models! {
    Chain => IntegratorChainLip,
    Vessel => Vessel,
    Expr => ExprModel,
}
