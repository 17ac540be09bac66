//! The pointwise claims — pair cancellation (20)–(21), the Lyapunov identity (17) and
//! V̇_m ≤ 0 — searched over admissible states: the search samples them, then climbs from
//! the worst with SCP; a candidate is re-checked by finite differences of V_m with dense
//! Jacobians ([`recheck_v_dot`]) before it is reported.

use crate::certify::claim::Claim;
use crate::certify::context::Context;
use crate::certify::progress::elapsed_over;
use crate::certify::report::verdict::{refuted_words, undefined_words, ClaimReport, Status};
use crate::certify::report::witness::{Replay, View, Witness, WitnessPlot};
use crate::certify::search::pointwise::{draw_in_domain, in_domain, recheck_v_dot, run_scp, violation, Pointwise};
use crate::certify::search::sampling::{self, SplitMix};
use crate::certify::search::scp;
use crate::error::Result;
use crate::io::StateFile;
use crate::model::Model;
use crate::point::Point;
use crate::scenario::Scenario;
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::time::Instant;

/// `pair_cancellation`: Σ_i g_i = Σ_i ∇P_{i,0}, the pair terms cancel ((20)–(21)).
pub struct PairCancellation;
/// `lyapunov_identity`: V̇_m computed from V_m equals (17).
pub struct LyapunovIdentity;
/// `lyapunov_decrease`: V̇_m ≤ 0.
pub struct LyapunovDecrease;

macro_rules! pointwise_claim {
    ($t:ty, $claim:expr) => {
        impl Claim for $t {
            fn search<M: Model>(ctx: &Context<M>) -> Result<ClaimReport> {
                search_pointwise(ctx, $claim)
            }
            fn replay<M: Model>(s: &Scenario<M>, w: &Witness) -> Result<Replay> {
                let claim = $claim;
                let threshold = claim.threshold(&w.spec);
                w.expect_threshold(threshold, claim.tolerance_field())?;
                let pt = w.point(&s.system)?;
                in_domain(&s.system, &w.spec, &pt)?;
                let (v, err) = recheck_v_dot(&s.system, claim, &pt);
                Ok(Replay::of(threshold - v, err))
            }
        }
    };
}
pointwise_claim!(PairCancellation, Pointwise::Cancellation);
pointwise_claim!(LyapunovIdentity, Pointwise::Identity);
pointwise_claim!(LyapunovDecrease, Pointwise::Decrease);

/// At most this many candidates of one claim are re-checked (worst first): a violation
/// seen in floating point and not re-checked decides nothing.
const RECHECK_MAX: usize = 64;

