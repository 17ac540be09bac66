//! `region_convergence`: every agent ends inside Ω. An asymptotic claim: a run outside Ω
//! at t_end does not falsify it (it may enter later) and one inside does not prove it, so
//! the runs give `inconclusive` with the distance to Ω over time and a fitted decay law
//! ([`decay`](mod@crate::certify::campaign::decay)). What falsifies it is an invariant set outside Ω: the
//! search for spurious equilibria looks for configurations where every
//! g_i = ∂U/∂q_{i,1} vanishes while at least one agent is outside Ω.
//!
//! At such a configuration the closed loop has a trajectory on which nothing moves
//! relative to the region: positions q_0(t) + p_i, every z_ρ = 0 (the higher states are
//! the stabilising functions α_ρ, which then follow q_0's derivatives), Θ̂ = Θ. Then
//! V̇_m = −Σ κ_{i,1}|g_i|² = 0 and the agent outside stays outside for ever, whatever
//! Theorem 1 says. [`crate::certify::search::lm`] finds such configurations,
//! [`crate::certify::search::classify`] says what they are.

use crate::certify::campaign::decay::{self, DecayFit};
use crate::certify::campaign::margins::{draw_initial, simulate_margins};
use crate::certify::campaign::outcomes::classes;
use crate::certify::campaign::runs::initial_of;
use crate::certify::claim::Claim;
use crate::certify::context::Context;
use crate::certify::progress::elapsed_over;
use crate::certify::property::Property;
use crate::certify::report::verdict::{ClaimReport, ProofRecord, Status};
use crate::certify::report::witness::{EquilibriumEvidence, Replay, View, Witness, WitnessPlot};
use crate::certify::search::classify::{classify, closed_loop_state, stationarity, system_for, Equilibrium};
use crate::certify::search::lm::{search, Outcome};
use crate::certify::search::sampling::SplitMix;
use crate::certify::spec::PropertySpec;
use crate::error::{CorralError, Result};
use crate::field::Kind;
use crate::io::StateFile;
use crate::model::Model;
use crate::scenario::Scenario;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// `region_convergence`.
pub struct RegionConvergence;

impl Claim for RegionConvergence {
    fn search<M: Model>(ctx: &Context<M>) -> Result<ClaimReport> {
        let part = search_equilibria(ctx)?;
        Ok(region_report(ctx, &part))
    }
    fn replay<M: Model>(s: &Scenario<M>, w: &Witness) -> Result<Replay> {
        match &w.equilibrium {
            Some(ev) => replay_equilibrium(s, w, ev),
            None => Err(CorralError::invalid(
                "equilibrium",
                "null",
                "region_convergence is falsified only by an equilibrium witness: a run outside Ω at t_end is inconclusive",
            )),
        }
    }
}

/// The signed distance to Ω of the farthest agent (m, positive outside) at every sample.
pub fn distance_to_region<M: crate::model::Dynamics>(
    sys: &crate::system::System<M>,
    run: &crate::sim::Run,
) -> Vec<(f64, f64)> {
    let l = sys.layout();
    run.samples
        .iter()
        .map(|s| {
            let c = sys.region.centre(s.point.t);
            let far = (0..sys.n).map(|i| crate::geometry::dist(s.point.x[l.pos(i)], c)).fold(0.0, f64::max);
            (s.point.t, far - sys.pot.r0)
        })
        .collect()
}

/// The decay law fitted to the last approach of a distance series: from the largest
/// distance of its second half (where the last rise, if any, peaks) to the end.
pub fn fit_tail(distance: &[(f64, f64)], atol: f64) -> Option<DecayFit> {
    let (t0, t1) = (distance.first()?.0, distance.last()?.0);
    let half = distance.iter().position(|p| p.0 >= t0 + 0.5 * (t1 - t0))?;
    let peak = (half..distance.len()).max_by(|&a, &b| distance[a].1.total_cmp(&distance[b].1).then(b.cmp(&a)))?;
    let from = if distance.len() - peak >= 8 { peak } else { half };
    let tail: Vec<&(f64, f64)> = distance[from..].iter().collect();
    let ts: Vec<f64> = tail.iter().map(|p| p.0).collect();
    let ds: Vec<f64> = tail.iter().map(|p| p.1).collect();
    decay::fit(&ts, &ds).map(|f| f.judged(atol))
}

