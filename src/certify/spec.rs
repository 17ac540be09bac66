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
    /// the campaign of the trajectory claims: how many sampled runs, from which law
    #[serde(default, skip_serializing_if = "Campaign::is_default")]
    pub campaign: Campaign,
    /// a tube (validated integration) from a box about the scenario's initial state, whose
    /// enclosures may prove the trajectory claims on its horizon
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub proof: Option<ProofSpec>,
}

/// `[proof]`: the tube of `corral enclose` computed for the trajectory claims
/// (collision_avoidance, collision_pair_avoidance, connectivity): over [0, horizon] from
/// every initial condition within `radius` of the scenario's initial state in every
/// coordinate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProofSpec {
    /// the tube's horizon T (s), at most the scenario's simulation.t_end
    pub horizon: f64,
    /// the initial box's radius ρ (m, and units of each higher state and estimate)
    #[serde(default)]
    pub radius: f64,
    /// the tube's step control (`corral enclose --tol`); default 1e-8
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tol: Option<f64>,
}

/// How a campaign draws an initial condition. Both move the scenario's formation by one
/// shift, uniform in the disc of radius `offset`, and each agent's position by a shift
/// uniform in the square [−jitter, jitter]²; higher states and estimates stay the
/// scenario's. Both keep the scenario's neighbour graph with margin `domain.eps`
/// (neighbours closer than R − ε, other pairs farther than R + ε, every pair farther than
/// ε).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Law {
    /// the agents in turn: a move that breaks the graph is redrawn up to 16 times, then
    /// the agent keeps its place (a draw that still breaks the graph is dropped)
    #[default]
    PerAgent,
    /// the whole draw is redrawn until it keeps the graph (up to `max_attempts`): exactly
    /// the uniform law above conditioned on the graph
    Rejection,
}

/// `[campaign.sequential]`: Wald's sequential probability ratio test on one claim's
/// violation probability p, H0: p ≤ p0 against H1: p ≥ p1, at error rates alpha (deciding
/// H1 when H0 holds) and beta (deciding H0 when H1 holds). The campaign stops at the first
/// run (in index order) where the test decides.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sequential {
    /// the trajectory claim tested
    pub claim: String,
    /// H0: p ≤ p0
    pub p0: f64,
    /// H1: p ≥ p1 (p0 < p1)
    pub p1: f64,
    /// P(deciding H1 | H0)
    #[serde(default = "default_error_rate")]
    pub alpha: f64,
    /// P(deciding H0 | H1)
    #[serde(default = "default_error_rate")]
    pub beta: f64,
}

impl Sequential {
    /// The test in words, for every note and report that names it: "Wald's sequential test
    /// on CLAIM (H0: p ≤ p0, H1: p ≥ p1, error rates α, β: …)".
    pub fn describe(&self) -> String {
        format!(
            "Wald's sequential test on {} (H0: p ≤ {}, H1: p ≥ {}, error rates α = {}, β = {}: by Wald's bounds at most α/(1 − β) and β/(1 − α))",
            self.claim, self.p0, self.p1, self.alpha, self.beta
        )
    }
}

fn default_error_rate() -> f64 {
    0.05
}

/// `[campaign]`: the sampled runs of the trajectory claims and their law.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Campaign {
    /// sampled runs (the scenario's own initial state is simulated besides them); when
    /// absent, `trajectories` − 1. `--runs` overrides it
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub runs: Option<usize>,
    /// how an initial condition is drawn
    #[serde(default, skip_serializing_if = "is_default_law")]
    pub law: Law,
    /// the formation's shift, up to (m); default `domain.offset`
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset: Option<f64>,
    /// each position's shift, per coordinate, up to (m); default `domain.jitter`
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub jitter: Option<f64>,
    /// with `law = "rejection"`: draws per run before the run counts as not drawn
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_attempts: Option<usize>,
    /// wall-clock limit of the whole campaign (s); default `time_limit`
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_limit: Option<f64>,
    /// an optional sequential test that stops the campaign once it decides
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sequential: Option<Sequential>,
}

fn is_default_law(l: &Law) -> bool {
    *l == Law::PerAgent
}

/// The default `max_attempts` of the rejection law.
pub const DEFAULT_MAX_ATTEMPTS: usize = 1000;

