//! The verdict on one claim ([`Status`]) and its evidence ([`ClaimReport`]): what was
//! searched, the worst margin, the witness, what random draws bound, the proof.

use crate::certify::campaign::outcomes::OutcomeClass;
use crate::certify::campaign::stats::Quantiles;
use crate::certify::property::{Group, Property};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The verdict on a claim.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// a counterexample to the claim as stated, re-checked independently, with a witness
    /// that `corral replay` re-checks again
    Falsified,
    /// searched and nothing found within the budget, with what was searched — no stronger
    /// word
    Holds,
    /// a finite search cannot decide: an asymptotic claim not yet reached at t_end, or a
    /// search cut by the time limit before it could say more
    Inconclusive,
    /// searched, but not one check was made (nothing admissible was drawn, or the budget or
    /// the time ran out first): never `holds` on zero checks
    NotChecked,
    /// not searched, with the reason
    NotApplicable,
    /// holds, with a proof (interval arithmetic plus the argument the report states), over
    /// the set the claim's `proof` names
    Proved,
}

impl Status {
    /// Whether the claim is established: `holds` on what was searched, or `proved`.
    pub fn established(self) -> bool {
        matches!(self, Status::Holds | Status::Proved)
    }
}

/// A computer-assisted proof attached to a claim (proofs/interval-arithmetic.md): what it
/// shows, in words, and its numbers (no wall-clock time: the same seed gives the same
/// report; `cargo bench --bench proofs` times the proofs).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ProofRecord {
    /// what was proved, and from what
    pub statement: String,
    /// an equilibrium proof: the box, the slice, the Krawczyk contraction, the Hessian's
    /// eigenvalue enclosures
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub equilibrium: Option<crate::proof::EquilibriumProof>,
    /// a proof of Properties 1–3: the inequalities proved by branch and bound, the steps argued
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub potentials: Option<crate::proof::potentials::PotentialProof>,
    /// a trajectory claim decided by a tube: its horizon, box and margin enclosure
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tube: Option<TubeProof>,
}

/// What the tube says about one claim, in its `proof` record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TubeProof {
    /// the initial time t0 (the scenario's)
    pub t0: f64,
    /// the horizon T asked for (s): the claim is decided on [t0, t0 + T]
    pub horizon: f64,
    /// the time the tube reached (s)
    pub reached: f64,
    /// the initial box's radius ρ, in every coordinate
    pub radius: f64,
    /// validated steps
    pub steps: usize,
    /// an enclosure of the claim's margin (docs/formats.md: the same margin as the runs')
    /// over every time of [t0, reached] and every trajectory from the box; absent when no
    /// pair is measured
    pub margin: Option<[f64; 2]>,
    /// whether the proved set holds the claim as the campaign searched it: the tube reached
    /// simulation.t_end and the box holds every initial condition the campaign's law can
    /// draw (radius ≥ offset + jitter, with rounding)
    pub covers_campaign: bool,
    /// the tube, relative to the report
    pub file: String,
}

/// What n independent random draws without a violation say: under the stated sampling
/// distribution the probability of drawing a violation is below 1 − 0.05^{1/n}, at 95 %
/// confidence (the one-sided Clopper–Pearson bound for 0 of n).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DrawBound {
    /// independent random draws checked
    pub draws: usize,
    /// the bound on the violation probability at 95 % confidence
    pub p95: f64,
}

impl DrawBound {
    /// The bound for n draws without a violation (None for n = 0).
    pub fn of(draws: usize) -> Option<DrawBound> {
        (draws > 0).then(|| DrawBound { draws, p95: 1.0 - 0.05f64.powf(1.0 / draws as f64) })
    }
}

