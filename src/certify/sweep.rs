//! Gain sweeps: `corral sweep --vary PATH=LO..HI:K` runs the campaign of the trajectory
//! claims at every point of a grid over numbers of the scenario file and tabulates what
//! the runs say at each: the violation probability of each trajectory claim with its
//! Clopper–Pearson interval, the smallest separation of any pair, the time to enter Ω and
//! V_m(0). Every point draws its initial conditions from the same seed (common random
//! numbers: the formations differ between points only where the scenario's change moves
//! the law), so neighbouring cells differ by the change, not by the draw.

use super::campaign::{self, Runs, Shard};
use super::spec::PropertySpec;
use super::{Progress, Property};
use crate::error::{CorralError, Result};
use crate::scenario::{Overrides, Scenario};
use serde::{Deserialize, Serialize};

/// The largest number of points a grid may have.
pub const MAX_POINTS: usize = 10_000;

/// One `--vary PATH=LO..HI:K`: K values from LO to HI, evenly spaced (K = 1: LO alone).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Vary {
    /// the dotted path of a number in the scenario file, e.g. `gains.collision`
    pub path: String,
    /// the values
    pub values: Vec<f64>,
}

impl Vary {
    /// Read `PATH=LO..HI:K`.
    pub fn parse(text: &str) -> Result<Vary> {
        let bad = |why: &str| CorralError::invalid("--vary", format!("\"{text}\""), why.to_string());
        if text.chars().any(char::is_whitespace) || text.contains("...") {
            return Err(bad("must be PATH=LO..HI:K without spaces, e.g. gains.collision=0.1..1.0:10"));
        }
        let (path, range) =
            text.split_once('=').ok_or_else(|| bad("must be PATH=LO..HI:K, e.g. gains.collision=0.1..1.0:10"))?;
        let path = path.trim();
        if path.is_empty() || path.split('.').any(|p| p.is_empty()) {
            return Err(bad("PATH must be a dotted path of a number in the scenario file, e.g. gains.collision"));
        }
        let (span, k) = range.split_once(':').ok_or_else(|| bad("the range must be LO..HI:K (K values)"))?;
        let (lo, hi) = span.split_once("..").ok_or_else(|| bad("the range must be LO..HI:K"))?;
        let num = |t: &str, what: &str| -> Result<f64> {
            t.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(&format!("{what} must be a finite number")))
        };
        let (lo, hi) = (num(lo, "LO")?, num(hi, "HI")?);
        let k: usize = k
            .parse()
            .ok()
            .filter(|_| k.bytes().all(|b| b.is_ascii_digit()))
            .ok_or_else(|| bad("K must be a whole number"))?;
        if k == 0 || k > 1000 {
            return Err(bad("K must be from 1 to 1000"));
        }
        if k > 1 && lo == hi {
            return Err(bad("LO and HI must differ when K > 1"));
        }
        // evenly spaced, rounded to 12 significant digits (0.45, not 0.44999999999999996)
        let round = |x: f64| format!("{x:.11e}").parse::<f64>().unwrap_or(x);
        let values =
            (0..k).map(|j| if k == 1 { lo } else { round(lo + (hi - lo) * j as f64 / (k - 1) as f64) }).collect();
        Ok(Vary { path: path.to_string(), values })
    }
}

/// The grid's points: every combination of the varies' values, the first vary slowest.
pub fn grid(varies: &[Vary]) -> Vec<Vec<f64>> {
    let mut pts = vec![Vec::new()];
    for v in varies {
        pts = pts.iter().flat_map(|p| v.values.iter().map(move |&x| [p.clone(), vec![x]].concat())).collect();
    }
    pts
}

/// The scenario text with each vary's number set to `values`; the path must name a number
/// the file has.
pub fn set_values(text: &str, varies: &[Vary], values: &[f64]) -> Result<String> {
    let mut doc: toml::Table = toml::from_str(text)
        .map_err(|e| CorralError::Parse { path: "scenario".into(), message: e.message().into() })?;
    for (v, &x) in varies.iter().zip(values) {
        let mut at: &mut toml::Table = &mut doc;
        let parts: Vec<&str> = v.path.split('.').collect();
        let missing = || {
            CorralError::invalid(
                "--vary",
                v.path.clone(),
                "the scenario file has no number at this path (a key of a table, e.g. gains.collision or ranges.danger)",
            )
        };
        for p in &parts[..parts.len() - 1] {
            at = at.get_mut(*p).and_then(|t| t.as_table_mut()).ok_or_else(missing)?;
        }
        let last = parts[parts.len() - 1];
        match at.get(last) {
            Some(toml::Value::Float(_)) | Some(toml::Value::Integer(_)) => {
                at.insert(last.to_string(), toml::Value::Float(x));
            }
            _ => return Err(missing()),
        }
    }
    toml::to_string(&doc).map_err(|e| CorralError::invalid("--vary", "the scenario", e.to_string()))
}

