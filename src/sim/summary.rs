//! summary.json of `corral simulate`: a run condensed into the fields of the file format.

use super::run::{Run, Stop};
use crate::model::Dynamics;
use crate::system::System;
use serde::Serialize;

/// summary.json of `corral simulate` (its fields are listed in README, Commands).
#[derive(Debug, Clone, Serialize)]
#[allow(non_snake_case)]
pub struct Summary {
    /// scenario name
    pub scenario: String,
    /// controller, potentials, collision pairs
    pub controller: String,
    /// potentials option
    pub potentials: String,
    /// collision-pairs option
    pub collision_pairs: String,
    /// how the loop departs from the theorem's (`[implementation]`, `[adaptation]`), one
    /// line each; absent for the ideal loop
    #[serde(skip_serializing_if = "Vec::is_empty", default)]
    pub implementation: Vec<String>,
    /// final time reached (s)
    pub t_end: f64,
    /// why the run stopped
    pub stop: Stop,
    /// first sample time after which every agent stays in Ω (null if never)
    pub all_inside_time: Option<f64>,
    /// Σ_i P_{i,0} at the end
    pub final_sum_target_potential: f64,
    /// Σ P_{i,j} at the end
    pub final_sum_collision_potential: f64,
    /// min over all pairs and all samples (m)
    pub min_pair_distance: f64,
    /// the agents (1-based) of that pair
    pub min_pair_agents: [usize; 2],
    /// min over collision pairs (m)
    pub min_collision_pair_distance: f64,
    /// max over neighbour pairs (m)
    pub max_neighbor_distance: f64,
    /// every pair that came closer than the danger radius r at a sample, closest first:
    /// whether a collision potential protects it (a neighbour pair, or any pair with
    /// collision_pairs = "sensed") says whether the paper's collision claim covers it
    pub pairs_within_danger: Vec<CloseApproach>,
    /// V_m(0)
    pub V0: f64,
    /// largest rise of V_m between consecutive samples (0 if it never rose)
    pub max_V_increase: f64,
    /// the time at which that rise ends (null if none)
    pub max_V_increase_time: Option<f64>,
    /// lower bound on collision-pair distances while V_m ≤ V0 (docs/maths.md §5)
    pub min_separation_bound: f64,
    /// upper bound on neighbour distances while V_m ≤ V0
    pub max_neighbor_distance_bound: f64,
    /// did every sample respect the bounds
    pub bounds_respected: bool,
    /// "proved" when the bounds' premise V_m(t) ≤ V_m(0) rests on the written proof of (17)
    /// — the exact controller in the theorem's loop, smooth enough potentials (the smooth
    /// shape, or m = 1) — with V_m(0) and the bounds in interval arithmetic, and this run
    /// agrees (the identity (17) at every sample to 1e-8, V_m never rising between samples by
    /// more than 1e-6·V0, t_end reached); else "observed": the bounds are then only numbers
    /// the run happened to respect.
    pub bounds_status: BoundsStatus,
    /// what the premise V_m(t) ≤ V_m(0) was checked on
    pub bounds_premise: String,
    /// the premise that failed, when the bounds are only observed
    pub bounds_premise_failed: Option<String>,
    /// the control effort on the output grid
    pub control_effort: ControlEffort,
    /// accepted integrator steps
    pub steps: usize,
    /// rejected integrator steps
    pub rejected_steps: usize,
    /// right-hand-side evaluations
    pub rhs_evaluations: usize,
    /// the integration method (`simulation.method`)
    pub method: &'static str,
    /// accepted steps taken by RODAS4 (all of them with "rodas4", the stiff stretches with "auto")
    pub implicit_steps: usize,
    /// exact Jacobians evaluated for RODAS4 steps (each one dual evaluation per state)
    pub jacobians: usize,
    /// wall-clock seconds of the integration and sampling (left out of the copies that
    /// `corral figures` writes, which are committed and must not change from run to run)
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wall_seconds: Option<f64>,
}

/// A pair that came closer than r.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CloseApproach {
    /// the agents, 1-based
    pub agents: [usize; 2],
    /// their smallest distance over the samples (m)
    pub min_distance: f64,
    /// the sample time of it (s)
    pub time: f64,
    /// whether a collision potential acts on the pair
    pub protected: bool,
}

