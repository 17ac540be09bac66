//! The claims `corral certify` checks, by name: [`Property`] (Theorem 1's conclusions,
//! then the steps of its proof, docs/maths.md §6), what kind of statement each is
//! ([`Kind`]) and where it sits in the theorem ([`Group`]). A leaf: the claims'
//! searches implement [`super::claim::Claim`] in their own files, and
//! [`super::registry`] maps each name to its search and its replay.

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

/// Where a claim sits in Theorem 1: one of its conclusions, or a step of its proof. A
/// failed step breaks the proof of the conclusions resting on it; it is not by itself a
/// counterexample to them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Group {
    /// what Theorem 1 concludes
    #[default]
    Conclusion,
    /// a step of its proof
    ProofStep,
}

macro_rules! properties {
    ($($variant:ident = $name:literal, $kind:ident, $group:ident;)*) => {
        /// The claims, in report order (names as in report.json).
        #[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
        pub enum Property {
            $(#[doc = concat!("`", $name, "`")] #[serde(rename = $name)] $variant),*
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
                match self { $(Property::$variant => Kind::$kind),* }
            }
            /// Theorem 1's conclusion, or a step of its proof.
            pub fn group(self) -> Group {
                match self { $(Property::$variant => Group::$group),* }
            }
        }
    };
}

// Theorem 1's conclusions first, then the steps of its proof (docs/maths.md §6).
properties! {
    CollisionAvoidance = "collision_avoidance", Trajectory, Conclusion;
    CollisionPairAvoidance = "collision_pair_avoidance", Trajectory, Conclusion;
    Connectivity = "connectivity", Trajectory, Conclusion;
    RegionConvergence = "region_convergence", Asymptotic, Conclusion;
    BoundedEstimates = "bounded_estimates", Asymptotic, Conclusion;
    PotentialProperties = "potential_properties", Function, ProofStep;
    PairCancellation = "pair_cancellation", Pointwise, ProofStep;
    LyapunovIdentity = "lyapunov_identity", Pointwise, ProofStep;
    LyapunovDecrease = "lyapunov_decrease", Pointwise, ProofStep;
    Continuity = "continuity", Surface, ProofStep;
    LyapunovAlongRuns = "lyapunov_along_runs", Trajectory, ProofStep;
}

/// The claims not decided by the campaign's runs, in the order shards take them
/// (`certify --shard`): the equilibrium search of region_convergence, then the searches
/// over states and functions.
pub const PARTS: [Property; 6] = [
    Property::RegionConvergence,
    Property::PotentialProperties,
    Property::PairCancellation,
    Property::LyapunovIdentity,
    Property::LyapunovDecrease,
    Property::Continuity,
];

impl Property {
    /// Why this claim is not searched when a control law of the library's user closes the
    /// loop (`states_v`: the law states a Lyapunov function of its own), if it is not: the
    /// pointwise claims and continuity are steps of the exact design's proof, taken by
    /// differentiating its tower, which a law evaluated in f64 does not have; the
    /// trajectory claims and the potentials' properties do not depend on the law.
    pub fn not_for_user_law(self, states_v: bool) -> Option<&'static str> {
        match self {
            Property::PairCancellation | Property::LyapunovIdentity | Property::LyapunovDecrease => {
                Some("a step of the exact design's proof, at sampled states of its tower; a control law of the library's user has no tower (its own V is checked along runs: lyapunov_along_runs)")
            }
            Property::Continuity => Some("continuity of the exact design's u and V_m across the switching surfaces; a control law of the library's user is checked on its runs"),
            Property::LyapunovAlongRuns if !states_v => Some("the control law of the library's user states no Lyapunov function (ControlLaw::lyapunov)"),
            _ => None,
        }
    }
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
    /// Whether the claim's search reads the campaign's runs.
    pub fn reads_runs(self) -> bool {
        self.is_campaign_claim() || matches!(self, Property::BoundedEstimates | Property::RegionConvergence)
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
