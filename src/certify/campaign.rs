//! The campaign of the trajectory claims: simulated runs from initial conditions drawn
//! from the law the property spec declares (`[campaign]`), each run reduced to a
//! [`Record`] (its margins and how it ended) as soon as it is simulated, so that thousands
//! of runs fit in memory. A run's initial condition and its record depend only on the
//! inputs, the seed and the run's index — never on timing or on the thread that ran it —
//! so a campaign can be split into shards by index ([`Shard`]), interrupted and resumed,
//! and its parts merged into the report the whole campaign writes.
//!
//! Run 0 is the scenario's own initial state; runs 1..=n are the sampled ones, and only
//! these enter the statistics (violations k of n with the Clopper–Pearson interval, the
//! margins' quantiles, the outcome classes).

use super::sampling::{self, SplitMix};
use super::spec::{Law, PropertySpec, Sequential, DEFAULT_MAX_ATTEMPTS};
use super::trajectory::{self, Encounter, Margins};
use super::{elapsed_over, Progress, Property};
use crate::error::{CorralError, Result};
use crate::geometry;
use crate::model::Model;
use crate::point::Point;
use crate::scenario::Scenario;
use crate::sim;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// `--shard K/N`: the runs whose index k has k mod N = K − 1, and the claims not decided
/// by the runs whose position in the report (among those claims) has the same residue.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// K, from 1
    pub index: usize,
    /// N
    pub count: usize,
}

/// The largest shard count.
pub const MAX_SHARDS: usize = 100_000;

impl Shard {
    /// The whole campaign.
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// Read `K/N` (1 ≤ K ≤ N ≤ [`MAX_SHARDS`]).
    pub fn parse(text: &str) -> Result<Shard> {
        let bad = |why: &str| CorralError::invalid("--shard", format!("\"{text}\""), why.to_string());
        let (k, n) = text.split_once('/').ok_or_else(|| bad("must be K/N, e.g. 2/7"))?;
        let whole =
            |t: &str| !t.is_empty() && t.bytes().all(|b| b.is_ascii_digit()) && !(t.len() > 1 && t.starts_with('0'));
        let k: usize = k.parse().ok().filter(|_| whole(k)).ok_or_else(|| bad("K must be a whole number"))?;
        let n: usize = n.parse().ok().filter(|_| whole(n)).ok_or_else(|| bad("N must be a whole number"))?;
        if n == 0 || n > MAX_SHARDS {
            return Err(bad(&format!("N must be from 1 to {MAX_SHARDS}")));
        }
        if k == 0 || k > n {
            return Err(bad("K must be from 1 to N"));
        }
        Ok(Shard { index: k, count: n })
    }
    /// Whether item `k` (a run index, or a claim's position) is this shard's.
    pub fn owns(&self, k: usize) -> bool {
        k % self.count == self.index - 1
    }
    /// Whether this is the whole campaign.
    pub fn is_whole(&self) -> bool {
        self.count == 1
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// How a run ended with respect to Ω.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RegionOutcome {
    /// every agent inside Ω at t_end
    Inside,
    /// an agent outside at t_end, the configuration relative to q_0 still moving over the
    /// last fifth of the run
    OutsideMoving,
    /// an agent outside at t_end, the configuration relative to q_0 at rest over the last
    /// fifth of the run (no agent moved more than 1e-6·r_0 relative to q_0): stuck near an
    /// equilibrium
    OutsideAtRest,
    /// the run ended before t_end (a breach, a blow-up, a collapsed step, the time limit)
    EndedEarly,
}

/// One simulated run, reduced to what the claims read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// the run's index (0: the scenario's own initial state)
    pub index: usize,
    /// V_m at its initial state: the c of its certified bounds (docs/maths.md §5)
    #[serde(with = "crate::io::nonfinite")]
    pub v0: f64,
    /// its margins
    pub margins: Margins,
    /// how it stopped, in words
    pub stop: String,
    /// when it became non-finite (s), if it did
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nonfinite_at: Option<f64>,
    /// the largest |θ̂| of its last quarter above that of the rest
    pub estimates_growing: bool,
    /// for a run violating collision_avoidance: how the closest pair met
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub encounter: Option<Encounter>,
    /// for a run violating collision_pair_avoidance: how the closest collision pair met
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pair_encounter: Option<Encounter>,
    /// how it ended with respect to Ω
    pub region: RegionOutcome,
    /// for a run that reached t_end with every agent inside Ω: the time from which every
    /// agent stayed inside (s)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub entered: Option<f64>,
}

