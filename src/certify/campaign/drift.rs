//! `corral drift`: the parameter drift of the three adaptation laws on one loop — the
//! scenario's own run and a campaign under the tuning-function law, σ-modification and
//! projection onto a box, everything else as the file has it.
//!
//! The tuning-function law integrates τ_m, which noise and sampling keep away from zero once
//! the agents have settled, so nothing in the law stops Θ̂ from drifting; σ-modification
//! leaks Θ̂ towards 0 and projection stops it at the faces of a box. For each law the
//! scenario's own run gives max_{i,l} |θ̂_{i,l}| at every output time (the curve of the
//! figure and of drift.csv), and a campaign of the spec (the same seed, so the same initial
//! conditions and draws under every law) measures `bounded_estimates` on the modified
//! loop: the largest |θ̂| over its runs, how many still grew in their last quarter, which
//! became non-finite. Bounded for all time is not decided by a finite run: the verdict is
//! `inconclusive` under every law, whatever the numbers.

use super::margins::stop_name;
use super::records::Shard;
use super::runs;
use crate::certify::progress::Progress;
use crate::certify::spec::PropertySpec;
use crate::error::{CorralError, Result};
use crate::scenario::{Overrides, Scenario};
use crate::sim;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// What `corral drift` compares.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DriftSettings {
    /// σ of the σ-modification law
    pub sigma: f64,
    /// the projection's box, [lower, upper] for every parameter of every agent
    pub bounds: [f64; 2],
    /// the campaign's seed (the same under every law)
    pub seed: u64,
    /// wall-clock seconds per law (its own run and its campaign each)
    pub time_limit: f64,
}

/// The laws compared, in order: the paper's, σ-modification, projection.
pub const LAWS: [&str; 3] = ["tuning", "sigma", "projection"];

/// One law's campaign, as `bounded_estimates` measures it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LawCampaign {
    /// runs simulated (the scenario's own and the sampled ones)
    pub runs: usize,
    /// the largest |θ̂_{i,l}| at an output time of any run
    pub largest: f64,
    /// runs whose largest |θ̂| of the last quarter exceeds that of the rest
    pub growing: usize,
    /// runs that stopped before t_end (a barrier breach, a blow-up, the time limit)
    pub stopped: usize,
    /// the times (s) at which runs became non-finite
    pub nonfinite_at: Vec<f64>,
    /// whether the time limit or a signal cut it
    pub cut: bool,
    /// always "inconclusive": bounded for all time is not decided on a finite horizon
    pub verdict: String,
}

/// One law's results.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LawDrift {
    /// "tuning", "sigma" or "projection"
    pub law: String,
    /// the law in words, with its parameter
    pub label: String,
    /// how the scenario's own run stopped
    pub stop: String,
    /// the output times of the scenario's own run (s)
    #[serde(skip)]
    pub t: Vec<f64>,
    /// max_{i,l} |θ̂_{i,l}| at those times
    #[serde(skip)]
    pub max_theta_hat: Vec<f64>,
    /// the largest of them
    pub largest: f64,
    /// the last of them, at `t_last`
    pub last: f64,
    /// the time of the last output (s)
    pub t_last: f64,
    /// the campaign
    pub campaign: LawCampaign,
}

/// `drift.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Drift {
    /// "corral-drift/1"
    pub format: String,
    /// the scenario's name
    pub scenario: String,
    /// what the loop changes of the theorem's, besides the adaptation law
    pub departures: Vec<String>,
    /// what was compared
    pub settings: DriftSettings,
    /// one entry per law, in the order of [`LAWS`]
    pub laws: Vec<LawDrift>,
}

/// Check the settings.
pub fn check(set: &DriftSettings) -> Result<()> {
    if !(set.sigma.is_finite() && set.sigma > 0.0) {
        return Err(CorralError::invalid("--sigma", set.sigma, "must be a positive number"));
    }
    let [lo, hi] = set.bounds;
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(CorralError::invalid("--box", format!("{lo}..{hi}"), "must be LO..HI with finite LO < HI"));
    }
    Ok(())
}

