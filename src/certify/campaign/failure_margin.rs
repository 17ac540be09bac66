//! `corral margin`: the margin to failure of one number of the scenario file — by bisection,
//! the value up to which a trajectory claim's violation probability stays below a bound with
//! confidence.
//!
//! At each value evaluated, the campaign of the spec runs with the same seed (common random
//! numbers: the same initial conditions, and the same noise and loss draws, at every value)
//! and the claim's k violations among the n runs that decide it give the Clopper–Pearson
//! interval at the confidence asked; the value *passes* when the interval's upper end is
//! ≤ `p_max`. The bisection assumes that passing is monotone in the value: it evaluates both
//! ends, takes the end that passes as the safe one (LO for a delay, a sample period, noise or
//! loss; HI for a saturation limit) and halves the bracket between a passing and a failing
//! value `steps` times. The assumption is then checked on every value evaluated: a value that
//! passes beyond one that fails, or a violation count that falls as the value moves away from
//! the safe end, is reported as an observation against it, never hidden.

use super::records::Shard;
use super::runs;
use super::stats::clopper_pearson;
use super::sweep::{set_values, Vary};
use crate::certify::progress::Progress;
use crate::certify::property::Property;
use crate::certify::spec::PropertySpec;
use crate::error::{CorralError, Result};
use crate::scenario::{Overrides, Scenario};
use serde::{Deserialize, Serialize};

/// What `corral margin` searches.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MarginSettings {
    /// the number varied (`values` = [LO, HI])
    pub vary: Vary,
    /// the claim whose violation probability is bounded
    pub claim: String,
    /// the bound on the violation probability
    pub p_max: f64,
    /// the confidence of the Clopper–Pearson interval (two-sided)
    pub confidence: f64,
    /// bisection steps after the two ends
    pub steps: usize,
    /// the campaign's seed (the same at every value)
    pub seed: u64,
    /// wall-clock seconds per value's campaign
    pub time_limit: f64,
}

/// One value evaluated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evaluated {
    /// the value
    pub value: f64,
    /// violations of the claim
    pub violations: usize,
    /// the runs that decide it
    pub runs: usize,
    /// the Clopper–Pearson interval at the confidence asked (None: no run decided it)
    pub interval: Option<[f64; 2]>,
    /// upper end ≤ p_max (false when no run decided it: a run decides a claim when it
    /// violates it or reaches its end)
    pub passes: bool,
    /// whether the time limit or a signal cut the value's campaign
    pub cut: bool,
}

/// What the search found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Finding {
    /// the bracket between the last passing and the first failing value
    Bracketed {
        /// the passing value nearest the failing one: the margin
        margin: f64,
        /// the failing value beside it
        failing: f64,
        /// "increasing" (LO safe, failing above) or "decreasing" (HI safe, failing below)
        direction: String,
    },
    /// both ends pass: no failure in [LO, HI]
    BothPass,
    /// neither end passes: no safe value found at the ends
    NeitherPasses,
}

/// `margin.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Margin {
    /// "corral-margin/1"
    pub format: String,
    /// what was searched
    pub settings: MarginSettings,
    /// the values in the order evaluated
    pub evaluated: Vec<Evaluated>,
    /// the result
    pub finding: Finding,
    /// the monotonicity the bisection assumes, in words
    pub assumption: String,
    /// observations on the evaluated values against that assumption (empty: none)
    pub non_monotone: Vec<String>,
}

/// Check the settings.
pub fn check(set: &MarginSettings) -> Result<Property> {
    let claim = Property::from_name(&set.claim).filter(|p| p.is_campaign_claim()).ok_or_else(|| {
        CorralError::invalid(
            "--claim",
            format!("\"{}\"", set.claim),
            "must be collision_avoidance, collision_pair_avoidance, connectivity or lyapunov_along_runs",
        )
    })?;
    if set.p_max.is_nan() || set.p_max <= 0.0 || set.p_max >= 1.0 {
        return Err(CorralError::invalid("--p-max", set.p_max, "must be a probability strictly between 0 and 1"));
    }
    if set.confidence.is_nan() || set.confidence < 0.5 || set.confidence >= 1.0 {
        return Err(CorralError::invalid("--confidence", set.confidence, "must be in [0.5, 1)"));
    }
    if set.steps > 30 {
        return Err(CorralError::invalid(
            "--steps",
            set.steps,
            "must be at most 30 (the bracket is then 2⁻³⁰ of the range)",
        ));
    }
    if set.vary.values.len() != 2 || set.vary.values[0] >= set.vary.values[1] {
        return Err(CorralError::invalid(
            "--vary",
            format!("{}={:?}", set.vary.path, set.vary.values),
            "must be KEY=LO..HI with LO < HI",
        ));
    }
    Ok(claim)
}