/// region_convergence's report: what the campaign's runs say, then the equilibrium
/// search's `part` (searched by this run, or by the shard that owned it).
pub fn region_report<M: Model>(ctx: &Context<M>, part: &EquilibriumPart) -> ClaimReport {
    let mut report = runs_report(ctx);
    part.apply(&mut report);
    // an asymptotic claim: runs outside at t_end bound no probability of it
    report.settle(0)
}

/// What the campaign's runs say about region convergence: `inconclusive` (or
/// `not_checked` with no run), the runs inside and outside at t_end, the outcome classes,
/// and for the farthest run outside the distance to Ω over time with its fitted decay law
/// and a figure.
fn runs_report<M: Model>(ctx: &Context<M>) -> ClaimReport {
    let (s, spec) = (ctx.scenario, ctx.spec);
    let sys = &s.system;
    let all = ctx.campaign();
    let runs = &all.records;
    let complete: Vec<usize> = (0..runs.len()).filter(|&k| runs[k].margins.complete).collect();
    let outside: Vec<usize> = complete.iter().copied().filter(|&k| runs[k].margins.region < 0.0).collect();
    let stopped: Vec<String> = runs
        .iter()
        .enumerate()
        .filter(|(_, r)| !r.margins.complete && !r.margins.truncated)
        .map(|(k, r)| format!("run {} ({})", k + 1, r.stop))
        .collect();
    let truncated = runs.iter().filter(|r| r.margins.truncated).count();
    let worst = complete.iter().map(|&k| runs[k].margins.region).fold(f64::INFINITY, f64::min);
    // a farthest distance within the integrator's tolerance of r_0 is on ∂Ω, not inside
    let on_boundary = complete.iter().filter(|&&k| (0.0..=s.sim.atol).contains(&runs[k].margins.region)).count();
    let mut lines = vec![format!(
        "an asymptotic claim: a run outside Ω at t_end may still enter, one inside may still leave; only an invariant set outside Ω (an equilibrium below) falsifies it. \
         Of {} runs, {} reached t_end: {} inside Ω there, {} outside{}; margin = r_0 − the farthest agent's distance from q_0 at t_end (m)",
        runs.len(),
        complete.len(),
        complete.len() - outside.len() - on_boundary,
        outside.len(),
        if on_boundary > 0 {
            format!(", {on_boundary} on ∂Ω (the farthest agent within the integrator's atol = {:.0e} m of it: not counted inside)", s.sim.atol)
        } else {
            String::new()
        }
    )];
    if !stopped.is_empty() {
        lines.push(format!("stopped before t_end: {}", stopped.join(", ")));
    }
    if truncated > 0 {
        lines.push(format!("{truncated} runs cut by the time limit"));
    }
    let mut figures = Vec::new();
    if let Some(&k) = outside.iter().min_by(|&&a, &&b| runs[a].margins.region.total_cmp(&runs[b].margins.region)) {
        // the run simulated again from its initial state (the same run: it reached t_end)
        let index = runs[k].index;
        let run =
            initial_of(s, spec, ctx.run.seed, index).map(|p| crate::sim::simulate_until(sys, &p, &s.sim, None, |_| {}));
        let distance = run.as_ref().map(|r| distance_to_region(sys, r)).unwrap_or_default();
        let fit = fit_tail(&distance, s.sim.atol);
        let who = if index == 0 { "the scenario's own run".to_string() } else { format!("run {} (sampled)", k + 1) };
        lines.push(format!(
            "farthest outside at t_end: {who}, {:.3e} m; {}",
            -runs[k].margins.region,
            fit.map(|f| f.describe()).unwrap_or_else(|| "too few samples for a decay fit".into())
        ));
        let file = "region_convergence_decay";
        figures.push(format!("{file}.png"));
        ctx.plot(WitnessPlot {
            file: file.into(),
            title: format!("region_convergence: distance to Ω of the farthest agent, {who}"),
            system: sys.clone(),
            view: View::Decay { distance, fit },
        });
    }
    ClaimReport {
        status: Status::Inconclusive,
        checked: runs.len(),
        worst: worst.is_finite().then_some(worst),
        threshold: Some(0.0),
        evaluations: runs.len(),
        note: Some(lines.join("; ")),
        time_limit_cut: all.cut(),
        figures,
        outcomes: classes(all, Property::RegionConvergence, spec),
        ..ClaimReport::new(
            Property::RegionConvergence,
            "simulation (scenario's initial state, then sampled initial conditions)",
        )
    }
}

