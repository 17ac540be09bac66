//! The campaign of the trajectory claims: simulated runs from initial conditions drawn
//! from the law the property spec declares (`[campaign]`), each run reduced to a
//! [`Record`] as soon as it is simulated. A run's initial condition and its record depend
//! only on the inputs, the seed and the run's index — never on timing or on the thread
//! that ran it — so a campaign can be split into shards by index ([`Shard`]),
//! interrupted and resumed, and its parts merged into the report the whole campaign
//! writes.

use super::checkpoint::{Checkpoint, CheckpointTo, CHECKPOINT_FILE};
use super::margins::{draw_initial, simulate_margins, stop_name, trajectory_margin, Encounter};
use super::records::{Record, RegionOutcome, Runs, Shard};
use super::sequential::sequential;
use crate::certify::progress::{elapsed_over, Progress};
use crate::certify::property::Property;
use crate::certify::search::sampling::{self, SplitMix};
use crate::certify::spec::{Law, PropertySpec, DEFAULT_MAX_ATTEMPTS};
use crate::controller::custom::LawFailure;
use crate::error::{CorralError, Result};
use crate::geometry;
use crate::model::Model;
use crate::point::Point;
use crate::scenario::Scenario;
use crate::sim;
use rayon::prelude::*;

use std::time::Instant;

/// The campaign's formation shift and jitter (m): the campaign's own, else the domain's.
fn spread(spec: &PropertySpec) -> sampling::Domain {
    let mut d = spec.domain.clone();
    d.offset = spec.campaign.offset.unwrap_or(d.offset);
    d.jitter = spec.campaign.jitter.unwrap_or(d.jitter);
    d
}

/// The initial condition of run `k` (0: the scenario's own), or None when its draw kept no
/// admissible one.
pub fn initial_of<M: Model>(s: &Scenario<M>, spec: &PropertySpec, seed: u64, k: usize) -> Option<Point<f64>> {
    if k == 0 {
        return Some(s.initial.clone());
    }
    let sys = &s.system;
    let dom = spread(spec);
    let mut rng = SplitMix::stream(seed ^ 0x7A7, k as u64);
    // a draw where the plant or the potentials are not defined (an expression plant's sqrt
    // of a negative, a singular G) is no initial condition: the draw is undrawn
    let defined = |p: Point<f64>| crate::io::state::check_domain(sys, &p).is_ok().then_some(p);
    let drawn = match spec.campaign.law {
        Law::PerAgent => draw_initial(sys, &s.initial, &dom, &mut rng),
        Law::Rejection => {
            let m = sys.m();
            let pos = |x: &[[f64; 2]]| -> Vec<[f64; 2]> { x.iter().step_by(m).copied().collect() };
            for _ in 0..spec.campaign.max_attempts.unwrap_or(DEFAULT_MAX_ATTEMPTS) {
                let ang = rng.range(0.0, std::f64::consts::TAU);
                let rad = dom.offset * rng.uniform().sqrt();
                let mut x = s.initial.x.clone();
                for i in 0..sys.n {
                    let q = &mut x[i * m];
                    q[0] += rad * ang.cos() + rng.range(-dom.jitter, dom.jitter);
                    q[1] += rad * ang.sin() + rng.range(-dom.jitter, dom.jitter);
                }
                if geometry::keeps_graph(&pos(&x), &sys.neighbors, sys.pot.big_r, dom.eps) {
                    if let Some(p) = defined(Point { t: s.initial.t, x, th: s.initial.th.clone() }) {
                        return Some(p);
                    }
                }
            }
            None
        }
    };
    drawn.and_then(defined)
}

/// The law of the initial conditions, in one sentence for the report.
pub fn describe_law(spec: &PropertySpec) -> String {
    let d = spread(spec);
    let how = match spec.campaign.law {
        Law::PerAgent => "the agents in turn: a move that breaks the graph is redrawn up to 16 times, then the agent keeps its place; a draw that still breaks the graph is dropped (\"per_agent\")".to_string(),
        Law::Rejection => format!(
            "the whole draw redrawn until it keeps the graph, up to {} times, so the law is the uniform one conditioned on the graph (\"rejection\")",
            spec.campaign.max_attempts.unwrap_or(DEFAULT_MAX_ATTEMPTS)
        ),
    };
    format!(
        "the scenario's formation shifted by a point uniform in the disc of radius {} m, each position by a point uniform in [−{j}, {j}]² m; higher states and estimates the scenario's; \
         kept: the scenario's neighbour graph with margin ε = {} m (neighbours closer than R − ε, other pairs farther than R + ε, every pair farther than ε); {how}",
        d.offset,
        d.eps,
        j = d.jitter
    )
}

/// The share of a campaign's records that [`verify`] simulates again (at least one), chosen
/// by the seed and the run's index.
pub const RESIMULATED: f64 = 0.05;