/// What Wald's sequential test decided.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SequentialOutcome {
    /// the test as the spec states it
    pub test: Sequential,
    /// "p <= p0", "p >= p1" or "undecided"
    pub decision: String,
    /// the sampled runs that decide the claim, up to the stop
    pub runs: usize,
    /// of those, the violations
    pub violations: usize,
    /// the index of the run where the test decided (the campaign stopped there)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stopped_at: Option<usize>,
    /// the log-likelihood ratio ln L(p1)/L(p0) at the stop
    pub llr: f64,
    /// ln(β/(1−α)) and ln((1−β)/α): deciding H0 at or below the first, H1 at or above the
    /// second
    pub bounds: [f64; 2],
}

/// A campaign's runs: every record, by index.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Runs {
    /// the records, sorted by index
    pub records: Vec<Record>,
    /// sampled indices whose draw kept no admissible initial condition (no run)
    pub undrawn: Vec<usize>,
    /// the indices this campaign (or shard) was to run: 0..=n (those of its shard)
    pub planned: usize,
    /// whether the time limit (or a signal) stopped it before every planned run
    pub cut: bool,
    /// the sequential test, when the spec has one (set when the runs are complete)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sequential: Option<SequentialOutcome>,
}

impl Runs {
    /// Whether the time limit cut the runs: not all planned were simulated, or one was
    /// truncated.
    pub fn cut(&self) -> bool {
        self.cut || self.records.iter().any(|r| r.margins.truncated)
    }
    /// Check runs read back from a file (campaign.json, shard.json, a checkpoint), naming
    /// `field`: every index at most `n` and `shard`'s, records and undrawn indices each
    /// strictly increasing and disjoint, and — unless the runs were cut — every index of the
    /// shard present once.
    pub fn check(&self, field: &str, n: usize, shard: Shard) -> Result<()> {
        let idx: Vec<usize> = self.records.iter().map(|r| r.index).collect();
        for (what, list) in [("records", &idx), ("undrawn", &self.undrawn)] {
            if let Some(w) = list.windows(2).find(|w| w[1] <= w[0]) {
                return Err(CorralError::invalid(
                    format!("{field}.{what}"),
                    format!("run {} after run {}", w[1], w[0]),
                    "the runs must be listed once each, by increasing index",
                ));
            }
            if let Some(&k) = list.iter().find(|&&k| k > n) {
                return Err(CorralError::invalid(
                    format!("{field}.{what}"),
                    format!("run {k}"),
                    format!("is beyond the spec's {n} runs"),
                ));
            }
            if let Some(&k) = list.iter().find(|&&k| !shard.owns(k)) {
                return Err(CorralError::invalid(
                    format!("{field}.{what}"),
                    format!("run {k}"),
                    format!("is not shard {shard}'s (k mod {} = {})", shard.count, shard.index - 1),
                ));
            }
        }
        if let Some(k) = self.undrawn.iter().find(|k| idx.binary_search(k).is_ok()) {
            return Err(CorralError::invalid(
                format!("{field}.undrawn"),
                format!("run {k}"),
                "also has a record: a run is either drawn or not",
            ));
        }
        let owned = (0..=n).filter(|&k| shard.owns(k)).count();
        if !self.cut && self.sequential.is_none() && idx.len() + self.undrawn.len() != owned {
            return Err(CorralError::invalid(
                format!("{field}.records"),
                format!("{} runs", idx.len() + self.undrawn.len()),
                format!("the runs are not cut, so all {owned} of the shard's runs must be there"),
            ));
        }
        Ok(())
    }
    /// The margins of claim `p` on the sampled runs that decide it: every run that violated
    /// it, and every run that reached t_end without violating it (in index order).
    pub fn deciding(&self, p: Property, spec: &PropertySpec) -> Vec<f64> {
        self.sampled()
            .map(|r| (trajectory::trajectory_margin(&r.margins, p, spec), r.margins.complete))
            .filter(|&(m, complete)| m < 0.0 || complete)
            .map(|(m, _)| m)
            .collect()
    }
    /// The sampled runs (the scenario's own left out).
    pub fn sampled(&self) -> impl Iterator<Item = &Record> {
        self.records.iter().filter(|r| r.index > 0)
    }
}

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
    match spec.campaign.law {
        Law::PerAgent => trajectory::draw_initial(sys, &s.initial, &dom, &mut rng),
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
                    return Some(Point { t: s.initial.t, x, th: s.initial.th.clone() });
                }
            }
            None
        }
    }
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