/// Read `KEY=LO..HI`.
pub fn parse_vary(text: &str) -> Result<Vary> {
    if text.contains(':') {
        return Err(CorralError::invalid(
            "--vary",
            format!("\"{text}\""),
            "must be KEY=LO..HI (the bisection chooses the values; no :K)",
        ));
    }
    Vary::parse(&format!("{text}:2"))
}

/// Search, from the scenario text `text` with `ov`.
pub fn search(
    text: &str,
    ov: &Overrides,
    spec: &PropertySpec,
    set: &MarginSettings,
    progress: Progress,
) -> Result<Margin> {
    let claim = check(set)?;
    if spec.campaign.runs == Some(0) {
        return Err(CorralError::invalid("--runs", 0, "must be at least 1: a margin is a campaign at every value"));
    }
    let (lo, hi) = (set.vary.values[0], set.vary.values[1]);
    let scenario = |x: f64| -> Result<Scenario> {
        let one = Vary { path: set.vary.path.clone(), values: vec![x] };
        let t = set_values(text, std::slice::from_ref(&one), &[x])?;
        Scenario::parse(&t, ov).map_err(|e| match e {
            CorralError::Invalid { field, value, rule } => {
                CorralError::Invalid { field, value, rule: format!("{rule} (at {} = {x})", set.vary.path) }
            }
            o => o,
        })
    };
    // both ends are refused before anything runs
    let ends = [scenario(lo)?, scenario(hi)?];
    let total = 2 + set.steps;
    let mut evaluated: Vec<Evaluated> = Vec::new();
    let eval = |x: f64, s: &Scenario, evaluated: &mut Vec<Evaluated>| {
        let r = runs::run(s, spec, set.seed, set.time_limit, Shard::WHOLE, None, &|_, _, _| {}, None);
        let m = r.deciding(claim, spec);
        let k = m.iter().filter(|v| **v < 0.0).count();
        let interval = clopper_pearson(k, m.len(), set.confidence);
        let passes = interval.is_some_and(|i| i[1] <= set.p_max);
        evaluated.push(Evaluated { value: x, violations: k, runs: m.len(), interval, passes, cut: r.cut() });
        progress("margin", evaluated.len(), total);
        passes
    };
    let pass_lo = eval(lo, &ends[0], &mut evaluated);
    let pass_hi = eval(hi, &ends[1], &mut evaluated);
    let finding = match (pass_lo, pass_hi) {
        (true, true) => Finding::BothPass,
        (false, false) => Finding::NeitherPasses,
        (safe_lo, _) => {
            let (mut good, mut bad) = if safe_lo { (lo, hi) } else { (hi, lo) };
            for _ in 0..set.steps {
                if crate::interrupt::requested() {
                    break;
                }
                let mid = 0.5 * (good + bad);
                if mid == good || mid == bad {
                    break;
                }
                if eval(mid, &scenario(mid)?, &mut evaluated) {
                    good = mid;
                } else {
                    bad = mid;
                }
            }
            let direction = if safe_lo { "increasing" } else { "decreasing" }.to_string();
            Finding::Bracketed { margin: good, failing: bad, direction }
        }
    };
    let increasing = !matches!(&finding, Finding::Bracketed { direction, .. } if direction == "decreasing");
    let non_monotone = observations(&evaluated, increasing);
    let assumption = format!(
        "that {} fails more often as {} {} (the value passes when the upper end of the {} % Clopper–Pearson interval of its violation probability is ≤ {}): then every value {} the margin passes",
        claim.name(),
        set.vary.path,
        if increasing { "grows" } else { "shrinks" },
        100.0 * set.confidence,
        set.p_max,
        if increasing { "below" } else { "above" },
    );
    Ok(Margin { format: "corral-margin/1".into(), settings: set.clone(), evaluated, finding, assumption, non_monotone })
}

