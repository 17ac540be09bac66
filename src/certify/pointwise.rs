//! The pointwise claims — pair cancellation (20)–(21), the Lyapunov identity (17) and
//! V̇_m ≤ 0 — as functions of a state: each returns a violation (> threshold means
//! falsified) over any scalar, so that SCP can take exact gradients. The search samples
//! admissible states, then climbs from the worst with SCP; a candidate is re-checked by
//! finite differences of V_m with dense Jacobians before it is reported.

use super::property::{Claim, Kind, Property};
use super::report::{ClaimReport, Group};
use super::sampling::{self, SplitMix};
use super::spec::PropertySpec;
use super::witness::{Replay, View, Witness, WitnessPlot};
use super::{elapsed_over, scp, Context};
use crate::error::Result;
use crate::io::StateFile;
use crate::lyapunov;
use crate::model::Dynamics;
use crate::model::Model;
use crate::point::Point;
use crate::scalar::{v2, Scalar};
use crate::scenario::Scenario;
use crate::system::{JacobianMode, System};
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
            const KIND: Kind = Kind::Pointwise;
            const GROUP: Group = Group::ProofStep;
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

/// Which pointwise claim.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pointwise {
    /// |V̇ − V̇_claimed| / scale
    Identity,
    /// V̇ / scale
    Decrease,
    /// |Σ g − Σ ∇P_0| / (1 + Σ|g|)
    Cancellation,
}

impl Pointwise {
    /// The property name.
    pub fn name(&self) -> &'static str {
        self.property().name()
    }
    /// The property.
    pub fn property(&self) -> Property {
        match self {
            Pointwise::Identity => Property::LyapunovIdentity,
            Pointwise::Decrease => Property::LyapunovDecrease,
            Pointwise::Cancellation => Property::PairCancellation,
        }
    }
    /// The spec's field that holds the threshold.
    pub fn tolerance_field(&self) -> &'static str {
        match self {
            Pointwise::Identity => "tolerances.identity",
            Pointwise::Decrease => "tolerances.decrease",
            Pointwise::Cancellation => "tolerances.cancellation",
        }
    }
    /// The threshold of the claim in a spec.
    pub fn threshold(&self, spec: &PropertySpec) -> f64 {
        match self {
            Pointwise::Identity => spec.tolerances.identity,
            Pointwise::Decrease => spec.tolerances.decrease,
            Pointwise::Cancellation => spec.tolerances.cancellation,
        }
    }
    /// Whether gradients pay (the cancellation is exact algebra: sampling only).
    pub fn smooth(&self) -> bool {
        !matches!(self, Pointwise::Cancellation)
    }
}

/// The violation of a claim at a point.
pub fn violation<M: Dynamics, D: Scalar>(sys: &System<M>, claim: Pointwise, pt: &Point<D>) -> D {
    let st = sys.structure(&pt.x);
    match claim {
        Pointwise::Identity => {
            let (vd, cl, sc) = lyapunov::v_dot_parts(sys, &st, pt);
            (vd - cl).abs() / sc
        }
        Pointwise::Decrease => {
            let (vd, _, sc) = lyapunov::v_dot_parts(sys, &st, pt);
            vd / sc
        }
        Pointwise::Cancellation => {
            let c = sys.region.centre(pt.t);
            let g = crate::field::gradient(sys, &st.inter, &pt.x, c);
            let l = sys.layout();
            let mut s = v2::zero::<D>();
            let mut scale = D::one();
            for i in 0..sys.n {
                let t = sys.pot.target_grad(i, v2::sub(pt.x[l.pos(i)], c));
                s = v2::add(s, v2::sub(g[i], t));
                scale += g[i][0].abs() + g[i][1].abs();
            }
            (s[0].abs() + s[1].abs()) / scale
        }
    }
}

