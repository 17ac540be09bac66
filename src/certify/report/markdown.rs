//! report.md: the verdicts on Theorem 1's conclusions and on the steps of its proof, what
//! the failed steps break, then each claim's evidence and witness figure.

use super::report::Report;
use crate::certify::property::Group;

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
            p.verdict_words(),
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

/// What every probability of the trajectory claims is about: the law of the initial
/// conditions, the number of runs, and the sequential test if it stopped the campaign.
fn campaign_words(c: &crate::certify::campaign::outcomes::CampaignReport) -> String {
    let mut s = format!(
        "\nThe trajectory claims' probabilities are over {} sampled runs ({} asked for, {} undrawn: no admissible initial condition kept) besides the scenario's own initial state, with initial conditions drawn as follows: {}.",
        c.simulated, c.runs, c.undrawn, c.distribution
    );
    if c.cut {
        s.push_str(" The time limit or a signal stopped the campaign before every run.");
    }
    if let Some(q) = &c.sequential {
        s.push_str(&match q.stopped_at {
            Some(at) => format!(
                " {} stopped the campaign at run {at}, after {} deciding runs with {} violations, and decided {}; no confidence interval is given after the stop.",
                q.test.describe(),
                q.runs,
                q.violations,
                q.decision
            ),
            None => format!(
                " Wald's sequential test on {} did not decide ({} deciding runs, {} violations): the campaign ran its fixed number of runs.",
                q.test.claim, q.runs, q.violations
            ),
        });
    }
    s.push('\n');
    s
}

/// report.md: the verdicts on Theorem 1's conclusions and on the steps of its proof, what
/// the failed steps break, then each claim's evidence and witness figure.
pub fn markdown(r: &Report) -> String {
    let mut s = format!(
        "# Certificate report: {} (controller {}, potentials {}, collision pairs {})\n\nseed {}, budget {} evaluations per claim, corral {}.\n\n\
         Verdicts: {STATUS_LEGEND} Margins are negative when the claim is violated.\n\n## Theorem 1's conclusions\n\n",
        r.scenario, r.controller, r.potentials, r.collision_pairs, r.seed, r.budget, r.corral_version
    );
    if !r.implementation.is_empty() {
        s.push_str("**Beyond the theorem's assumptions**: every claim below is measured on this loop, not predicted by Theorem 1:\n\n");
        for line in &r.implementation {
            s.push_str(&format!("- {line}\n"));
        }
        s.push('\n');
    }
    if !r.nonsmooth_model.is_empty() {
        s.push_str("**Non-smooth model** (`dynamics.accept_nonsmooth`): the exact controller assumes m-times differentiable G_k and Φ_k; where these have a kink, (17) and the smooth claims need not hold:\n\n");
        for line in &r.nonsmooth_model {
            s.push_str(&format!("- {line}\n"));
        }
        s.push('\n');
    }
    table(&mut s, r, Group::Conclusion);
    if let Some(c) = &r.campaign {
        s.push_str(&campaign_words(c));
    }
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
        r.bounds.v0,
        r.bounds.min_collision_pair_distance,
        r.bounds.max_neighbor_distance,
        r.bounds.note,
        match &r.bounds.premise_failed {
            None => format!(
                "proved: their premise V_m(t) ≤ V_m(0) rests on the written proof of (17) (proofs/exact-controller.md: the exact controller in the theorem's loop, potentials C^m), V_m(0) and the bounds are evaluated in outward-rounded interval arithmetic, and no search of the proof's steps falsified it ({})",
                r.bounds.premise
            ),
            Some(why) => format!("observed: their premise is not established ({why})"),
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
        s.push_str(&format!(
            "- **{}** ({}): {}{}\n",
            p.name,
            p.verdict_words(),
            p.note.as_deref().unwrap_or(""),
            statuses
        ));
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
