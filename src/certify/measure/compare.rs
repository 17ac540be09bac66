//! A gradient method against pure random sampling: evaluations to the first
//! counterexample over seeds, under the same budget (as ARCH-COMP reports falsifiers).
//! The measurement behind the choice of method in [`crate::certify::claims::pointwise`]
//! (SCP after sampling) and [`crate::certify::claims::trajectory`] (derivative-free).

use crate::certify::campaign::margins;
use crate::certify::progress::elapsed_over;
use crate::certify::property::Property;
use crate::certify::search::pointwise::{draw_in_domain, run_scp, violation, Pointwise};
use crate::certify::search::sampling::SplitMix;
use crate::certify::search::scp;
use crate::certify::spec::PropertySpec;
use crate::error::{CorralError, Result};
use crate::model::Model;
use crate::point::Point;
use crate::scenario::Scenario;
use rayon::prelude::*;
use serde::Serialize;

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
    /// seeds whose search the time limit (or a stop request) ended before their budget,
    /// without a counterexample
    pub cut: usize,
}

/// How one seed's search ended.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Hit {
    /// a counterexample after this many evaluations
    Found(usize),
    /// the budget spent without one
    Missed,
    /// the time limit came first
    Cut,
}

/// The first `k < budget` for which `hit(k)` is true, as a [`Hit`]; `over()` is asked
/// before each evaluation.
fn first(budget: usize, over: &dyn Fn() -> bool, hit: impl Fn(usize) -> bool) -> Hit {
    for k in 0..budget {
        if over() {
            return Hit::Cut;
        }
        if hit(k) {
            return Hit::Found(k + 1);
        }
    }
    Hit::Missed
}

/// What a comparison may spend: seeds 1..=`seeds`, `budget` evaluations (or simulations)
/// per seed and method, and `time_limit` seconds for the whole comparison.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Budget {
    /// the seeds compared, 1..=seeds
    pub seeds: u64,
    /// evaluations per seed and method
    pub budget: usize,
    /// wall-clock seconds for the whole comparison
    pub time_limit: f64,
}

/// Evaluations to the first counterexample of a pointwise claim by pure random sampling
/// and by SCP (8 samples, then trust-region steps from the best), over seeds 1..=seeds
/// under the same budget, as ARCH-COMP reports falsifiers.
pub fn compare<M: Model>(s: &Scenario<M>, spec: &PropertySpec, property: &str, b: &Budget) -> Result<Vec<CompareRow>> {
    let Budget { seeds, budget, time_limit } = *b;
    let start = std::time::Instant::now();
    let over = || elapsed_over(&start, time_limit);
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
    let threshold = claim.threshold(spec);
    let draw = |seed: u64, k: usize| {
        let mut rng = SplitMix::stream(seed, k as u64);
        draw_in_domain(sys, spec, &s.initial, &mut rng)
    };
    let random: Vec<Hit> = (1..=seeds)
        .into_par_iter()
        .map(|seed| first(budget, &over, |k| draw(seed, k).is_some_and(|pt| violation(sys, claim, &pt) > threshold)))
        .collect();
    let settings = scp::ScpSettings {
        deadline: Some(start + std::time::Duration::from_secs_f64(time_limit)),
        ..scp::ScpSettings::from_spec(&spec.scp, 4, 1e-7)
    };
    let scp_hits: Vec<Hit> = (1..=seeds)
        .into_par_iter()
        .map(|seed| {
            let warm = 8.min(budget);
            let pt = match warm_start(warm, &over, |k| draw(seed, k), |pt| violation(sys, claim, pt), threshold) {
                Ok(hit) => return hit,
                Err(Some(best)) => best,
                Err(None) => return Hit::Missed,
            };
            let r = run_scp(sys, spec, claim, pt.to_decision(), &settings, budget - warm, threshold);
            scp_hit(&r, warm)
        })
        .collect();
    Ok(vec![median_row("random", &random), median_row("scp", &scp_hits)])
}