/// Search one pointwise claim: sampling, then SCP from the worst samples. A state where the
/// claim's quantity is not finite (outside the plant's domain, an overflow) is counted
/// apart, never as a check; a candidate counts only once the independent re-check confirms
/// it, and one it refutes leaves the worst margin.
fn search_pointwise<M: Model>(ctx: &Context<M>, claim: Pointwise) -> Result<ClaimReport> {
    let (s, spec, run, progress) = (ctx.scenario, ctx.spec, ctx.run, ctx.progress);
    let sys = &s.system;
    let layout = sys.layout();
    let start = Instant::now();
    let dom = &spec.domain;
    let threshold = claim.threshold(spec);
    let n_samples = if claim.smooth() { run.budget / 2 } else { run.budget }.max(1);
    // sampling: stream k of the seed for draw k, whatever the thread count
    let chunk = 64;
    let mut samples: Vec<(usize, Vec<f64>, f64)> = Vec::new();
    let mut undefined = 0usize;
    let mut first_hit: Option<usize> = None;
    let mut k0 = 0;
    while k0 < n_samples && !elapsed_over(&start, run.time_limit) {
        let k1 = (k0 + chunk).min(n_samples);
        let got: Vec<Option<(usize, Vec<f64>, f64)>> = (k0..k1)
            .into_par_iter()
            .map(|k| {
                let mut rng = SplitMix::stream(run.seed ^ claim.name().len() as u64, k as u64);
                let pt = draw_in_domain(sys, spec, &s.initial, &mut rng)?;
                let v = violation(sys, claim, &pt);
                Some((k, pt.to_decision(), v))
            })
            .collect();
        for (k, x, v) in got.into_iter().flatten() {
            if !v.is_finite() {
                undefined += 1;
                continue;
            }
            if first_hit.is_none() && v > threshold {
                first_hit = Some(k + 1);
            }
            samples.push((k, x, v));
        }
        progress(claim.name(), k1, run.budget);
        k0 = k1;
    }
    let mut evaluations = k0;
    let mut statuses = BTreeMap::new();
    // the violating samples, worst first (ties broken by draw index: the same for any
    // thread count)
    let mut hits: Vec<&(usize, Vec<f64>, f64)> = samples.iter().filter(|s| s.2 > threshold).collect();
    hits.sort_by(|a, b| b.2.total_cmp(&a.2).then(a.0.cmp(&b.0)));
    let mut candidates: Vec<(Vec<f64>, f64, &'static str, usize)> =
        hits.iter().map(|s| (s.1.clone(), s.2, "sampling", first_hit.unwrap_or(s.0 + 1))).collect();
    // the worst of what no re-check refuted: the states at or below the threshold here, a
    // confirmed candidate's value below
    let mut worst = samples.iter().map(|s| s.2).filter(|&v| v <= threshold).fold(f64::NEG_INFINITY, f64::max);
    let mut checked = samples.len();
    let sampled = samples.len();
    let mut methods = vec!["sampling"];
    // SCP from the worst samples
    let want_scp = claim.smooth() && candidates.is_empty() && !samples.is_empty();
    let time_up = elapsed_over(&start, run.time_limit);
    let time_limit_cut = k0 < n_samples || (want_scp && time_up);
    if want_scp && !time_up {
        methods.push("scp");
        let mut order: Vec<usize> = (0..samples.len()).collect();
        order.sort_by(|&a, &b| samples[b].2.total_cmp(&samples[a].2).then(a.cmp(&b)));
        let restarts: Vec<usize> = order.into_iter().take(spec.scp.restarts).collect();
        let per = (run.budget.saturating_sub(evaluations)) / restarts.len().max(1);
        let settings = scp::ScpSettings::from_spec(&spec.scp, 1, 1e-7);
        let results: Vec<scp::ScpResult> = restarts
            .par_iter()
            .map(|&r| run_scp(sys, spec, claim, samples[r].1.clone(), &settings, per, threshold))
            .collect();
        for res in &results {
            evaluations += res.evaluations;
            checked += 1;
            for (k, v) in &res.statuses {
                *statuses.entry(k.clone()).or_insert(0) += v;
            }
            if res.value > threshold {
                candidates.push((
                    res.x.clone(),
                    res.value,
                    "scp",
                    res.first_hit.map(|h| h + samples.len()).unwrap_or(evaluations),
                ));
            } else {
                worst = worst.max(res.value);
            }
        }
        progress(claim.name(), run.budget, run.budget);
    }
    // independent re-check, worst candidate first: the witness is the worst that survives
    candidates.sort_by(|a, b| b.1.total_cmp(&a.1));
    let unrechecked = candidates.len().saturating_sub(RECHECK_MAX);
    let mut spurious = 0;
    let mut witness = None;
    let mut first = None;
    for (x, v, method, at) in candidates.into_iter().take(RECHECK_MAX) {
        let pt = Point::from_decision(layout, &x);
        let (rv, err) = recheck_v_dot(sys, claim, &pt);
        if rv - err > threshold && sampling::admissible(sys, &pt.x, dom.eps) {
            let state = StateFile::from_point(sys, &pt);
            let mut w = Witness::new(claim.property(), s, spec, state, threshold - v, threshold, method)?;
            w.recheck = [threshold - rv, err];
            witness = Some(w.write(&run.out, claim.name())?);
            ctx.plot(WitnessPlot {
                file: format!("counterexamples/{}", claim.name()),
                title: w.state_title(),
                system: sys.clone(),
                view: View::State(pt),
            });
            first = Some(at);
            worst = v;
            break;
        }
        spurious += 1;
    }
    // a violation seen in floating point that no re-check looked at decides nothing
    let status = match (&witness, unrechecked) {
        (Some(_), _) => Status::Falsified,
        (None, 0) => Status::Holds,
        (None, _) => Status::Inconclusive,
    };
    let note = match claim {
        Pointwise::Identity | Pointwise::Decrease if sys.pot.shape == crate::potential::Shape::Paper => Some(format!(
            "searched at least {} m from the switching surfaces, where the paper's potentials are smooth; the jumps across them are the continuity claim",
            spec.domain.switching_margin
        )),
        _ => None,
    };
    let what = match claim {
        Pointwise::Identity => "tolerance − |V̇_m − (17)| / (1 + Σ|terms of (17)|)",
        Pointwise::Decrease => "tolerance − V̇_m / (1 + Σ|terms of (17)|)",
        Pointwise::Cancellation => "tolerance − |Σ g_i − Σ ∇P_i0| / (1 + Σ|g_i|)",
    };
    let mut note = match note {
        Some(n) => format!("margin = {what}; {n}"),
        None => format!("margin = {what}"),
    };
    note.push_str(&undefined_words(
        undefined,
        undefined + sampled,
        "states",
        "the claim's quantity is not finite there: outside the plant's domain or an overflow",
    ));
    if witness.is_none() {
        note.push_str(&refuted_words(
            spurious,
            "states above the tolerance in floating point",
            "the independent re-check (finite differences of V_m)",
        ));
    }
    if unrechecked > 0 {
        note.push_str(&format!(
            "; {unrechecked} more states above the tolerance were not re-checked (at most {RECHECK_MAX} are): inconclusive"
        ));
    }
    let note = Some(note);
    Ok(ClaimReport {
        status,
        checked,
        worst: worst.is_finite().then_some(threshold - worst),
        threshold: Some(threshold),
        witness,
        evaluations,
        first_counterexample_at: first,
        clarabel_statuses: statuses,
        spurious,
        note,
        time_limit_cut,
        ..ClaimReport::new(claim.property(), methods.join("+"))
    }
    .settle(sampled))
}