/// Value and exact gradient (forward mode, one dual evaluation per coordinate).
pub fn value_and_gradient<M: Dynamics>(sys: &System<M>, claim: Pointwise, x: &[f64]) -> (f64, Vec<f64>) {
    let mut g = vec![0.0; x.len()];
    let mut v = f64::NAN;
    for j in 0..x.len() {
        let xd: Vec<crate::scalar::L1> =
            x.iter().enumerate().map(|(k, &a)| f64::seed(a, if k == j { 1.0 } else { 0.0 })).collect();
        let (re, eps) = f64::split(violation(sys, claim, &Point::from_decision(sys.layout(), &xd)));
        v = re;
        g[j] = eps;
    }
    (v, g)
}

/// The independent re-check of a V̇ claim: V̇ by Richardson-extrapolated central finite
/// differences of V_m along the true field, with dense Jacobian products (no colouring,
/// no AD of V_m), against (17). Returns (violation, its error bound).
pub fn recheck_v_dot<M: Dynamics + Clone>(sys: &System<M>, claim: Pointwise, pt: &Point<f64>) -> (f64, f64) {
    let mut dense = sys.clone();
    dense.jacobian = JacobianMode::Dense;
    let st = dense.structure(&pt.x);
    let c = crate::controller::control(&dense, &st, pt);
    let field = lyapunov::closed_loop_field(&dense, pt, &c);
    let terms = lyapunov::claimed_terms(&dense, &c);
    let claimed = -terms.iter().sum::<f64>();
    let scale = 1.0 + terms.iter().sum::<f64>();
    let norm =
        field.x.iter().map(|q| q[0].abs() + q[1].abs()).chain(field.th.iter().map(|a| a.abs())).fold(1.0, f64::max);
    let at = |s: f64| {
        let q = Point {
            t: pt.t + s,
            x: pt.x.iter().zip(&field.x).map(|(a, b)| [a[0] + s * b[0], a[1] + s * b[1]]).collect(),
            th: pt.th.iter().zip(&field.th).map(|(a, b)| a + s * b).collect(),
        };
        lyapunov::lyapunov(&dense, &st, &q)
    };
    let h = 1e-4 / norm;
    let (vp, vm, vp2, vm2) = (at(h), at(-h), at(h / 2.0), at(-h / 2.0));
    let (d1, d2) = ((vp - vm) / (2.0 * h), (vp2 - vm2) / (h));
    let rich = (4.0 * d2 - d1) / 3.0;
    // error bound: the truncation estimate |d2 − d1|, the rounding of the differences (each
    // V_m taken as accurate to 1e-12 of the largest |V_m|: then rich errs by at most
    // 3·1e-12·|V|/h), and a floor
    let v_max = vp.abs().max(vm.abs()).max(vp2.abs()).max(vm2.abs());
    let err = (d2 - d1).abs() + 3e-12 * v_max / h + 1e-10 * scale;
    let v = match claim {
        Pointwise::Identity => (rich - claimed).abs() / scale,
        Pointwise::Decrease => rich / scale,
        Pointwise::Cancellation => violation(&dense, claim, pt),
    };
    (v, err / scale)
}

/// Refuse a state outside the claim's domain: every pair farther than the spec's ε,
/// neighbours closer than R − ε, and with the paper's potentials at least the switching
/// margin from the switching surfaces (where they are smooth enough for (17)).
fn in_domain<M: Dynamics>(sys: &System<M>, spec: &PropertySpec, pt: &Point<f64>) -> Result<()> {
    let eps = spec.domain.eps;
    if !sampling::admissible(sys, &pt.x, eps) {
        return Err(crate::error::CorralError::invalid(
            "state.q",
            "the positions",
            format!("are not admissible: some pair is within ε = {eps} m of another agent, or a neighbour pair within ε of R"),
        ));
    }
    if !margin_ok(sys, spec, pt) {
        return Err(crate::error::CorralError::invalid(
            "state.q",
            format!("{:.3e} m from a switching surface", sampling::distance_to_switching(sys, pt)),
            format!(
                "must be at least domain.switching_margin = {} m from the switching surfaces with the paper's potentials",
                spec.domain.switching_margin
            ),
        ));
    }
    Ok(())
}