/// The evidence on one claim.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ClaimReport {
    /// property name
    pub name: Property,
    /// verdict
    pub status: Status,
    /// states (or crossings) checked
    pub checked: usize,
    /// the worst margin seen, negative = violated (the units of the claim's measured
    /// quantity; the note says what the margin measures)
    pub worst: Option<f64>,
    /// the number the claim's measured quantity is compared with (a tolerance, the safety
    /// distance, 0); the margin is measured from it
    pub threshold: Option<f64>,
    /// Theorem 1's conclusion, or a step of its proof
    #[serde(default)]
    pub group: Group,
    /// witness file (relative to the report), if falsified
    pub witness: Option<String>,
    /// methods used
    pub method: String,
    /// evaluations spent
    pub evaluations: usize,
    /// evaluations to the first confirmed counterexample
    pub first_counterexample_at: Option<usize>,
    /// Clarabel statuses of the SCP subproblems
    pub clarabel_statuses: BTreeMap<String, usize>,
    /// candidates that did not survive the re-check
    pub spurious: usize,
    /// why not applicable, or what the verdict means
    pub note: Option<String>,
    /// whether the wall-clock limit cut the search short: then a rerun with the same seed
    /// may search more or less and the claim's numbers may differ
    #[serde(default)]
    pub time_limit_cut: bool,
    /// for a claim that holds on independent random draws: what they bound (the
    /// distribution is the one the method states)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub draw_bound: Option<DrawBound>,
    /// figures beside the witness's (relative to the report): the decay of the distance
    /// to Ω, an equilibrium that is not the witness
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub figures: Vec<String>,
    /// whether SIGINT/SIGTERM stopped the claim before or during its search (`certify
    /// --resume` searches it again)
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub interrupted: bool,
    /// for a trajectory claim: the sampled runs (the scenario's own initial state left
    /// out) that decide the claim — every run that violated it, and every run that reached
    /// t_end without violating it
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub runs: Option<usize>,
    /// of those, the runs whose margin was negative
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub violations: Option<usize>,
    /// the 95 % Clopper–Pearson interval of the violation probability over the spec's
    /// distribution of initial conditions, from `violations` of `runs`
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interval: Option<[f64; 2]>,
    /// with no violation in `runs` runs: the one-sided 95 % upper bound 1 − 0.05^{1/runs}
    /// on the violation probability
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub upper95: Option<f64>,
    /// the margins of the `runs` runs: order statistics
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub margin_quantiles: Option<Quantiles>,
    /// the outcome classes of the sampled runs, with their fractions and, for a class of
    /// violations, a witness
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub outcomes: Vec<OutcomeClass>,
    /// the verdict rests on a proof (`proof` says what it shows): `proved`, or `falsified`
    /// by a proved counterexample
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub proved: bool,
    /// the proof, when `proved`
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub proof: Option<ProofRecord>,
}

