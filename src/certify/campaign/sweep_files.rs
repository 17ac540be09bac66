//! A sweep's files: the shard file `sweep --shard` writes ([`SweepShard`]) and `corral
//! merge` checks, and the outputs — sweep.csv, sweep.md and the heatmap, which the caller
//! draws ([`DrawHeatmap`]) — written all or nothing.

use super::records::{check_parts, Shard};
use super::sweep::{csv, grid, markdown, run, PointStat, Statistic, Vary, MAX_POINTS};
use crate::certify::progress::Progress;
use crate::certify::property::Property;
use crate::certify::spec::PropertySpec;
use crate::error::{CorralError, Result};
use crate::scenario::Overrides;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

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

/// A sweep's heatmap, for the caller to draw (`corral::figures::sweep::draw`): one cell per
/// grid point, x the first varied number, y the second (one row when there is one).
#[derive(Debug, Clone, PartialEq)]
pub struct Heatmap {
    /// the title
    pub title: String,
    /// the first varied number's path and values
    pub x: (String, Vec<f64>),
    /// the second's (empty when one number is varied)
    pub y: (String, Vec<f64>),
    /// the statistic at (x index, y index), None where it is undefined
    pub cells: Vec<Vec<Option<f64>>>,
    /// what each cell states besides its value, one line each: the 95 % interval of a
    /// probability, the runs the cell rests on and the undrawn
    pub notes: Vec<Vec<Vec<String>>>,
    /// the colour bar's label
    pub scale: String,
    /// the colour scale's range when it is fixed (probabilities: [0, 1])
    pub fixed: Option<(f64, f64)>,
}

/// What draws a sweep's heatmap into a file: the caller's, never certify's.
pub type DrawHeatmap<'a> = &'a dyn Fn(&Path, &Heatmap) -> Result<()>;

/// Write sweep.csv, sweep.md and sweep.png into `dir`.
pub fn write_outputs(
    dir: &Path,
    set: &SweepSettings,
    spec: &PropertySpec,
    points: &[PointStat],
    draw: DrawHeatmap,
) -> Result<()> {
    crate::io::write_atomic(&dir.join("sweep.csv"), csv(&set.varies, points).as_bytes())?;
    crate::io::write_atomic(&dir.join("sweep.md"), markdown(&set.varies, points, spec).as_bytes())?;
    let v = &set.varies;
    let nx = v[0].values.len();
    let ny = v.get(1).map_or(1, |y| y.values.len());
    let mut cells = vec![vec![None; ny]; nx];
    let mut notes = vec![vec![Vec::new(); ny]; nx];
    for p in points {
        let (i, j) = (p.index / ny, p.index % ny);
        cells[i][j] = set.statistic.of(p, set.claim);
        let claim = p.claims.iter().find(|c| c.claim == set.claim.name());
        let mut lines = Vec::new();
        if set.statistic == Statistic::ViolationProbability {
            if let Some(c) = claim {
                if let Some([lo, hi]) = c.interval.filter(|_| c.runs > 0) {
                    lines.push(format!("[{lo:.2}, {hi:.2}]"));
                }
                lines.push(format!("{}/{}", c.violations, c.runs));
            }
        } else {
            lines.push(format!("n = {}", p.runs));
        }
        if p.undrawn > 0 {
            lines.push(format!("{} undrawn", p.undrawn));
        }
        if p.cut {
            lines.push("cut".into());
        }
        notes[i][j] = lines;
    }
    let what = match set.statistic {
        Statistic::ViolationProbability => format!("violation probability of {}", set.claim.name()),
        Statistic::MinSeparation => "smallest distance of any pair (m)".into(),
        Statistic::TimeToEnter => "median time to enter Ω (s)".into(),
        Statistic::V0 => "median V_m(0)".into(),
    };
    let fixed = (set.statistic == Statistic::ViolationProbability).then_some((0.0, 1.0));
    let rests = match set.statistic {
        Statistic::ViolationProbability => "each cell: k/n violations with the 95 % Clopper–Pearson interval",
        _ => "each cell: n runs simulated",
    };
    let map = Heatmap {
        title: format!("{what}; {} draws per point, {rests}", spec.sampled_runs()),
        notes,
        scale: match set.statistic {
            Statistic::ViolationProbability => "violation p",
            Statistic::MinSeparation => "distance (m)",
            Statistic::TimeToEnter => "time (s)",
            Statistic::V0 => "V_m(0)",
        }
        .into(),
        x: (v[0].path.clone(), v[0].values.clone()),
        y: v.get(1).map_or((String::new(), Vec::new()), |y| (y.path.clone(), y.values.clone())),
        cells,
        fixed,
    };
    draw(&dir.join("sweep.png"), &map)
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
    out: &Path,
    progress: Progress,
    draw: DrawHeatmap,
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
        None => write_outputs(stage.path(), set, spec, &points, draw)?,
    }
    stage.commit()?;
    Ok(points)
}

/// Merge sweep shard directories into `out`: the outputs the unsharded sweep writes.
pub fn merge(dirs: &[PathBuf], out: &Path, draw: DrawHeatmap) -> Result<Vec<PointStat>> {
    crate::io::staging::refuse_out_among(out, dirs)?;
    let mut shards: Vec<(PathBuf, SweepShard)> = Vec::new();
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
    let parts: Vec<(&Path, Shard)> = shards.iter().map(|(d, f)| (d.as_path(), f.shard)).collect();
    check_parts(SWEEP_SHARD_FILE, &parts)?;
    let (d0, first) = &shards[0];
    for (d, f) in &shards {
        for (field, now, was) in [
            ("format", f.format.clone(), first.format.clone()),
            ("corral_version", f.corral_version.clone(), first.corral_version.clone()),
            ("inputs", f.inputs.clone(), first.inputs.clone()),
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
    write_outputs(stage.path(), &set, &first.spec, &points, draw)?;
    stage.commit()?;
    Ok(points)
}