/// The pairs closer than r at some sample of a run, closest first (samples where no pair
/// is that close are skipped at the cost of one comparison).
pub fn close_approaches<M: Dynamics>(sys: &System<M>, run: &Run) -> Vec<CloseApproach> {
    let l = sys.layout();
    let r = sys.pot.r;
    let mut found: std::collections::BTreeMap<(usize, usize), (f64, f64)> = Default::default();
    for smp in run.samples.iter().filter(|s| s.dist.min_pair < r) {
        let pos: Vec<[f64; 2]> = (0..sys.n).map(|i| smp.point.x[l.pos(i)]).collect();
        // the grid's candidates (a hair wider than r), then the exact test d < r
        for (i, j) in crate::graph::pairs_within(&pos, r * (1.0 + 1e-9), false) {
            let d = crate::geometry::dist(pos[i], pos[j]);
            if d < r {
                let e = found.entry((i, j)).or_insert((d, smp.point.t));
                if d < e.0 {
                    *e = (d, smp.point.t);
                }
            }
        }
    }
    let mut v: Vec<CloseApproach> = found
        .into_iter()
        .map(|((i, j), (d, t))| CloseApproach {
            agents: [i + 1, j + 1],
            min_distance: d,
            time: t,
            protected: sys.is_neighbor(i, j) || sys.collision_pairs == crate::system::CollisionPairs::Sensed,
        })
        .collect();
    v.sort_by(|a, b| a.min_distance.total_cmp(&b.min_distance));
    v
}

/// How far the bounds of docs/maths.md §5 are established: three words, never more than was shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BoundsStatus {
    /// the premise V_m(t) ≤ V_m(0) proved for all t: by the written proof of (17), V_m(0)
    /// and the bounds in interval arithmetic
    Proved,
    /// the premise checked on samples only and held there: the bounds hold if V_m does not
    /// rise between the samples either (read in reports of earlier versions; corral now
    /// says `proved` or `observed`)
    Conditional,
    /// the premise failed or was not checked: the bounds are numbers the run respected
    Observed,
}

/// The premise of the written proof behind the bounds of docs/maths.md §5 — V̇_m ≤ 0 by
/// (17) for the exact controller, the theorem's loop and potentials C^m (proofs/exact-controller.md)
/// — or what of it a system does not meet.
pub fn written_premise<M: Dynamics>(sys: &System<M>) -> Option<String> {
    if !sys.runs(crate::laws::Controller::Exact) {
        return Some(format!("the controller is {}, not the exact one: (17) is not its identity", sys.law_name()));
    }
    if let Some(d) = sys.implementation.departures().first() {
        return Some(format!("the loop departs from the theorem's ({d}): (17) is not its identity"));
    }
    if sys.pot.shape == crate::potential::Shape::Paper && sys.m() >= 2 {
        return Some("the paper's potentials are only C¹: V_m and u jump where an agent crosses ∂Ω or r".into());
    }
    None
}

/// The first premise of the bounds of docs/maths.md §5 that fails on a run, if any: the
/// written proof's ([`written_premise`]), then the run's agreement with it.
pub fn bounds_premise<M: Dynamics>(sys: &System<M>, run: &Run) -> Option<String> {
    if let Some(w) = written_premise(sys) {
        return Some(w);
    }
    let v0 = run.samples.first()?.v;
    for w in run.samples.windows(2) {
        if w[1].v - w[0].v > 1e-6 * v0.abs().max(1.0) {
            return Some(format!("V_m rose by {:.3e} at t = {:.2} s", w[1].v - w[0].v, w[1].point.t));
        }
    }
    let worst =
        run.samples.iter().map(|s| crate::lyapunov::evaluate(sys, &s.point).identity_residual()).fold(0.0, f64::max);
    if worst.is_nan() || worst > 1e-8 {
        return Some(format!("the identity (17) fails along the run (residual {worst:.3e})"));
    }
    if run.stop != Stop::ReachedEnd {
        return Some("the run stopped before t_end".into());
    }
    None
}

/// The control effort of a run, on its output grid: the largest |u_i| over agents and
/// output times, with who and when, and ∫|u_i|² dt per agent by the trapezoidal rule over
/// the output times (what the plant received between them is not looked at).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ControlEffort {
    /// the largest Euclidean norm |u_i(t)| at an output time (NaN where u is undefined)
    pub max_norm: f64,
    /// the agent (1-based) that needed it
    pub max_agent: usize,
    /// when (s)
    pub max_time: f64,
    /// ∫|u_i|² dt per agent (agent 1 first)
    pub integral_squared: Vec<f64>,
    /// what it is computed on
    pub over: String,
}

