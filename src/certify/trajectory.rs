//! Trajectory claims (Theorem 1): no two agents collide, neighbour pairs stay closer than
//! R, every agent ends inside Ω, and the estimates stay bounded — checked on simulated
//! runs from the scenario's own initial state and from sampled initial conditions that
//! keep the scenario's assumptions (the same neighbour graph, no pair at R).

use super::property::{Claim, Kind, Property};
use super::report::{ClaimReport, Status};
use super::sampling::{self, SplitMix};
use super::witness::{Replay, View, Witness, WitnessPlot};
use super::{elapsed_over, Context};
use crate::error::{CorralError, Result};
use crate::geometry;
use crate::io::StateFile;
use crate::model::Dynamics;
use crate::point::Point;
use crate::scenario::Scenario;
use crate::sim::{self, SimSettings};
use crate::system::{CollisionPairs, System};
use rayon::prelude::*;
use std::time::Instant;

/// `collision_avoidance`: no two agents (any pair) come closer than the safety distance.
pub struct CollisionAvoidance;
/// `connectivity`: neighbour pairs stay closer than R, so G stays connected.
pub struct Connectivity;
/// `bounded_estimates`: Θ̂ stays bounded (reported on the finite horizon).
pub struct BoundedEstimates;

macro_rules! run_claim {
    ($t:ty, $p:expr) => {
        impl Claim for $t {
            const KIND: Kind = Kind::Trajectory;
            fn search(ctx: &Context) -> Result<ClaimReport> {
                // the scenario's own run is not a random draw: the others are
                let sampled = ctx.trajectory_runs().runs.len().saturating_sub(1);
                Ok(claim_report(ctx, $p)?.settle(sampled))
            }
            fn replay(s: &Scenario, w: &Witness) -> Result<Replay> {
                replay_run(s, w, $p)
            }
        }
    };
}
run_claim!(CollisionAvoidance, Property::CollisionAvoidance);
run_claim!(Connectivity, Property::Connectivity);

impl Claim for BoundedEstimates {
    const KIND: Kind = Kind::Trajectory;
    fn search(ctx: &Context) -> Result<ClaimReport> {
        let all = ctx.trajectory_runs();
        let results = &all.runs;
        let max_th = results.iter().map(|r| r.margins.max_theta_hat).fold(0.0, f64::max);
        let finite = results.iter().all(|r| r.margins.max_theta_hat.is_finite());
        Ok(ClaimReport {
            status: if finite { Status::Holds } else { Status::Falsified },
            checked: results.len(),
            worst: Some(max_th),
            evaluations: results.len(),
            note: Some(format!("largest |θ̂_i,l| along the {} simulated runs (finite horizon: boundedness for all time is not provable by simulation)", results.len())),
            time_limit_cut: all.cut(),
            ..ClaimReport::new(Property::BoundedEstimates, "simulation")
        }
        .settle(0))
    }
    fn replay(_s: &Scenario, _w: &Witness) -> Result<Replay> {
        Err(CorralError::invalid("property", "\"bounded_estimates\"", "has no witnesses to replay"))
    }
}

/// Re-simulate a trajectory witness at tolerances a hundred times tighter and measure its
/// margin again.
pub(crate) fn replay_run(s: &Scenario, w: &Witness, p: Property) -> Result<Replay> {
    let sys = &s.system;
    let spec = &w.spec;
    let threshold = match p {
        Property::CollisionAvoidance => {
            let safety = spec.safety_fraction * sys.pot.r;
            w.expect_threshold(safety, "safety_fraction · ranges.danger")?;
            safety
        }
        _ => {
            w.expect_threshold(0.0, "claim (a margin against 0)")?;
            0.0
        }
    };
    let pt = w.state.to_point(sys)?;
    // the initial condition keeps the scenario's assumptions: its own initial state, or one
    // with the same neighbour graph kept with the spec's margin
    let pos = pt.positions(sys.layout());
    if pos != s.initial.positions(sys.layout())
        && !geometry::keeps_graph(&pos, &sys.neighbors, sys.pot.big_r, spec.domain.eps)
    {
        return Err(CorralError::invalid(
            "state.q",
            "the initial positions",
            format!("must keep the scenario's neighbour graph with margin domain.eps = {} m", spec.domain.eps),
        ));
    }
    let mut set = s.sim.clone();
    set.rtol *= 0.01;
    set.atol *= 0.01;
    let margin = trajectory_margin(&margins(sys, &pt, &set, threshold, None), p);
    Ok(Replay { confirmed: margin < 0.0, violation: -margin, error: 0.0 })
}