/// Simulate run `k` from `initial` and reduce it to its record (and the run itself).
pub fn simulate_record<M: Model>(
    s: &Scenario<M>,
    spec: &PropertySpec,
    k: usize,
    initial: &Point<f64>,
    deadline: Option<Instant>,
) -> (Record, sim::Run) {
    let sys = &s.system;
    let safety = spec.safety_fraction * sys.pot.r;
    let (margins, run) = trajectory::simulate_margins(sys, initial, &s.sim, safety, deadline);
    let n = run.samples.len();
    let big = |x: &[sim::Sample]| x.iter().flat_map(|x| x.point.th.iter()).fold(0.0f64, |a, b| a.max(b.abs()));
    let estimates_growing = n >= 4 && big(&run.samples[3 * n / 4..]) > big(&run.samples[..3 * n / 4]);
    let encounter_of = |p: Property| {
        (trajectory::trajectory_margin(&margins, p, spec) < 0.0)
            .then(|| margins.pair_of(p).and_then(|pair| Encounter::of(sys, &run, pair)))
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
        stop: super::equilibrium::stop_name(&run.stop),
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
    (record, run)
}

/// Run the campaign's runs of `shard`, continuing `earlier` (the records of an interrupted
/// run of the same inputs): the indices it holds are not simulated again. Runs go in chunks
/// of a few per thread until every planned index is done, the campaign's time limit
/// passes or a signal arrives; for the whole campaign, the sequential test (if any) stops
/// it at the first index where it decides.
/// The file a campaign keeps its finished runs in while it runs, in the output directory
/// itself (not the staging directory), so that a run killed outright (SIGKILL, a node
/// lost) can be resumed from it: `certify --resume DIR` reads it when the run wrote no
/// report. A run that commits its outputs removes it.
pub const CHECKPOINT_FILE: &str = "campaign.checkpoint.json";

/// Seconds between two writes of the checkpoint, at least.
pub const CHECKPOINT_EVERY: f64 = 2.0;

/// campaign.checkpoint.json.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Checkpoint {
    /// "corral-checkpoint/1"
    pub format: String,
    /// the inputs' checksum of the run that wrote it ([`super::Report::inputs`])
    pub inputs: String,
    /// the shard it ran
    pub shard: Shard,
    /// the runs finished so far
    pub runs: Runs,
}

impl Checkpoint {
    /// Read `dir`'s checkpoint, if it has one, refusing one of other inputs or another shard.
    pub fn read(dir: &std::path::Path, inputs: &str, shard: Shard, n: usize) -> Result<Option<Runs>> {
        let path = dir.join(CHECKPOINT_FILE);
        if !path.is_file() {
            return Ok(None);
        }
        let c: Checkpoint = crate::io::from_json(&crate::io::read_text(&path)?, &path.display().to_string())?;
        if c.format != "corral-checkpoint/1" {
            return Err(CorralError::invalid(
                format!("{}: format", path.display()),
                format!("\"{}\"", c.format),
                "must be \"corral-checkpoint/1\"",
            ));
        }
        if c.inputs != inputs || c.shard != shard {
            return Err(CorralError::invalid(
                format!("--resume: {CHECKPOINT_FILE} inputs"),
                format!("\"{}\" (shard {})", c.inputs, c.shard),
                format!("differs from this run's \"{inputs}\" (shard {shard}): resume with the killed run's inputs"),
            ));
        }
        c.runs.check(CHECKPOINT_FILE, n, shard)?;
        Ok(Some(c.runs))
    }
}

/// Where and for what a campaign writes its checkpoint.
#[derive(Debug, Clone)]
pub struct CheckpointTo {
    /// the file
    pub path: std::path::PathBuf,
    /// the inputs' checksum
    pub inputs: String,
}