/// Read `LO..HI`.
pub fn parse_box(text: &str) -> Result<[f64; 2]> {
    let bad = || CorralError::invalid("--box", format!("\"{text}\""), "must be LO..HI, two numbers");
    let (lo, hi) = text.split_once("..").ok_or_else(bad)?;
    Ok([lo.trim().parse().map_err(|_| bad())?, hi.trim().parse().map_err(|_| bad())?])
}

/// The scenario text with its `[adaptation]` replaced by `law`'s (every parameter of every
/// agent boxed alike for projection; `params` parameters per agent).
pub fn with_law(text: &str, law: &str, set: &DriftSettings, params: usize) -> Result<String> {
    let mut doc: toml::Table = toml::from_str(text)
        .map_err(|e| CorralError::Parse { path: "scenario".into(), message: e.message().into() })?;
    let mut a = toml::Table::new();
    a.insert("law".into(), toml::Value::String(law.into()));
    match law {
        "sigma" => {
            a.insert("sigma".into(), toml::Value::Float(set.sigma));
        }
        "projection" => {
            let side = |x: f64| toml::Value::Array(vec![toml::Value::Float(x); params]);
            a.insert("lower".into(), side(set.bounds[0]));
            a.insert("upper".into(), side(set.bounds[1]));
        }
        _ => {}
    }
    doc.insert("adaptation".into(), toml::Value::Table(a));
    toml::to_string(&doc).map_err(|e| CorralError::invalid("scenario", "the scenario", e.to_string()))
}

fn label(law: &str, set: &DriftSettings) -> String {
    match law {
        "sigma" => format!("σ-modification (σ = {})", set.sigma),
        "projection" => format!("projection onto [{}, {}]", set.bounds[0], set.bounds[1]),
        _ => "tuning functions (the paper's)".into(),
    }
}

/// Compare the laws on the scenario text `text` with `ov`.
pub fn compare(
    text: &str,
    ov: &Overrides,
    spec: &PropertySpec,
    set: &DriftSettings,
    progress: Progress,
) -> Result<Drift> {
    check(set)?;
    let base = Scenario::parse(text, ov)?;
    let p = base.initial.th.len() / base.system.n.max(1);
    // every law's scenario is refused before anything runs
    let scenarios: Vec<Scenario> = LAWS
        .iter()
        .map(|law| {
            Scenario::parse(&with_law(text, law, set, p)?, ov).map_err(|e| match e {
                CorralError::Invalid { field, value, rule } => {
                    CorralError::Invalid { field, value, rule: format!("{rule} (with adaptation.law = \"{law}\")") }
                }
                o => o,
            })
        })
        .collect::<Result<_>>()?;
    let mut laws = Vec::new();
    for (law, s) in LAWS.iter().zip(&scenarios) {
        if crate::interrupt::requested() {
            break;
        }
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs_f64(set.time_limit);
        let run = sim::simulate_until(&s.system, &s.initial, &s.sim, Some(deadline), |_| {});
        let t: Vec<f64> = run.samples.iter().map(|x| x.point.t).collect();
        let max_theta_hat: Vec<f64> =
            run.samples.iter().map(|x| x.point.th.iter().fold(0.0, |a: f64, b| a.max(b.abs()))).collect();
        let r = runs::run(s, spec, set.seed, set.time_limit, Shard::WHOLE, None, &|_, _, _| {}, None);
        if let Some(f) = r.failure.as_ref().or(run.failure.as_ref()) {
            return Err(CorralError::invalid("controller", s.system.law_name(), f.to_string()));
        }
        let campaign = LawCampaign {
            runs: r.records.len(),
            largest: r.records.iter().map(|x| x.margins.max_theta_hat).fold(0.0, f64::max),
            growing: r.records.iter().filter(|x| x.estimates_growing).count(),
            stopped: r.records.iter().filter(|x| !x.margins.complete).count(),
            nonfinite_at: r.records.iter().filter_map(|x| x.nonfinite_at).collect(),
            cut: r.cut(),
            verdict: "inconclusive".into(),
        };
        laws.push(LawDrift {
            law: law.to_string(),
            label: label(law, set),
            stop: stop_name(&run.stop),
            largest: max_theta_hat.iter().copied().fold(0.0, f64::max),
            last: max_theta_hat.last().copied().unwrap_or(f64::NAN),
            t_last: t.last().copied().unwrap_or(0.0),
            t,
            max_theta_hat,
            campaign,
        });
        progress("drift", laws.len(), LAWS.len());
    }
    Ok(Drift {
        format: "corral-drift/1".into(),
        scenario: base.name.clone(),
        departures: base.system.implementation.departures(),
        settings: set.clone(),
        laws,
    })
}