/// Simulations to the first counterexample of a trajectory claim from sampled initial
/// conditions (the scenario's own initial state excluded), over seeds 1..=seeds: pure
/// random sampling against trust-region steps on the initial positions whose gradient is
/// taken by forward differences of the simulated margin (2N + 1 simulations per
/// gradient), each step a Clarabel SOCP that keeps the neighbour graph. Both methods
/// count simulations.
pub fn compare_trajectory<M: Model>(
    s: &Scenario<M>,
    spec: &PropertySpec,
    property: &str,
    b: &Budget,
) -> Result<Vec<CompareRow>> {
    let Budget { seeds, budget, time_limit } = *b;
    let start = std::time::Instant::now();
    let over = || elapsed_over(&start, time_limit);
    let claim = match Property::from_name(property) {
        Some(p @ (Property::CollisionAvoidance | Property::Connectivity | Property::RegionConvergence)) => p,
        _ => return Err(CorralError::invalid("--property", format!("\"{property}\""), "is not a trajectory claim")),
    };
    let sys = &s.system;
    let dom = &spec.domain;
    let safety = spec.safety_fraction * sys.pot.r;
    let l = sys.layout();
    let n = sys.n;
    let draw = |seed: u64, k: usize| {
        margins::draw_initial(sys, &s.initial, dom, &mut SplitMix::stream(seed ^ 0xC0B, k as u64 + 1))
    };
    let margin_of = |pt: &Point<f64>| {
        // a run where a user's law failed finds nothing (NaN is never below 0)
        margins::simulate_margins(sys, pt, &s.sim, safety, None)
            .map_or(f64::NAN, |(g, _)| margins::trajectory_margin(&g, claim, spec))
    };
    let random: Vec<Hit> = (1..=seeds)
        .into_par_iter()
        .map(|seed| first(budget, &over, |k| draw(seed, k).is_some_and(|pt| margin_of(&pt) < 0.0)))
        .collect();
    // the initial positions as the search variable; everything else as in the scenario
    let with_positions = |base: &Point<f64>, x: &[f64]| {
        let mut pt = base.clone();
        for i in 0..n {
            pt.x[l.pos(i)] = [x[2 * i], x[2 * i + 1]];
        }
        pt
    };
    let keeps_graph = |x: &[f64]| {
        let pos: Vec<[f64; 2]> = x.chunks(2).map(|c| [c[0], c[1]]).collect();
        crate::geometry::keeps_graph(&pos, &sys.neighbors, sys.pot.big_r, dom.eps)
    };
    let graph_constraints = |x: &[f64]| {
        let mut c = scp::Convex::default();
        for i in 0..n {
            for j in (i + 1)..n {
                let d = [x[2 * i] - x[2 * j], x[2 * i + 1] - x[2 * j + 1]];
                let nrm = (d[0] * d[0] + d[1] * d[1]).sqrt().max(1e-12);
                let nh = [d[0] / nrm, d[1] / nrm];
                let row = vec![(2 * i, -nh[0]), (2 * i + 1, -nh[1]), (2 * j, nh[0]), (2 * j + 1, nh[1])];
                if sys.is_neighbor(i, j) {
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
    let settings = scp::ScpSettings {
        steps: budget,
        radius: spec.scp.radius * 2.0,
        min_radius: 1e-6,
        deadline: Some(start + std::time::Duration::from_secs_f64(time_limit)),
    };
    let gradient: Vec<Hit> = (1..=seeds)
        .into_par_iter()
        .map(|seed| {
            let warm = 2.min(budget);
            // violation = −margin: a counterexample when it exceeds 0
            let base = match warm_start(warm, &over, |k| draw(seed, k), |pt| -margin_of(pt), 0.0) {
                Ok(hit) => return hit,
                Err(Some(best)) => best,
                Err(None) => return Hit::Missed,
            };
            let x0: Vec<f64> = (0..n).flat_map(|i| base.x[l.pos(i)]).collect();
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
            let r = scp::maximise(x0, &value, &grad, &graph_constraints, &keeps_graph, &settings, budget - warm, 0.0);
            scp_hit(&r, warm)
        })
        .collect();
    Ok(vec![median_row("random", &random), median_row("fd-gradient scp", &gradient)])
}

/// How an SCP search after `warm` draws ended.
fn scp_hit(r: &scp::ScpResult, warm: usize) -> Hit {
    match r.first_hit {
        Some(h) => Hit::Found(h + warm),
        None if r.cut => Hit::Cut,
        None => Hit::Missed,
    }
}

/// The first `warm` draws of a comparison: `Ok(Found(k + 1))` at the first draw whose
/// violation exceeds `threshold` (`Ok(Cut)` when the time limit comes first), else `Err`
/// with the draw of the largest violation (the start of the gradient method), if any draw
/// was admissible.
fn warm_start<T>(
    warm: usize,
    over: &dyn Fn() -> bool,
    draw: impl Fn(usize) -> Option<T>,
    violation: impl Fn(&T) -> f64,
    threshold: f64,
) -> std::result::Result<Hit, Option<T>> {
    let mut best: Option<(T, f64)> = None;
    for k in 0..warm {
        if over() {
            return Ok(Hit::Cut);
        }
        if let Some(pt) = draw(k) {
            let v = violation(&pt);
            if v > threshold {
                return Ok(Hit::Found(k + 1));
            }
            if best.as_ref().is_none_or(|b| v > b.1) {
                best = Some((pt, v));
            }
        }
    }
    Err(best.map(|b| b.0))
}

fn median_row(method: &str, hits: &[Hit]) -> CompareRow {
    let mut v: Vec<f64> = hits
        .iter()
        .filter_map(|h| match h {
            Hit::Found(k) => Some(*k as f64),
            _ => None,
        })
        .collect();
    v.sort_by(f64::total_cmp);
    let median = (!v.is_empty()).then(|| {
        if v.len() % 2 == 1 {
            v[v.len() / 2]
        } else {
            0.5 * (v[v.len() / 2 - 1] + v[v.len() / 2])
        }
    });
    let cut = hits.iter().filter(|h| **h == Hit::Cut).count();
    CompareRow { method: method.into(), falsified: v.len(), seeds: hits.len(), median_evaluations: median, cut }
}