/// The runs of the trajectory claims and how many were planned.
#[derive(Debug, Clone)]
pub struct TrajectoryRuns {
    /// the runs simulated (the scenario's own first)
    pub runs: Vec<TrajectoryRun>,
    /// the runs the spec asked for (fewer were simulated when the time limit passed)
    pub planned: usize,
}

impl TrajectoryRuns {
    /// Whether the time limit cut the runs: fewer simulated than planned, or one truncated.
    pub fn cut(&self) -> bool {
        self.runs.len() < self.planned || self.runs.iter().any(|r| r.margins.truncated)
    }
}

/// One simulated run of the trajectory claims: its initial state, margins and samples.
#[derive(Debug, Clone)]
pub struct TrajectoryRun {
    /// the initial state
    pub initial: Point<f64>,
    /// its margins
    pub margins: Margins,
    /// the run
    pub run: sim::Run,
}

/// Robustness margins of one run (negative = the claim fails on it).
#[derive(Debug, Clone)]
pub struct Margins {
    /// min over time and all pairs of (distance − safety distance) (m)
    pub collision: f64,
    /// the pair (0-based) and time of that minimum
    pub collision_at: (usize, usize, f64),
    /// min over time of the distance between collision pairs (m; ∞ if none came within r)
    pub min_collision_pair: f64,
    /// max over time of the largest neighbour distance (m)
    pub max_neighbor: f64,
    /// min over time of (R − largest neighbour distance) (m)
    pub connectivity: f64,
    /// the neighbour pair (0-based) and time of that minimum
    pub connectivity_at: (usize, usize, f64),
    /// r_0 − largest distance of an agent from q_0 at the final time (m)
    pub region: f64,
    /// largest |θ̂_{i,l}| seen
    pub max_theta_hat: f64,
    /// whether the run reached t_end
    pub complete: bool,
    /// whether the wall-clock limit cut the run (then region_convergence says nothing)
    pub truncated: bool,
}

/// Simulate from `initial` and measure the margins.
pub fn margins<M: Dynamics>(
    sys: &System<M>,
    initial: &Point<f64>,
    set: &SimSettings,
    safety: f64,
    deadline: Option<std::time::Instant>,
) -> Margins {
    simulate_margins(sys, initial, set, safety, deadline).0
}

/// [`margins`], with the simulated run.
pub fn simulate_margins<M: Dynamics>(
    sys: &System<M>,
    initial: &Point<f64>,
    set: &SimSettings,
    safety: f64,
    deadline: Option<std::time::Instant>,
) -> (Margins, sim::Run) {
    let run = sim::simulate_until(sys, initial, set, deadline, |_| {});
    let truncated = matches!(run.stop, sim::Stop::Deadline { .. });
    let mut g = Margins {
        collision: f64::INFINITY,
        collision_at: (0, 0, 0.0),
        min_collision_pair: f64::INFINITY,
        max_neighbor: 0.0,
        connectivity: f64::INFINITY,
        connectivity_at: (0, 0, 0.0),
        region: f64::NEG_INFINITY,
        max_theta_hat: 0.0,
        complete: run.stop == sim::Stop::ReachedEnd,
        truncated,
    };
    for s in &run.samples {
        let d = &s.dist;
        if d.min_pair - safety < g.collision {
            g.collision = d.min_pair - safety;
            g.collision_at = (d.min_pair_agents.0, d.min_pair_agents.1, s.point.t);
        }
        g.min_collision_pair = g.min_collision_pair.min(d.min_collision_pair);
        g.max_neighbor = g.max_neighbor.max(d.max_neighbor);
        if sys.pot.big_r - d.max_neighbor < g.connectivity {
            g.connectivity = sys.pot.big_r - d.max_neighbor;
            g.connectivity_at = (d.max_neighbor_agents.0, d.max_neighbor_agents.1, s.point.t);
        }
        g.max_theta_hat = s.point.th.iter().fold(g.max_theta_hat, |a, b| a.max(b.abs()));
    }
    if let Some(last) = run.samples.last() {
        let l = sys.layout();
        let c = sys.region.centre(last.point.t);
        let far = (0..sys.n).map(|i| geometry::dist(last.point.x[l.pos(i)], c)).fold(0.0, f64::max);
        g.region = sys.pot.r0 - far;
    }
    if truncated {
        g.region = f64::NAN;
    } else if !g.complete {
        // a run that stopped early (a barrier breach, a blow-up) did not end inside Ω
        g.region = g.region.min(-0.0);
    }
    (g, run)
}

