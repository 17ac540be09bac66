//! What makes a plant model nameable in a scenario file: [`Builtin`], implemented by
//! every model of the `models!` list in [`crate::models`].

use crate::model::Dynamics;

/// A model a scenario file can name.
pub trait Builtin: Dynamics + Sized {
    /// The name in `dynamics.model`.
    const NAME: &'static str;
    /// The model of order m, or the rule that m breaks (as the `rule` of a refusal of
    /// `dynamics.order`).
    fn with_order(m: usize) -> std::result::Result<Self, String>;
}
