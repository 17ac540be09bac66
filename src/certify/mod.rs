//! The certificate checker: for each claim of math.md §6 either a counterexample that
//! replays, or an exact statement of what was searched and found nothing.
//!
//! Methods, each in a module of its own: seeded sampling ([`crate::sampling`]), sequential
//! convex programming with Clarabel subproblems ([`scp`]), and the switching-surface search
//! for discontinuities ([`continuity`]). Every candidate is re-checked independently
//! ([`claims::recheck_v_dot`]: finite differences of V_m, dense Jacobians) before it is
//! reported; one that does not survive is counted as spurious.

pub mod claims;
pub mod continuity;
pub mod equilibrium;
pub mod scp;
pub mod spec;
pub mod trajectory;

use crate::error::{CorralError, Result};
use crate::model::Dynamics;
use crate::potential::Potentials;
use crate::sampling::{self, SplitMix};
use crate::scenario::{Overrides, Scenario};
use crate::state::StateFile;
use crate::system::{Point, System};
use claims::Pointwise;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use spec::{PropertySpec, PROPERTIES};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The verdict on a claim.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// nothing found within the budget — no stronger word
    Holds,
    /// a counterexample that survived the independent re-check
    Falsified,
    /// not searched, with the reason
    NotApplicable,
}

/// The evidence on one claim.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ClaimReport {
    /// property name (contract.md)
    pub name: String,
    /// verdict
    pub status: Status,
    /// states (or crossings) checked
    pub checked: usize,
    /// the largest violation seen (same units as `threshold`)
    pub worst: Option<f64>,
    /// the threshold a violation must exceed
    pub threshold: Option<f64>,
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
}

impl ClaimReport {
    fn not_applicable(name: &str, why: &str) -> Self {
        ClaimReport {
            name: name.into(),
            status: Status::NotApplicable,
            checked: 0,
            worst: None,
            threshold: None,
            witness: None,
            method: "none".into(),
            evaluations: 0,
            first_counterexample_at: None,
            clarabel_statuses: BTreeMap::new(),
            spurious: 0,
            note: Some(why.into()),
        }
    }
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
    /// corral version
    pub corral_version: String,
    /// V_m at the scenario's initial state and the certified bounds it gives (math.md §5)
    pub certified: Certified,
    /// one entry per property of contract.md
    pub properties: Vec<ClaimReport>,
}

/// The certified bounds of math.md §5 at the scenario's initial state.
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
}

/// A counterexample file: everything `corral replay` needs.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Witness {
    /// property name
    pub property: String,
    /// corral version that found it
    pub corral_version: String,
    /// the scenario file's text
    pub scenario_source: String,
    /// controller, potentials, collision pairs
    pub options: BTreeMap<String, String>,
    /// the state (pointwise claims) or the state on the surface (continuity)
    pub state: StateFile,
    /// the violation found
    pub value: f64,
    /// the threshold
    pub threshold: f64,
    /// the method that found it
    pub method: String,
    /// the crossing, for continuity
    pub crossing: Option<continuity::Crossing>,
    /// the re-check's violation and error bound
    pub recheck: [f64; 2],
    /// for a spurious equilibrium: the configuration, its classification and the
    /// simulated check that it is a trajectory of the closed loop
    #[serde(default)]
    pub equilibrium: Option<EquilibriumEvidence>,
}

/// What an equilibrium witness carries beyond its state.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct EquilibriumEvidence {
    /// the configuration and its classification
    pub equilibrium: equilibrium::Equilibrium,
    /// the closed loop simulated from it
    pub stationarity: equilibrium::Stationarity,
}