/// What the equilibrium search adds to region_convergence's report: kept apart from the
/// runs' part so that a shard can search it and the merge combine the two.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EquilibriumPart {
    /// starts searched
    pub starts: usize,
    /// LM steps
    pub steps: usize,
    /// Clarabel statuses
    pub clarabel_statuses: std::collections::BTreeMap<String, usize>,
    /// equilibria that did not replay
    pub spurious: usize,
    /// whether the time limit cut the search
    pub time_limit_cut: bool,
    /// the note's sentences
    pub lines: Vec<String>,
    /// the witness file and its margin, if one replayed
    pub witness: Option<(String, f64)>,
    /// the witness's equilibrium proved in interval arithmetic, and what that shows
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub proof: Option<ProofRecord>,
}

impl EquilibriumPart {
    /// Add the search to `report` (the runs' part).
    pub fn apply(&self, report: &mut ClaimReport) {
        report.time_limit_cut |= self.time_limit_cut;
        for (k, v) in &self.clarabel_statuses {
            *report.clarabel_statuses.entry(k.clone()).or_insert(0) += v;
        }
        report.method.push_str(" + equilibrium search (constrained Levenberg–Marquardt, Clarabel QPs)");
        report.evaluations += self.steps;
        report.checked += self.starts;
        report.spurious += self.spurious;
        if let Some((w, margin)) = &self.witness {
            report.witness = Some(w.clone());
            report.first_counterexample_at = Some(report.checked);
            report.worst = Some(*margin);
            report.status = Status::Falsified;
            if let Some(p) = &self.proof {
                report.proved = true;
                report.proof = Some(p.clone());
            }
        }
        let note = report.note.take().unwrap_or_default();
        report.note = Some(format!("{note}. {}", self.lines.join(". ")));
    }
}

/// What a proved equilibrium shows about region_convergence: with the exact controller the
/// equilibrium's closed-loop state is a trajectory that keeps the agents outside for ever
/// (proofs/region-convergence.md §1), so the claim is falsified by a proved
/// counterexample; with the smooth potentials and a proved strict local minimum, from every
/// initial state of the proved basin when one is proved (§3, proofs/interval-arithmetic.md
/// §4), and only expected from an open set otherwise. With another
/// controller the proof shows the equilibrium of U only.
pub fn proof_record<M: crate::model::Dynamics>(
    sys: &crate::system::System<M>,
    pr: &crate::proof::EquilibriumProof,
) -> ProofRecord {
    let exact = exact_controller(sys);
    let at_rest = "with the exact controller, the closed-loop state at the equilibrium (z = 0, Θ̂ = Θ) is a trajectory on which these agents stay outside Ω for ever: region convergence fails from that initial condition";
    let conclusion = match (&pr.kind, exact, &pr.basin) {
        (_, false, _) => format!("with the {} controller this proves the equilibrium of U, not a trajectory of the closed loop", sys.law_name()),
        (Kind::LocalMinimum, true, Some(b)) => format!(
            "{at_rest}; and from every initial state whose positions lie within {:.3e} m of the equilibrium's orbit under the rotation about q_0 ({}), whose graph is the scenario's G and whose V_m exceeds U(q*) by less than {:.3e} (at the equilibrium's own positions: Σ|z|²/2 + θ̃ᵀΓ⁻¹θ̃/2 < {:.3e}), {} stay outside Ω for ever (the proved basin; machine-proved: U − U(q*) > {:.3e} on W's boundary and those agents outside Ω by at least {:.3e} m on W; by the written argument of proofs/region-convergence.md §3: V_m does not increase under the exact controller and the smooth potentials (17), so the positions never leave W)",
            b.radius,
            crate::proof::basin::BASIN_NORM,
            b.energy,
            b.energy,
            agents_list(&b.outside, pr.center.len()),
            b.energy,
            b.outside.iter().map(|o| o.1).fold(f64::INFINITY, f64::min)
        ),
        (Kind::LocalMinimum, true, None) => format!(
            "{at_rest}; a strict local minimum is expected to attract an open set of initial conditions, but no basin is proved ({})",
            pr.basin_unproved.as_deref().unwrap_or("not looked for: the potentials are not the smooth ones, under which V_m does not increase")
        ),
        (_, true, _) => at_rest.to_string(),
    };
    ProofRecord {
        statement: format!("{}; {conclusion}", pr.statement),
        equilibrium: Some(pr.clone()),
        ..ProofRecord::default()
    }
}