impl ControlEffort {
    /// The effort of inputs `u` (per output time, per agent) at times `t`.
    pub fn of(t: &[f64], u: &[Vec<[f64; 2]>]) -> ControlEffort {
        let n = u.first().map_or(0, |x| x.len());
        let norm = |v: [f64; 2]| (v[0] * v[0] + v[1] * v[1]).sqrt();
        // the largest finite norm; a non-finite input wins over every finite one (NaN, with
        // the first agent and time where u is undefined)
        let mut best: Option<(f64, usize, f64)> = None;
        let mut undefined: Option<(usize, f64)> = None;
        for (k, row) in u.iter().enumerate() {
            for (i, &v) in row.iter().enumerate() {
                let a = norm(v);
                if !a.is_finite() {
                    undefined.get_or_insert((i + 1, t[k]));
                } else if best.is_none_or(|b| a > b.0) {
                    best = Some((a, i + 1, t[k]));
                }
            }
        }
        let (max_norm, max_agent, max_time) = match (undefined, best) {
            (Some((i, at)), _) => (f64::NAN, i, at),
            (None, Some(b)) => b,
            (None, None) => (0.0, 1, t.first().copied().unwrap_or(0.0)),
        };
        let integral_squared = (0..n)
            .map(|i| {
                t.windows(2)
                    .zip(u.windows(2))
                    .map(|(w, x)| 0.5 * (w[1] - w[0]) * (norm(x[0][i]).powi(2) + norm(x[1][i]).powi(2)))
                    .sum()
            })
            .collect();
        ControlEffort {
            max_norm,
            max_agent,
            max_time,
            integral_squared,
            over: format!("the {} output times (trapezoidal rule between them)", t.len()),
        }
    }
}

/// The summary of a run of the scenario called `name`.
pub fn summarize<M: Dynamics>(name: &str, sys: &System<M>, run: &Run) -> Summary {
    let first = &run.samples[0];
    let last = run.samples.last().unwrap_or(first);
    let v0 = first.v;
    let mut all_inside_time = None;
    for smp in run.samples.iter().rev() {
        if smp.all_inside {
            all_inside_time = Some(smp.point.t);
        } else {
            break;
        }
    }
    let (mut max_inc, mut max_inc_t) = (0.0_f64, None);
    for w in run.samples.windows(2) {
        let d = w[1].v - w[0].v;
        if d > max_inc {
            max_inc = d;
            max_inc_t = Some(w[1].point.t);
        }
    }
    let min_pair = run.samples.iter().min_by(|a, b| a.dist.min_pair.total_cmp(&b.dist.min_pair)).unwrap_or(first);
    let min_cp = run.samples.iter().map(|x| x.dist.min_collision_pair).fold(f64::INFINITY, f64::min);
    let max_nb = run.samples.iter().map(|x| x.dist.max_neighbor).fold(0.0, f64::max);
    let premise = bounds_premise(sys, run);
    // the bounds for every V_m at most the enclosure's upper end of V_m(0), in interval
    // arithmetic: proved values, whatever the premise's status
    let v0_hi = crate::lyapunov::enclose_v(sys, &first.point).hi;
    let sep = sys.pot.proved_min_separation_bound(v0_hi);
    let nbd = sys.pot.proved_max_neighbor_distance_bound(v0_hi);
    Summary {
        scenario: name.into(),
        controller: sys.law_name().into(),
        potentials: sys.pot.shape.name().into(),
        collision_pairs: sys.collision_pairs.name().into(),
        implementation: sys.implementation.departures(),
        t_end: last.point.t,
        stop: run.stop.clone(),
        all_inside_time,
        final_sum_target_potential: last.sum_target,
        final_sum_collision_potential: last.sum_collision,
        min_pair_distance: min_pair.dist.min_pair,
        min_pair_agents: [min_pair.dist.min_pair_agents.0 + 1, min_pair.dist.min_pair_agents.1 + 1],
        min_collision_pair_distance: min_cp,
        max_neighbor_distance: max_nb,
        pairs_within_danger: close_approaches(sys, run),
        V0: v0,
        max_V_increase: max_inc,
        max_V_increase_time: max_inc_t,
        min_separation_bound: sep,
        max_neighbor_distance_bound: nbd,
        bounds_respected: min_cp >= sep && max_nb <= nbd,
        bounds_status: if premise.is_none() { BoundsStatus::Proved } else { BoundsStatus::Observed },
        bounds_premise: format!(
            "V_m(t) ≤ V_m(0) for all t, since V̇_m = −Σ κ|z|² ≤ 0 by (17) for the exact controller in the theorem's loop with potentials C^m (written proof: proofs/exact-controller.md); V_m(0) enclosed at the initial state and the bounds evaluated in outward-rounded interval arithmetic (machine-checked); this run's {} samples agree (V_m never rising by more than 1e-6·max(1, V0), (17) to 1e-8, t_end reached), else the bounds are only observed",
            run.samples.len()
        ),
        bounds_premise_failed: premise,
        control_effort: ControlEffort::of(
            &run.samples.iter().map(|s| s.point.t).collect::<Vec<_>>(),
            &super::run::inputs(sys, run),
        ),
        steps: run.counts.steps,
        rejected_steps: run.counts.rejected,
        rhs_evaluations: run.counts.rhs_evaluations,
        method: run.method.name(),
        implicit_steps: run.counts.implicit_steps,
        jacobians: run.counts.jacobians,
        wall_seconds: Some(run.wall_seconds),
    }
}