/// An initial condition satisfying the scenario's assumptions: the formation jittered
/// with the same neighbour graph (neighbours closer than R − ε, others farther than
/// R + ε, all pairs farther than ε) and moved up to `offset` from where it started;
/// higher states and estimates as in the scenario.
pub fn draw_initial<M: Dynamics>(
    sys: &System<M>,
    initial: &Point<f64>,
    dom: &sampling::Domain,
    rng: &mut SplitMix,
) -> Option<Point<f64>> {
    let m = sys.m();
    let ang = rng.range(0.0, std::f64::consts::TAU);
    let rad = dom.offset * rng.uniform().sqrt();
    let mut x = initial.x.clone();
    for i in 0..sys.n {
        x[i * m][0] += rad * ang.cos();
        x[i * m][1] += rad * ang.sin();
    }
    let keeps_graph = |x: &[[f64; 2]]| {
        let pos: Vec<[f64; 2]> = x.iter().step_by(m).copied().collect();
        geometry::keeps_graph(&pos, &sys.neighbors, sys.pot.big_r, dom.eps)
    };
    for i in 0..sys.n {
        for _ in 0..16 {
            let old = x[i * m];
            x[i * m] = [old[0] + rng.range(-dom.jitter, dom.jitter), old[1] + rng.range(-dom.jitter, dom.jitter)];
            if keeps_graph(&x) {
                break;
            }
            x[i * m] = old;
        }
    }
    keeps_graph(&x).then(|| Point { t: initial.t, x, th: initial.th.clone() })
}

/// The runs of the trajectory claims: the scenario's own initial state first, then
/// sampled initial conditions, two at a time, until the count or the time limit.
pub(crate) fn simulate_runs(ctx: &Context) -> TrajectoryRuns {
    let (s, spec, run, progress) = (ctx.scenario, ctx.spec, ctx.run, ctx.progress);
    let sys = &s.system;
    let start = Instant::now();
    let safety = spec.safety_fraction * sys.pot.r;
    let dom = &spec.domain;
    let n = spec.trajectories.max(1);
    let inits: Vec<Point<f64>> = std::iter::once(s.initial.clone())
        .chain(
            (1..n)
                .filter_map(|k| draw_initial(sys, &s.initial, dom, &mut SplitMix::stream(run.seed ^ 0x7A7, k as u64))),
        )
        .collect();
    let mut results: Vec<TrajectoryRun> = Vec::new();
    let deadline = start + std::time::Duration::from_secs_f64(run.time_limit);
    for chunk in inits.chunks(2) {
        if elapsed_over(&start, run.time_limit) && !results.is_empty() {
            break;
        }
        let got: Vec<(Margins, sim::Run)> =
            chunk.par_iter().map(|p| simulate_margins(sys, p, &s.sim, safety, Some(deadline))).collect();
        results.extend(chunk.iter().cloned().zip(got).map(|(initial, (margins, run))| TrajectoryRun {
            initial,
            margins,
            run,
        }));
        progress("trajectories", results.len(), inits.len());
    }
    TrajectoryRuns { runs: results, planned: inits.len() }
}

/// The margin a trajectory claim is judged by (negative = falsified).
pub(crate) fn trajectory_margin(g: &Margins, p: Property) -> f64 {
    match p {
        Property::CollisionAvoidance => g.collision,
        Property::Connectivity => g.connectivity,
        _ => g.region,
    }
}