/// Whether a basin shows anything on `sys`: exact controller, smooth potentials (V_m ≤ V_m(0)).
fn basin_applies<M: crate::model::Dynamics>(sys: &crate::system::System<M>) -> bool {
    exact_controller(sys) && matches!(sys.pot.shape, crate::potential::Shape::Smooth { m } if m >= 2)
}

/// Look for a proved basin of a proved strict local minimum (proofs/interval-arithmetic.md §4).
fn look_for_basin<M: crate::model::Dynamics>(
    sys: &crate::system::System<M>,
    land: &crate::proof::field::Landscape,
    pr: &mut crate::proof::EquilibriumProof,
) {
    if pr.kind != Kind::LocalMinimum || !basin_applies(sys) {
        return;
    }
    match crate::proof::prove_basin(land, &pr.center, pr.radius, &pr.held) {
        Ok(b) => pr.basin = Some(b),
        Err(e) => pr.basin_unproved = Some(e),
    }
}

/// The agents named, 1-based.
fn agents_list(outside: &[(usize, f64)], n: usize) -> String {
    if outside.len() == n {
        return format!("all {n} agents");
    }
    let names = outside.iter().map(|o| (o.0 + 1).to_string()).collect::<Vec<_>>().join(", ");
    format!("agent(s) {names}")
}

/// Whether the loop runs the exact controller: a proved equilibrium is then a proved trajectory.
fn exact_controller<M: crate::model::Dynamics>(sys: &crate::system::System<M>) -> bool {
    sys.runs(crate::laws::Controller::Exact) || sys.runs(crate::laws::Controller::ExactSeeded)
}

/// The eigenvalue enclosures for a note: the three lowest and the highest.
fn enclosures(e: &[[f64; 2]]) -> String {
    let f = |x: &[f64; 2]| format!("[{:.6e}, {:.6e}]", x[0], x[1]);
    match e.len() {
        0 => "–".into(),
        1..=4 => e.iter().map(f).collect::<Vec<_>>().join(", "),
        n => format!("{}, … ({} in all), {}", e[..3].iter().map(f).collect::<Vec<_>>().join(", "), n, f(&e[n - 1])),
    }
}

