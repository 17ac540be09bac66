//! The claims `corral certify` checks, registered once in the `properties!` list below.
//! Each is a type implementing [`Claim`] in the file of its method: its search and its
//! replay. To add a property, write that file and add one line to the list.

use super::report::{ClaimReport, Group};
use super::witness::{Replay, Witness};
use super::Context;
use crate::error::Result;
use crate::model::Model;
use crate::scenario::Scenario;
use serde::{Deserialize, Serialize};

/// What kind of statement a claim is, which decides how it can be checked.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// A fact about the potentials as functions.
    Function,
    /// An identity or inequality at every admissible state: checked state by state.
    Pointwise,
    /// A property of the control law across the switching surfaces.
    Surface,
    /// A statement about every trajectory, checked on simulated runs over their horizon.
    Trajectory,
    /// A statement about the limit t → ∞, checked on runs and by its invariant sets.
    Asymptotic,
}

/// One claim: how it is searched and how a witness of it is re-checked.
pub trait Claim {
    /// What kind of statement it is.
    const KIND: Kind;
    /// Theorem 1's conclusion, or a step of its proof.
    const GROUP: Group;
    /// Search for a counterexample within the context's budget and limits.
    fn search<M: Model>(ctx: &Context<M>) -> Result<ClaimReport>;
    /// Re-check a witness of this claim against the scenario it embeds.
    fn replay<M: Model>(s: &Scenario<M>, w: &Witness) -> Result<Replay>;
}

macro_rules! properties {
    ($($variant:ident = $name:literal => $claim:ty),* $(,)?) => {
        /// The claims, in report order (names as in report.json).
        #[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
        pub enum Property {
            $(#[doc = concat!("`", $name, "`: [`", stringify!($claim), "`]")] #[serde(rename = $name)] $variant),*
        }

        impl Property {
            /// Every claim, in report order.
            pub const ALL: &'static [Property] = &[$(Property::$variant),*];
            /// The name in report.json, property specs and witnesses.
            pub fn name(self) -> &'static str {
                match self { $(Property::$variant => $name),* }
            }
            /// What kind of statement it is.
            pub fn kind(self) -> Kind {
                match self { $(Property::$variant => <$claim as Claim>::KIND),* }
            }
            /// Theorem 1's conclusion, or a step of its proof.
            pub fn group(self) -> Group {
                match self { $(Property::$variant => <$claim as Claim>::GROUP),* }
            }
            /// Search the claim.
            pub fn search<M: Model>(self, ctx: &Context<M>) -> Result<ClaimReport> {
                match self { $(Property::$variant => <$claim as Claim>::search(ctx)),* }
            }
            /// Re-check a witness of the claim.
            pub fn replay<M: Model>(self, s: &Scenario<M>, w: &Witness) -> Result<Replay> {
                match self { $(Property::$variant => <$claim as Claim>::replay(s, w)),* }
            }
        }
    };
}

// Theorem 1's conclusions first, then the steps of its proof (docs/maths.md §6).
properties! {
    CollisionAvoidance = "collision_avoidance" => super::trajectory::CollisionAvoidance,
    CollisionPairAvoidance = "collision_pair_avoidance" => super::trajectory::CollisionPairAvoidance,
    Connectivity = "connectivity" => super::trajectory::Connectivity,
    RegionConvergence = "region_convergence" => super::equilibrium::RegionConvergence,
    BoundedEstimates = "bounded_estimates" => super::trajectory::BoundedEstimates,
    PotentialProperties = "potential_properties" => super::potentials::PotentialProperties,
    PairCancellation = "pair_cancellation" => super::pointwise::PairCancellation,
    LyapunovIdentity = "lyapunov_identity" => super::pointwise::LyapunovIdentity,
    LyapunovDecrease = "lyapunov_decrease" => super::pointwise::LyapunovDecrease,
    Continuity = "continuity" => super::continuity::Continuity,
    LyapunovAlongRuns = "lyapunov_along_runs" => super::trajectory::LyapunovAlongRuns,
}

impl Property {
    /// The claim of a name.
    pub fn from_name(name: &str) -> Option<Property> {
        Property::ALL.iter().copied().find(|p| p.name() == name)
    }
    /// Whether the proof of `conclusion` rests on this step (docs/maths.md §6): every
    /// conclusion rests on V_m(t) ≤ V_m(0), hence on (17), V̇_m ≤ 0, continuity and the
    /// runs' V_m; the collision, connectivity and region arguments also on the potentials'
    /// Properties 1–3; only the region argument on the pair cancellation (20)–(21).
    pub fn supports(self, conclusion: Property) -> bool {
        use Property::*;
        match self {
            PotentialProperties => conclusion != BoundedEstimates,
            PairCancellation => conclusion == RegionConvergence,
            _ => self.group() == Group::ProofStep,
        }
    }
    /// The claims decided by the campaign's runs alone (a violation on a run falsifies
    /// them): the collision claims, connectivity and V_m along the runs.
    pub fn is_campaign_claim(self) -> bool {
        use Property::*;
        matches!(self, CollisionAvoidance | CollisionPairAvoidance | Connectivity | LyapunovAlongRuns)
    }
    /// Every name, for messages.
    pub fn names() -> Vec<&'static str> {
        Property::ALL.iter().map(|p| p.name()).collect()
    }
}

impl std::fmt::Display for Property {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
