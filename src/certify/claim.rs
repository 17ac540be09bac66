//! The contract every claim's file implements: how it is searched and how a witness of it
//! is re-checked. [`super::registry`] maps each [`Property`](super::property::Property)
//! to its implementation; the claims themselves are in [`super::claims`].

use super::context::Context;
use super::report::verdict::ClaimReport;
use super::report::witness::{Replay, Witness};
use crate::error::Result;
use crate::model::Model;
use crate::scenario::Scenario;

/// One claim: how it is searched and how a witness of it is re-checked.
pub trait Claim {
    /// Search for a counterexample within the context's budget and limits.
    fn search<M: Model>(ctx: &Context<M>) -> Result<ClaimReport>;
    /// Re-check a witness of this claim against the scenario it embeds.
    fn replay<M: Model>(s: &Scenario<M>, w: &Witness) -> Result<Replay>;
}