/// One claim's statistic at a grid point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClaimStat {
    /// the claim
    pub claim: String,
    /// violations
    pub violations: usize,
    /// the sampled runs that decide it
    pub runs: usize,
    /// the 95 % Clopper–Pearson interval
    pub interval: Option<[f64; 2]>,
}

/// What the campaign at one grid point says.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointStat {
    /// the point's index in the grid
    pub index: usize,
    /// the varied numbers
    pub values: Vec<f64>,
    /// sampled runs simulated
    pub runs: usize,
    /// indices whose draw kept no admissible initial condition
    pub undrawn: usize,
    /// per trajectory claim
    pub claims: Vec<ClaimStat>,
    /// the smallest distance of any pair over the sampled runs (m)
    pub min_separation: Option<f64>,
    /// the median over the sampled runs of the time from which every agent stays inside
    /// Ω (s; None when fewer than half of them entered)
    pub median_time_to_enter: Option<f64>,
    /// the fraction of sampled runs that ended with every agent inside Ω
    pub entered_fraction: f64,
    /// the median V_m(0) over the sampled runs
    pub median_v0: Option<f64>,
    /// whether the time limit or a signal cut the point's campaign
    pub cut: bool,
}

/// The statistic a sweep's figure shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Statistic {
    /// k/n of `--claim`
    ViolationProbability,
    /// the smallest distance of any pair (m)
    MinSeparation,
    /// the median time to enter Ω (s)
    TimeToEnter,
    /// the median V_m(0)
    V0,
}

impl Statistic {
    /// Read a statistic's name.
    pub fn parse(t: &str) -> Result<Statistic> {
        Ok(match t {
            "violation_probability" => Statistic::ViolationProbability,
            "min_separation" => Statistic::MinSeparation,
            "time_to_enter" => Statistic::TimeToEnter,
            "v0" => Statistic::V0,
            _ => {
                return Err(CorralError::invalid(
                    "--statistic",
                    format!("\"{t}\""),
                    "must be violation_probability, min_separation, time_to_enter or v0",
                ))
            }
        })
    }
    /// The name.
    pub fn name(self) -> &'static str {
        match self {
            Statistic::ViolationProbability => "violation_probability",
            Statistic::MinSeparation => "min_separation",
            Statistic::TimeToEnter => "time_to_enter",
            Statistic::V0 => "v0",
        }
    }
    /// Its value at a point (None: undefined there).
    pub fn of(self, p: &PointStat, claim: Property) -> Option<f64> {
        match self {
            Statistic::ViolationProbability => p
                .claims
                .iter()
                .find(|c| c.claim == claim.name())
                .filter(|c| c.runs > 0)
                .map(|c| c.violations as f64 / c.runs as f64),
            Statistic::MinSeparation => p.min_separation,
            Statistic::TimeToEnter => p.median_time_to_enter,
            Statistic::V0 => p.median_v0,
        }
    }
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    v.sort_by(f64::total_cmp);
    (!v.is_empty()).then(|| v[(v.len() - 1) / 2])
}

/// The statistics of one point's runs.
pub fn point_stat(index: usize, values: Vec<f64>, s: &Scenario, spec: &PropertySpec, runs: &Runs) -> PointStat {
    let safety = spec.safety_fraction * s.system.pot.r;
    let sampled: Vec<&campaign::Record> = runs.sampled().collect();
    let claims = Property::ALL
        .iter()
        .filter(|p| p.is_campaign_claim())
        .map(|&p| {
            let m = runs.deciding(p, spec);
            let k = m.iter().filter(|x| **x < 0.0).count();
            ClaimStat {
                claim: p.name().into(),
                violations: k,
                runs: m.len(),
                interval: super::stats::clopper_pearson(k, m.len(), 0.95),
            }
        })
        .collect();
    let n = sampled.len();
    let entered: Vec<f64> = sampled.iter().filter_map(|r| r.entered).collect();
    // the median over all runs, those that never entered counted as later than any
    let median_time_to_enter = if 2 * entered.len() > n {
        let mut e = entered.clone();
        e.sort_by(f64::total_cmp);
        Some(e[(n - 1) / 2])
    } else {
        None
    };
    PointStat {
        index,
        values,
        runs: n,
        undrawn: runs.undrawn.len(),
        claims,
        min_separation: sampled.iter().map(|r| r.margins.collision + safety).filter(|d| d.is_finite()).reduce(f64::min),
        median_time_to_enter,
        entered_fraction: entered.len() as f64 / n.max(1) as f64,
        median_v0: median(sampled.iter().map(|r| r.v0).filter(|v| v.is_finite()).collect()),
        cut: runs.cut(),
    }
}