/// What the evaluated values say against monotonicity: sorted from the safe end, a pass after
/// a fail, and a violation count below an earlier one.
fn observations(evaluated: &[Evaluated], increasing: bool) -> Vec<String> {
    let mut v: Vec<&Evaluated> = evaluated.iter().collect();
    v.sort_by(|a, b| a.value.total_cmp(&b.value));
    if !increasing {
        v.reverse();
    }
    let mut out = Vec::new();
    for (a, b) in v.iter().zip(v.iter().skip(1)) {
        if !a.passes && b.passes {
            out.push(format!("{} fails and {}, farther from the safe end, passes", a.value, b.value));
        }
        if b.violations < a.violations && b.runs == a.runs {
            out.push(format!(
                "{} violations of {} at {}, {} at {}, farther from the safe end",
                a.violations, a.runs, a.value, b.violations, b.value
            ));
        }
    }
    out
}

/// margin.md: the finding, the assumption and its check, the values evaluated.
pub fn markdown(m: &Margin) -> String {
    let s = &m.settings;
    let path = &s.vary.path;
    let head = match &m.finding {
        Finding::Bracketed { margin, failing, direction } => format!(
            "**Margin of `{path}` for {}: {margin}** — the {} value found at which the violation probability's {} % upper bound is ≤ {}; {failing} does not pass.",
            s.claim,
            if direction == "increasing" { "largest" } else { "smallest" },
            100.0 * s.confidence,
            s.p_max
        ),
        Finding::BothPass => format!(
            "**No failure found in [{}, {}]**: both ends keep {}'s violation probability's {} % upper bound ≤ {}.",
            s.vary.values[0], s.vary.values[1], s.claim, 100.0 * s.confidence, s.p_max
        ),
        Finding::NeitherPasses => format!(
            "**No passing end**: at both {} and {} the {} % upper bound of {}'s violation probability exceeds {} (or no run decided it).",
            s.vary.values[0], s.vary.values[1], 100.0 * s.confidence, s.claim, s.p_max
        ),
    };
    let mut out = format!("{head}\n\nThe bisection assumes {}.\n", m.assumption);
    if m.non_monotone.is_empty() {
        out.push_str("The values evaluated agree with it (checked on them only).\n");
    } else {
        out.push_str("**Observed against it** (the margin is then not established by the bisection alone):\n");
        for o in &m.non_monotone {
            out.push_str(&format!("- {o}\n"));
        }
    }
    out.push_str(&format!(
        "\nCampaign seed {} at every value (common random numbers).\n\n| `{path}` | violations / runs | {} % interval | passes |\n|---|---|---|---|\n",
        s.seed,
        100.0 * s.confidence
    ));
    for e in &m.evaluated {
        let iv = e.interval.map_or("—".to_string(), |i| format!("[{:.3}, {:.3}]", i[0], i[1]));
        out.push_str(&format!(
            "| {} | {} / {}{} | {iv} | {} |\n",
            e.value,
            e.violations,
            e.runs,
            if e.cut { " (cut)" } else { "" },
            if e.passes {
                "yes"
            } else if e.runs == 0 {
                "no (no run decided the claim)"
            } else {
                "no"
            }
        ));
    }
    out
}

/// [`search`], then margin.json and margin.md into `out` (all or nothing: an interrupted
/// search writes nothing and returns what it evaluated).
pub fn into_dir(
    text: &str,
    ov: &Overrides,
    spec: &PropertySpec,
    set: &MarginSettings,
    out: &std::path::Path,
    progress: Progress,
) -> Result<Margin> {
    check(set)?;
    let m = search(text, ov, spec, set, progress)?;
    if crate::interrupt::requested() {
        return Ok(m);
    }
    let stage = crate::io::staging::Staging::new(out, "margin", &[])?;
    crate::io::write_json(&stage.path().join("margin.json"), &m)?;
    crate::io::write_atomic(&stage.path().join("margin.md"), markdown(&m).as_bytes())?;
    stage.commit()?;
    Ok(m)
}