impl ClaimReport {
    /// The verdict in words: the status, with "(proved)" after a proved counterexample.
    pub fn verdict(&self) -> String {
        if self.proved && self.status == Status::Falsified {
            "falsified (proved)".into()
        } else {
            self.status.name().into()
        }
    }
    /// The verdict in words for report.md and stdout: a trajectory claim that holds on
    /// finitely many sampled runs is "not falsified in n runs (p ≤ x at 95 %)" — x the
    /// one-sided bound for 0 violations of n, absent after a sequential stop — rather than a
    /// bare `holds` (report.json keeps `holds` with its evidence).
    pub fn verdict_words(&self) -> String {
        match (self.status, self.runs, self.name.kind()) {
            (Status::Holds, Some(n), crate::certify::property::Kind::Trajectory) if n > 0 => match self.upper95 {
                Some(x) => format!("not falsified in {n} runs (p ≤ {x:.2e} at 95 %)"),
                None => format!("not falsified in {n} runs (no bound after the sequential stop)"),
            },
            (Status::Proved, _, _) => match self.proof.as_ref().and_then(|p| p.tube.as_ref()) {
                Some(t) if !t.covers_campaign => {
                    let beyond = match (self.runs, self.upper95) {
                        (Some(n), Some(x)) if n > 0 => format!("not falsified in {n} runs (p ≤ {x:.2e} at 95 %)"),
                        (Some(n), None) if n > 0 => format!("not falsified in {n} runs"),
                        _ => "not searched".to_string(),
                    };
                    format!(
                        "proved on [{}, {}] s for the box of ρ = {:?}; beyond it {beyond}",
                        t.t0, t.reached, t.radius
                    )
                }
                Some(t) => {
                    format!("proved on [{}, {}] s for every initial condition the campaign draws", t.t0, t.reached)
                }
                None => self.verdict(),
            },
            _ => self.verdict(),
        }
    }
    /// An empty report on `name` searched by `method`: holds, nothing checked yet; the
    /// searches fill in the rest (`ClaimReport { checked, .., ..ClaimReport::new(..) }`).
    pub fn new(name: Property, method: impl Into<String>) -> Self {
        ClaimReport {
            name,
            status: Status::Holds,
            checked: 0,
            worst: None,
            threshold: None,
            group: name.group(),
            witness: None,
            method: method.into(),
            evaluations: 0,
            first_counterexample_at: None,
            clarabel_statuses: BTreeMap::new(),
            spurious: 0,
            note: None,
            time_limit_cut: false,
            draw_bound: None,
            figures: Vec::new(),
            interrupted: false,
            runs: None,
            violations: None,
            interval: None,
            upper95: None,
            margin_quantiles: None,
            outcomes: Vec::new(),
            proved: false,
            proof: None,
        }
    }
    /// Not searched: the run was interrupted (SIGINT/SIGTERM) before its search began.
    pub fn interrupted(name: Property) -> Self {
        ClaimReport {
            status: Status::NotChecked,
            interrupted: true,
            note: Some("interrupted (SIGINT or SIGTERM) before its search began".into()),
            ..Self::new(name, "none")
        }
    }
    /// A search the interrupt stopped part-way: a counterexample found stands, anything
    /// else decides nothing (`inconclusive`, or `not_checked` with no check made).
    pub fn cut_by_interrupt(mut self) -> Self {
        if self.status != Status::Falsified {
            self.status = if self.checked == 0 { Status::NotChecked } else { Status::Inconclusive };
            self.draw_bound = None;
        }
        self.interrupted = true;
        let why = "interrupted (SIGINT or SIGTERM) during its search";
        self.note = Some(match self.note.take() {
            Some(n) => format!("{why}. {n}"),
            None => why.to_string(),
        });
        self
    }
    /// Not searched, with the reason.
    pub fn not_applicable(name: Property, why: &str) -> Self {
        ClaimReport { status: Status::NotApplicable, note: Some(why.into()), ..Self::new(name, "none") }
    }
    /// The verdict as reported: a claim that "holds" on zero checks is `not_checked`, and one
    /// that holds on random draws states what they bound (`draws` of them).
    pub fn settle(mut self, draws: usize) -> Self {
        if self.status == Status::Proved {
            // the proof stands on its own; its sampled checks still state what they bound
            self.draw_bound = DrawBound::of(draws);
        } else if matches!(self.status, Status::Holds | Status::Inconclusive) {
            if self.checked == 0 {
                self.status = Status::NotChecked;
                let why =
                    "not one check was made: nothing admissible was drawn, or the budget or the time ran out first";
                self.note = Some(match self.note.take() {
                    Some(n) => format!("{why}. {n}"),
                    None => why.to_string(),
                });
            } else if self.status == Status::Holds {
                self.draw_bound = DrawBound::of(draws);
            }
        }
        self
    }

    /// Falsified when a witness was written, else holds.
    pub fn status_from_witness(witness: &Option<String>) -> Status {
        if witness.is_some() {
            Status::Falsified
        } else {
            Status::Holds
        }
    }
}

impl Status {
    /// The name in report.json.
    pub fn name(self) -> &'static str {
        match self {
            Status::Falsified => "falsified",
            Status::Holds => "holds",
            Status::Inconclusive => "inconclusive",
            Status::NotChecked => "not_checked",
            Status::NotApplicable => "not_applicable",
            Status::Proved => "proved",
        }
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The words a note adds for the draws where the claim's quantity was undefined: "; undefined
/// at `n` of the `of` `what` drawn (`why`), which count toward nothing" (nothing when n = 0).
pub fn undefined_words(n: usize, of: usize, what: &str, why: &str) -> String {
    if n == 0 {
        return String::new();
    }
    format!("; undefined at {n} of the {of} {what} drawn ({why}), which count toward nothing")
}

/// The words a note adds for the apparent violations an independent re-check refuted:
/// "; `n` `what` were refuted by `how`: the worst margin is of what was not refuted" (nothing
/// when n = 0).
pub fn refuted_words(n: usize, what: &str, how: &str) -> String {
    if n == 0 {
        return String::new();
    }
    format!("; {n} {what} were refuted by {how}: the worst margin is of what was not refuted")
}