/// Run the sweep's points that `shard` owns (point p when p mod N = K − 1), each a whole
/// campaign of `spec`, from the scenario text `text` with `ov`.
pub fn run(
    text: &str,
    ov: &Overrides,
    spec: &PropertySpec,
    varies: &[Vary],
    seed: u64,
    time_limit: f64,
    shard: Shard,
    progress: Progress,
) -> Result<Vec<PointStat>> {
    let pts = grid(varies);
    // every point's scenario is built (and refused) before any is simulated
    let mut scenarios = Vec::new();
    for (j, v) in pts.iter().enumerate() {
        if shard.owns(j) {
            let text = set_values(text, varies, v)?;
            let s = Scenario::parse(&text, ov).map_err(|e| at_point(e, varies, v))?;
            scenarios.push((j, v.clone(), s));
        }
    }
    let total = scenarios.len();
    let mut out = Vec::new();
    for (done, (j, v, s)) in scenarios.into_iter().enumerate() {
        if crate::interrupt::requested() {
            break;
        }
        let runs = campaign::run(&s, spec, seed, time_limit, Shard::WHOLE, None, &|_, _, _| {}, None);
        out.push(point_stat(j, v, &s, spec, &runs));
        progress("sweep", done + 1, total);
    }
    Ok(out)
}

/// An error of a grid point's scenario, said with the point.
fn at_point(e: CorralError, varies: &[Vary], v: &[f64]) -> CorralError {
    let at: Vec<String> = varies.iter().zip(v).map(|(x, y)| format!("{} = {y}", x.path)).collect();
    match e {
        CorralError::Invalid { field, value, rule } => {
            CorralError::Invalid { field, value, rule: format!("{rule} (at the grid point {})", at.join(", ")) }
        }
        o => o,
    }
}

/// sweep.csv: one row per point.
pub fn csv(varies: &[Vary], points: &[PointStat]) -> String {
    let opt = |v: Option<f64>| v.map(|x| format!("{x}")).unwrap_or_default();
    let mut head: Vec<String> = varies.iter().map(|v| v.path.clone()).collect();
    head.extend(["runs", "undrawn"].map(String::from));
    for p in Property::ALL.iter().filter(|p| p.is_campaign_claim()) {
        for f in ["violations", "runs", "p", "lo", "hi"] {
            head.push(format!("{}_{f}", p.name()));
        }
    }
    head.extend(["min_separation", "median_time_to_enter", "entered_fraction", "median_v0", "cut"].map(String::from));
    let mut s = head.join(",") + "\n";
    for p in points {
        let mut row: Vec<String> = p.values.iter().map(|x| format!("{x}")).collect();
        row.push(p.runs.to_string());
        row.push(p.undrawn.to_string());
        for c in &p.claims {
            row.push(c.violations.to_string());
            row.push(c.runs.to_string());
            row.push(opt((c.runs > 0).then(|| c.violations as f64 / c.runs as f64)));
            row.push(opt(c.interval.map(|i| i[0])));
            row.push(opt(c.interval.map(|i| i[1])));
        }
        row.push(opt(p.min_separation));
        row.push(opt(p.median_time_to_enter));
        row.push(format!("{}", p.entered_fraction));
        row.push(opt(p.median_v0));
        row.push(p.cut.to_string());
        s.push_str(&(row.join(",") + "\n"));
    }
    s
}

