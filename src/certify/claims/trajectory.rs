//! Trajectory claims, checked on simulated runs from the scenario's own initial state and
//! from sampled initial conditions that keep the scenario's assumptions (the same
//! neighbour graph, no pair at R): Theorem 1's conclusions that no two agents collide
//! (`collision_avoidance`, every pair; `collision_pair_avoidance`, the pairs the proof
//! covers), that neighbour pairs stay closer than R, and that the estimates stay bounded;
//! and the proof step V_m(t) ≤ V_m(0) along the runs. Region convergence, asymptotic, is
//! in [`region`](super::region).

use crate::certify::campaign::margins::{simulate_margins, threshold, trajectory_margin, Encounter, Margins};
use crate::certify::campaign::outcomes::{class_of, classes};
use crate::certify::campaign::runs::initial_of;
use crate::certify::campaign::stats::{clopper_pearson, Quantiles};
use crate::certify::claim::Claim;
use crate::certify::context::Context;
use crate::certify::property::Property;
use crate::certify::report::verdict::{ClaimReport, Status};
use crate::certify::report::witness::{Replay, View, Witness, WitnessPlot};
use crate::error::{CorralError, Result};
use crate::geometry;
use crate::io::StateFile;
use crate::model::Model;
use crate::scenario::Scenario;
use crate::system::CollisionPairs;
use std::time::Instant;

/// `collision_avoidance`: no two agents (any pair) come closer than the safety distance.
pub struct CollisionAvoidance;
/// `collision_pair_avoidance`: no collision pair (the pairs carrying a collision
/// potential: neighbours, or every pair closer than r with "sensed") comes closer than the
/// safety distance — what the proof covers.
pub struct CollisionPairAvoidance;
/// `connectivity`: neighbour pairs stay closer than R, so G stays connected.
pub struct Connectivity;
/// `lyapunov_along_runs`: V_m does not increase along the runs, so V_m(t) ≤ V_m(0) (the
/// proof's step from V̇_m ≤ 0 and continuity), to the spec's tolerance for integration
/// error.
pub struct LyapunovAlongRuns;
/// `bounded_estimates`: Θ̂ stays bounded — for all time, so a finite run says only how
/// large it grew.
pub struct BoundedEstimates;

macro_rules! run_claim {
    ($t:ty, $p:expr) => {
        impl Claim for $t {
            fn search<M: Model>(ctx: &Context<M>) -> Result<ClaimReport> {
                // the scenario's own run is not a random draw: the others are
                let sampled = ctx.campaign().sampled().count();
                Ok(super::tube::with_tube(ctx, $p, claim_report(ctx, $p)?)?.settle(sampled))
            }
            fn replay<M: Model>(s: &Scenario<M>, w: &Witness) -> Result<Replay> {
                // the embedded spec's time limit bounds the re-simulation as it bounded the search
                let deadline = std::time::Instant::now() + std::time::Duration::from_secs_f64(w.spec.time_limit);
                replay_run(s, w, $p, Some(deadline), None)
            }
        }
    };
}
run_claim!(CollisionAvoidance, Property::CollisionAvoidance);
run_claim!(CollisionPairAvoidance, Property::CollisionPairAvoidance);
run_claim!(Connectivity, Property::Connectivity);
run_claim!(LyapunovAlongRuns, Property::LyapunovAlongRuns);