impl Campaign {
    fn is_default(&self) -> bool {
        *self == Campaign::default()
    }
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
/// How much the continuity gaps must span (largest / smallest): a continuous function's
/// difference across them shrinks at least this much, a jump's not at all.
pub const MIN_GAP_SPREAD: f64 = 100.0;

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
    /// The spec with the seed, budget and time limit a run actually uses (its command-line
    /// overrides applied): what reports and witnesses embed, so that a replay reads the
    /// settings that found the witness.
    pub fn with_settings(&self, seed: u64, budget: usize, time_limit: f64) -> PropertySpec {
        PropertySpec { seed, budget, time_limit, ..self.clone() }
    }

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
        // a jump stays as the gap shrinks, a slope shrinks with it: the test (a jump at the
        // smallest gap above a tenth of the one at the largest) tells them apart only when
        // the gaps span a factor of 100 at least
        let (h_max, h_min) = (s.continuity.gaps[0], s.continuity.gaps[s.continuity.gaps.len() - 1]);
        if h_max < MIN_GAP_SPREAD * h_min {
            return Err(CorralError::invalid(
                "continuity.gaps",
                format!("{:?}", s.continuity.gaps),
                format!(
                    "must span a factor of at least {MIN_GAP_SPREAD} from the largest to the smallest gap: closer gaps cannot tell a jump from a slope"
                ),
            ));
        }
        let c = &s.campaign;
        if let Some(r) = c.runs {
            count("campaign.runs", r)?;
        }
        for (f, v) in [("campaign.offset", c.offset), ("campaign.jitter", c.jitter)] {
            if let Some(v) = v {
                if !(v.is_finite() && v >= 0.0) {
                    return Err(CorralError::invalid(f, v, "must be a non-negative finite number"));
                }
            }
        }
        if let Some(a) = c.max_attempts {
            if a == 0 || a > MAX_COUNT {
                return Err(CorralError::invalid("campaign.max_attempts", a, format!("must be from 1 to {MAX_COUNT}")));
            }
            if c.law != Law::Rejection {
                return Err(CorralError::invalid("campaign.max_attempts", a, "applies only to law = \"rejection\""));
            }
        }
        if let Some(t) = c.time_limit {
            pos("campaign.time_limit", t)?;
            if t > MAX_TIME_LIMIT {
                return Err(CorralError::invalid(
                    "campaign.time_limit",
                    t,
                    format!("must be at most {MAX_TIME_LIMIT} s (a week)"),
                ));
            }
        }
        if let Some(q) = &c.sequential {
            match Property::from_name(&q.claim) {
                Some(p) if p.is_campaign_claim() => {}
                _ => {
                    return Err(CorralError::invalid(
                        "campaign.sequential.claim",
                        format!("\"{}\"", q.claim),
                        "must name a trajectory claim: collision_avoidance, collision_pair_avoidance, connectivity or lyapunov_along_runs",
                    ))
                }
            }
            for (f, v) in [("campaign.sequential.p0", q.p0), ("campaign.sequential.p1", q.p1)] {
                if !(v > 0.0 && v < 1.0) {
                    return Err(CorralError::invalid(f, v, "must be a probability strictly between 0 and 1"));
                }
            }
            if q.p0 >= q.p1 {
                return Err(CorralError::invalid(
                    "campaign.sequential.p1",
                    q.p1,
                    format!("must exceed campaign.sequential.p0 = {}", q.p0),
                ));
            }
            for (f, v) in [("campaign.sequential.alpha", q.alpha), ("campaign.sequential.beta", q.beta)] {
                if !(v > 0.0 && v < 0.5) {
                    return Err(CorralError::invalid(f, v, "must be an error rate strictly between 0 and 0.5"));
                }
            }
        }
        if let Some(p) = &s.proof {
            pos("proof.horizon", p.horizon)?;
            crate::proof::tube::request::radius("proof.radius", p.radius)?;
            if let Some(t) = p.tol {
                pos("proof.tol", t)?;
            }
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

    /// The sampled runs of the campaign: `campaign.runs`, else `trajectories` − 1.
    pub fn sampled_runs(&self) -> usize {
        self.campaign.runs.unwrap_or(self.trajectories.saturating_sub(1))
    }
    /// The campaign's wall-clock limit (s) when the per-claim limit is `per_claim`.
    pub fn campaign_time_limit(&self, per_claim: f64) -> f64 {
        self.campaign.time_limit.unwrap_or(per_claim)
    }

    /// Whether the spec skips a claim.
    pub fn skips(&self, p: Property) -> bool {
        self.skip.iter().any(|k| k == p.name())
    }
}
