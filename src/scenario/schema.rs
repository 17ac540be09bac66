//! The scenario file as written (TOML), field for field: what serde reads and writes.
//! Validation is [`super::check`]'s; a [`super::Scenario`] keeps the schema it was built
//! from, so that variants (other options, another initial state) are built from typed
//! data and a witness stores its scenario by serialising this schema.

use crate::region::Axis;
use serde::{de, Deserialize, Deserializer, Serialize};

/// A list of parameters: one for all agents, or one per agent.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ParamList {
    /// The same list for every agent.
    Shared(Vec<f64>),
    /// One list per agent.
    PerAgent(Vec<Vec<f64>>),
}

/// Γ_i: a scalar (γ·I) or a p×p matrix, for every agent or one per agent.
#[derive(Debug, Clone, PartialEq, Serialize)]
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
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum AgentGain {
    /// The same gain for every agent.
    Shared(f64),
    /// One gain per agent.
    PerAgent(Vec<f64>),
}

/// A gain of a pair (C_ij, C'_ij): one for all pairs, a symmetric N×N table, or the
/// sparse form (one gain for every pair but those listed), whose size is that of the list.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum PairGain {
    /// The same gain for every pair.
    Shared(f64),
    /// `table[i][j]` = C_ij = C_ji.
    Table(Vec<Vec<f64>>),
    /// `{ default = c, pairs = [[i, j, c_ij], …] }`: C_ij = c_ij for the listed pairs of
    /// agents i and j (numbered from 1, as `pairs_within_danger` names them), C_ij = c for
    /// every other pair.
    Sparse {
        /// the gain of every pair not listed
        default: f64,
        /// `[i, j, c_ij]`, agents numbered from 1
        pairs: Vec<(i64, i64, f64)>,
    },
}

/// The sparse form of a pair table, as read.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSparse {
    default: f64,
    pairs: Vec<(i64, i64, f64)>,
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
    /// "exact" | "exact-seeded" | "paper" | the planted bugs "mutant-alpha2",
    /// "mutant-b-gamma-tau", "mutant-tau-sign", "mutant-gamma-inverse", "mutant-own-agent"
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
    /// `[implementation]`: how the loop departs from the theorem's (absent: the ideal loop)
    #[serde(default, skip_serializing_if = "RawImplementation::is_ideal")]
    pub implementation: RawImplementation,
    /// `[adaptation]`: the update law of the estimates (absent: the tuning-function law)
    #[serde(default, skip_serializing_if = "RawAdaptation::is_tuning")]
    pub adaptation: RawAdaptation,
}

/// `[implementation]`: the loop as built rather than as the theorem assumes it.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawImplementation {
    /// per agent: u_i ← u_i · min(1, saturation / |u_i|) (Euclidean norm)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub saturation: Option<f64>,
    /// s: the controller evaluated at t_k = k·h from the state at t_k, u and Θ̂̇ held on
    /// [t_k, t_{k+1}) (zero-order hold)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sample_period: Option<f64>,
    /// s: agent i's controller sees every other agent's state as it was at t − delay
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delay: Option<f64>,
    /// standard deviation of the Gaussian noise on every measured coordinate, per sample
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise: Option<f64>,
    /// probability that at a sample agent i receives no update from agent j
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub packet_loss: Option<f64>,
    /// the seed of the noise and loss draws (default 1)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
}

impl RawImplementation {
    /// Every key at its ideal default.
    pub fn is_ideal(&self) -> bool {
        *self == RawImplementation::default()
    }
}

/// `[adaptation]`: the estimates' update law.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawAdaptation {
    /// "tuning" (Θ̂̇_i = Γ_i τ_{m,i}), "sigma" or "projection"
    #[serde(default = "default_adaptation")]
    pub law: String,
    /// σ of the σ-modification Θ̂̇_i = Γ_i (τ_{m,i} − σ Θ̂_i)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma: Option<f64>,
    /// the projection's box: lower ends (p numbers, or one list per agent)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lower: Option<ParamList>,
    /// the projection's box: upper ends
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub upper: Option<ParamList>,
}

fn default_adaptation() -> String {
    "tuning".into()
}

impl Default for RawAdaptation {
    fn default() -> Self {
        RawAdaptation { law: default_adaptation(), sigma: None, lower: None, upper: None }
    }
}

impl RawAdaptation {
    /// The paper's law with nothing else set.
    pub fn is_tuning(&self) -> bool {
        *self == RawAdaptation::default()
    }
}

impl RawScenario {
    /// Parse scenario text (no validation beyond the format).
    pub fn parse(src: &str) -> crate::error::Result<RawScenario> {
        crate::io::from_toml(src, "scenario")
    }
    /// The scenario as TOML text.
    pub fn to_toml(&self) -> crate::error::Result<String> {
        toml::to_string(self).map_err(|e| crate::error::CorralError::output("scenario", e.to_string()))
    }
}

/// A number or a nested list of numbers, as read: the lists of numbers that may be given
/// shared or per agent are read through it, so that a wrong entry is named by its path
/// (`gains.kappa[1]: invalid type: string "x", expected a number or a list of numbers`) and
/// a wrong shape by its field.
enum Tree {
    Num(f64),
    List(Vec<Tree>),
}

