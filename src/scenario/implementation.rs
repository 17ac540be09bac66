//! `[implementation]` and `[adaptation]` checked into the loop's [`Implementation`]: every
//! key at its default is the ideal loop of Theorem 1, which then runs exactly as without
//! the sections (no arithmetic is added to it).

use super::rules::{params, positive};
use super::schema::RawScenario;
use crate::error::{CorralError, Result};
use crate::gains::PerAgent;
use crate::system::{Adaptation, Implementation};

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
    Ok(Implementation { saturation, sample_period, adaptation })
}