/// sweep.md: one row per point, the violation probabilities with their intervals.
pub fn markdown(varies: &[Vary], points: &[PointStat], spec: &PropertySpec) -> String {
    let mut head: Vec<String> = varies.iter().map(|v| format!("`{}`", v.path)).collect();
    head.push("runs".into());
    for p in Property::ALL.iter().filter(|p| p.is_campaign_claim()) {
        head.push(format!("{} p [95 %]", p.name()));
    }
    head.extend(["min separation (m)", "median time to enter Ω (s)", "median V_m(0)"].map(String::from));
    let mut s = format!(
        "Campaign of {} sampled runs per point ({}); violation probabilities with 95 % Clopper–Pearson intervals.\n\n| {} |\n|{}\n",
        spec.sampled_runs(),
        campaign::describe_law(spec),
        head.join(" | "),
        "---|".repeat(head.len())
    );
    for p in points {
        let mut row: Vec<String> = p.values.iter().map(|x| format!("{x}")).collect();
        row.push(p.runs.to_string());
        for c in &p.claims {
            row.push(match c.interval {
                Some([lo, hi]) if c.runs > 0 => {
                    format!("{:.3} [{lo:.3}, {hi:.3}]", c.violations as f64 / c.runs as f64)
                }
                _ => "–".into(),
            });
        }
        row.push(p.min_separation.map(|x| format!("{x:.3e}")).unwrap_or("–".into()));
        row.push(p.median_time_to_enter.map(|x| format!("{x:.2}")).unwrap_or("never".into()));
        row.push(p.median_v0.map(|x| format!("{x:.4}")).unwrap_or("–".into()));
        s.push_str(&format!("| {} |\n", row.join(" | ")));
    }
    s
}

/// sweep-shard.json: a shard's points, with what `corral merge` checks.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepShard {
    /// "corral-sweep-shard/1"
    pub format: String,
    /// corral version
    pub corral_version: String,
    /// K/N
    pub shard: Shard,
    /// the checksum of the inputs: of `scenario` and the fields below
    pub inputs: String,
    /// the checksum of the scenario text and the options over it
    pub scenario: String,
    /// seed
    pub seed: u64,
    /// the campaign's time limit per point (s)
    pub time_limit: f64,
    /// the varies
    pub varies: Vec<Vary>,
    /// the statistic of the figure
    pub statistic: Statistic,
    /// the claim of violation_probability
    pub claim: String,
    /// the spec (for the table's caption)
    pub spec: PropertySpec,
    /// the points this shard ran
    pub points: Vec<PointStat>,
}

/// The sweep shard file's name.
pub const SWEEP_SHARD_FILE: &str = "sweep-shard.json";

/// The checksum of a sweep's scenario: its text and the options over it.
pub fn scenario_checksum(text: &str, ov: &Overrides) -> String {
    let t = serde_json::json!({ "scenario": text, "options": format!("{ov:?}") }).to_string();
    format!("{:016x}", crate::io::staging::fnv1a64(t.as_bytes()))
}

/// The checksum of a sweep's inputs, from what a sweep shard records of them (so that
/// `merge` recomputes it from the file and refuses one whose fields were altered).
pub fn inputs_checksum(
    scenario: &str,
    spec: &PropertySpec,
    varies: &[Vary],
    seed: u64,
    time_limit: f64,
    statistic: Statistic,
    claim: &str,
) -> String {
    let t = serde_json::json!({
        "scenario": scenario, "spec": spec, "varies": varies, "seed": seed,
        "time_limit": time_limit, "statistic": statistic, "claim": claim,
    })
    .to_string();
    format!("{:016x}", crate::io::staging::fnv1a64(t.as_bytes()))
}

/// What a sweep asks, besides the scenario and the spec.
#[derive(Debug, Clone)]
pub struct SweepSettings {
    /// the varies (one or two)
    pub varies: Vec<Vary>,
    /// seed
    pub seed: u64,
    /// the campaign's time limit per point (s)
    pub time_limit: f64,
    /// the statistic of the figure
    pub statistic: Statistic,
    /// the claim of violation_probability
    pub claim: Property,
}

/// Write sweep.csv, sweep.md and sweep.png into `dir`.
pub fn write_outputs(
    dir: &std::path::Path,
    set: &SweepSettings,
    spec: &PropertySpec,
    points: &[PointStat],
) -> Result<()> {
    crate::io::write_atomic(&dir.join("sweep.csv"), csv(&set.varies, points).as_bytes())?;
    crate::io::write_atomic(&dir.join("sweep.md"), markdown(&set.varies, points, spec).as_bytes())?;
    let v = &set.varies;
    let nx = v[0].values.len();
    let ny = v.get(1).map_or(1, |y| y.values.len());
    let mut cells = vec![vec![None; ny]; nx];
    for p in points {
        cells[p.index / ny][p.index % ny] = set.statistic.of(p, set.claim);
    }
    let what = match set.statistic {
        Statistic::ViolationProbability => format!("violation probability of {}", set.claim.name()),
        Statistic::MinSeparation => "smallest distance of any pair (m)".into(),
        Statistic::TimeToEnter => "median time to enter Ω (s)".into(),
        Statistic::V0 => "median V_m(0)".into(),
    };
    let fixed = (set.statistic == Statistic::ViolationProbability).then_some((0.0, 1.0));
    crate::figures::sweep::heatmap(
        &dir.join("sweep.png"),
        &format!("{what}, {} runs per point", spec.sampled_runs()),
        (&v[0].path, &v[0].values),
        v.get(1).map_or(("", &[][..]), |y| (y.path.as_str(), &y.values[..])),
        &cells,
        fixed,
    )
}