impl Claim for BoundedEstimates {
    fn search<M: Model>(ctx: &Context<M>) -> Result<ClaimReport> {
        let all = ctx.campaign();
        let results = &all.records;
        let max_th = results.iter().map(|r| r.margins.max_theta_hat).fold(0.0, f64::max);
        // still growing: the largest |θ̂| of the last quarter of a run above that of the rest
        let growing = results.iter().filter(|r| r.estimates_growing).count();
        let blown: Vec<String> =
            results.iter().filter_map(|r| r.nonfinite_at.map(|t| format!("t = {t:.3} s"))).collect();
        let spec = ctx.spec;
        Ok(ClaimReport {
            status: Status::Inconclusive,
            checked: results.len(),
            worst: None,
            evaluations: results.len(),
            note: Some(format!(
                "an asymptotic claim (bounded for all time): a finite run cannot decide it. Largest |θ̂_i,l| along the {} runs: {max_th:.3e}; \
                 still growing in the last quarter of {growing} of them{}",
                results.len(),
                if blown.is_empty() {
                    String::new()
                } else {
                    format!("; {} runs became non-finite ({}): a blow-up of the integration, not a replayed counterexample", blown.len(), blown.join(", "))
                }
            )),
            time_limit_cut: all.cut(),
            outcomes: classes(all, Property::BoundedEstimates, spec),
            ..ClaimReport::new(Property::BoundedEstimates, "simulation")
        }
        .settle(0))
    }
    fn replay<M: Model>(_s: &Scenario<M>, _w: &Witness) -> Result<Replay> {
        Err(CorralError::invalid("property", "\"bounded_estimates\"", "has no witnesses to replay"))
    }
}

/// Re-simulate a trajectory witness at tolerances a hundred times tighter and measure its
/// margin again; a re-simulation stopped by `deadline` confirms nothing. `until` (the
/// search's re-check only) ends the re-simulation just after the time its own run saw the
/// violation: a violation on a prefix of the horizon is one on the horizon, so a negative
/// margin there confirms it, and a positive one does not (the claim's replay from the file
/// always simulates the whole horizon).
pub(crate) fn replay_run<M: Model>(
    s: &Scenario<M>,
    w: &Witness,
    p: Property,
    deadline: Option<std::time::Instant>,
    until: Option<f64>,
) -> Result<Replay> {
    let sys = &s.system;
    let spec = &w.spec;
    let rule = match p {
        Property::CollisionAvoidance | Property::CollisionPairAvoidance => "safety_fraction · ranges.danger",
        Property::LyapunovAlongRuns => "tolerances.v_rise",
        Property::RegionConvergence => return Err(CorralError::invalid(
            "equilibrium",
            "null",
            "region_convergence is falsified only by an equilibrium witness: a run outside Ω at t_end is inconclusive",
        )),
        _ => "claim (a margin against 0)",
    };
    w.expect_threshold(threshold(sys, spec, p), rule)?;
    let pt = w.point(sys)?;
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
    if let Some(t) = until {
        // two output intervals past the violation, on the output grid
        set.t_end = set.t_end.min(pt.t + ((t - pt.t) / set.output_dt).ceil() * set.output_dt + 2.0 * set.output_dt);
    }
    let (g, run) = simulate_margins(sys, &pt, &set, spec.safety_fraction * sys.pot.r, deadline)?;
    let margin = trajectory_margin(&g, p, spec);
    let mut r = Replay::of(margin, 0.0);
    if g.truncated {
        r.confirmed = false;
        r.cut = true;
        r.detail = Some(format!(
            "the re-simulation was cut by the time limit at t = {:.3} s",
            run.samples.last().map_or(0.0, |x| x.point.t)
        ));
        return Ok(r);
    }
    if let Some(pair) = g.pair_of(p) {
        r.detail = Encounter::of(sys, &run, pair, spec.safety_fraction * sys.pot.r).map(|e| e.describe());
    }
    Ok(r)
}

