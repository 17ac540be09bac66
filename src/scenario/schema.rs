//! The scenario file as written (TOML), field for field: what serde reads and writes.
//! Validation is [`super::check`]'s; a [`super::Scenario`] keeps the schema it was built
//! from, so that variants (other options, another initial state) are built from typed
//! data and a witness stores its scenario by serialising this schema.

use crate::region::Axis;
use serde::{Deserialize, Serialize};

/// A list of parameters: one for all agents, or one per agent.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ParamList {
    /// The same list for every agent.
    Shared(Vec<f64>),
    /// One list per agent.
    PerAgent(Vec<Vec<f64>>),
}

/// Γ_i: a scalar (γ·I) or a p×p matrix, for every agent or one per agent.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum GammaSpec {
    /// γ·I for every agent
    Scalar(f64),
    /// A p×p matrix, by rows, for every agent.
    Matrix(Vec<Vec<f64>>),
    /// γ_i·I, one number per agent.
    PerAgentScalar(Vec<f64>),
    /// One p×p matrix per agent.
    PerAgentMatrix(Vec<Vec<Vec<f64>>>),
}

/// A gain of one agent (C_i): one for all agents, or one per agent.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum AgentGain {
    /// The same gain for every agent.
    Shared(f64),
    /// One gain per agent.
    PerAgent(Vec<f64>),
}

/// A gain of a pair (C_ij, C'_ij): one for all pairs, or a symmetric N×N table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PairGain {
    /// The same gain for every pair.
    Shared(f64),
    /// `table[i][j]` = C_ij = C_ji.
    Table(Vec<Vec<f64>>),
}

/// `[dynamics]`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawDynamics {
    /// model name
    pub model: String,
    /// m
    pub order: i64,
    /// θ
    pub theta: ParamList,
    /// `model = "expr"` only: accept abs, min and max (a non-smooth plant; reports flag it)
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub accept_nonsmooth: bool,
    /// `model = "expr"` only: one table per level k = 1..m with G_k and Φ_k
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub level: Option<Vec<crate::models::RawLevel>>,
}

/// `[region]`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRegion {
    /// r_0
    pub radius: f64,
    /// x(t)
    #[serde(default)]
    pub x: Axis,
    /// y(t)
    #[serde(default)]
    pub y: Axis,
}

/// `[agents]`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawAgents {
    /// q_{i,1}(0)
    pub positions: Vec<Vec<f64>>,
    /// q_{i,2..m}(0)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub higher_states: Option<Vec<Vec<Vec<f64>>>>,
    /// θ̂_i(0)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta_hat: Option<ParamList>,
}

/// `[ranges]`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRanges {
    /// r
    pub danger: f64,
    /// R
    pub communication: f64,
}

/// `[gains]`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawGains {
    /// C_i
    pub target: AgentGain,
    /// C_ij
    pub collision: PairGain,
    /// C'_ij
    pub barrier: PairGain,
    /// κ_{i,1..m}
    pub kappa: ParamList,
    /// Γ_i
    pub gamma: GammaSpec,
}

/// `[options]`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawOptions {
    /// "exact" | "paper" | the planted bugs "mutant-alpha2", "mutant-b-gamma-tau",
    /// "mutant-tau-sign", "mutant-gamma-inverse"
    #[serde(default = "default_controller")]
    pub controller: String,
    /// "paper" | "smooth"
    #[serde(default = "default_potentials")]
    pub potentials: String,
    /// "neighbors" | "sensed"
    #[serde(default = "default_pairs")]
    pub collision_pairs: String,
}

fn default_controller() -> String {
    "exact".into()
}
fn default_potentials() -> String {
    "paper".into()
}
fn default_pairs() -> String {
    "neighbors".into()
}

impl Default for RawOptions {
    fn default() -> Self {
        RawOptions {
            controller: default_controller(),
            potentials: default_potentials(),
            collision_pairs: default_pairs(),
        }
    }
}

/// `[simulation]`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSimulation {
    /// end time (s)
    #[serde(default = "d_t_end")]
    pub t_end: f64,
    /// relative tolerance
    #[serde(default = "d_tol")]
    pub rtol: f64,
    /// absolute tolerance
    #[serde(default = "d_tol")]
    pub atol: f64,
    /// output interval (s)
    #[serde(default = "d_dt")]
    pub output_dt: f64,
    /// integration method: "dop853", "rodas4" or "auto"
    #[serde(default = "d_method", skip_serializing_if = "is_d_method")]
    pub method: String,
}
fn d_method() -> String {
    "dop853".into()
}
fn is_d_method(m: &str) -> bool {
    m == "dop853"
}
fn d_t_end() -> f64 {
    20.0
}
fn d_tol() -> f64 {
    1e-9
}
fn d_dt() -> f64 {
    0.01
}
impl Default for RawSimulation {
    fn default() -> Self {
        RawSimulation { t_end: d_t_end(), rtol: d_tol(), atol: d_tol(), output_dt: d_dt(), method: d_method() }
    }
}

/// A scenario file as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawScenario {
    /// name
    pub name: String,
    /// `[dynamics]`
    pub dynamics: RawDynamics,
    /// `[region]`
    pub region: RawRegion,
    /// `[agents]`
    pub agents: RawAgents,
    /// `[ranges]`
    pub ranges: RawRanges,
    /// `[gains]`
    pub gains: RawGains,
    /// `[options]`
    #[serde(default)]
    pub options: RawOptions,
    /// `[simulation]`
    #[serde(default)]
    pub simulation: RawSimulation,
}

impl RawScenario {
    /// Parse scenario text (no validation beyond the format).
    pub fn parse(src: &str) -> crate::Result<RawScenario> {
        crate::io::from_toml(src, "scenario")
    }
    /// The scenario as TOML text.
    pub fn to_toml(&self) -> crate::Result<String> {
        toml::to_string(self).map_err(|e| crate::CorralError::output("scenario", e.to_string()))
    }
}