/// Check a sweep's settings: one or two varies, at most [`MAX_POINTS`] points, a
/// trajectory claim.
pub fn check(set: &SweepSettings) -> Result<()> {
    if set.varies.is_empty() || set.varies.len() > 2 {
        return Err(CorralError::invalid(
            "--vary",
            format!("{} given", set.varies.len()),
            "give one or two (a table and a heatmap over one or two numbers)",
        ));
    }
    if set.varies.len() == 2 && set.varies[0].path == set.varies[1].path {
        return Err(CorralError::invalid("--vary", set.varies[1].path.clone(), "is varied twice"));
    }
    let n: usize = set.varies.iter().map(|v| v.values.len()).product();
    if n > MAX_POINTS {
        return Err(CorralError::invalid("--vary", format!("{n} grid points"), format!("at most {MAX_POINTS}")));
    }
    if !set.claim.is_campaign_claim() {
        return Err(CorralError::invalid(
            "--claim",
            set.claim.name(),
            "must be a trajectory claim: collision_avoidance, collision_pair_avoidance, connectivity or lyapunov_along_runs",
        ));
    }
    Ok(())
}

/// Run a sweep (or shard `shard` of it) into `out`, all-or-nothing: sweep.csv, sweep.md and
/// sweep.png, or for a shard sweep-shard.json.
pub fn into_dir(
    text: &str,
    ov: &Overrides,
    spec: &PropertySpec,
    set: &SweepSettings,
    shard: Option<Shard>,
    out: &std::path::Path,
    progress: Progress,
) -> Result<Vec<PointStat>> {
    check(set)?;
    let points = run(text, ov, spec, &set.varies, set.seed, set.time_limit, shard.unwrap_or(Shard::WHOLE), progress)?;
    if crate::interrupt::requested() {
        // a sweep's outputs are all-or-nothing: an interrupted one writes nothing
        return Ok(points);
    }
    let stage = crate::io::staging::Staging::new(out, if shard.is_some() { "sweep --shard" } else { "sweep" }, &[])?;
    match shard {
        Some(k) => {
            let f = SweepShard {
                format: "corral-sweep-shard/1".into(),
                corral_version: env!("CARGO_PKG_VERSION").into(),
                shard: k,
                inputs: inputs_checksum(
                    &scenario_checksum(text, ov),
                    spec,
                    &set.varies,
                    set.seed,
                    set.time_limit,
                    set.statistic,
                    set.claim.name(),
                ),
                scenario: scenario_checksum(text, ov),
                seed: set.seed,
                time_limit: set.time_limit,
                varies: set.varies.clone(),
                statistic: set.statistic,
                claim: set.claim.name().into(),
                spec: spec.clone(),
                points: points.clone(),
            };
            crate::io::write_json(&stage.path().join(SWEEP_SHARD_FILE), &f)?;
        }
        None => write_outputs(stage.path(), set, spec, &points)?,
    }
    stage.commit()?;
    Ok(points)
}

