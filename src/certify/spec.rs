//! Property specs (TOML): what `corral certify` searches, validated like scenarios. The
//! settings structs are deserialised directly, with their defaults beside their fields,
//! and checked once by [`PropertySpec::parse`].

use super::property::Property;
use crate::error::{CorralError, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// `[domain]`: where and how widely admissible states are sampled.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Domain {
    /// times searched (s)
    #[serde(deserialize_with = "crate::io::exact")]
    pub t_range: [f64; 2],
    /// formation offset from the region centre, up to (m)
    pub offset: f64,
    /// positions move up to this from the initial formation (m, per coordinate)
    pub jitter: f64,
    /// higher states in [−h, h]
    pub higher: f64,
    /// estimates in θ ± e
    pub estimate: f64,
    /// every pair farther than ε, neighbour pairs closer than R − ε (m)
    pub eps: f64,
    /// with the paper's potentials, the identity and the decrease are searched this far
    /// from the switching surfaces (m), where the potentials are smooth
    pub switching_margin: f64,
}

/// `[tolerances]`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tolerances {
    /// |V̇ − V̇_claimed| / (1 + Σ|terms of (17)|)
    pub identity: f64,
    /// V̇ / (1 + Σ|terms of (17)|)
    pub decrease: f64,
    /// |Σ_i g_i − Σ_i ∇P_{i,0}| / (1 + Σ|g_i|)
    pub cancellation: f64,
    /// relative jump of u or V_m at the smallest gap that counts as a discontinuity
    pub continuity: f64,
    /// largest rise of V_m above V_m(0) along a simulated run, relative to max(1, V_m(0)),
    /// that is still integration error (`lyapunov_along_runs`)
    #[serde(default = "default_v_rise")]
    pub v_rise: f64,
}

fn default_v_rise() -> f64 {
    1e-6
}

/// `[scp]`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scp {
    /// restarts from the worst samples
    pub restarts: usize,
    /// trust-region steps per restart
    pub steps: usize,
    /// initial trust radius (in the stacked state)
    pub radius: f64,
}

/// `[continuity]`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContinuitySpec {
    /// gaps between the two states either side of a switching surface (m), decreasing
    pub gaps: Vec<f64>,
}

/// `[equilibria]`: the search for spurious equilibria (region_convergence).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EqSettings {
    /// starting configurations (the scenario's formation is the first)
    #[serde(default = "default_eq_starts")]
    pub starts: usize,
    /// Levenberg–Marquardt steps per start
    #[serde(default = "default_eq_steps")]
    pub steps: usize,
    /// initial trust radius (m)
    #[serde(default = "default_eq_radius")]
    pub radius: f64,
    /// the agent kept outside stays this far outside ∂Ω (m)
    #[serde(default = "default_eq_margin")]
    pub outside_margin: f64,
    /// converged when max_i |g_i| ≤ tol · (largest sum of |terms| of one g_i)
    #[serde(default = "default_eq_tol")]
    pub tol: f64,
    /// the configuration's graph is kept with this margin: neighbour pairs closer than
    /// R − eps, other pairs farther than R + eps, every pair farther than eps (m)
    #[serde(default = "default_eq_eps")]
    pub eps: f64,
}

impl Default for EqSettings {
    fn default() -> Self {
        EqSettings {
            starts: default_eq_starts(),
            steps: default_eq_steps(),
            radius: default_eq_radius(),
            outside_margin: default_eq_margin(),
            tol: default_eq_tol(),
            eps: default_eq_eps(),
        }
    }
}

fn default_eq_starts() -> usize {
    12
}
fn default_eq_steps() -> usize {
    80
}
fn default_eq_radius() -> f64 {
    0.2
}
fn default_eq_margin() -> f64 {
    0.01
}
fn default_eq_tol() -> f64 {
    1e-11
}
fn default_eq_eps() -> f64 {
    1e-4
}

/// A property spec.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PropertySpec {
    /// default seed
    pub seed: u64,
    /// evaluations per claim
    pub budget: usize,
    /// wall-clock limit per claim (s)
    pub time_limit: f64,
    /// the searched domain
    pub domain: Domain,
    /// thresholds
    pub tolerances: Tolerances,
    /// SCP settings
    pub scp: Scp,
    /// continuity settings
    pub continuity: ContinuitySpec,
    /// simulations for the trajectory claims (the scenario's own initial state is the first)
    #[serde(default = "default_trajectories")]
    pub trajectories: usize,
    /// safety distance for collision_avoidance, as a fraction of r
    #[serde(default = "default_safety")]
    pub safety_fraction: f64,
    /// the equilibrium search
    #[serde(default)]
    pub equilibria: EqSettings,
    /// claims not to search (reported `not_applicable` with this reason)
    #[serde(default)]
    pub skip: Vec<String>,
}

fn default_trajectories() -> usize {
    8
}
fn default_safety() -> f64 {
    0.1
}

/// The largest wall-clock limit per claim a spec or `--time-limit` may set (s): a week.
pub const MAX_TIME_LIMIT: f64 = 604_800.0;
/// The largest evaluation budget per claim.
pub const MAX_BUDGET: usize = 100_000_000;
/// The largest count of simulated runs, equilibrium starts, SCP restarts or steps.
pub const MAX_COUNT: usize = 1_000_000;