/// Check runs read back (a shard's, a checkpoint's, campaign.json's) against the campaign
/// they say they are of, naming `field`: every undrawn index really draws no admissible
/// initial condition; every record's V_m(0) is that of its run's initial condition; and a
/// share [`RESIMULATED`] of the records (at least one, chosen by the seed), simulated
/// again, equals what the file says, field for field (records the time limit cut are not
/// re-simulated: they decide nothing). Returns how many were simulated again.
pub fn verify<M: Model>(runs: &Runs, s: &Scenario<M>, spec: &PropertySpec, seed: u64, field: &str) -> Result<usize> {
    for &k in &runs.undrawn {
        if initial_of(s, spec, seed, k).is_some() {
            return Err(CorralError::invalid(
                format!("{field}.undrawn"),
                format!("run {k}"),
                "draws an admissible initial condition: it is not undrawn (the file was altered)",
            ));
        }
    }
    let sys = &s.system;
    let mut picked: Vec<&Record> = Vec::new();
    for r in &runs.records {
        let Some(p) = initial_of(s, spec, seed, r.index) else {
            return Err(CorralError::invalid(
                format!("{field}.records"),
                format!("run {}", r.index),
                "draws no admissible initial condition: it cannot have a record (the file was altered)",
            ));
        };
        let v0 = crate::lyapunov::lyapunov(sys, &sys.structure(&p.x), &p);
        if v0.to_bits() != r.v0.to_bits() {
            return Err(CorralError::invalid(
                format!("{field}.records"),
                format!("run {} with V_m(0) = {}", r.index, r.v0),
                format!("is not of this campaign: its initial condition has V_m(0) = {v0} (the file was altered)"),
            ));
        }
        if !r.margins.truncated && SplitMix::stream(seed ^ 0x5E5, r.index as u64).uniform() < RESIMULATED {
            picked.push(r);
        }
    }
    if picked.is_empty() {
        picked.extend(runs.records.iter().filter(|r| !r.margins.truncated).take(1));
    }
    let again: Vec<(usize, String, String)> = picked
        .par_iter()
        .map(|r| {
            let p = initial_of(s, spec, seed, r.index).expect("drawn above");
            let fresh = simulate_record(s, spec, r.index, &p, None)?.0;
            let text = |x: &Record| serde_json::to_string(x).unwrap_or_default();
            Ok((r.index, text(&fresh), text(r)))
        })
        .collect::<std::result::Result<_, LawFailure>>()?;
    // a run stopped by a signal is cut short, not altered: the check itself was interrupted
    if crate::interrupt::requested() {
        return Err(CorralError::Interrupted { what: format!("{field} were being checked: nothing was written") });
    }
    for (k, fresh, read) in &again {
        if fresh != read {
            return Err(CorralError::invalid(
                format!("{field}.records"),
                format!("run {k}"),
                "differs from the same run simulated again (the file was altered, or written by another build)",
            ));
        }
    }
    Ok(again.len())
}

/// Simulate run `k` from `initial` and reduce it to its record (and the run itself).
pub fn simulate_record<M: Model>(
    s: &Scenario<M>,
    spec: &PropertySpec,
    k: usize,
    initial: &Point<f64>,
    deadline: Option<Instant>,
) -> std::result::Result<(Record, sim::Run), LawFailure> {
    let sys = &s.system;
    let safety = spec.safety_fraction * sys.pot.r;
    let (margins, run) = simulate_margins(sys, initial, &s.sim, safety, deadline)?;
    let n = run.samples.len();
    let big = |x: &[sim::Sample]| x.iter().flat_map(|x| x.point.th.iter()).fold(0.0f64, |a, b| a.max(b.abs()));
    let estimates_growing = n >= 4 && big(&run.samples[3 * n / 4..]) > big(&run.samples[..3 * n / 4]);
    let encounter_of = |p: Property| {
        (trajectory_margin(&margins, p, spec) < 0.0)
            .then(|| margins.pair_of(p).and_then(|pair| Encounter::of(sys, &run, pair, safety)))
            .flatten()
    };
    let region = if !margins.complete {
        RegionOutcome::EndedEarly
    } else if margins.region >= 0.0 {
        RegionOutcome::Inside
    } else {
        // the configuration relative to q_0 over the last fifth of the run
        let l = sys.layout();
        let rel = |x: &sim::Sample| -> Vec<[f64; 2]> {
            let c = sys.region.centre(x.point.t);
            (0..sys.n).map(|i| [x.point.x[l.pos(i)][0] - c[0], x.point.x[l.pos(i)][1] - c[1]]).collect()
        };
        let (a, b) = (rel(&run.samples[4 * (n - 1) / 5]), rel(&run.samples[n - 1]));
        let moved = a.iter().zip(&b).map(|(p, q)| geometry::dist(*p, *q)).fold(0.0, f64::max);
        if moved <= 1e-6 * sys.pot.r0 {
            RegionOutcome::OutsideAtRest
        } else {
            RegionOutcome::OutsideMoving
        }
    };
    let mut entered = None;
    if margins.complete {
        for x in run.samples.iter().rev() {
            if !x.all_inside {
                break;
            }
            entered = Some(x.point.t);
        }
    }
    let record = Record {
        index: k,
        entered,
        v0: crate::lyapunov::lyapunov(sys, &sys.structure(&initial.x), initial),
        stop: stop_name(&run.stop),
        nonfinite_at: match run.stop {
            sim::Stop::NonFinite { t } => Some(t),
            _ => None,
        },
        estimates_growing,
        encounter: encounter_of(Property::CollisionAvoidance),
        pair_encounter: encounter_of(Property::CollisionPairAvoidance),
        region,
        margins,
    };
    Ok((record, run))
}

