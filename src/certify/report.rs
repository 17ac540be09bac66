//! What `certify` reports: the verdict and evidence per claim ([`ClaimReport`]), the
//! whole report ([`Report`], report.json) and its Markdown rendering (report.md).

use super::property::Property;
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
    pub margin_quantiles: Option<super::campaign::Quantiles>,
    /// the outcome classes of the sampled runs, with their fractions and, for a class of
    /// violations, a witness
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub outcomes: Vec<super::campaign::OutcomeClass>,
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
    /// V_m at the scenario's initial state and the certified bounds it gives (docs/maths.md §5)
    pub certified: Certified,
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
    pub campaign: Option<super::campaign::CampaignReport>,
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

/// The certified bounds of docs/maths.md §5 at the scenario's initial state.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Certified {
    /// c = V_m(0)
    pub v0: f64,
    /// lower bound on collision-pair distances while V_m ≤ c
    pub min_collision_pair_distance: f64,
    /// upper bound on neighbour distances while V_m ≤ c
    pub max_neighbor_distance: f64,
    /// which pairs the bounds cover
    pub note: String,
    /// "certified" when this certification established their premise (the exact
    /// controller, and the identity, the decrease, continuity and V_m along runs all searched
    /// and holding), else "observed"
    #[serde(default = "observed")]
    pub status: crate::sim::summary::BoundsStatus,
    /// the premise that failed or was not established
    #[serde(default)]
    pub premise_failed: Option<String>,
}

fn observed() -> crate::sim::summary::BoundsStatus {
    crate::sim::summary::BoundsStatus::Observed
}

fn fmt_opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x:.3e}")).unwrap_or_else(|| "–".into())
}

/// The six statuses, as report.md, README and `certify --help` explain them.
pub const STATUS_LEGEND: &str = "`proved`: holds with a proof — interval arithmetic and the argument the claim's note and `proof` state, over the set they name; \
`falsified`: a counterexample to the claim as stated, re-checked independently, with a witness that `corral replay` re-checks again (`falsified (proved)`: the counterexample itself is proved, and replay re-proves it); \
`holds`: searched and nothing found, with what was searched (for random draws, `draw_bound` says what they bound) — no stronger word; \
`inconclusive`: a finite search cannot decide (an asymptotic claim not reached by t_end, a search cut by the time limit); \
`not_checked`: not one check was made (nothing admissible drawn, or the budget or the time ran out first); \
`not_applicable`: not searched, with the reason.";

fn table(s: &mut String, r: &Report, group: Group) {
    s.push_str("| property | status | checked | worst margin | threshold | method | evaluations | spurious | witness |\n|---|---|---|---|---|---|---|---|---|\n");
    for p in r.properties.iter().filter(|p| p.group == group) {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            p.name,
            p.verdict(),
            p.checked,
            fmt_opt(p.worst),
            fmt_opt(p.threshold),
            p.method,
            p.evaluations,
            p.spurious,
            p.witness.as_deref().map(|w| format!("[{w}]({w})")).unwrap_or_else(|| "–".into())
        ));
    }
}

/// report.md: the verdicts on Theorem 1's conclusions and on the steps of its proof, what
/// the failed steps break, then each claim's evidence and witness figure.
pub fn markdown(r: &Report) -> String {
    let mut s = format!(
        "# Certificate report: {} (controller {}, potentials {}, collision pairs {})\n\nseed {}, budget {} evaluations per claim, corral {}.\n\n\
         Verdicts: {STATUS_LEGEND} Margins are negative when the claim is violated.\n\n## Theorem 1's conclusions\n\n",
        r.scenario, r.controller, r.potentials, r.collision_pairs, r.seed, r.budget, r.corral_version
    );
    if !r.nonsmooth_model.is_empty() {
        s.push_str("**Non-smooth model** (`dynamics.accept_nonsmooth`): the exact controller assumes m-times differentiable G_k and Φ_k; where these have a kink, (17) and the smooth claims need not hold:\n\n");
        for line in &r.nonsmooth_model {
            s.push_str(&format!("- {line}\n"));
        }
        s.push('\n');
    }
    table(&mut s, r, Group::Conclusion);
    s.push_str("\n## Steps of its proof\n\n");
    table(&mut s, r, Group::ProofStep);
    s.push_str("\n## What the steps mean for the proof\n\n");
    if r.proof.steps_not_established.is_empty() {
        s.push_str("Every proof step held on what was searched, or was proved.\n");
    } else {
        s.push_str(&format!(
            "Not established: {}. A failed step breaks the proof of the conclusions resting on it; it is not by itself a counterexample to them (their own verdicts are above).\n\n",
            r.proof.steps_not_established.join(", ")
        ));
        for (c, broken) in &r.proof.conclusions {
            if !broken.is_empty() {
                s.push_str(&format!("- the proof of **{c}** rests on {}\n", broken.join(", ")));
            }
        }
    }
    for u in &r.proof.uncovered {
        s.push_str(&format!("\nNot covered by any step: {u}.\n"));
    }
    if r.interrupted {
        s.push_str("\n**Interrupted** (SIGINT or SIGTERM): the claims after the one in progress are `not_checked`; every witness found is listed.\n");
    }
    let cut: Vec<&str> = r.properties.iter().filter(|p| p.time_limit_cut).map(|p| p.name.name()).collect();
    s.push_str(&if cut.is_empty() {
        "\nNo time limit cut a search: the same seed gives this report for any thread count.\n".to_string()
    } else {
        format!(
            "\nThe time limit cut the search of {}: a rerun with the same seed may search more or less.\n",
            cut.join(", ")
        )
    });
    s.push_str(&format!(
        "\n## Bounds from V_m(0) (docs/maths.md §5)\n\nV_m(0) = {:.6e}: collision pairs stay farther than {:.3e} m and neighbour pairs closer than {:.6} m while V_m does not increase ({}). These bounds are {}.\n",
        r.certified.v0,
        r.certified.min_collision_pair_distance,
        r.certified.max_neighbor_distance,
        r.certified.note,
        match &r.certified.premise_failed {
            None => "certified as far as this certification searched: the exact controller, and the identity (17), V̇_m ≤ 0, continuity and V_m(t) ≤ V_m(0) along the runs held on everything searched".to_string(),
            Some(why) => format!("observed, not certified: {why}"),
        }
    ));
    s.push_str("\n## Notes per claim\n\n");
    for p in &r.properties {
        let statuses = if p.clarabel_statuses.is_empty() {
            String::new()
        } else {
            format!(
                " Clarabel statuses: {}.",
                p.clarabel_statuses.iter().map(|(k, v)| format!("{k} × {v}")).collect::<Vec<_>>().join(", ")
            )
        };
        s.push_str(&format!("- **{}** ({}): {}{}\n", p.name, p.verdict(), p.note.as_deref().unwrap_or(""), statuses));
        if let Some(w) = &p.witness {
            let png = w.replace(".json", ".png");
            s.push_str(&format!("\n  ![{}]({png})\n\n", p.name));
        }
        for fig in &p.figures {
            s.push_str(&format!("\n  ![{}]({fig})\n\n", p.name));
        }
    }
    s
}