/// Refuse a count above [`MAX_COUNT`].
fn count(field: &str, v: usize) -> Result<()> {
    if v <= MAX_COUNT {
        Ok(())
    } else {
        Err(CorralError::invalid(field, v, format!("must be at most {MAX_COUNT}")))
    }
}

/// The default spec, `properties/paper.toml`, compiled in.
pub const DEFAULT_SPEC: &str = include_str!("../../properties/paper.toml");

fn pos(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(CorralError::invalid(field, v, "must be a positive finite number"))
    }
}

impl PropertySpec {
    /// Read and validate a spec file.
    pub fn load(path: &Path) -> Result<PropertySpec> {
        let src = crate::io::read_text(path)?;
        Self::parse(&src).map_err(|e| match e {
            CorralError::Parse { message, .. } => CorralError::Parse { path: path.display().to_string(), message },
            o => o,
        })
    }

    /// Parse and validate spec text.
    pub fn parse(src: &str) -> Result<PropertySpec> {
        let s: PropertySpec = crate::io::from_toml(src, "properties")?;
        s.validate()?;
        Ok(s)
    }

    /// Check every rule of the format (a spec embedded in a witness is checked the same way).
    pub fn validate(&self) -> Result<()> {
        let s = self;
        if s.budget == 0 || s.budget > MAX_BUDGET {
            return Err(CorralError::invalid(
                "budget",
                s.budget,
                format!("must be from 1 to {MAX_BUDGET} evaluations"),
            ));
        }
        pos("time_limit", s.time_limit)?;
        if s.time_limit > MAX_TIME_LIMIT {
            return Err(CorralError::invalid(
                "time_limit",
                s.time_limit,
                format!("must be at most {MAX_TIME_LIMIT} s (a week)"),
            ));
        }
        for (field, v) in [("trajectories", s.trajectories), ("equilibria.starts", s.equilibria.starts)] {
            if v == 0 {
                return Err(CorralError::invalid(
                    field,
                    v,
                    format!("must be from 1 to {MAX_COUNT} (the scenario's own start is the first; `skip` leaves a claim out)"),
                ));
            }
            count(field, v)?;
        }
        count("equilibria.steps", s.equilibria.steps)?;
        count("scp.restarts", s.scp.restarts)?;
        count("scp.steps", s.scp.steps)?;
        if s.continuity.gaps.len() > 64 {
            return Err(CorralError::invalid(
                "continuity.gaps",
                format!("{} gaps", s.continuity.gaps.len()),
                "at most 64 gaps",
            ));
        }
        let d = &s.domain;
        if !(d.t_range[0].is_finite() && d.t_range[1].is_finite() && d.t_range[0] <= d.t_range[1]) {
            return Err(CorralError::invalid(
                "domain.t_range",
                format!("{:?}", d.t_range),
                "must be [t_min, t_max] with t_min ≤ t_max",
            ));
        }
        for (f, v) in [
            ("domain.offset", d.offset),
            ("domain.jitter", d.jitter),
            ("domain.higher", d.higher),
            ("domain.estimate", d.estimate),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(CorralError::invalid(f, v, "must be a non-negative finite number"));
            }
        }
        pos("domain.eps", d.eps)?;
        pos("domain.switching_margin", d.switching_margin)?;
        pos("tolerances.identity", s.tolerances.identity)?;
        pos("tolerances.decrease", s.tolerances.decrease)?;
        pos("tolerances.cancellation", s.tolerances.cancellation)?;
        pos("tolerances.continuity", s.tolerances.continuity)?;
        pos("tolerances.v_rise", s.tolerances.v_rise)?;
        pos("scp.radius", s.scp.radius)?;
        pos("safety_fraction", s.safety_fraction)?;
        if s.safety_fraction > 1.0 {
            return Err(CorralError::invalid(
                "safety_fraction",
                s.safety_fraction,
                "must not exceed 1: the safety distance is a fraction of the danger range r",
            ));
        }
        pos("equilibria.radius", s.equilibria.radius)?;
        pos("equilibria.outside_margin", s.equilibria.outside_margin)?;
        pos("equilibria.tol", s.equilibria.tol)?;
        pos("equilibria.eps", s.equilibria.eps)?;
        if s.continuity.gaps.len() < 2
            || s.continuity.gaps.windows(2).any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Less))
            || s.continuity.gaps.iter().any(|g| !(g.is_finite() && *g > 0.0))
        {
            return Err(CorralError::invalid(
                "continuity.gaps",
                format!("{:?}", s.continuity.gaps),
                "needs at least two positive gaps, strictly decreasing",
            ));
        }
        for k in &s.skip {
            if Property::from_name(k).is_none() {
                return Err(CorralError::invalid(
                    "skip",
                    format!("\"{k}\""),
                    format!("must name properties of: {}", Property::names().join(", ")),
                ));
            }
        }
        Ok(())
    }

    /// Whether the spec skips a claim.
    pub fn skips(&self, p: Property) -> bool {
        self.skip.iter().any(|k| k == p.name())
    }
}
