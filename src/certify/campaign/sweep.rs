//! Gain sweeps: `corral sweep --vary PATH=LO..HI:K` runs the campaign of the trajectory
//! claims at every point of a grid over numbers of the scenario file and tabulates what
//! the runs say at each: the violation probability of each trajectory claim with its
//! Clopper–Pearson interval, the smallest separation of any pair, the time to enter Ω and
//! V_m(0). Every point draws its initial conditions from the same seed (common random
//! numbers: the formations differ between points only where the scenario's change moves
//! the law), so neighbouring cells differ by the change, not by the draw.

use super::records::{Record, Runs, Shard};
use super::runs;
use super::stats::clopper_pearson;
use crate::certify::progress::Progress;
use crate::certify::property::Property;
use crate::certify::spec::PropertySpec;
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
        if path.is_empty() || path.split('.').any(|p| segment(p).is_none()) {
            return Err(bad(REACH));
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

/// What `--vary` reaches, for its messages.
const REACH: &str = "PATH must name a number of the scenario file (or of [implementation], which may be left out: implementation.delay): a key of a table (ranges.danger, gains.target) or an entry of an array or table by 0-based indices (gains.kappa[2], gains.kappa[1][3], gains.collision[0][3], which sets [3][0] too and keeps the table symmetric)";

/// One dotted segment of a path: a key and its 0-based indices (`kappa[1][3]`).
fn segment(p: &str) -> Option<(&str, Vec<usize>)> {
    let (key, mut rest) = match p.find('[') {
        Some(k) => (&p[..k], &p[k..]),
        None => (p, ""),
    };
    if key.is_empty() || !key.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-') {
        return None;
    }
    let mut idx = Vec::new();
    while !rest.is_empty() {
        let close = rest.find(']')?;
        let digits = rest.strip_prefix('[')?.get(..close - 1)?;
        if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) || digits.len() > 9 {
            return None;
        }
        idx.push(digits.parse().ok()?);
        rest = &rest[close + 1..];
    }
    Some((key, idx))
}

/// The number at `idx` inside `v` (arrays by index), if there is one.
fn entry<'a>(mut v: &'a mut toml::Value, idx: &[usize]) -> Option<&'a mut toml::Value> {
    for &i in idx {
        v = v.as_array_mut()?.get_mut(i)?;
    }
    matches!(v, toml::Value::Float(_) | toml::Value::Integer(_)).then_some(v)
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
        let missing = || {
            CorralError::invalid(
                "--vary",
                v.path.clone(),
                format!("the scenario file has no number at this path; {REACH}"),
            )
        };
        let parts: Vec<(&str, Vec<usize>)> =
            v.path.split('.').map(segment).collect::<Option<_>>().ok_or_else(missing)?;
        let (last, inner) = parts.split_last().ok_or_else(missing)?;
        // `[implementation]`'s numbers default to the ideal loop: a vary may set one the file
        // leaves out (the scenario's checks then judge the key and its value)
        let optional = inner.len() == 1 && inner[0].0 == "implementation" && inner[0].1.is_empty() && last.1.is_empty();
        if optional {
            let t = doc.entry("implementation").or_insert_with(|| toml::Value::Table(toml::Table::new()));
            if let Some(t) = t.as_table_mut() {
                t.entry(last.0).or_insert(toml::Value::Float(0.0));
            }
        }
        let mut at: &mut toml::Table = &mut doc;
        for (key, idx) in inner {
            let mut node = at.get_mut(*key).ok_or_else(missing)?;
            for &i in idx {
                node = node.as_array_mut().and_then(|a| a.get_mut(i)).ok_or_else(missing)?;
            }
            at = node.as_table_mut().ok_or_else(missing)?;
        }
        let (key, idx) = last;
        let node = at.get_mut(*key).ok_or_else(missing)?;
        // a pair table's entry [i][j] moves with [j][i]: the table stays symmetric
        let pair_table = inner.len() == 1 && inner[0].0 == "gains" && (*key == "collision" || *key == "barrier");
        let mirror = (pair_table && idx.len() == 2 && idx[0] != idx[1]).then(|| vec![idx[1], idx[0]]);
        *entry(node, idx).ok_or_else(missing)? = toml::Value::Float(x);
        if let Some(m) = mirror {
            *entry(node, &m).ok_or_else(missing)? = toml::Value::Float(x);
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
    let sampled: Vec<&Record> = runs.sampled().collect();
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
                interval: clopper_pearson(k, m.len(), 0.95),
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
        let runs = runs::run(&s, spec, seed, time_limit, Shard::WHOLE, None, &|_, _, _| {}, None);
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
    head.extend(["runs", "undrawn"].map(String::from));
    for p in Property::ALL.iter().filter(|p| p.is_campaign_claim()) {
        head.push(format!("{} p [95 %]", p.name()));
    }
    head.extend(["min separation (m)", "median time to enter Ω (s)", "median V_m(0)"].map(String::from));
    let mut s = format!(
        "Campaign of {} sampled draws per point ({}); `runs` is how many of them were simulated and `undrawn` how many kept no admissible initial condition; violation probabilities with 95 % Clopper–Pearson intervals over the runs that decide each claim.\n\n| {} |\n|{}\n",
        spec.sampled_runs(),
        runs::describe_law(spec),
        head.join(" | "),
        "---|".repeat(head.len())
    );
    for p in points {
        let mut row: Vec<String> = p.values.iter().map(|x| format!("{x}")).collect();
        row.push(p.runs.to_string());
        row.push(p.undrawn.to_string());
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