/// The report of one trajectory claim over the campaign's runs: the worst margin, the
/// worst run whose violation replays as the witness, a witness for every other class of
/// violation, the statistics over the sampled runs and what the runs say about the
/// bounds from V_m(0).
pub(crate) fn claim_report<M: Model>(ctx: &Context<M>, name: Property) -> Result<ClaimReport> {
    let (s, spec, run) = (ctx.scenario, ctx.spec, ctx.run);
    let sys = &s.system;
    let safety = spec.safety_fraction * sys.pot.r;
    let all = ctx.campaign();
    let results = &all.records;
    let what = match name {
        Property::CollisionAvoidance => format!("min over all pairs (not only collision pairs) and time of distance − {safety} m ({}·r)", spec.safety_fraction),
        Property::CollisionPairAvoidance => format!(
            "min over the collision pairs ({}) and time of distance − {safety} m ({}·r)",
            match sys.collision_pairs {
                CollisionPairs::Neighbors => "the neighbour pairs",
                CollisionPairs::Sensed => "every pair closer than r",
            },
            spec.safety_fraction
        ),
        Property::Connectivity => "min over time of R − largest neighbour distance (m); G stays connected while every pair of G is closer than R".to_string(),
        _ => format!("{} − max over time of (V_m(t) − min_{{s ≤ t}} V_m(s)) / max(1, |V_m(0)|): V_m may not rise, hence V_m(t) ≤ V_m(0)", spec.tolerances.v_rise),
    };
    let margin = |g: &Margins| trajectory_margin(g, name, spec);
    let worst = results.iter().map(|r| margin(&r.margins)).fold(f64::INFINITY, f64::min);
    // the violating runs, worst first (ties by run index): the witness is the worst that
    // survives the re-simulation
    let mut bad: Vec<usize> = (0..results.len()).filter(|&k| margin(&results[k].margins) < 0.0).collect();
    bad.sort_by(|&a, &b| {
        margin(&results[a].margins)
            .total_cmp(&margin(&results[b].margins))
            .then(results[a].index.cmp(&results[b].index))
    });
    let mut witness = None;
    let mut spurious = 0;
    let mut unreplayed = 0;
    let mut encounter = None;
    let mut outcomes = classes(all, name, spec);
    let deadline = Instant::now() + std::time::Duration::from_secs_f64(run.time_limit);
    // the main witness: the worst violating run that replays; then, for every other class
    // of violation among the sampled runs, the worst of that class that replays
    // (at most 3 tries for the main witness, 2 per other class)
    let mut class_done: Vec<&str> = Vec::new();
    let mut tries: Vec<(&str, usize)> = Vec::new();
    let mut main_tries = 0;
    for &k in &bad {
        let tr = &results[k];
        let (class, _, _) = class_of(tr, name, spec);
        if witness.is_none() {
            if main_tries >= 3 {
                break;
            }
            main_tries += 1;
        } else {
            if tr.index == 0 || class_done.contains(&class) {
                continue;
            }
            let t = match tries.iter_mut().find(|t| t.0 == class) {
                Some(t) => t,
                None => {
                    tries.push((class, 0));
                    tries.last_mut().expect("just pushed")
                }
            };
            if t.1 >= 2 {
                continue;
            }
            t.1 += 1;
        }
        let Some(p) = initial_of(s, spec, run.seed, tr.index) else { continue };
        let g = &tr.margins;
        let method = if tr.index == 0 { "scenario initial state" } else { "sampled initial condition" };
        let mut w =
            Witness::new(name, s, spec, StateFile::from_point(sys, &p), margin(g), threshold(sys, spec, name), method)?;
        let mark = g.pair_of(name);
        w.encounter =
            if name == Property::CollisionPairAvoidance { tr.pair_encounter.clone() } else { tr.encounter.clone() };
        let again = replay_run(s, &w, name, Some(deadline), g.time_of(name))?;
        if again.cut {
            if witness.is_none() {
                unreplayed += 1;
            }
            continue;
        }
        if !again.confirmed {
            if witness.is_none() {
                spurious += 1;
            }
            continue;
        }
        w.recheck = [again.margin, again.error];
        let at = g.time_of(name).unwrap_or(0.0);
        let stem = if witness.is_none() { name.name().to_string() } else { format!("{}-{class}", name.name()) };
        let file = w.write(&run.out, &stem)?;
        // the figure's run: simulated again from the same initial state (the same run,
        // the time limit aside)
        let shown = crate::sim::simulate_until(sys, &p, &s.sim, None, |_| {});
        ctx.plot(WitnessPlot {
            file: format!("counterexamples/{stem}"),
            title: w.run_title(at, mark),
            system: sys.clone(),
            view: View::Run { run: Box::new(shown), at, mark },
        });
        if tr.index > 0 {
            class_done.push(class);
            if let Some(c) = outcomes.iter_mut().find(|c| c.class == class) {
                c.witness = Some(file.clone());
            }
        }
        if witness.is_none() {
            witness = Some(file);
            encounter = w.encounter.clone();
        }
    }
    let extra = match name {
        Property::CollisionAvoidance | Property::CollisionPairAvoidance => {
            let closest = results.iter().min_by(|a, b| margin(&a.margins).total_cmp(&margin(&b.margins)));
            let (i, j, t) = closest
                .map(|r| {
                    if name == Property::CollisionAvoidance {
                        r.margins.collision_at
                    } else {
                        r.margins.collision_pair_at
                    }
                })
                .unwrap_or((0, 0, 0.0));
            let kind = match (sys.is_neighbor(i, j), sys.collision_pairs) {
                (true, _) => "neighbours",
                (false, CollisionPairs::Neighbors) => {
                    "not neighbours: no potential between them with collision_pairs = \"neighbors\""
                }
                (false, CollisionPairs::Sensed) => {
                    "not neighbours; a collision pair whenever closer than r (\"sensed\")"
                }
            };
            let held =
                results.iter().filter(|r| r.margins.min_collision_pair >= sys.pot.min_separation_bound(r.v0)).count();
            let how = encounter.as_ref().map(|e| format!("; the witness run: {}", e.describe())).unwrap_or_default();
            format!(
                "; closest: agents {} and {} at t = {t:.2} s ({kind}){how}; the separation bound of docs/maths.md §5 (c = V_m(0) of each run; conditional on V_m(t) ≤ V_m(0), which lyapunov_along_runs samples) was respected on {held} of {} runs",
                i + 1,
                j + 1,
                results.len()
            )
        }
        Property::Connectivity => {
            let held =
                results.iter().filter(|r| r.margins.max_neighbor <= sys.pot.max_neighbor_distance_bound(r.v0)).count();
            let far = results.iter().map(|r| r.margins.max_neighbor).fold(0.0, f64::max);
            format!(
                "; neighbour pairs came no farther apart than {far:.6} m; the distance bound of docs/maths.md §5 (c = V_m(0) of each run; conditional on V_m(t) ≤ V_m(0), which lyapunov_along_runs samples) was respected on {held} of {} runs",
                results.len()
            )
        }
        _ => {
            let (k, r) = results
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.margins.v_rise.0.total_cmp(&b.1.margins.v_rise.0))
                .map(|(k, r)| (k, r.margins.v_rise))
                .unwrap_or((0, (0.0, 0.0)));
            if r.0 > 0.0 {
                format!("; the largest rise, {:.3e} relative, at t = {:.2} s of run {}", r.0, r.1, k + 1)
            } else {
                format!("; V_m never rose above its running minimum on any of the {} runs", results.len())
            }
        }
    };
    let first = bad.iter().min().map(|k| k + 1);
    // a violation seen but not re-checked in time decides nothing
    // runs that ended before t_end (the time limit, a collapsed step, a non-finite state, a
    // breach) searched less than the horizon the claim is about
    let short: Vec<String> = results
        .iter()
        .enumerate()
        .filter(|(_, r)| !r.margins.complete)
        .map(|(k, r)| format!("run {} ({})", k + 1, r.stop))
        .collect();
    let status = match (&witness, unreplayed) {
        (Some(_), _) => Status::Falsified,
        (None, 0) if short.is_empty() => Status::Holds,
        (None, _) => Status::Inconclusive,
    };
    let unreplayed_note = if unreplayed > 0 {
        format!("; {unreplayed} violating runs could not be re-simulated within the time limit: inconclusive")
    } else {
        String::new()
    };
    let unreplayed_note = if short.is_empty() || witness.is_some() {
        unreplayed_note
    } else {
        format!("{unreplayed_note}; ended before t_end, so the horizon was not searched in full: {}", short.join(", "))
    };
    // the campaign's statistic over the sampled runs (run 0 is the scenario's own): a run
    // decides the claim when it violated it or reached t_end
    let deciding = all.deciding(name, spec);
    let n_runs = deciding.len();
    let k_bad = deciding.iter().filter(|m| **m < 0.0).count();
    // after a sequential stop the number of runs depends on the outcomes: a fixed-n
    // interval would under-cover, so the test's decision and error rates are given instead
    let stopped = all.sequential.as_ref().filter(|q| q.stopped_at.is_some());
    let interval = if stopped.is_some() { None } else { clopper_pearson(k_bad, n_runs, 0.95) };
    let stat_note = match (interval, stopped) {
        (_, Some(q)) => format!(
            "; {k_bad} of {n_runs} sampled runs violate it; {} stopped the campaign at run {} and decided {}: no confidence interval is given, since the number of runs depends on the outcomes (a fixed-n Clopper–Pearson interval on the stopped sample under-covers)",
            q.test.describe(),
            q.stopped_at.unwrap_or(0),
            q.decision
        ),
        (Some([lo, hi]), None) => format!(
            "; {k_bad} of {n_runs} sampled runs violate it: violation probability {:.3} [{lo:.3}, {hi:.3}] (95 % Clopper–Pearson, a fixed number of runs) over the spec's initial conditions",
            k_bad as f64 / n_runs as f64
        ),
        (None, None) => String::new(),
    };
    // what the statistic does not rest on: the draws that kept no admissible initial condition
    let undrawn = all.undrawn.len();
    let drawn = all.sampled().count();
    let stat_note = if undrawn == 0 {
        stat_note
    } else if undrawn >= drawn {
        format!(
            "{stat_note}; {undrawn} of the {} sampled draws kept no admissible initial condition (undrawn): most draws were undrawn, so the statistic rests on {drawn} runs and the spec's law is mostly unsampled",
            undrawn + drawn
        )
    } else {
        format!(
            "{stat_note}; {undrawn} of the {} sampled draws kept no admissible initial condition (undrawn)",
            undrawn + drawn
        )
    };
    let mut figures = Vec::new();
    if n_runs >= 2 {
        let file = format!("{}_margins", name.name());
        figures.push(format!("{file}.png"));
        ctx.plot(WitnessPlot {
            file,
            title: format!("{}: margins of {n_runs} sampled runs ({k_bad} violate it, margin < 0)", name.name()),
            system: sys.clone(),
            view: View::Histogram { margins: deciding.clone(), unit: margin_unit(name).into() },
        });
    }
    let has_witness = witness.is_some();
    Ok(ClaimReport {
        status,
        checked: results.len(),
        worst: worst.is_finite().then_some(worst),
        threshold: Some(threshold(sys, spec, name)),
        runs: Some(n_runs),
        violations: Some(k_bad),
        interval,
        upper95: (k_bad == 0 && n_runs > 0 && stopped.is_none()).then(|| 1.0 - 0.05f64.powf(1.0 / n_runs as f64)),
        margin_quantiles: Quantiles::of(&deciding),
        outcomes,
        figures,
        witness,
        evaluations: results.len(),
        first_counterexample_at: first,
        spurious,
        note: Some(format!(
            "margin = {what}{extra}{stat_note}{}; {} of {} runs cut by the time limit (margins over the part simulated){unreplayed_note}",
            if has_witness { "; the witness is the worst violating run that replays" } else { "" },
            results.iter().filter(|r| r.margins.truncated).count(),
            results.len(),
        )),
        time_limit_cut: all.cut() || unreplayed > 0,
        ..ClaimReport::new(name, "simulation (scenario's initial state, then sampled initial conditions)")
    })
}

/// The unit of a trajectory claim's margin, for its histogram.
fn margin_unit(p: Property) -> &'static str {
    match p {
        Property::LyapunovAlongRuns => "margin (relative rise of V_m below the tolerance)",
        _ => "margin (m)",
    }
}