/// The figure a witness carries.
enum WitnessFigure<'a> {
    /// the witness state
    State(&'a Point<f64>),
    /// a simulated run, the worst time and the pair to mark
    Run(&'a crate::sim::Run, f64, Option<(usize, usize)>),
}

/// Settings from the command line.
#[derive(Debug, Clone)]
pub struct RunSettings {
    /// seed
    pub seed: u64,
    /// evaluations per claim
    pub budget: usize,
    /// seconds per claim
    pub time_limit: f64,
    /// output directory
    pub out: PathBuf,
}

/// Progress callback: (claim, done, total).
pub type Progress<'a> = &'a (dyn Fn(&str, usize, usize) + Sync);

fn options(s: &Scenario) -> BTreeMap<String, String> {
    BTreeMap::from([
        ("controller".to_string(), s.options.controller.clone()),
        ("potentials".to_string(), s.options.potentials.clone()),
        ("collision_pairs".to_string(), s.options.collision_pairs.clone()),
    ])
}

/// Rebuild a witness's scenario.
pub fn witness_scenario(w: &Witness) -> Result<Scenario> {
    let ov = Overrides {
        controller: w.options.get("controller").cloned(),
        potentials: w.options.get("potentials").cloned(),
        collision_pairs: w.options.get("collision_pairs").cloned(),
    };
    Scenario::parse(&w.scenario_source, &ov)
}

/// Re-check a witness from its contents alone: (confirmed, violation, error bound).
pub fn replay(w: &Witness) -> Result<(bool, f64, f64)> {
    let s = witness_scenario(w)?;
    let sys = &s.system;
    let pt = w.state.to_point(sys)?;
    match w.property.as_str() {
        "lyapunov_identity" | "lyapunov_decrease" | "pair_cancellation" => {
            let claim = match w.property.as_str() {
                "lyapunov_identity" => Pointwise::Identity,
                "lyapunov_decrease" => Pointwise::Decrease,
                _ => Pointwise::Cancellation,
            };
            let (v, err) = claims::recheck_v_dot(sys, claim, &pt);
            Ok((v - err > w.threshold, v, err))
        }
        "continuity" => {
            let c = w
                .crossing
                .as_ref()
                .ok_or_else(|| CorralError::invalid("crossing", "null", "a continuity witness needs its crossing"))?;
            let mut gaps = c.gaps.clone();
            let last = *gaps.last().unwrap_or(&1e-6);
            gaps.push(last / 10.0);
            let again = continuity::measure(sys, &pt, c.agent, c.partner, c.dir, &gaps);
            Ok((again.discontinuous(w.threshold), again.worst(), 0.0))
        }
        "region_convergence" if w.equilibrium.is_some() => {
            // the configuration is an equilibrium again, of the same kind, and the closed
            // loop re-simulated at tighter tolerances keeps an agent outside at t_end
            let ev = w.equilibrium.as_ref().expect("checked");
            let m = sys.m();
            let c = sys.region.centre(pt.t);
            let p: Vec<[f64; 2]> = (0..sys.n).map(|i| [pt.x[i * m][0] - c[0], pt.x[i * m][1] - c[1]]).collect();
            let again = equilibrium::classify(sys, &p);
            let mut set = s.sim.clone();
            set.rtol *= 0.01;
            set.atol *= 0.01;
            let g = trajectory::margins(sys, &pt, &set, 0.0, None);
            let same = again.kind == ev.equilibrium.kind && again.relative_residual <= 1e-8;
            Ok((same && g.region < 0.0, -g.region, again.relative_residual))
        }
        "collision_avoidance" | "connectivity" | "region_convergence" => {
            // re-simulate at tolerances a hundred times tighter
            let mut set = s.sim.clone();
            set.rtol *= 0.01;
            set.atol *= 0.01;
            let margin = trajectory_margin(&trajectory::margins(sys, &pt, &set, w.threshold, None), &w.property);
            Ok((margin < 0.0, -margin, 0.0))
        }
        other => Err(CorralError::invalid("property", format!("\"{other}\""), "has no replay")),
    }
}

fn elapsed_over(start: &Instant, limit: f64) -> bool {
    start.elapsed().as_secs_f64() > limit
}

fn margin_ok<M: Dynamics>(sys: &System<M>, spec: &PropertySpec, pt: &Point<f64>) -> bool {
    matches!(sys.pot.shape, crate::potential::Shape::Smooth { .. })
        || sampling::distance_to_switching(sys, pt) > spec.domain.switching_margin
}

/// Search one pointwise claim: sampling, then SCP from the worst samples.
fn search_pointwise(
    s: &Scenario,
    spec: &PropertySpec,
    run: &RunSettings,
    claim: Pointwise,
    progress: Progress,
) -> Result<ClaimReport> {
    let sys = &s.system;
    let start = Instant::now();
    let dom = spec.domain();
    let threshold = match claim {
        Pointwise::Identity => spec.tolerances.identity,
        Pointwise::Decrease => spec.tolerances.decrease,
        Pointwise::Cancellation => spec.tolerances.cancellation,
    };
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
                let pt = sampling::draw(sys, &s.initial, &dom, &mut rng)?;
                if !margin_ok(sys, spec, &pt) {
                    return None;
                }
                let v = claims::violation(sys, claim, &pt);
                Some((k, claims::to_vec(&pt), v))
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
    let mut candidates: Vec<(Vec<f64>, f64, &'static str, usize)> =
        samples.iter().filter(|s| s.2 > threshold).take(3).map(|s| (s.1.clone(), s.2, "sampling", s.0 + 1)).collect();
    let mut worst = samples.iter().map(|s| s.2).fold(f64::NEG_INFINITY, f64::max);
    let mut checked = samples.len();
    let mut methods = vec!["sampling"];
    // SCP from the worst samples
    if claim.smooth() && candidates.is_empty() && !samples.is_empty() && !elapsed_over(&start, run.time_limit) {
        methods.push("scp");
        let mut order: Vec<usize> = (0..samples.len()).collect();
        order.sort_by(|&a, &b| samples[b].2.total_cmp(&samples[a].2).then(a.cmp(&b)));
        let restarts: Vec<usize> = order.into_iter().take(spec.scp.restarts).collect();
        let per = (run.budget.saturating_sub(evaluations)) / restarts.len().max(1);
        let settings = scp::ScpSettings { steps: spec.scp.steps, radius: spec.scp.radius, min_radius: 1e-7 };
        let results: Vec<scp::ScpResult> = restarts
            .par_iter()
            .map(|&r| run_scp(sys, spec, claim, samples[r].1.clone(), &settings, per, threshold))
            .collect();
        for (res, &r) in results.iter().zip(&restarts) {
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
            let _ = r;
        }
        progress(claim.name(), run.budget, run.budget);
    }
    // independent re-check
    let mut spurious = 0;
    let mut witness = None;
    let mut first = None;
    for (x, v, method, at) in candidates {
        let pt = claims::from_vec::<_, f64>(sys, &x);
        let (rv, err) = claims::recheck_v_dot(sys, claim, &pt);
        if rv - err > threshold && sampling::admissible(sys, &pt.x, dom.eps) {
            let w = Witness {
                property: claim.name().into(),
                corral_version: env!("CARGO_PKG_VERSION").into(),
                scenario_source: s.source.clone(),
                options: options(s),
                state: StateFile::from_point(sys, &pt),
                value: v,
                threshold,
                method: method.into(),
                crossing: None,
                recheck: [rv, err],
                equilibrium: None,
            };
            witness = Some(write_witness(&run.out, &w.property.clone(), &w, sys, WitnessFigure::State(&pt))?);
            first = Some(at);
            break;
        }
        spurious += 1;
    }
    let status = if witness.is_some() { Status::Falsified } else { Status::Holds };
    let note = match claim {
        Pointwise::Identity | Pointwise::Decrease if sys.pot.shape == crate::potential::Shape::Paper => Some(format!(
            "searched at least {} m from the switching surfaces, where the paper's potentials are smooth; the jumps across them are the continuity claim",
            spec.domain.switching_margin
        )),
        _ => None,
    };
    Ok(ClaimReport {
        name: claim.name().into(),
        status,
        checked,
        worst: worst.is_finite().then_some(worst),
        threshold: Some(threshold),
        witness,
        method: methods.join("+"),
        evaluations,
        first_counterexample_at: first,
        clarabel_statuses: statuses,
        spurious,
        note,
    })
}

/// SCP on a pointwise claim from x0, within the spec's domain: the box, the pair cones and
/// linearisations, the switching-surface margin and sides.
fn run_scp<M: Dynamics>(
    sys: &System<M>,
    spec: &PropertySpec,
    claim: Pointwise,
    x0: Vec<f64>,
    settings: &scp::ScpSettings,
    budget: usize,
    threshold: f64,
) -> scp::ScpResult {
    let eps = spec.domain.eps;
    let value = |x: &[f64]| claims::violation(sys, claim, &claims::from_vec::<_, f64>(sys, x));
    let grad = |x: &[f64]| claims::value_and_gradient(sys, claim, x);
    let cons = |x: &[f64]| domain_constraints(sys, spec, x);
    let feas = |x: &[f64]| {
        let pt = claims::from_vec::<_, f64>(sys, x);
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
    let (a, b) = (claims::from_vec::<_, f64>(sys, x0), claims::from_vec::<_, f64>(sys, x));
    let m = sys.m();
    let side = |p: &Point<f64>, i: usize, j: Option<usize>| {
        let q = p.x[i * m];
        let (c, rho) = match j {
            Some(j) => (p.x[j * m], sys.pot.r),
            None => (sys.region.centre(p.t), sys.pot.r0),
        };
        ((q[0] - c[0]).powi(2) + (q[1] - c[1]).powi(2)).sqrt() < rho
    };
    (0..sys.n).all(|i| {
        side(&a, i, None) == side(&b, i, None) && (i + 1..sys.n).all(|j| side(&a, i, Some(j)) == side(&b, i, Some(j)))
    })
}

/// The box of the search around its start: t in t_range, positions within the jitter and
/// offset of where they started, higher states and estimates within their ranges.
fn box_bounds<M: Dynamics>(sys: &System<M>, spec: &PropertySpec, x0: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let d = &spec.domain;
    let m = sys.m();
    let nx = sys.n * m;
    let mut lo = vec![0.0; x0.len()];
    let mut hi = vec![0.0; x0.len()];
    lo[0] = d.t_range[0];
    hi[0] = d.t_range[1];
    for k in 0..nx {
        for c in 0..2 {
            let j = 1 + 2 * k + c;
            let (l, h) = if k % m == 0 {
                (x0[j] - 2.0 * d.jitter - 1.0, x0[j] + 2.0 * d.jitter + 1.0)
            } else {
                (-d.higher, d.higher)
            };
            lo[j] = l;
            hi[j] = h;
        }
    }
    for (l, th) in sys.theta.iter().enumerate() {
        lo[1 + 2 * nx + l] = th - d.estimate;
        hi[1 + 2 * nx + l] = th + d.estimate;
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
    let m = sys.m();
    let idx = |i: usize, comp: usize| 1 + 2 * (i * m) + comp;
    let eps = spec.domain.eps;
    for i in 0..sys.n {
        for j in (i + 1)..sys.n {
            let d = [x[idx(i, 0)] - x[idx(j, 0)], x[idx(i, 1)] - x[idx(j, 1)]];
            if sys.neighbors[i].binary_search(&j).is_ok() {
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

/// The continuity claim.
fn search_continuity(s: &Scenario, spec: &PropertySpec, run: &RunSettings, progress: Progress) -> Result<ClaimReport> {
    let sys = &s.system;
    let start = Instant::now();
    let dom = spec.domain();
    let gaps = &spec.continuity.gaps;
    let cost = 2 * gaps.len();
    let draws = (run.budget / cost).max(1);
    let tol = spec.tolerances.continuity;
    let mut found: Vec<(usize, continuity::Crossing)> = Vec::new();
    let mut checked = 0;
    let mut worst = 0.0_f64;
    let mut k0 = 0;
    let mut first_hit = None;
    while k0 < draws && !elapsed_over(&start, run.time_limit) {
        let k1 = (k0 + 32).min(draws);
        let got: Vec<Option<continuity::Crossing>> = (k0..k1)
            .into_par_iter()
            .map(|k| {
                let mut rng = SplitMix::stream(run.seed ^ 0xC0A7, k as u64);
                continuity::draw(sys, &s.initial, &dom, gaps, &mut rng)
            })
            .collect();
        for (k, c) in (k0..k1).zip(got) {
            if let Some(c) = c {
                checked += 1;
                worst = worst.max(c.worst());
                if c.discontinuous(tol) {
                    if first_hit.is_none() {
                        first_hit = Some((k + 1) * cost);
                    }
                    if found.len() < 3 {
                        found.push((k, c));
                    }
                }
            }
        }
        progress("continuity", k1 * cost, run.budget);
        k0 = k1;
        if !found.is_empty() {
            break;
        }
    }
    let mut spurious = 0;
    let mut witness = None;
    for (_, c) in found {
        let pt = c.state.to_point(sys)?;
        let mut w = Witness {
            property: "continuity".into(),
            corral_version: env!("CARGO_PKG_VERSION").into(),
            scenario_source: s.source.clone(),
            options: options(s),
            state: c.state.clone(),
            value: c.worst(),
            threshold: tol,
            method: "switching-surface root finding".into(),
            crossing: Some(c.clone()),
            recheck: [0.0, 0.0],
            equilibrium: None,
        };
        let (ok, v, e) = replay(&w)?;
        if ok {
            w.recheck = [v, e];
            witness = Some(write_witness(&run.out, &w.property.clone(), &w, sys, WitnessFigure::State(&pt))?);
            break;
        }
        spurious += 1;
    }
    let note = Some(match sys.pot.shape {
        crate::potential::Shape::Paper if sys.m() >= 2 => {
            "the paper's potentials are C¹ only: u needs their m-th derivatives".to_string()
        }
        _ => format!("jump of u and V_m across ∂Ω and |q̃_ij| = r at gaps {gaps:?}"),
    });
    Ok(ClaimReport {
        name: "continuity".into(),
        status: if witness.is_some() { Status::Falsified } else { Status::Holds },
        checked,
        worst: Some(worst),
        threshold: Some(tol),
        witness,
        method: "switching-surface root finding".into(),
        evaluations: k0 * cost,
        first_counterexample_at: first_hit,
        clarabel_statuses: BTreeMap::new(),
        spurious,
        note,
    })
}

/// Properties 1–3 of the potentials, sampled over their arguments.
fn search_potentials(pot: &Potentials, run: &RunSettings) -> ClaimReport {
    let mut rng = SplitMix::stream(run.seed, 0x9071);
    let mut bad = 0;
    let n = run.budget.max(10);
    let mut worst = 0.0_f64;
    for _ in 0..n {
        let a = rng.range(0.0, std::f64::consts::TAU);
        let u = [a.cos(), a.sin()];
        let at = |d: f64| [d * u[0], d * u[1]];
        // Property 1: zero inside Ω, positive outside, increasing outside
        let d = rng.range(0.0, 3.0 * pot.r0);
        let p = pot.target(at(d));
        let more = pot.target(at(d + rng.range(1e-3, 1.0)));
        if (d <= pot.r0 && p != 0.0) || (d > pot.r0 && (p <= 0.0 || more <= p)) {
            bad += 1;
        }
        // Property 2: zero beyond r, positive below, increasing as d falls
        let d = rng.range(1e-6, 2.0 * pot.r);
        let p = pot.collision(at(d));
        let closer = pot.collision(at(d * rng.range(0.01, 0.999)));
        if (d >= pot.r && p != 0.0) || (d < pot.r && (p <= 0.0 || closer <= p)) {
            bad += 1;
        }
        // Property 3: Q(0) = 0, increasing on [0, R)
        let d = rng.range(0.0, pot.big_r * 0.999);
        let q = pot.barrier(at(d));
        let farther = pot.barrier(at(d + (pot.big_r - d) * rng.range(0.001, 0.999)));
        if q < 0.0 || farther <= q {
            bad += 1;
        }
        // (iii): gradients continuous at the switching surfaces (vanish from outside)
        let g = pot.target_grad(at(pot.r0 * (1.0 + 1e-9)));
        let h = pot.collision_grad(at(pot.r * (1.0 - 1e-9)));
        worst = worst.max(g[0].abs() + g[1].abs()).max(h[0].abs() + h[1].abs());
    }
    let zero = pot.barrier([0.0, 0.0]) == 0.0;
    let status = if bad == 0 && zero && worst < 1e-6 { Status::Holds } else { Status::Falsified };
    ClaimReport {
        name: "potential_properties".into(),
        status,
        checked: 3 * n,
        worst: Some(worst),
        threshold: Some(1e-6),
        witness: None,
        method: "sampling".into(),
        evaluations: 3 * n,
        first_counterexample_at: None,
        clarabel_statuses: BTreeMap::new(),
        spurious: 0,
        note: Some(format!(
            "{bad} violations of Properties 1–3 (i)–(ii); worst = largest |∇P| a relative 1e-9 outside the switching surfaces. \
             Property 2 (i) as printed (|q̃| ≤ r ⇒ P > 0) fails at |q̃| = r exactly, where ln(r²/|q̃|²) = 0; it is checked as |q̃| < r ⇒ P > 0"
        )),
    }
}

/// The trajectory claims: the scenario's own run first, then sampled initial conditions
/// (derivative-free: see [`trajectory`] for the measured comparison with finite-difference
/// gradients), and for region_convergence the search for spurious equilibria.
fn search_trajectories(
    s: &Scenario,
    spec: &PropertySpec,
    run: &RunSettings,
    progress: Progress,
) -> Result<Vec<ClaimReport>> {
    let sys = &s.system;
    let start = Instant::now();
    let safety = spec.safety_fraction * sys.pot.r;
    // V_m at a run's initial state: the c of its certified bounds (math.md §5)
    let run_v0 = |p: &Point<f64>| crate::lyapunov::lyapunov(sys, &sys.structure(&p.x), p);
    let dom = spec.domain();
    let n = spec.trajectories.max(1);
    let inits: Vec<Point<f64>> = std::iter::once(s.initial.clone())
        .chain((1..n).filter_map(|k| {
            trajectory::draw_initial(sys, &s.initial, &dom, &mut SplitMix::stream(run.seed ^ 0x7A7, k as u64))
        }))
        .collect();
    let mut results: Vec<(Point<f64>, trajectory::Margins, crate::sim::Run)> = Vec::new();
    let deadline = start + std::time::Duration::from_secs_f64(run.time_limit);
    for chunk in inits.chunks(2) {
        if elapsed_over(&start, run.time_limit) && !results.is_empty() {
            break;
        }
        let got: Vec<(trajectory::Margins, crate::sim::Run)> =
            chunk.par_iter().map(|p| trajectory::simulate_margins(sys, p, &s.sim, safety, Some(deadline))).collect();
        results.extend(chunk.iter().cloned().zip(got).map(|(p, (g, r))| (p, g, r)));
        progress("trajectories", results.len(), inits.len());
    }
    let mut out = Vec::new();
    for (name, pick, threshold, what) in [
        ("collision_avoidance", 0usize, safety, format!("min over all pairs (not only collision pairs) and time of distance − {safety} m ({}·r)", spec.safety_fraction)),
        ("connectivity", 1, 0.0, "min over time of R − largest neighbour distance (m); G stays connected while every pair of G is closer than R".to_string()),
        ("region_convergence", 2, 0.0, "r_0 − largest distance of an agent from q_0 at t_end (m); a run that stopped early counts as not inside".to_string()),
    ] {
        let margin = |g: &trajectory::Margins| trajectory_margin(g, name);
        // NaN margins (runs cut by the wall clock, for region_convergence) are skipped
        let worst = results.iter().map(|r| margin(&r.1)).filter(|v| !v.is_nan()).fold(f64::INFINITY, f64::min);
        let mut witness = None;
        let mut spurious = 0;
        let mut first = None;
        for (k, (p, g, r)) in results.iter().enumerate() {
            if margin(g).is_nan() || margin(g) >= 0.0 {
                continue;
            }
            let w = Witness {
                property: name.into(),
                corral_version: env!("CARGO_PKG_VERSION").into(),
                scenario_source: s.source.clone(),
                options: options(s),
                state: StateFile::from_point(sys, p),
                value: -margin(g),
                threshold,
                method: if k == 0 { "scenario initial state".into() } else { "sampled initial condition".into() },
                crossing: None,
                recheck: [0.0, 0.0],
                equilibrium: None,
            };
            let (ok, v, _) = replay(&w)?;
            if ok {
                let mut w = w;
                w.recheck = [v, 0.0];
                let (at, mark) = match pick {
                    0 => (g.collision_at.2, Some((g.collision_at.0, g.collision_at.1))),
                    1 => (g.connectivity_at.2, Some((g.connectivity_at.0, g.connectivity_at.1))),
                    _ => (r.samples.last().map(|x| x.point.t).unwrap_or(0.0), None),
                };
                witness = Some(write_witness(&run.out, name, &w, sys, WitnessFigure::Run(r, at, mark))?);
                first = Some(k + 1);
                break;
            }
            spurious += 1;
        }
        let extra = match name {
            "collision_avoidance" => {
                let (i, j, t) = results.iter().min_by(|a, b| a.1.collision.total_cmp(&b.1.collision)).map(|r| r.1.collision_at).unwrap_or((0, 0, 0.0));
                let nb = sys.neighbors[i].binary_search(&j).is_ok();
                let kind = match (nb, sys.collision_pairs) {
                    (true, _) => "neighbours",
                    (false, crate::system::CollisionPairs::Neighbors) => "not neighbours: no potential between them with collision_pairs = \"neighbors\"",
                    (false, crate::system::CollisionPairs::Sensed) => "not neighbours; a collision pair whenever closer than r (\"sensed\")",
                };
                let held = results.iter().filter(|r| r.1.min_collision_pair >= sys.pot.certified_min_separation(run_v0(&r.0))).count();
                let closest_cp = results.iter().map(|r| r.1.min_collision_pair).fold(f64::INFINITY, f64::min);
                format!(
                    "; closest: agents {} and {} at t = {t:.2} s ({kind}); collision pairs came no closer than {closest_cp:.3e} m; the certified separation of math.md §5 (c = V_m(0) of each run) held on {held} of {} runs",
                    i + 1,
                    j + 1,
                    results.len()
                )
            }
            "connectivity" => {
                let held = results.iter().filter(|r| r.1.max_neighbor <= sys.pot.certified_max_neighbor_distance(run_v0(&r.0))).count();
                let far = results.iter().map(|r| r.1.max_neighbor).fold(0.0, f64::max);
                format!(
                    "; neighbour pairs came no farther apart than {far:.6} m; the certified distance bound of math.md §5 (c = V_m(0) of each run) held on {held} of {} runs",
                    results.len()
                )
            }
            _ => String::new(),
        };
        let mut report = ClaimReport {
            name: name.into(),
            status: if witness.is_some() { Status::Falsified } else { Status::Holds },
            checked: results.len(),
            worst: worst.is_finite().then_some(worst),
            threshold: Some(0.0),
            witness,
            method: "simulation (scenario's initial state, then sampled initial conditions)".into(),
            evaluations: results.len(),
            first_counterexample_at: first,
            clarabel_statuses: BTreeMap::new(),
            spurious,
            note: Some(format!(
                "margin = {what}{extra}; {} of {} runs cut by the time limit{}",
                results.iter().filter(|r| r.1.truncated).count(),
                results.len(),
                if pick == 2 && results.iter().all(|r| r.1.truncated) {
                    " (no run reached t_end: the claim at t_end is unchecked)"
                } else {
                    ""
                }
            )),
        };
        if name == "region_convergence" {
            search_equilibria(s, spec, run, &mut report, progress)?;
        }
        out.push(report);
    }
    let max_th = results.iter().map(|r| r.1.max_theta_hat).fold(0.0, f64::max);
    let finite = results.iter().all(|r| r.1.max_theta_hat.is_finite());
    out.push(ClaimReport {
        name: "bounded_estimates".into(),
        status: if finite { Status::Holds } else { Status::Falsified },
        checked: results.len(),
        worst: Some(max_th),
        threshold: None,
        witness: None,
        method: "simulation".into(),
        evaluations: results.len(),
        first_counterexample_at: None,
        clarabel_statuses: BTreeMap::new(),
        spurious: 0,
        note: Some(format!("largest |θ̂_i,l| along the {} simulated runs (finite horizon: boundedness for all time is not provable by simulation)", results.len())),
    });
    Ok(out)
}

/// Starting configurations (positions relative to q_0) for the equilibrium search: the
/// scenario's formation, then formations drawn as for the trajectory claims and
/// formations contracted towards q_0 with jitter.
pub fn equilibrium_starts(s: &Scenario, spec: &PropertySpec, seed: u64) -> Vec<Vec<[f64; 2]>> {
    let sys = &s.system;
    let m = sys.m();
    let c0 = sys.region.centre(s.initial.t);
    let rel =
        |x: &[[f64; 2]]| -> Vec<[f64; 2]> { (0..sys.n).map(|i| [x[i * m][0] - c0[0], x[i * m][1] - c0[1]]).collect() };
    let dom = spec.domain();
    let mut starts = vec![rel(&s.initial.x)];
    for k in 1..spec.equilibria.starts.max(1) {
        let mut rng = SplitMix::stream(seed ^ 0xE0, k as u64);
        if k % 2 == 1 {
            if let Some(p) = trajectory::draw_initial(sys, &s.initial, &dom, &mut rng) {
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
fn search_equilibria(
    s: &Scenario,
    spec: &PropertySpec,
    run: &RunSettings,
    report: &mut ClaimReport,
    progress: Progress,
) -> Result<()> {
    let sys = &s.system;
    let start = Instant::now();
    let e = &spec.equilibria;
    let set = equilibrium::EqSettings {
        steps: e.steps,
        radius: e.radius,
        outside_margin: e.outside_margin,
        eps: e.eps,
        tol: e.tol,
    };
    let starts = equilibrium_starts(s, spec, run.seed);
    let mut outcomes: Vec<equilibrium::Outcome> = Vec::new();
    for chunk in starts.chunks(4) {
        if elapsed_over(&start, run.time_limit) {
            break;
        }
        outcomes.extend(chunk.par_iter().map(|p| equilibrium::search(sys, p, &set)).collect::<Vec<_>>());
        progress("equilibria", outcomes.len(), starts.len());
    }
    let steps: usize = outcomes.iter().map(|o| o.steps).sum();
    for o in &outcomes {
        for (k, v) in &o.statuses {
            *report.clarabel_statuses.entry(k.clone()).or_insert(0) += v;
        }
    }
    let rejected = outcomes.iter().filter(|o| o.rejected.is_some()).count();
    let best = outcomes.iter().map(|o| o.best_relative_residual).fold(f64::INFINITY, f64::min);
    // distinct equilibria (by energy: rotations of one are the same)
    let mut found: Vec<equilibrium::Equilibrium> = Vec::new();
    for eq in outcomes.iter().filter_map(|o| o.found.clone()) {
        if !found.iter().any(|f| (f.energy - eq.energy).abs() <= 1e-9 * (1.0 + eq.energy.abs())) {
            found.push(eq);
        }
    }
    // local minima first: they are counterexamples on an open set
    found.sort_by_key(|f| !f.attracts_open_set());
    report.method.push_str(" + equilibrium search (constrained Levenberg–Marquardt, Clarabel QPs)");
    report.evaluations += steps;
    report.checked += outcomes.len();
    let mut lines = vec![format!(
        "equilibrium search: {} starts ({} rejected), {steps} LM steps, {} distinct equilibria with an agent outside Ω; smallest relative residual reached {best:.1e}",
        outcomes.len(),
        rejected,
        found.len()
    )];
    let mut eq_witness = None;
    for eq in found.iter().take(3) {
        let sys_eq = equilibrium::system_for(sys, &eq.positions);
        let pt = equilibrium::closed_loop_state(&sys_eq, &eq.positions, 0.0);
        let st = equilibrium::stationarity(&sys_eq, &eq.positions, &pt, &s.sim);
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
        let src = crate::scenario::source_with_initial(&s.source, &pt, sys.m(), sys.p())?;
        let margin = -eq.outside.iter().map(|o| o.1).fold(0.0, f64::max);
        let w = Witness {
            property: "region_convergence".into(),
            corral_version: env!("CARGO_PKG_VERSION").into(),
            scenario_source: src,
            options: options(s),
            state: StateFile::from_point(&sys_eq, &pt),
            value: -margin,
            threshold: 0.0,
            method: "equilibrium search".into(),
            crossing: None,
            recheck: [0.0, 0.0],
            equilibrium: Some(EquilibriumEvidence { equilibrium: eq.clone(), stationarity: st }),
        };
        let (ok, v, _) = replay(&w)?;
        if ok {
            let mut w = w;
            w.recheck = [v, 0.0];
            eq_witness = Some(write_witness(
                &run.out,
                "region_convergence_equilibrium",
                &w,
                &sys_eq,
                WitnessFigure::State(&pt),
            )?);
        } else {
            report.spurious += 1;
        }
    }
    if let Some(w) = eq_witness {
        lines.push(format!("equilibrium witness: [{w}]({w})"));
        if report.witness.is_none() {
            report.witness = Some(w);
            report.first_counterexample_at = Some(report.checked);
        }
        report.status = Status::Falsified;
    }
    let note = report.note.take().unwrap_or_default();
    report.note = Some(format!("{note}. {}", lines.join(". ")));
    Ok(())
}

/// Write a witness JSON (atomically) as `counterexamples/{stem}.json` and its figure
/// `{stem}.png`; returns the relative path.
fn write_witness<M: Dynamics>(
    out: &Path,
    stem: &str,
    w: &Witness,
    sys: &System<M>,
    fig: WitnessFigure,
) -> Result<String> {
    let dir = out.join("counterexamples");
    crate::sim::ensure_dir(&dir)?;
    let name = format!("{stem}.json");
    let json =
        serde_json::to_string_pretty(w).map_err(|e| CorralError::invalid("witness", &w.property, e.to_string()))?;
    crate::sim::write_atomic(&dir.join(&name), json.as_bytes())?;
    let png = dir.join(format!("{stem}.png"));
    match fig {
        WitnessFigure::State(pt) => {
            let title =
                format!("{} counterexample: violation {:.3e} (threshold {:.1e})", w.property, w.value, w.threshold);
            crate::figures::witness_figure(&png, sys, pt, &title)?
        }
        WitnessFigure::Run(r, at, mark) => {
            let pair = mark.map(|(i, j)| format!(", agents {} and {} (red)", i + 1, j + 1)).unwrap_or_default();
            let title = format!("{}: margin {:.3e} m, worst at t = {at:.2} s{pair}", w.property, -w.value);
            crate::figures::trajectory_witness_figure(&png, sys, r, at, mark, &title)?
        }
    }
    Ok(format!("counterexamples/{name}"))
}

/// Run every claim; write report.json and report.md; return the report.
pub fn certify(s: &Scenario, spec: &PropertySpec, run: &RunSettings, progress: Progress) -> Result<Report> {
    crate::sim::ensure_dir(&run.out)?;
    let sys = &s.system;
    let st = sys.structure(&s.initial.x);
    let v0 = crate::lyapunov::lyapunov(sys, &st, &s.initial);
    let certified = Certified {
        v0,
        min_collision_pair_distance: sys.pot.certified_min_separation(v0),
        max_neighbor_distance: sys.pot.certified_max_neighbor_distance(v0),
        note: format!(
            "from V_m(t) ≤ V_m(0); the separation bound covers collision pairs ({}), the distance bound neighbour pairs; other pairs get no bound",
            s.options.collision_pairs
        ),
    };
    let mut props = Vec::new();
    for name in PROPERTIES {
        if spec.skip.iter().any(|k| k == name) {
            props.push(ClaimReport::not_applicable(name, "skipped by the property spec"));
            continue;
        }
        let r = match name {
            "potential_properties" => search_potentials(&sys.pot, run),
            "pair_cancellation" => search_pointwise(s, spec, run, Pointwise::Cancellation, progress)?,
            "lyapunov_identity" => search_pointwise(s, spec, run, Pointwise::Identity, progress)?,
            "lyapunov_decrease" => search_pointwise(s, spec, run, Pointwise::Decrease, progress)?,
            "continuity" => search_continuity(s, spec, run, progress)?,
            // the trajectory claims are searched together below
            _ => continue,
        };
        props.push(r);
    }
    let traj: Vec<&str> = ["collision_avoidance", "connectivity", "region_convergence", "bounded_estimates"]
        .into_iter()
        .filter(|n| !spec.skip.iter().any(|k| k == n))
        .collect();
    if !traj.is_empty() {
        let reports = search_trajectories(s, spec, run, progress)?;
        props.extend(reports.into_iter().filter(|r| traj.contains(&r.name.as_str())));
    }
    props.sort_by_key(|p| PROPERTIES.iter().position(|n| *n == p.name));
    let report = Report {
        scenario: s.name.clone(),
        controller: s.options.controller.clone(),
        potentials: s.options.potentials.clone(),
        collision_pairs: s.options.collision_pairs.clone(),
        seed: run.seed,
        budget: run.budget,
        corral_version: env!("CARGO_PKG_VERSION").into(),
        certified,
        properties: props,
    };
    let json =
        serde_json::to_string_pretty(&report).map_err(|e| CorralError::invalid("report", "json", e.to_string()))?;
    crate::sim::write_atomic(&run.out.join("report.json"), json.as_bytes())?;
    crate::sim::write_atomic(&run.out.join("report.md"), report_md(&report).as_bytes())?;
    Ok(report)
}

fn fmt_opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x:.3e}")).unwrap_or_else(|| "–".into())
}

/// report.md: the table of verdicts, then each claim's evidence and witness figure.
pub fn report_md(r: &Report) -> String {
    let mut s = format!(
        "# Certificate report: {} (controller {}, potentials {}, collision pairs {})\n\nseed {}, budget {} evaluations per claim, corral {}.\n\n\
         Verdicts: `holds` means nothing was found within the budget, no stronger word; `falsified` comes with a witness that \
         survived an independent re-check and replays with `corral replay`.\n\n\
         | property | status | checked | worst | threshold | method | evaluations | spurious | witness |\n|---|---|---|---|---|---|---|---|---|\n",
        r.scenario, r.controller, r.potentials, r.collision_pairs, r.seed, r.budget, r.corral_version
    );
    for p in &r.properties {
        s.push_str(&format!(
            "| {} | {:?} | {} | {} | {} | {} | {} | {} | {} |\n",
            p.name,
            p.status,
            p.checked,
            fmt_opt(p.worst),
            fmt_opt(p.threshold),
            p.method,
            p.evaluations,
            p.spurious,
            p.witness.as_deref().map(|w| format!("[{w}]({w})")).unwrap_or_else(|| "–".into())
        ));
    }
    s.push_str(&format!(
        "\n## Certified bounds (math.md §5)\n\nV_m(0) = {:.6e}: collision pairs stay farther than {:.3e} m and neighbour pairs closer than {:.6} m while V_m does not increase. {}\n",
        r.certified.v0, r.certified.min_collision_pair_distance, r.certified.max_neighbor_distance, r.certified.note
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
        s.push_str(&format!("- **{}** ({:?}): {}{}\n", p.name, p.status, p.note.as_deref().unwrap_or(""), statuses));
        if let Some(w) = &p.witness {
            let png = w.replace(".json", ".png");
            s.push_str(&format!("\n  ![{}]({png})\n\n", p.name));
        }
        let eq = "counterexamples/region_convergence_equilibrium";
        if p.note.as_deref().is_some_and(|n| n.contains(eq)) && p.witness.as_deref() != Some(&format!("{eq}.json")) {
            s.push_str(&format!("\n  ![the equilibrium]({eq}.png)\n\n"));
        }
    }
    s
}

/// One row of the SCP-against-random comparison.
#[derive(Debug, Clone, Serialize)]
pub struct CompareRow {
    /// "random" or "scp"
    pub method: String,
    /// seeds whose search found a counterexample within the budget
    pub falsified: usize,
    /// seeds run
    pub seeds: usize,
    /// median evaluations to the first counterexample over the seeds that found one
    pub median_evaluations: Option<f64>,
}

/// Evaluations to the first counterexample of a pointwise claim by pure random sampling
/// and by SCP (8 samples, then trust-region steps from the best), over seeds 1..=seeds
/// under the same budget, as ARCH-COMP reports falsifiers.
pub fn compare(
    s: &Scenario,
    spec: &PropertySpec,
    property: &str,
    seeds: u64,
    budget: usize,
) -> Result<Vec<CompareRow>> {
    let claim = match property {
        "lyapunov_identity" => Pointwise::Identity,
        "lyapunov_decrease" => Pointwise::Decrease,
        other => {
            return Err(CorralError::invalid(
                "--property",
                format!("\"{other}\""),
                "must be lyapunov_identity or lyapunov_decrease",
            ))
        }
    };
    let sys = &s.system;
    let dom = spec.domain();
    let threshold = if claim == Pointwise::Identity { spec.tolerances.identity } else { spec.tolerances.decrease };
    let draw = |seed: u64, k: usize| {
        let mut rng = SplitMix::stream(seed, k as u64);
        sampling::draw(sys, &s.initial, &dom, &mut rng).filter(|pt| margin_ok(sys, spec, pt))
    };
    let random: Vec<Option<usize>> = (1..=seeds)
        .into_par_iter()
        .map(|seed| {
            (0..budget)
                .find(|&k| draw(seed, k).is_some_and(|pt| claims::violation(sys, claim, &pt) > threshold))
                .map(|k| k + 1)
        })
        .collect();
    let settings = scp::ScpSettings { steps: spec.scp.steps * 4, radius: spec.scp.radius, min_radius: 1e-7 };
    let scp_hits: Vec<Option<usize>> = (1..=seeds)
        .into_par_iter()
        .map(|seed| {
            let warm = 8.min(budget);
            let pt = match warm_start(warm, |k| draw(seed, k), |pt| claims::violation(sys, claim, pt), threshold) {
                Ok(hit) => return Some(hit),
                Err(best) => best?,
            };
            run_scp(sys, spec, claim, claims::to_vec(&pt), &settings, budget - warm, threshold)
                .first_hit
                .map(|h| h + warm)
        })
        .collect();
    Ok(vec![median_row("random", &random), median_row("scp", &scp_hits)])
}

/// The margin a trajectory claim is judged by (negative = falsified).
fn trajectory_margin(g: &trajectory::Margins, property: &str) -> f64 {
    match property {
        "collision_avoidance" => g.collision,
        "connectivity" => g.connectivity,
        _ => g.region,
    }
}

/// Simulations to the first counterexample of a trajectory claim from sampled initial
/// conditions (the scenario's own initial state excluded), over seeds 1..=seeds: pure
/// random sampling against trust-region steps on the initial positions whose gradient is
/// taken by forward differences of the simulated margin (2N + 1 simulations per
/// gradient), each step a Clarabel SOCP that keeps the neighbour graph. Both methods
/// count simulations.
pub fn compare_trajectory(
    s: &Scenario,
    spec: &PropertySpec,
    property: &str,
    seeds: u64,
    budget: usize,
) -> Result<Vec<CompareRow>> {
    if !["collision_avoidance", "connectivity", "region_convergence"].contains(&property) {
        return Err(CorralError::invalid("--property", format!("\"{property}\""), "is not a trajectory claim"));
    }
    let sys = &s.system;
    let dom = spec.domain();
    let safety = spec.safety_fraction * sys.pot.r;
    let m = sys.m();
    let n = sys.n;
    let draw = |seed: u64, k: usize| {
        trajectory::draw_initial(sys, &s.initial, &dom, &mut SplitMix::stream(seed ^ 0xC0B, k as u64 + 1))
    };
    let margin_of = |pt: &Point<f64>| trajectory_margin(&trajectory::margins(sys, pt, &s.sim, safety, None), property);
    let random: Vec<Option<usize>> = (1..=seeds)
        .into_par_iter()
        .map(|seed| (0..budget).find(|&k| draw(seed, k).is_some_and(|pt| margin_of(&pt) < 0.0)).map(|k| k + 1))
        .collect();
    // the initial positions as the search variable; everything else as in the scenario
    let with_positions = |base: &Point<f64>, x: &[f64]| {
        let mut pt = base.clone();
        for i in 0..n {
            pt.x[i * m] = [x[2 * i], x[2 * i + 1]];
        }
        pt
    };
    let keeps_graph = |x: &[f64]| {
        let pos: Vec<[f64; 2]> = x.chunks(2).map(|c| [c[0], c[1]]).collect();
        trajectory::keeps_graph(&pos, &sys.neighbors, sys.pot.big_r, dom.eps)
    };
    let graph_constraints = |x: &[f64]| {
        let mut c = scp::Convex::default();
        for i in 0..n {
            for j in (i + 1)..n {
                let d = [x[2 * i] - x[2 * j], x[2 * i + 1] - x[2 * j + 1]];
                let nrm = (d[0] * d[0] + d[1] * d[1]).sqrt().max(1e-12);
                let nh = [d[0] / nrm, d[1] / nrm];
                let row = vec![(2 * i, -nh[0]), (2 * i + 1, -nh[1]), (2 * j, nh[0]), (2 * j + 1, nh[1])];
                if sys.neighbors[i].binary_search(&j).is_ok() {
                    let rows = (0..2).map(|comp| vec![(2 * i + comp, 1.0), (2 * j + comp, -1.0)]).collect();
                    c.soc.push((sys.pot.big_r - dom.eps, rows, d.to_vec()));
                    c.linear.push((row, nrm - dom.eps));
                } else {
                    c.linear.push((row, nrm - sys.pot.big_r - dom.eps));
                }
            }
        }
        c
    };
    let settings = scp::ScpSettings { steps: budget, radius: spec.scp.radius * 2.0, min_radius: 1e-6 };
    let gradient: Vec<Option<usize>> = (1..=seeds)
        .into_par_iter()
        .map(|seed| {
            let warm = 2.min(budget);
            // violation = −margin: a counterexample when it exceeds 0
            let base = match warm_start(warm, |k| draw(seed, k), |pt| -margin_of(pt), 0.0) {
                Ok(hit) => return Some(hit),
                Err(best) => best?,
            };
            let x0: Vec<f64> = (0..n).flat_map(|i| base.x[i * m]).collect();
            let value = |x: &[f64]| -margin_of(&with_positions(&base, x));
            let grad = |x: &[f64]| {
                let v = value(x);
                let h = 1e-5;
                let g = (0..x.len())
                    .map(|k| {
                        let mut y = x.to_vec();
                        y[k] += h;
                        (value(&y) - v) / h
                    })
                    .collect();
                (v, g)
            };
            scp::maximise(x0, &value, &grad, &graph_constraints, &keeps_graph, &settings, budget - warm, 0.0)
                .first_hit
                .map(|h| h + warm)
        })
        .collect();
    Ok(vec![median_row("random", &random), median_row("fd-gradient scp", &gradient)])
}

/// The first `warm` draws of a comparison: `Ok(k + 1)` at the first draw whose violation
/// exceeds `threshold`, else `Err` with the draw of the largest violation (the start of the
/// gradient method), if any draw was admissible.
fn warm_start<T>(
    warm: usize,
    draw: impl Fn(usize) -> Option<T>,
    violation: impl Fn(&T) -> f64,
    threshold: f64,
) -> std::result::Result<usize, Option<T>> {
    let mut best: Option<(T, f64)> = None;
    for k in 0..warm {
        if let Some(pt) = draw(k) {
            let v = violation(&pt);
            if v > threshold {
                return Ok(k + 1);
            }
            if best.as_ref().is_none_or(|b| v > b.1) {
                best = Some((pt, v));
            }
        }
    }
    Err(best.map(|b| b.0))
}

fn median_row(method: &str, hits: &[Option<usize>]) -> CompareRow {
    let mut v: Vec<f64> = hits.iter().flatten().map(|&h| h as f64).collect();
    v.sort_by(f64::total_cmp);
    let median = (!v.is_empty()).then(|| {
        if v.len() % 2 == 1 {
            v[v.len() / 2]
        } else {
            0.5 * (v[v.len() / 2 - 1] + v[v.len() / 2])
        }
    });
    CompareRow { method: method.into(), falsified: v.len(), seeds: hits.len(), median_evaluations: median }
}