/// Run the campaign's runs of `shard`, continuing `earlier` (the records of an interrupted
/// run of the same inputs): the indices it holds are not simulated again. Runs go in chunks
/// of a few per thread until every planned index is done, the campaign's time limit
/// passes or a signal arrives; for the whole campaign, the sequential test (if any) stops
/// it at the first index where it decides. With `checkpoint`, the finished runs are written
/// there after a chunk, at most every `c.every` seconds ([`super::checkpoint::CHECKPOINT_EVERY`] unless the
/// environment says otherwise) (a failed write is said
/// on stderr and the campaign goes on: its outputs are written at the end as always).
pub fn run<M: Model>(
    s: &Scenario<M>,
    spec: &PropertySpec,
    seed: u64,
    time_limit: f64,
    shard: Shard,
    earlier: Option<&Runs>,
    progress: Progress,
    checkpoint: Option<&CheckpointTo>,
) -> Runs {
    let mut saved = Instant::now();
    let start = Instant::now();
    let limit = spec.campaign_time_limit(time_limit);
    let deadline = start + std::time::Duration::from_secs_f64(limit);
    let n = spec.sampled_runs();
    let planned: Vec<usize> = (0..=n).filter(|&k| shard.owns(k)).collect();
    let mut records: Vec<Record> = Vec::new();
    let mut undrawn: Vec<usize> = Vec::new();
    if let Some(e) = earlier {
        records
            .extend(e.records.iter().filter(|r| shard.owns(r.index) && r.index <= n && !r.margins.truncated).cloned());
        undrawn.extend(e.undrawn.iter().copied().filter(|&k| shard.owns(k) && k <= n));
    }
    let done = |k: usize, r: &[Record], u: &[usize]| r.iter().any(|x| x.index == k) || u.contains(&k);
    let todo: Vec<usize> = planned.iter().copied().filter(|&k| !done(k, &records, &undrawn)).collect();
    let chunk = 2 * rayon::current_num_threads().max(1);
    let mut cut = false;
    let mut failure = None;
    for part in todo.chunks(chunk) {
        if (elapsed_over(&start, limit) && !records.is_empty()) || crate::interrupt::requested() {
            cut = true;
            break;
        }
        let got: Vec<(usize, Option<std::result::Result<Record, LawFailure>>)> = part
            .par_iter()
            .map(|&k| {
                (k, initial_of(s, spec, seed, k).map(|p| simulate_record(s, spec, k, &p, Some(deadline)).map(|r| r.0)))
            })
            .collect();
        for (k, r) in got {
            match r {
                Some(Ok(r)) => records.push(r),
                Some(Err(f)) => failure = failure.or(Some(f)),
                None => undrawn.push(k),
            }
        }
        if failure.is_some() {
            // a user's law failed: no verdict stands on these runs (certify returns the failure)
            cut = true;
            break;
        }
        records.sort_by_key(|r| r.index);
        undrawn.sort_unstable();
        progress("trajectories", records.len() + undrawn.len(), planned.len());
        if let Some(c) = checkpoint {
            if saved.elapsed().as_secs_f64() >= c.every {
                saved = Instant::now();
                let runs = Runs {
                    records: records.clone(),
                    undrawn: undrawn.clone(),
                    planned: planned.len(),
                    cut: true,
                    sequential: None,
                    failure: None,
                };
                let file = Checkpoint::of(&c.inputs, shard, runs);
                let written = serde_json::to_string(&file)
                    .map_err(|e| CorralError::output(CHECKPOINT_FILE, e.to_string()))
                    .and_then(|t| crate::io::write_atomic(&c.path, t.as_bytes()));
                if let Err(e) = written {
                    eprintln!("warning: the campaign's checkpoint was not written ({e}); the campaign goes on");
                }
            }
        }
        if shard.is_whole() {
            if let Some(q) = &spec.campaign.sequential {
                if sequential(q, spec, &records, &undrawn).stopped_at.is_some() {
                    break;
                }
            }
        }
    }
    let mut runs = Runs { records, undrawn, planned: planned.len(), cut, sequential: None, failure };
    if shard.is_whole() {
        finish(&mut runs, spec);
    }
    runs
}

/// Complete a whole campaign's runs: apply the sequential test (dropping the runs past the
/// index where it decided) — the same for a campaign run whole and for merged shards.
pub fn finish(runs: &mut Runs, spec: &PropertySpec) {
    if let Some(q) = &spec.campaign.sequential {
        let out = sequential(q, spec, &runs.records, &runs.undrawn);
        if let Some(t) = out.stopped_at {
            runs.records.retain(|r| r.index <= t);
            runs.undrawn.retain(|&k| k <= t);
            // a campaign stopped by its test is complete, not cut
            runs.cut = false;
        }
        runs.sequential = Some(out);
    }
}