pub(crate) fn margin_ok<M: Dynamics>(sys: &System<M>, spec: &PropertySpec, pt: &Point<f64>) -> bool {
    matches!(sys.pot.shape, crate::potential::Shape::Smooth { .. })
        || sampling::distance_to_switching(sys, pt) > spec.domain.switching_margin
}

/// Search one pointwise claim: sampling, then SCP from the worst samples.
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
    let mut first_hit: Option<usize> = None;
    let mut k0 = 0;
    while k0 < n_samples && !elapsed_over(&start, run.time_limit) {
        let k1 = (k0 + chunk).min(n_samples);
        let got: Vec<Option<(usize, Vec<f64>, f64)>> = (k0..k1)
            .into_par_iter()
            .map(|k| {
                let mut rng = SplitMix::stream(run.seed ^ claim.name().len() as u64, k as u64);
                let pt = sampling::draw(sys, &s.initial, dom, &mut rng)?;
                if !margin_ok(sys, spec, &pt) {
                    return None;
                }
                let v = violation(sys, claim, &pt);
                Some((k, pt.to_decision(), v))
            })
            .collect();
        for (k, x, v) in got.into_iter().flatten() {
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
    // the three worst violating samples (ties broken by draw index: the same for any
    // thread count)
    let mut hits: Vec<&(usize, Vec<f64>, f64)> = samples.iter().filter(|s| s.2 > threshold).collect();
    hits.sort_by(|a, b| b.2.total_cmp(&a.2).then(a.0.cmp(&b.0)));
    let mut candidates: Vec<(Vec<f64>, f64, &'static str, usize)> =
        hits.iter().take(3).map(|s| (s.1.clone(), s.2, "sampling", first_hit.unwrap_or(s.0 + 1))).collect();
    let mut worst = samples.iter().map(|s| s.2).fold(f64::NEG_INFINITY, f64::max);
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
            worst = worst.max(res.value);
            if res.value > threshold {
                candidates.push((
                    res.x.clone(),
                    res.value,
                    "scp",
                    res.first_hit.map(|h| h + samples.len()).unwrap_or(evaluations),
                ));
            }
        }
        progress(claim.name(), run.budget, run.budget);
    }
    // independent re-check, worst candidate first: the witness is the worst that survives
    candidates.sort_by(|a, b| b.1.total_cmp(&a.1));
    let mut spurious = 0;
    let mut witness = None;
    let mut first = None;
    for (x, v, method, at) in candidates {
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
            break;
        }
        spurious += 1;
    }
    let status = ClaimReport::status_from_witness(&witness);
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
    let note = Some(match note {
        Some(n) => format!("margin = {what}; {n}"),
        None => format!("margin = {what}"),
    });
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

/// SCP on a pointwise claim from x0, within the spec's domain: the box, the pair cones and
/// linearisations, the switching-surface margin and sides.
pub(crate) fn run_scp<M: Dynamics>(
    sys: &System<M>,
    spec: &PropertySpec,
    claim: Pointwise,
    x0: Vec<f64>,
    settings: &scp::ScpSettings,
    budget: usize,
    threshold: f64,
) -> scp::ScpResult {
    let eps = spec.domain.eps;
    let layout = sys.layout();
    let value = |x: &[f64]| violation(sys, claim, &Point::from_decision(layout, x));
    let grad = |x: &[f64]| value_and_gradient(sys, claim, x);
    let cons = |x: &[f64]| domain_constraints(sys, spec, x);
    let feas = |x: &[f64]| {
        let pt = Point::from_decision(layout, x);
        in_box(sys, spec, &x0, x)
            && sampling::admissible(sys, &pt.x, eps)
            && margin_ok(sys, spec, &pt)
            && same_sides(sys, &x0, x)
    };
    scp::maximise(x0.clone(), &value, &grad, &cons, &feas, settings, budget, threshold)
}