impl<'de> Deserialize<'de> for Tree {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Tree, D::Error> {
        struct V;
        impl<'de> de::Visitor<'de> for V {
            type Value = Tree;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number or a list of numbers")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Tree, E> {
                Ok(Tree::Num(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Tree, E> {
                Ok(Tree::Num(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Tree, E> {
                Ok(Tree::Num(v as f64))
            }
            fn visit_seq<A: de::SeqAccess<'de>>(self, seq: A) -> Result<Tree, A::Error> {
                Tree::visit(seq)
            }
        }
        d.deserialize_any(V)
    }
}

impl Tree {
    /// The list a sequence holds.
    fn visit<'de, A: de::SeqAccess<'de>>(mut seq: A) -> Result<Tree, A::Error> {
        let mut out = Vec::new();
        while let Some(t) = seq.next_element::<Tree>()? {
            out.push(t);
        }
        Ok(Tree::List(out))
    }
    /// Nesting depth: 0 for a number, 1 for a list of numbers, … (None when mixed).
    fn depth(&self) -> Option<usize> {
        match self {
            Tree::Num(_) => Some(0),
            Tree::List(v) => {
                let mut d = None;
                for t in v {
                    let e = t.depth()?;
                    if d.is_some_and(|d| d != e) {
                        return None;
                    }
                    d = Some(e);
                }
                Some(d.unwrap_or(0) + 1)
            }
        }
    }
    fn num(&self) -> f64 {
        match self {
            Tree::Num(v) => *v,
            Tree::List(_) => unreachable!("depth checked"),
        }
    }
    fn list(&self) -> Vec<f64> {
        match self {
            Tree::List(v) => v.iter().map(Tree::num).collect(),
            Tree::Num(_) => unreachable!("depth checked"),
        }
    }
    fn lists(&self) -> Vec<Vec<f64>> {
        match self {
            Tree::List(v) => v.iter().map(Tree::list).collect(),
            Tree::Num(_) => unreachable!("depth checked"),
        }
    }
    /// Read a tree of the depths `allowed` (an empty list counts as any depth ≥ 1).
    fn read<'de, D: Deserializer<'de>>(d: D, allowed: &[usize], what: &str) -> Result<(Tree, usize), D::Error> {
        let t = Tree::deserialize(d)?;
        let depth = match (&t, t.depth()) {
            (Tree::List(v), _) if v.is_empty() => allowed.iter().copied().find(|&a| a >= 1),
            (_, Some(dp)) if allowed.contains(&dp) => Some(dp),
            _ => None,
        };
        depth.map(|dp| (t, dp)).ok_or_else(|| de::Error::custom(format!("expected {what}")))
    }
}

impl<'de> Deserialize<'de> for ParamList {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<ParamList, D::Error> {
        match Tree::read(d, &[1, 2], "one list of numbers for all agents, or one list per agent")? {
            (t, 1) => Ok(ParamList::Shared(t.list())),
            (t, _) => Ok(ParamList::PerAgent(t.lists())),
        }
    }
}

impl<'de> Deserialize<'de> for AgentGain {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<AgentGain, D::Error> {
        match Tree::read(d, &[0, 1], "a number for all agents, or a list of one number per agent")? {
            (t, 0) => Ok(AgentGain::Shared(t.num())),
            (t, _) => Ok(AgentGain::PerAgent(t.list())),
        }
    }
}

impl<'de> Deserialize<'de> for PairGain {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<PairGain, D::Error> {
        const WHAT: &str = "a number for all pairs, an N×N table of numbers (a list of N lists), or a table { default = c, pairs = [[i, j, c_ij], …] }";
        struct V;
        impl<'de> de::Visitor<'de> for V {
            type Value = PairGain;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(WHAT)
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<PairGain, E> {
                Ok(PairGain::Shared(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<PairGain, E> {
                Ok(PairGain::Shared(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<PairGain, E> {
                Ok(PairGain::Shared(v as f64))
            }
            fn visit_seq<A: de::SeqAccess<'de>>(self, seq: A) -> Result<PairGain, A::Error> {
                let t = Tree::visit(seq)?;
                match t.depth() {
                    Some(2) => Ok(PairGain::Table(t.lists())),
                    _ if matches!(&t, Tree::List(v) if v.is_empty()) => Ok(PairGain::Table(Vec::new())),
                    _ => Err(de::Error::custom(format!("expected {WHAT}"))),
                }
            }
            fn visit_map<A: de::MapAccess<'de>>(self, map: A) -> Result<PairGain, A::Error> {
                let r = RawSparse::deserialize(de::value::MapAccessDeserializer::new(map))?;
                Ok(PairGain::Sparse { default: r.default, pairs: r.pairs })
            }
        }
        d.deserialize_any(V)
    }
}

impl<'de> Deserialize<'de> for GammaSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<GammaSpec, D::Error> {
        let what = "a number or a p×p matrix (a list of p lists) for all agents, or a list of one number or one matrix per agent";
        match Tree::read(d, &[0, 1, 2, 3], what)? {
            (t, 0) => Ok(GammaSpec::Scalar(t.num())),
            (t, 1) => Ok(GammaSpec::PerAgentScalar(t.list())),
            (t, 2) => Ok(GammaSpec::Matrix(t.lists())),
            (Tree::List(v), _) => Ok(GammaSpec::PerAgentMatrix(v.iter().map(Tree::lists).collect())),
            (Tree::Num(_), _) => unreachable!("depth checked"),
        }
    }
}
