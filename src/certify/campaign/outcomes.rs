//! What a campaign's runs say per claim: the outcome class of every run ([`class_of`],
//! [`classes`]) and the campaign as report.json states it ([`CampaignReport`]).

use super::margins::{trajectory_margin, Encounter};
use super::records::{Record, RegionOutcome, Runs, SequentialOutcome};
use super::runs::describe_law;
use crate::certify::property::Property;
use crate::certify::spec::{Law, PropertySpec};
use serde::{Deserialize, Serialize};

/// One outcome class of a claim over the sampled runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OutcomeClass {
    /// the class's name
    pub class: String,
    /// what it means
    pub description: String,
    /// sampled runs in it
    pub runs: usize,
    /// runs / sampled runs
    pub fraction: f64,
    /// for a class of violations: the worst run of it that replays, as a witness (relative
    /// to the report)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub witness: Option<String>,
}

/// The class of one record under a claim, with its description; `violation` is whether the
/// class holds violations of the claim (and so has a witness).
pub fn class_of(r: &Record, p: Property, spec: &PropertySpec) -> (&'static str, &'static str, bool) {
    let m = trajectory_margin(&r.margins, p, spec);
    let violated = m < 0.0;
    let early = !r.margins.complete;
    match p {
        Property::CollisionAvoidance | Property::CollisionPairAvoidance => {
            let e = if p == Property::CollisionAvoidance { &r.encounter } else { &r.pair_encounter };
            match (violated, e) {
                (true, Some(Encounter::Converges { .. })) => {
                    ("converges", "a pair closer than the safety distance, still closer than it at the run's end", true)
                }
                (true, _) => ("passes_close", "a pair closer than the safety distance, at least the safety distance apart again at the run's end", true),
                (false, _) if early => ("ended_early", "no violation, but the run ended before t_end", false),
                _ => ("kept_apart", "no pair closer than the safety distance", false),
            }
        }
        Property::Connectivity => match violated {
            true => ("neighbour_lost", "a neighbour pair reached R", true),
            false if early => ("ended_early", "no violation, but the run ended before t_end", false),
            false => ("connected", "every neighbour pair closer than R throughout", false),
        },
        Property::LyapunovAlongRuns => match violated {
            true => ("rises", "V_m rose above its running minimum beyond the tolerance", true),
            false if early => ("ended_early", "no rise, but the run ended before t_end", false),
            false => ("never_rises", "V_m never rose beyond the tolerance", false),
        },
        Property::RegionConvergence => match r.region {
            RegionOutcome::Inside => ("inside", "every agent inside Ω at t_end", false),
            RegionOutcome::OutsideMoving => ("outside_moving", "an agent outside Ω at t_end, the configuration still moving", false),
            RegionOutcome::OutsideAtRest => (
                "outside_at_rest",
                "an agent outside Ω at t_end, no agent moving more than 1e-6·r_0 relative to q_0 over the last fifth of the run (at rest: near an equilibrium, or approaching ∂Ω too slowly to tell)",
                false,
            ),
            RegionOutcome::EndedEarly => ("ended_early", "the run ended before t_end", false),
        },
        _ => match (r.nonfinite_at, r.estimates_growing) {
            (Some(_), _) => ("non_finite", "the run became non-finite", false),
            (None, true) => ("growing", "|θ̂| still growing in the last quarter of the run", false),
            (None, false) => ("settled", "|θ̂| not growing in the last quarter of the run", false),
        },
    }
}

/// The outcome classes of claim `p` over the sampled runs, in order of first appearance;
/// fractions of the sampled runs.
pub fn classes(runs: &Runs, p: Property, spec: &PropertySpec) -> Vec<OutcomeClass> {
    let total = runs.sampled().count();
    let mut out: Vec<OutcomeClass> = Vec::new();
    for r in runs.sampled() {
        let (class, description, _) = class_of(r, p, spec);
        match out.iter_mut().find(|c| c.class == class) {
            Some(c) => c.runs += 1,
            None => out.push(OutcomeClass {
                class: class.into(),
                description: description.into(),
                runs: 1,
                fraction: 0.0,
                witness: None,
            }),
        }
    }
    for c in &mut out {
        c.fraction = c.runs as f64 / total.max(1) as f64;
    }
    out
}

/// The campaign as report.json states it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CampaignReport {
    /// sampled runs asked for
    pub runs: usize,
    /// sampled runs simulated
    pub simulated: usize,
    /// sampled indices whose draw kept no admissible initial condition
    pub undrawn: usize,
    /// the law of the initial conditions
    pub law: Law,
    /// the law in words
    pub distribution: String,
    /// whether the time limit or a signal stopped the campaign before every run
    pub cut: bool,
    /// the sequential test, when the spec has one
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sequential: Option<SequentialOutcome>,
}

impl CampaignReport {
    /// The report of `runs` under `spec`.
    pub fn of(runs: &Runs, spec: &PropertySpec) -> CampaignReport {
        CampaignReport {
            runs: spec.sampled_runs(),
            simulated: runs.sampled().count(),
            undrawn: runs.undrawn.len(),
            law: spec.campaign.law,
            distribution: describe_law(spec),
            cut: runs.cut(),
            sequential: runs.sequential.clone(),
        }
    }
}