/// Whether a witness's positions (relative to q_0) lie in its proof's box: free
/// coordinates within the radius, held ones at their value, up to the rounding of q − q_0.
fn in_box(p: &[[f64; 2]], pr: &crate::proof::EquilibriumProof, c: [f64; 2]) -> Result<()> {
    if p.len() != pr.center.len() {
        return Err(CorralError::invalid(
            "proof.center",
            format!("{} agents", pr.center.len()),
            format!("the proof's box must have the witness's {} agents", p.len()),
        ));
    }
    for (i, (q, b)) in p.iter().zip(&pr.center).enumerate() {
        for a in 0..2 {
            let held = pr.held.iter().any(|h| h.agent == i && h.axis == a);
            let slack = 8.0 * f64::EPSILON * (c[a].abs() + q[a].abs() + 1.0);
            let r = if held { 0.0 } else { pr.radius };
            if (q[a] - b[a]).abs() > r + slack {
                return Err(CorralError::invalid(
                    format!("state.q[{i}][0][{a}]"),
                    format!("{}", q[a] + c[a]),
                    format!(
                        "the position must lie in the proof's box (proof.center {} ± {:e} relative to q_0): it lies outside the proof's box",
                        b[a], r
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// The largest relative residual max_i |g_i| / (the largest sum of |terms| of one g_i) at
/// which corral calls a configuration an equilibrium in floating point, whatever the spec
/// says: a spec's `equilibria.tol` may make the search stricter, never looser (with
/// `tol = 1` a configuration that drifts a metre in 20 s would be a "counterexample").
pub const EQUILIBRIUM_RESIDUAL: f64 = 1e-9;

/// The largest drift of the closed loop from an equilibrium's closed-loop state over the
/// horizon, relative to r_0, for it to count as stationary.
pub const EQUILIBRIUM_DRIFT: f64 = 1e-6;

/// The residual an equilibrium must reach: the spec's tolerance, or corral's own if that is
/// stricter.
pub fn accepted_residual(spec: &PropertySpec) -> f64 {
    spec.equilibria.tol.min(EQUILIBRIUM_RESIDUAL)
}

/// The largest distance of an agent from its equilibrium position (relative to q_0) along
/// `run` (m).
fn drift_from<M: crate::model::Dynamics>(sys: &crate::system::System<M>, p: &[[f64; 2]], run: &crate::sim::Run) -> f64 {
    let l = sys.layout();
    let mut drift = 0.0f64;
    for smp in &run.samples {
        let c = sys.region.centre(smp.point.t);
        for (i, q) in p.iter().enumerate() {
            let x = smp.point.x[l.pos(i)];
            drift = drift.max(crate::geometry::dist([x[0] - c[0], x[1] - c[1]], *q));
        }
    }
    drift
}

fn replay_equilibrium<M: Model>(s: &Scenario<M>, w: &Witness, ev: &EquilibriumEvidence) -> Result<Replay> {
    // the configuration is an equilibrium again, of the same kind, and the closed loop
    // re-simulated at tighter tolerances keeps an agent outside at t_end
    let sys = &s.system;
    w.expect_threshold(0.0, "claim (a margin against 0)")?;
    let pt = w.point(sys)?;
    let l = sys.layout();
    let c = sys.region.centre(pt.t);
    let p: Vec<[f64; 2]> = (0..sys.n).map(|i| [pt.x[l.pos(i)][0] - c[0], pt.x[l.pos(i)][1] - c[1]]).collect();
    // a proof is re-proved from its box and slice alone, and must contain the witness
    let (proved, proof_detail) = match &w.proof {
        None => (false, String::new()),
        Some(pr) => {
            in_box(&p, pr, c)?;
            let land = crate::proof::landscape(sys);
            match crate::proof::verify(&land, &pr.center, pr.radius, &pr.held) {
                Ok(again) if again.kind == pr.kind => match &pr.basin {
                    None => (true, format!("; proved again in interval arithmetic: {}", again.statement)),
                    // a basin shows something only where V_m does not increase
                    Some(_) if !basin_applies(sys) => (
                        false,
                        "; the witness carries a basin, which needs the exact controller and the smooth potentials (V_m non-increasing); this scenario has neither or only one".to_string(),
                    ),
                    // a basin is re-proved at the witness's radius and weight: every number recomputed
                    Some(b) => match crate::proof::verify_basin(&land, &pr.center, pr.radius, &pr.held, b.radius, b.kappa) {
                        Ok(nb) if b.energy.is_nan() || b.energy > nb.energy || b.outside != nb.outside => (
                            false,
                            format!(
                                "; the witness's basin claims more than is proved again (energy {:e} against {:e}, outside agents {:?} against {:?})",
                                b.energy, nb.energy, b.outside, nb.outside
                            ),
                        ),
                        Ok(nb) => (
                            true,
                            format!(
                                "; proved again in interval arithmetic: {}; the basin of radius {:.3e} m proved again (U − U(q*) > {:.3e} on its boundary)",
                                again.statement, nb.radius, nb.energy
                            ),
                        ),
                        Err(e) => (false, format!("; the basin of radius {:e} m does not check again: {e}", b.radius)),
                    },
                },
                Ok(again) => (false, format!("; the proof gives {:?}, the witness says {:?}", again.kind, pr.kind)),
                Err(e) => (false, format!("; the proof does not check again: {e}")),
            }
        }
    };
    let again = classify(sys, &p);
    let mut set = s.sim.clone();
    set.rtol *= 0.01;
    set.atol *= 0.01;
    let (g, run) = simulate_margins(sys, &pt, &set, 0.0, None)?;
    // an equilibrium to corral's own tolerance, whatever the spec's (which may only be
    // stricter), or a proved one; and the closed loop stays at it over the horizon
    let tol = accepted_residual(&w.spec);
    let stationary = again.relative_residual <= tol || proved;
    let drift = drift_from(sys, &p, &run);
    let still = drift <= EQUILIBRIUM_DRIFT * sys.pot.r0;
    let same = again.kind == ev.equilibrium.kind && stationary;
    let proof_ok = w.proof.is_none() || proved;
    let mut detail = format!("{}{proof_detail}", again.describe());
    if !stationary {
        detail.push_str(&format!(
            "; not an equilibrium: relative residual {:.2e} above {tol:.0e} (corral's own tolerance, or the spec's if stricter)",
            again.relative_residual
        ));
    }
    if !still {
        detail.push_str(&format!(
            "; the closed loop from it drifts {drift:.3e} m over the horizon, above {:.0e}·r_0: not stationary",
            EQUILIBRIUM_DRIFT
        ));
    }
    Ok(Replay {
        confirmed: same && still && g.region < 0.0 && proof_ok,
        margin: g.region,
        error: again.relative_residual,
        detail: Some(detail),
        cut: false,
        proved,
    })
}

/// Starting configurations (positions relative to q_0) for the equilibrium search: the
/// scenario's formation, then formations drawn as for the trajectory claims and
/// formations contracted towards q_0 with jitter.
pub fn starts<M: Model>(s: &Scenario<M>, spec: &PropertySpec, seed: u64) -> Vec<Vec<[f64; 2]>> {
    let sys = &s.system;
    let l = sys.layout();
    let c0 = sys.region.centre(s.initial.t);
    let rel = |x: &[[f64; 2]]| -> Vec<[f64; 2]> {
        (0..sys.n).map(|i| [x[l.pos(i)][0] - c0[0], x[l.pos(i)][1] - c0[1]]).collect()
    };
    let dom = &spec.domain;
    let mut starts = vec![rel(&s.initial.x)];
    for k in 1..spec.equilibria.starts.max(1) {
        let mut rng = SplitMix::stream(seed ^ 0xE0, k as u64);
        if k % 2 == 1 {
            if let Some(p) = draw_initial(sys, &s.initial, dom, &mut rng) {
                starts.push(rel(&p.x));
            }
        } else {
            let f = rng.range(0.5, 1.0);
            let p: Vec<[f64; 2]> = starts[0]
                .iter()
                .map(|q| [f * q[0] + rng.range(-dom.jitter, dom.jitter), f * q[1] + rng.range(-dom.jitter, dom.jitter)])
                .collect();
            starts.push(p);
        }
    }
    starts
}

/// The equilibrium search for region_convergence: every start searched, each equilibrium
/// found classified, simulated from its closed-loop state, and the first one that replays
/// written as `counterexamples/region_convergence_equilibrium.json`.
pub fn search_equilibria<M: Model>(ctx: &Context<M>) -> Result<EquilibriumPart> {
    let (s, spec, run, progress) = (ctx.scenario, ctx.spec, ctx.run, ctx.progress);
    let sys = &s.system;
    let start = Instant::now();
    // corral's own tolerance unless the spec's is stricter
    let set = &crate::certify::spec::EqSettings { tol: accepted_residual(spec), ..spec.equilibria.clone() };
    let starts = starts(s, spec, run.seed);
    let mut outcomes: Vec<Outcome> = Vec::new();
    for chunk in starts.chunks(4) {
        if elapsed_over(&start, run.time_limit) {
            break;
        }
        outcomes.extend(chunk.par_iter().map(|p| search(sys, p, set)).collect::<Vec<_>>());
        progress("equilibria", outcomes.len(), starts.len());
    }
    let mut part = EquilibriumPart {
        starts: outcomes.len(),
        steps: outcomes.iter().map(|o| o.steps).sum(),
        clarabel_statuses: Default::default(),
        spurious: 0,
        time_limit_cut: outcomes.len() < starts.len(),
        lines: Vec::new(),
        witness: None,
        proof: None,
    };
    let steps = part.steps;
    for o in &outcomes {
        for (k, v) in &o.statuses {
            *part.clarabel_statuses.entry(k.clone()).or_insert(0) += v;
        }
    }
    let rejected = outcomes.iter().filter(|o| o.rejected.is_some()).count();
    let best = outcomes.iter().map(|o| o.best_relative_residual).fold(f64::INFINITY, f64::min);
    // distinct equilibria (by energy: rotations of one are the same)
    let mut found: Vec<Equilibrium> = Vec::new();
    for eq in outcomes.iter().filter_map(|o| o.found.clone()) {
        if !found.iter().any(|f| (f.energy - eq.energy).abs() <= 1e-9 * (1.0 + eq.energy.abs())) {
            found.push(eq);
        }
    }
    // local minima first: they are counterexamples on an open set
    found.sort_by_key(|f| !f.attracts_open_set());
    let mut lines = vec![format!(
        "equilibrium search: {} starts ({} rejected), {steps} LM steps, {} distinct equilibria with an agent outside Ω; smallest relative residual reached {best:.1e}",
        outcomes.len(),
        rejected,
        found.len()
    )];
    let mut eq_witness: Option<(String, f64)> = None;
    for eq in found.iter().take(3) {
        let sys_eq = system_for(sys, &eq.positions);
        let pt = closed_loop_state(&sys_eq, &eq.positions, 0.0);
        let st = stationarity(&sys_eq, &eq.positions, &pt, &s.sim);
        lines.push(format!(
            "{}; from its closed-loop state (z = 0, Θ̂ = Θ) the agents stay within {:.1e} m of it over {} s ({})",
            eq.describe(),
            st.max_drift,
            st.horizon,
            st.stop
        ));
        if eq_witness.is_some() {
            continue;
        }
        let s_eq = s.with_initial(&pt)?;
        let margin = -eq.outside.iter().map(|o| o.1).fold(0.0, f64::max);
        let state = StateFile::from_point(&sys_eq, &pt);
        let mut w = Witness::new(Property::RegionConvergence, &s_eq, spec, state, margin, 0.0, "equilibrium search")?;
        w.equilibrium = Some(EquilibriumEvidence { equilibrium: eq.clone(), stationarity: st });
        // the proof in interval arithmetic (proofs/interval-arithmetic.md)
        let land = crate::proof::landscape(&sys_eq);
        let proved = crate::proof::prove(&land, &eq.positions);
        let record = match proved {
            Ok(mut pr) => {
                look_for_basin(sys, &land, &mut pr);
                let record = proof_record(sys, &pr);
                lines.push(format!(
                    "proved in interval arithmetic: {}; the reduced Hessian's Gershgorin intervals {} (the discs of QᵀHQ, Q the floating-point eigenvectors: every eigenvalue of QᵀHQ lies in their union, and the congruence keeps H's inertia; widest entry of its enclosure {:.1e}), Krawczyk contraction {:.3}, the zero within {:.1e} m of the box's centre",
                    record.statement,
                    enclosures(&pr.eigenvalues),
                    pr.hessian_width,
                    pr.contraction,
                    pr.zero_within
                ));
                w.proof = Some(pr);
                Some(record)
            }
            Err(e) => {
                lines.push(format!("not proved in interval arithmetic: {e}"));
                None
            }
        };
        let again = RegionConvergence::replay(&s_eq, &w)?;
        if again.confirmed {
            // the claim is falsified by a proved counterexample only with the exact controller
            part.proof = record.filter(|_| again.proved && exact_controller(sys));
            w.recheck = [again.margin, again.error];
            let stem = "region_convergence_equilibrium";
            eq_witness = Some((w.write(&run.out, stem)?, w.margin));
            ctx.plot(WitnessPlot {
                file: format!("counterexamples/{stem}"),
                title: w.state_title(),
                system: sys_eq.clone(),
                view: View::State(pt),
            });
        } else {
            part.spurious += 1;
        }
    }
    if let Some((w, _)) = &eq_witness {
        lines.push(format!(
            "equilibrium witness (the first that replays, local minima first): [{w}]({w}); the report's margin is its r_0 − farthest distance from q_0"
        ));
    }
    part.lines = lines;
    part.witness = eq_witness;
    Ok(part)
}