/// The report of one trajectory claim over the runs: the worst margin, the first run
/// whose violation replays as the witness, and what the runs say about the certified
/// bounds.
pub(crate) fn claim_report(ctx: &Context, name: Property) -> Result<ClaimReport> {
    let (s, spec, run) = (ctx.scenario, ctx.spec, ctx.run);
    let sys = &s.system;
    let safety = spec.safety_fraction * sys.pot.r;
    // V_m at a run's initial state: the c of its certified bounds (proofs/exact-controller.md)
    let run_v0 = |p: &Point<f64>| crate::lyapunov::lyapunov(sys, &sys.structure(&p.x), p);
    let all = ctx.trajectory_runs();
    let results = &all.runs;
    let (threshold, what) = match name {
        Property::CollisionAvoidance => (safety, format!("min over all pairs (not only collision pairs) and time of distance − {safety} m ({}·r)", spec.safety_fraction)),
        Property::Connectivity => (0.0, "min over time of R − largest neighbour distance (m); G stays connected while every pair of G is closer than R".to_string()),
        _ => (0.0, "r_0 − largest distance of an agent from q_0 at t_end (m); a run that stopped early counts as not inside".to_string()),
    };
    let margin = |g: &Margins| trajectory_margin(g, name);
    // NaN margins (runs cut by the wall clock, for region_convergence) are skipped
    let worst = results.iter().map(|r| margin(&r.margins)).filter(|v| !v.is_nan()).fold(f64::INFINITY, f64::min);
    let mut witness = None;
    let mut spurious = 0;
    let mut first = None;
    for (k, tr) in results.iter().enumerate() {
        let (p, g, r) = (&tr.initial, &tr.margins, &tr.run);
        if margin(g).is_nan() || margin(g) >= 0.0 {
            continue;
        }
        let method = if k == 0 { "scenario initial state" } else { "sampled initial condition" };
        let mut w = Witness::new(name, s, spec, StateFile::from_point(sys, p), -margin(g), threshold, method)?;
        let again = replay_run(s, &w, name)?;
        if again.confirmed {
            w.recheck = [again.violation, 0.0];
            let (at, mark) = match name {
                Property::CollisionAvoidance => (g.collision_at.2, Some((g.collision_at.0, g.collision_at.1))),
                Property::Connectivity => (g.connectivity_at.2, Some((g.connectivity_at.0, g.connectivity_at.1))),
                _ => (r.samples.last().map(|x| x.point.t).unwrap_or(0.0), None),
            };
            witness = Some(w.write(&run.out, name.name())?);
            ctx.plot(WitnessPlot {
                stem: name.name().into(),
                title: w.run_title(at, mark),
                system: sys.clone(),
                view: View::Run { run: r.clone(), at, mark },
            });
            first = Some(k + 1);
            break;
        }
        spurious += 1;
    }
    let extra = match name {
        Property::CollisionAvoidance => {
            let (i, j, t) = results
                .iter()
                .min_by(|a, b| a.margins.collision.total_cmp(&b.margins.collision))
                .map(|r| r.margins.collision_at)
                .unwrap_or((0, 0, 0.0));
            let nb = sys.is_neighbor(i, j);
            let kind = match (nb, sys.collision_pairs) {
                (true, _) => "neighbours",
                (false, CollisionPairs::Neighbors) => {
                    "not neighbours: no potential between them with collision_pairs = \"neighbors\""
                }
                (false, CollisionPairs::Sensed) => {
                    "not neighbours; a collision pair whenever closer than r (\"sensed\")"
                }
            };
            let held = results
                .iter()
                .filter(|r| r.margins.min_collision_pair >= sys.pot.certified_min_separation(run_v0(&r.initial)))
                .count();
            let closest_cp = results.iter().map(|r| r.margins.min_collision_pair).fold(f64::INFINITY, f64::min);
            format!(
                "; closest: agents {} and {} at t = {t:.2} s ({kind}); collision pairs came no closer than {closest_cp:.3e} m; the certified separation of docs/maths.md §5 (c = V_m(0) of each run) held on {held} of {} runs",
                i + 1,
                j + 1,
                results.len()
            )
        }
        Property::Connectivity => {
            let held = results
                .iter()
                .filter(|r| r.margins.max_neighbor <= sys.pot.certified_max_neighbor_distance(run_v0(&r.initial)))
                .count();
            let far = results.iter().map(|r| r.margins.max_neighbor).fold(0.0, f64::max);
            format!(
                "; neighbour pairs came no farther apart than {far:.6} m; the certified distance bound of docs/maths.md §5 (c = V_m(0) of each run) held on {held} of {} runs",
                results.len()
            )
        }
        _ => String::new(),
    };
    Ok(ClaimReport {
        status: ClaimReport::status_from_witness(&witness),
        checked: results.len(),
        worst: worst.is_finite().then_some(worst),
        threshold: Some(0.0),
        witness,
        evaluations: results.len(),
        first_counterexample_at: first,
        spurious,
        note: Some(format!(
            "margin = {what}{extra}; {} of {} runs cut by the time limit{}",
            results.iter().filter(|r| r.margins.truncated).count(),
            results.len(),
            if name == Property::RegionConvergence && results.iter().all(|r| r.margins.truncated) {
                " (no run reached t_end: the claim at t_end is unchecked)"
            } else {
                ""
            }
        )),
        time_limit_cut: all.cut(),
        ..ClaimReport::new(name, "simulation (scenario's initial state, then sampled initial conditions)")
    })
}
