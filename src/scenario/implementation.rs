//! `[implementation]` and `[adaptation]` checked into the loop's [`Implementation`]: every
//! key at its default is the ideal loop of Theorem 1, which then runs exactly as without
//! the sections (no arithmetic is added to it).

use super::rules::{nonnegative, params, positive};
use super::schema::RawScenario;
use crate::error::{CorralError, Result};
use crate::gains::PerAgent;
use crate::system::{Adaptation, Implementation};

/// The most agents a loop with a delay or packet loss may have.
pub const MAX_VIEW_AGENTS: usize = 256;

/// The loop's departures from the theorem's, from the schema; `user_law`: a law of the
/// library's user closes the loop (it computes its own Θ̂̇, so only `tuning` fits it).
pub(super) fn implementation(
    raw: &RawScenario,
    n: usize,
    p: usize,
    gamma: &PerAgent,
    theta_hat: &[f64],
    user_law: bool,
) -> Result<Implementation> {
    let saturation = match raw.implementation.saturation {
        Some(s) => Some(positive("implementation.saturation", s)?),
        None => None,
    };
    let sample_period = match raw.implementation.sample_period {
        Some(h) => {
            let h = positive("implementation.sample_period", h)?;
            if raw.simulation.t_end / h > 1e7 {
                return Err(CorralError::invalid(
                    "implementation.sample_period",
                    h,
                    format!("gives more than 10⁷ samples in simulation.t_end = {}", raw.simulation.t_end),
                ));
            }
            Some(h)
        }
        None => None,
    };
    let t_end = raw.simulation.t_end;
    let delay = match raw.implementation.delay {
        Some(d) => {
            let d = nonnegative("implementation.delay", d)?;
            if d >= t_end {
                return Err(CorralError::invalid(
                    "implementation.delay",
                    d,
                    format!("must be shorter than the horizon simulation.t_end = {t_end}"),
                ));
            }
            if d > 0.0 && sample_period.is_none() && t_end / d > 1e7 {
                return Err(CorralError::invalid(
                    "implementation.delay",
                    d,
                    format!("gives more than 10⁷ steps of the method of steps in simulation.t_end = {t_end} (with a sample_period it may be that short)"),
                ));
            }
            (d > 0.0).then_some(d)
        }
        None => None,
    };
    let needs_period = |key: &str, v: f64| -> Result<()> {
        if sample_period.is_none() {
            return Err(CorralError::invalid(
                format!("implementation.{key}"),
                v,
                "needs implementation.sample_period (it is drawn afresh at every sample instant)",
            ));
        }
        Ok(())
    };
    let noise = match raw.implementation.noise {
        Some(n) => {
            let n = nonnegative("implementation.noise", n)?;
            if n > 0.0 {
                needs_period("noise", n)?;
            }
            (n > 0.0).then_some(n)
        }
        None => None,
    };
    let packet_loss = match raw.implementation.packet_loss {
        Some(p) => {
            let p = nonnegative("implementation.packet_loss", p)?;
            if p >= 1.0 {
                return Err(CorralError::invalid(
                    "implementation.packet_loss",
                    p,
                    "must be a probability below 1 (at 1 no update ever arrives)",
                ));
            }
            if p > 0.0 {
                needs_period("packet_loss", p)?;
            }
            (p > 0.0).then_some(p)
        }
        None => None,
    };
    // with a delay or lost packets each agent reads its own view: the controller runs once
    // per agent (N² work per evaluation), and loss keeps N² received blocks
    for (key, value) in [("delay", delay), ("packet_loss", packet_loss)] {
        if let Some(v) = value.filter(|_| n > MAX_VIEW_AGENTS) {
            return Err(CorralError::invalid(
                format!("implementation.{key}"),
                v,
                format!("is simulated with one controller evaluation per agent and view: at most {MAX_VIEW_AGENTS} agents (this scenario has {n})"),
            ));
        }
    }
    let seed = raw.implementation.seed.unwrap_or(1);
    let a = &raw.adaptation;
    let only = |key: &str, law: &str| {
        CorralError::invalid(
            format!("adaptation.{key}"),
            "given",
            format!("is read only with adaptation.law = \"{law}\""),
        )
    };
    let adaptation = match a.law.as_str() {
        "tuning" => Adaptation::Tuning,
        "sigma" => {
            let s = a.sigma.ok_or_else(|| {
                CorralError::invalid("adaptation.sigma", "missing", "law = \"sigma\" needs sigma, a positive number")
            })?;
            Adaptation::Sigma(positive("adaptation.sigma", s)?)
        }
        "projection" => {
            let need = |key: &str| {
                CorralError::invalid(
                    format!("adaptation.{key}"),
                    "missing",
                    "law = \"projection\" needs lower and upper",
                )
            };
            let lower = params("adaptation.lower", a.lower.as_ref().ok_or_else(|| need("lower"))?, n, p)?;
            let upper = params("adaptation.upper", a.upper.as_ref().ok_or_else(|| need("upper"))?, n, p)?;
            for k in 0..n * p {
                let (i, l) = (k / p, k % p);
                if lower[k] >= upper[k] {
                    return Err(CorralError::invalid(
                        format!("adaptation.lower (agent {}, parameter {l})", i + 1),
                        lower[k],
                        format!("must be below adaptation.upper's {}", upper[k]),
                    ));
                }
                if !(lower[k]..=upper[k]).contains(&theta_hat[k]) {
                    return Err(CorralError::invalid(
                        format!("agents.theta_hat (agent {}, parameter {l})", i + 1),
                        theta_hat[k],
                        format!("must lie in the projection's box [{}, {}]", lower[k], upper[k]),
                    ));
                }
            }
            for i in 0..n {
                let g = gamma.of(i);
                if (0..p).any(|r| (0..p).any(|c| r != c && g[r * p + c] != 0.0)) {
                    return Err(CorralError::invalid(
                        "gains.gamma",
                        format!("agent {}'s {g:?}", i + 1),
                        "must be diagonal with adaptation.law = \"projection\" (the box's projection in Γ's metric is then componentwise)",
                    ));
                }
            }
            Adaptation::Projection { lower, upper }
        }
        other => {
            return Err(CorralError::invalid(
                "adaptation.law",
                format!("\"{other}\""),
                "must be one of \"tuning\", \"sigma\", \"projection\"",
            ))
        }
    };
    if a.sigma.is_some() && a.law != "sigma" {
        return Err(only("sigma", "sigma"));
    }
    if (a.lower.is_some() || a.upper.is_some()) && a.law != "projection" {
        return Err(only(if a.lower.is_some() { "lower" } else { "upper" }, "projection"));
    }
    if user_law && adaptation != Adaptation::Tuning {
        return Err(CorralError::invalid(
            "adaptation.law",
            format!("\"{}\"", a.law),
            "a control law of the library's user computes its own Θ̂̇: leave [adaptation] out",
        ));
    }
    Ok(Implementation { saturation, sample_period, delay, noise, packet_loss, seed, adaptation })
}