/// Merge sweep shard directories into `out`: the outputs the unsharded sweep writes.
pub fn merge(dirs: &[std::path::PathBuf], out: &std::path::Path) -> Result<Vec<PointStat>> {
    super::shard::refuse_out_among(out, dirs)?;
    let mut shards: Vec<(std::path::PathBuf, SweepShard)> = Vec::new();
    for d in dirs {
        let path = d.join(SWEEP_SHARD_FILE);
        if !path.is_file() {
            return Err(CorralError::invalid(
                "shard",
                d.display(),
                "holds no sweep-shard.json of a `sweep --shard` run",
            ));
        }
        let f: SweepShard = crate::io::from_json(&crate::io::read_text(&path)?, &path.display().to_string())?;
        shards.push((d.clone(), f));
    }
    let (d0, first) = shards
        .first()
        .ok_or_else(|| CorralError::invalid("merge", "no shard directories", "needs the N directories"))?;
    let n = first.shard.count;
    if n == 0 || n > super::campaign::MAX_SHARDS {
        return Err(CorralError::invalid(
            format!("{}/{SWEEP_SHARD_FILE} shard", d0.display()),
            first.shard,
            format!("N must be from 1 to {}", super::campaign::MAX_SHARDS),
        ));
    }
    for (d, f) in &shards {
        for (field, now, was) in [
            ("format", f.format.clone(), first.format.clone()),
            ("corral_version", f.corral_version.clone(), first.corral_version.clone()),
            ("inputs", f.inputs.clone(), first.inputs.clone()),
            ("shard count", f.shard.count.to_string(), n.to_string()),
        ] {
            if now != was {
                return Err(CorralError::invalid(
                    format!("{}/{SWEEP_SHARD_FILE} {field}", d.display()),
                    now,
                    format!(
                        "differs from {}/{SWEEP_SHARD_FILE}'s {was}: the shards are not parts of one sweep",
                        d0.display()
                    ),
                ));
            }
        }
        if f.shard.index == 0 || f.shard.index > n {
            return Err(CorralError::invalid(
                format!("{}/{SWEEP_SHARD_FILE} shard", d.display()),
                f.shard,
                format!("K must be from 1 to {n}"),
            ));
        }
        let here = |field: &str| format!("{}/{SWEEP_SHARD_FILE} {field}", d.display());
        let again = inputs_checksum(&f.scenario, &f.spec, &f.varies, f.seed, f.time_limit, f.statistic, &f.claim);
        if again != f.inputs {
            return Err(CorralError::invalid(
                here("inputs"),
                format!("\"{}\"", f.inputs),
                format!("does not match the file's own fields (\"{again}\"): the shard file was altered"),
            ));
        }
        let pts = grid(&f.varies);
        let names: Vec<&str> = Property::ALL.iter().filter(|p| p.is_campaign_claim()).map(|p| p.name()).collect();
        for p in &f.points {
            let at = here(&format!("points[{}]", p.index));
            if pts.get(p.index) != Some(&p.values) {
                return Err(CorralError::invalid(
                    at,
                    format!("{:?}", p.values),
                    "are not the grid's values at this index",
                ));
            }
            if p.claims.iter().map(|c| c.claim.as_str()).collect::<Vec<_>>() != names
                || p.claims.iter().any(|c| c.violations > c.runs || c.runs > p.runs)
            {
                return Err(CorralError::invalid(
                    at,
                    "claims",
                    format!("must hold {} with violations ≤ runs ≤ the point's runs", names.join(", ")),
                ));
            }
        }
        if let Some(p) = f.points.iter().find(|p| !f.shard.owns(p.index)) {
            return Err(CorralError::invalid(
                format!("{}/{SWEEP_SHARD_FILE} points", d.display()),
                format!("point {}", p.index),
                format!("is not shard {}'s", f.shard),
            ));
        }
    }
    for k in 1..=n {
        let c = shards.iter().filter(|(_, f)| f.shard.index == k).count();
        if c != 1 {
            return Err(CorralError::invalid(
                "merge",
                format!("shard {k}/{n}"),
                if c == 0 { format!("is missing: merge needs all {n} shards") } else { "is given twice".into() },
            ));
        }
    }
    let claim = Property::from_name(&first.claim)
        .ok_or_else(|| CorralError::invalid("sweep-shard.json claim", first.claim.clone(), "is not a claim"))?;
    let set =
        SweepSettings { varies: first.varies.clone(), seed: 0, time_limit: 1.0, statistic: first.statistic, claim };
    check(&set)?;
    let mut points: Vec<PointStat> = shards.iter().flat_map(|(_, f)| f.points.iter().cloned()).collect();
    points.sort_by_key(|p| p.index);
    let expect = grid(&set.varies).len();
    if points.len() != expect || points.iter().enumerate().any(|(j, p)| p.index != j) {
        return Err(CorralError::invalid(
            "merge",
            format!("{} points", points.len()),
            format!("the grid has {expect}: a shard is incomplete"),
        ));
    }
    let stage = crate::io::staging::Staging::new(out, "merge", &[])?;
    write_outputs(stage.path(), &set, &first.spec, &points)?;
    stage.commit()?;
    Ok(points)
}