/// drift.csv: `t` and one column of max |θ̂| per law, empty after a law's run stopped.
pub fn csv(d: &Drift) -> String {
    let mut out = String::from("t");
    for l in &d.laws {
        out.push_str(&format!(",max_abs_theta_hat_{}", l.law));
    }
    out.push('\n');
    let longest = d.laws.iter().max_by_key(|l| l.t.len()).map_or(&[][..], |l| &l.t[..]);
    for (k, t) in longest.iter().enumerate() {
        out.push_str(&t.to_string());
        for l in &d.laws {
            out.push(',');
            if let Some(v) = l.max_theta_hat.get(k) {
                out.push_str(&v.to_string());
            }
        }
        out.push('\n');
    }
    out
}

/// drift.md: per law, its own run and its campaign.
pub fn markdown(d: &Drift) -> String {
    let loop_words = if d.departures.is_empty() { "the theorem's loop".to_string() } else { d.departures.join("; ") };
    let mut out = format!(
        "**Parameter drift of `{}`** on {loop_words}. Each law's own run from the scenario's initial state, and a campaign \
         (seed {}, the same initial conditions and draws under every law) of `bounded_estimates`: bounded for all time, which \
         a finite run cannot decide — **inconclusive** under every law; the numbers say how large |θ̂| grew.\n\n\
         | adaptation law | own run: max \\|θ̂\\| | at the last output | own run stopped | campaign: runs | stopped before t_end | largest \\|θ̂\\| | growing in the last quarter | non-finite |\n\
         |---|---|---|---|---|---|---|---|---|\n",
        d.scenario, d.settings.seed
    );
    for l in &d.laws {
        let c = &l.campaign;
        out.push_str(&format!(
            "| {} | {:.4} | {:.4} (t = {:.2} s) | {} | {}{} | {} | {} | {} | {} |\n",
            l.label,
            l.largest,
            l.last,
            l.t_last,
            l.stop,
            c.runs,
            if c.cut { " (cut)" } else { "" },
            c.stopped,
            crate::numfmt::sig(c.largest, 4),
            c.growing,
            c.nonfinite_at.len()
        ));
    }
    out.push_str(
        "\nA campaign's largest |θ̂| is over all its runs, those that stopped before t_end with the estimates they had \
         reached; a run is growing when the largest |θ̂| of its last quarter exceeds that of the rest.\n",
    );
    out
}

/// A figure of the laws' curves (drawn by the caller: `corral::figures::drift::draw`).
pub type DrawDrift<'a> = &'a dyn Fn(&Path, &Drift) -> Result<()>;

/// [`compare`], then drift.json, drift.csv, drift.md and drift.png into `out` (all or
/// nothing: an interrupted comparison writes nothing and returns what it finished).
pub fn into_dir(
    text: &str,
    ov: &Overrides,
    spec: &PropertySpec,
    set: &DriftSettings,
    out: &Path,
    draw: DrawDrift,
    progress: Progress,
) -> Result<Drift> {
    check(set)?;
    let d = compare(text, ov, spec, set, progress)?;
    if crate::interrupt::requested() {
        return Ok(d);
    }
    let stage = crate::io::staging::Staging::new(out, "drift", &[])?;
    crate::io::write_json(&stage.path().join("drift.json"), &d)?;
    crate::io::write_atomic(&stage.path().join("drift.csv"), csv(&d).as_bytes())?;
    crate::io::write_atomic(&stage.path().join("drift.md"), markdown(&d).as_bytes())?;
    draw(&stage.path().join("drift.png"), &d)?;
    stage.commit()?;
    Ok(d)
}