/// Run the campaign's runs of `shard`, continuing `earlier` (the records of an interrupted
/// run of the same inputs): the indices it holds are not simulated again. Runs go in chunks
/// of a few per thread until every planned index is done, the campaign's time limit
/// passes or a signal arrives; for the whole campaign, the sequential test (if any) stops
/// it at the first index where it decides. With `checkpoint`, the finished runs are written
/// there after a chunk, at most every [`CHECKPOINT_EVERY`] seconds (a failed write is said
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
    for part in todo.chunks(chunk) {
        if (elapsed_over(&start, limit) && !records.is_empty()) || crate::interrupt::requested() {
            cut = true;
            break;
        }
        let got: Vec<(usize, Option<Record>)> = part
            .par_iter()
            .map(|&k| (k, initial_of(s, spec, seed, k).map(|p| simulate_record(s, spec, k, &p, Some(deadline)).0)))
            .collect();
        for (k, r) in got {
            match r {
                Some(r) => records.push(r),
                None => undrawn.push(k),
            }
        }
        records.sort_by_key(|r| r.index);
        undrawn.sort_unstable();
        progress("trajectories", records.len() + undrawn.len(), planned.len());
        if let Some(c) = checkpoint {
            if saved.elapsed().as_secs_f64() >= CHECKPOINT_EVERY {
                saved = Instant::now();
                let file = Checkpoint {
                    format: "corral-checkpoint/1".into(),
                    inputs: c.inputs.clone(),
                    shard,
                    runs: Runs {
                        records: records.clone(),
                        undrawn: undrawn.clone(),
                        planned: planned.len(),
                        cut: true,
                        sequential: None,
                    },
                };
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
    let mut runs = Runs { records, undrawn, planned: planned.len(), cut, sequential: None };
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

/// Wald's test over the records in index order: the runs that decide the claim (a
/// violation, or t_end reached), up to the first where the log-likelihood ratio leaves
/// (ln(β/(1−α)), ln((1−β)/α)). `records` are sorted by index; the test stops reading at
/// the first index neither recorded nor `undrawn` (a run not simulated yet).
pub fn sequential(q: &Sequential, spec: &PropertySpec, records: &[Record], undrawn: &[usize]) -> SequentialOutcome {
    let claim = Property::from_name(&q.claim).unwrap_or(Property::CollisionAvoidance);
    let (lo, hi) = ((q.beta / (1.0 - q.alpha)).ln(), ((1.0 - q.beta) / q.alpha).ln());
    let (up, down) = ((q.p1 / q.p0).ln(), ((1.0 - q.p1) / (1.0 - q.p0)).ln());
    let (mut n, mut k, mut llr) = (0, 0, 0.0);
    let mut stop = None;
    let mut next = records.iter().filter(|r| r.index > 0).peekable();
    for index in 1.. {
        if undrawn.binary_search(&index).is_ok() {
            continue;
        }
        let Some(r) = next.next_if(|r| r.index == index) else { break };
        let m = trajectory::trajectory_margin(&r.margins, claim, spec);
        let violated = m < 0.0;
        if !(violated || r.margins.complete) {
            continue;
        }
        n += 1;
        if violated {
            k += 1;
            llr += up;
        } else {
            llr += down;
        }
        if llr <= lo || llr >= hi {
            stop = Some(r.index);
            break;
        }
    }
    SequentialOutcome {
        test: q.clone(),
        decision: match stop {
            Some(_) if llr >= hi => "p >= p1".into(),
            Some(_) => "p <= p0".into(),
            None => "undecided".into(),
        },
        runs: n,
        violations: k,
        stopped_at: stop,
        llr,
        bounds: [lo, hi],
    }
}

/// Order statistics of the margins (nearest rank: the q-quantile of n sorted values is the
/// ⌈q·n⌉-th, so every number is a margin some run had).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Quantiles {
    /// smallest
    pub min: f64,
    /// 1 %
    pub p01: f64,
    /// 5 %
    pub p05: f64,
    /// 25 %
    pub p25: f64,
    /// 50 %
    pub median: f64,
    /// 75 %
    pub p75: f64,
    /// 95 %
    pub p95: f64,
    /// 99 %
    pub p99: f64,
    /// largest
    pub max: f64,
}

impl Quantiles {
    /// The quantiles of `v` (finite values only); None when none is finite.
    pub fn of(v: &[f64]) -> Option<Quantiles> {
        let mut v: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let q = |p: f64| v[((p * n as f64).ceil() as usize).clamp(1, n) - 1];
        Some(Quantiles {
            min: v[0],
            p01: q(0.01),
            p05: q(0.05),
            p25: q(0.25),
            median: q(0.5),
            p75: q(0.75),
            p95: q(0.95),
            p99: q(0.99),
            max: v[n - 1],
        })
    }
}

/// One outcome class of a claim over the sampled runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OutcomeClass {
    /// the class's name
    pub class: String,
    /// what it means
    pub description: String,
    /// sampled runs in it
    pub runs: usize,
    /// runs / sampled runs
    pub fraction: f64,
    /// for a class of violations: the worst run of it that replays, as a witness (relative
    /// to the report)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub witness: Option<String>,
}

/// The class of one record under a claim, with its description; `violation` is whether the
/// class holds violations of the claim (and so has a witness).
pub fn class_of(r: &Record, p: Property, spec: &PropertySpec) -> (&'static str, &'static str, bool) {
    let m = trajectory::trajectory_margin(&r.margins, p, spec);
    let violated = m < 0.0;
    let early = !r.margins.complete;
    match p {
        Property::CollisionAvoidance | Property::CollisionPairAvoidance => {
            let e = if p == Property::CollisionAvoidance { &r.encounter } else { &r.pair_encounter };
            match (violated, e) {
                (true, Some(Encounter::Converges { .. })) => {
                    ("converges", "a pair closer than the safety distance converging to one point at t_end", true)
                }
                (true, _) => ("passes_close", "a pair closer than the safety distance once, apart again at t_end", true),
                (false, _) if early => ("ended_early", "no violation, but the run ended before t_end", false),
                _ => ("kept_apart", "no pair closer than the safety distance", false),
            }
        }
        Property::Connectivity => match violated {
            true => ("neighbour_lost", "a neighbour pair reached R", true),
            false if early => ("ended_early", "no violation, but the run ended before t_end", false),
            false => ("connected", "every neighbour pair closer than R throughout", false),
        },
        Property::LyapunovAlongRuns => match violated {
            true => ("rises", "V_m rose above its running minimum beyond the tolerance", true),
            false if early => ("ended_early", "no rise, but the run ended before t_end", false),
            false => ("never_rises", "V_m never rose beyond the tolerance", false),
        },
        Property::RegionConvergence => match r.region {
            RegionOutcome::Inside => ("inside", "every agent inside Ω at t_end", false),
            RegionOutcome::OutsideMoving => ("outside_moving", "an agent outside Ω at t_end, the configuration still moving", false),
            RegionOutcome::OutsideAtRest => (
                "outside_at_rest",
                "an agent outside Ω at t_end, no agent moving more than 1e-6·r_0 relative to q_0 over the last fifth of the run (stuck near an equilibrium)",
                false,
            ),
            RegionOutcome::EndedEarly => ("ended_early", "the run ended before t_end", false),
        },
        _ => match (r.nonfinite_at, r.estimates_growing) {
            (Some(_), _) => ("non_finite", "the run became non-finite", false),
            (None, true) => ("growing", "|θ̂| still growing in the last quarter of the run", false),
            (None, false) => ("settled", "|θ̂| not growing in the last quarter of the run", false),
        },
    }
}

/// The outcome classes of claim `p` over the sampled runs, in order of first appearance;
/// fractions of the sampled runs.
pub fn classes(runs: &Runs, p: Property, spec: &PropertySpec) -> Vec<OutcomeClass> {
    let total = runs.sampled().count();
    let mut out: Vec<OutcomeClass> = Vec::new();
    for r in runs.sampled() {
        let (class, description, _) = class_of(r, p, spec);
        match out.iter_mut().find(|c| c.class == class) {
            Some(c) => c.runs += 1,
            None => out.push(OutcomeClass {
                class: class.into(),
                description: description.into(),
                runs: 1,
                fraction: 0.0,
                witness: None,
            }),
        }
    }
    for c in &mut out {
        c.fraction = c.runs as f64 / total.max(1) as f64;
    }
    out
}

/// The campaign as report.json states it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CampaignReport {
    /// sampled runs asked for
    pub runs: usize,
    /// sampled runs simulated
    pub simulated: usize,
    /// sampled indices whose draw kept no admissible initial condition
    pub undrawn: usize,
    /// the law of the initial conditions
    pub law: Law,
    /// the law in words
    pub distribution: String,
    /// whether the time limit or a signal stopped the campaign before every run
    pub cut: bool,
    /// the sequential test, when the spec has one
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sequential: Option<SequentialOutcome>,
}

impl CampaignReport {
    /// The report of `runs` under `spec`.
    pub fn of(runs: &Runs, spec: &PropertySpec) -> CampaignReport {
        CampaignReport {
            runs: spec.sampled_runs(),
            simulated: runs.sampled().count(),
            undrawn: runs.undrawn.len(),
            law: spec.campaign.law,
            distribution: describe_law(spec),
            cut: runs.cut(),
            sequential: runs.sequential.clone(),
        }
    }
}
