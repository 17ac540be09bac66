//! Which file searches and replays each claim: one `match` over [`Property`], so a
//! property without an implementation does not compile. To add a claim, add its name to
//! [`super::property`], write its file under [`super::claims`] and add its arm here.

use super::claim::Claim;
use super::claims::{continuity, pointwise, potentials, region, trajectory};
use super::context::Context;
use super::property::Property;
use super::report::verdict::ClaimReport;
use super::report::witness::{Replay, Witness};
use crate::error::Result;
use crate::model::Model;
use crate::scenario::Scenario;

macro_rules! dispatch {
    ($p:expr, $f:ident ( $($arg:expr),* )) => {
        match $p {
            Property::CollisionAvoidance => <trajectory::CollisionAvoidance as Claim>::$f($($arg),*),
            Property::CollisionPairAvoidance => <trajectory::CollisionPairAvoidance as Claim>::$f($($arg),*),
            Property::Connectivity => <trajectory::Connectivity as Claim>::$f($($arg),*),
            Property::RegionConvergence => <region::RegionConvergence as Claim>::$f($($arg),*),
            Property::BoundedEstimates => <trajectory::BoundedEstimates as Claim>::$f($($arg),*),
            Property::PotentialProperties => <potentials::PotentialProperties as Claim>::$f($($arg),*),
            Property::PairCancellation => <pointwise::PairCancellation as Claim>::$f($($arg),*),
            Property::LyapunovIdentity => <pointwise::LyapunovIdentity as Claim>::$f($($arg),*),
            Property::LyapunovDecrease => <pointwise::LyapunovDecrease as Claim>::$f($($arg),*),
            Property::Continuity => <continuity::Continuity as Claim>::$f($($arg),*),
            Property::LyapunovAlongRuns => <trajectory::LyapunovAlongRuns as Claim>::$f($($arg),*),
        }
    };
}

/// Search claim `p`. On a loop that departs from the theorem's (`[implementation]`,
/// `[adaptation]`) every claim but the potentials' says so first: it is measured on the
/// modified loop, whose departures break an assumption of Theorem 1's proof.
pub fn search<M: Model>(p: Property, ctx: &Context<M>) -> Result<ClaimReport> {
    Ok(on_the_loop(p, ctx, dispatch!(p, search(ctx))?))
}

/// Claim `p`'s report `r` with what the loop's departures from the theorem's mean for it
/// said first (every claim's but the potentials'): what [`search`] returns, and what a
/// merge that assembles a claim from its shards' parts must say too.
pub fn on_the_loop<M: Model>(p: Property, ctx: &Context<M>, mut r: ClaimReport) -> ClaimReport {
    let d = ctx.scenario.system.implementation.departures();
    if !d.is_empty() && p != Property::PotentialProperties {
        let said = format!(
            "measured on the modified loop ({}), which breaks an assumption of Theorem 1's proof (unsaturated inputs and the tuning-function law)",
            d.join("; ")
        );
        r.note = Some(match r.note {
            Some(n) => format!("{said}; {n}"),
            None => said,
        });
    }
    r
}

/// Re-check a witness of claim `p`.
pub fn replay<M: Model>(p: Property, s: &Scenario<M>, w: &Witness) -> Result<Replay> {
    dispatch!(p, replay(s, w))
}
