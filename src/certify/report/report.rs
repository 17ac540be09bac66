//! report.json: the whole report of a certification ([`Report`]), what the proof steps'
//! verdicts mean for Theorem 1's conclusions ([`ProofStatus`]) and the bounds from V_m(0)
//! ([`Bounds`]).

use super::verdict::{ClaimReport, Status};
use crate::certify::campaign::outcomes::CampaignReport;
use crate::certify::property::{Group, Property};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// What the proof steps' verdicts mean for the proof of Theorem 1's conclusions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProofStatus {
    /// the proof steps that are not `holds` (falsified, inconclusive, not checked or
    /// skipped), with their status
    pub steps_not_established: Vec<String>,
    /// for each conclusion, the steps its proof rests on that were not established (an
    /// empty list: every step it rests on held on what was searched)
    pub conclusions: BTreeMap<String, Vec<String>>,
    /// what no proof step covers
    pub uncovered: Vec<String>,
}

/// report.json
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Report {
    /// scenario name
    pub scenario: String,
    /// controller option
    pub controller: String,
    /// potentials option
    pub potentials: String,
    /// collision-pairs option
    pub collision_pairs: String,
    /// how the loop departs from the theorem's (`[implementation]`, `[adaptation]`), one
    /// line each; absent for the ideal loop
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub implementation: Vec<String>,
    /// seed
    pub seed: u64,
    /// evaluations per claim
    pub budget: usize,
    /// wall-clock seconds per claim
    #[serde(default)]
    pub time_limit: f64,
    /// corral version
    pub corral_version: String,
    /// `model = "expr"` with abs, min or max (`dynamics.accept_nonsmooth`): one line per
    /// call. The exact controller assumes m-times differentiable G_k and Φ_k; at a kink of
    /// these the identity (17) and the smooth claims need not hold
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub nonsmooth_model: Vec<String>,
    /// V_m at the scenario's initial state and the bounds it gives (docs/maths.md §5), with
    /// how far their premise is established
    #[serde(alias = "certified")]
    pub bounds: Bounds,
    /// whether the wall-clock limit cut any claim's search: when false, the same seed gives
    /// the same report for any thread count
    #[serde(default)]
    pub time_limit_cut: bool,
    /// whether SIGINT or SIGTERM stopped the run: the claims after it are `not_checked`
    #[serde(default)]
    pub interrupted: bool,
    /// FNV-1a 64 checksum (hexadecimal) of everything the verdicts depend on: the validated
    /// scenario, the options, the property spec, the seed, the budget and the time limit.
    /// `certify --resume` continues a run only with the same inputs
    #[serde(default)]
    pub inputs: String,
    /// the campaign of the trajectory claims: its runs and their law, the sequential test
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub campaign: Option<CampaignReport>,
    /// what the proof steps' verdicts mean for the conclusions' proof
    pub proof: ProofStatus,
    /// one entry per property
    pub properties: Vec<ClaimReport>,
}

/// The proof's status from the claims' verdicts.
pub fn proof_status(props: &[ClaimReport], pairs: crate::system::CollisionPairs) -> ProofStatus {
    let not_established: Vec<(Property, Status)> = props
        .iter()
        .filter(|c| c.group == Group::ProofStep && !c.status.established())
        .map(|c| (c.name, c.status))
        .collect();
    let conclusions = Property::ALL
        .iter()
        .filter(|p| p.group() == Group::Conclusion)
        .map(|&c| {
            let broken = not_established
                .iter()
                .filter(|(s, _)| s.supports(c))
                .map(|(s, st)| format!("{s} ({})", st.name()))
                .collect();
            (c.name().to_string(), broken)
        })
        .collect();
    let mut uncovered = vec![
        "region_convergence: the proof's last step (g_i = 0 for every i implies every agent inside Ω) is not a claim \
         checked pointwise: the equilibrium search looks for configurations where it fails (docs/maths.md §6)"
            .to_string(),
    ];
    if pairs == crate::system::CollisionPairs::Neighbors {
        uncovered.push(
            "collision_avoidance: with collision_pairs = \"neighbors\" no potential acts between agents that are not \
             neighbours, so no proof step covers those pairs"
                .to_string(),
        );
    }
    ProofStatus {
        steps_not_established: not_established.iter().map(|(s, st)| format!("{s} ({})", st.name())).collect(),
        conclusions,
        uncovered,
    }
}

/// The bounds of docs/maths.md §5 at the scenario's initial state.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Bounds {
    /// c = V_m(0)
    pub v0: f64,
    /// lower bound on collision-pair distances while V_m ≤ c
    pub min_collision_pair_distance: f64,
    /// upper bound on neighbour distances while V_m ≤ c
    pub max_neighbor_distance: f64,
    /// which pairs the bounds cover
    pub note: String,
    /// "proved" when their premise V_m(t) ≤ V_m(0) rests on the written proof of (17) (the
    /// exact controller in the theorem's loop, potentials C^m) and no search of the proof's
    /// steps (the identity, the decrease, continuity, V_m along runs) falsified it — V_m(0)
    /// and the bounds in interval arithmetic; else "observed"
    #[serde(default = "observed")]
    pub status: crate::sim::summary::BoundsStatus,
    /// what the premise V_m(t) ≤ V_m(0) was checked on
    #[serde(default)]
    pub premise: String,
    /// the premise that failed or was not established
    #[serde(default)]
    pub premise_failed: Option<String>,
}

fn observed() -> crate::sim::summary::BoundsStatus {
    crate::sim::summary::BoundsStatus::Observed
}