/// Whether every agent stays on its side of ∂Ω and of r for every pair (the switching
/// surfaces are not crossed by an SCP step: across them the gradient means nothing).
fn same_sides<M: Dynamics>(sys: &System<M>, x0: &[f64], x: &[f64]) -> bool {
    let l = sys.layout();
    let (a, b) = (Point::from_decision(l, x0), Point::from_decision(l, x));
    let side = |p: &Point<f64>, i: usize, j: Option<usize>| {
        let q = p.x[l.pos(i)];
        let (c, rho) = match j {
            Some(j) => (p.x[l.pos(j)], sys.pot.r),
            None => (sys.region.centre(p.t), sys.pot.r0),
        };
        crate::geometry::dist(q, c) < rho
    };
    (0..sys.n).all(|i| {
        side(&a, i, None) == side(&b, i, None) && (i + 1..sys.n).all(|j| side(&a, i, Some(j)) == side(&b, i, Some(j)))
    })
}

/// The box of the search around its start: t in t_range, positions within the jitter and
/// offset of where they started, higher states and estimates within their ranges.
fn box_bounds<M: Dynamics>(sys: &System<M>, spec: &PropertySpec, x0: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let d = &spec.domain;
    let layout = sys.layout();
    let mut lo = vec![0.0; x0.len()];
    let mut hi = vec![0.0; x0.len()];
    lo[0] = d.t_range[0];
    hi[0] = d.t_range[1];
    for i in 0..layout.n {
        for k in 1..=layout.m {
            for c in 0..2 {
                let j = layout.decision_q(i, k, c);
                let (l, h) = if k == 1 {
                    (x0[j] - 2.0 * d.jitter - 1.0, x0[j] + 2.0 * d.jitter + 1.0)
                } else {
                    (-d.higher, d.higher)
                };
                lo[j] = l;
                hi[j] = h;
            }
        }
    }
    for (l, th) in sys.theta.iter().enumerate() {
        lo[layout.decision_theta(l)] = th - d.estimate;
        hi[layout.decision_theta(l)] = th + d.estimate;
    }
    (lo, hi)
}

fn in_box<M: Dynamics>(sys: &System<M>, spec: &PropertySpec, x0: &[f64], x: &[f64]) -> bool {
    let (lo, hi) = box_bounds(sys, spec, x0);
    x.iter().zip(lo.iter().zip(&hi)).all(|(v, (l, h))| *v >= *l - 1e-12 && *v <= *h + 1e-12)
}

/// The convex subproblem's constraints at x: the box, neighbour pairs closer than R − ε
/// as second-order cones, all pairs farther than ε linearised.
fn domain_constraints<M: Dynamics>(sys: &System<M>, spec: &PropertySpec, x: &[f64]) -> scp::Convex {
    let mut c = scp::Convex::default();
    let (lo, hi) = box_bounds(sys, spec, x);
    for j in 0..x.len() {
        c.bound(j, lo[j] - x[j], hi[j] - x[j]);
    }
    let layout = sys.layout();
    let idx = |i: usize, comp: usize| layout.decision_q(i, 1, comp);
    let eps = spec.domain.eps;
    for i in 0..sys.n {
        for j in (i + 1)..sys.n {
            let d = [x[idx(i, 0)] - x[idx(j, 0)], x[idx(i, 1)] - x[idx(j, 1)]];
            if sys.is_neighbor(i, j) {
                // ‖q̃ + δ_i − δ_j‖ ≤ R − ε
                let rows = (0..2).map(|comp| vec![(idx(i, comp), 1.0), (idx(j, comp), -1.0)]).collect();
                c.soc.push((sys.pot.big_r - eps, rows, d.to_vec()));
            }
            // n̂ᵀ(q̃ + δ_i − δ_j) ≥ ε, n̂ = q̃/|q̃|
            let nrm = (d[0] * d[0] + d[1] * d[1]).sqrt().max(1e-12);
            let nh = [d[0] / nrm, d[1] / nrm];
            c.linear.push((
                vec![(idx(i, 0), -nh[0]), (idx(i, 1), -nh[1]), (idx(j, 0), nh[0]), (idx(j, 1), nh[1])],
                nrm - eps,
            ));
        }
    }
    c
}
