//! Scenario files (TOML): read, check every rule of contract.md, build a [`System`].

use crate::error::{CorralError, Result};
use crate::graph;
use crate::models::{BuiltinModel, IntegratorChainLip, Vessel};
use crate::potential::{Potentials, Shape};
use crate::region::{Axis, Region};
use crate::scalar::MAX_ORDER;
use crate::system::{CollisionPairs, ControllerKind, JacobianMode, Point, System};
use serde::Deserialize;
use std::path::Path;

/// A list of parameters: one for all agents, or one per agent.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum ParamList {
    /// The same list for every agent.
    Shared(Vec<f64>),
    /// One list per agent.
    PerAgent(Vec<Vec<f64>>),
}

/// Γ_i: a scalar (γ·I) or a p×p matrix.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum GammaSpec {
    /// γ·I
    Scalar(f64),
    /// A p×p matrix, by rows.
    Matrix(Vec<Vec<f64>>),
}

/// `[dynamics]`
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawDynamics {
    /// model name
    pub model: String,
    /// m
    pub order: i64,
    /// θ
    pub theta: ParamList,
}

/// `[region]`
#[derive(Debug, Clone, Deserialize)]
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
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawAgents {
    /// q_{i,1}(0)
    pub positions: Vec<Vec<f64>>,
    /// q_{i,2..m}(0)
    #[serde(default)]
    pub higher_states: Option<Vec<Vec<Vec<f64>>>>,
    /// θ̂_i(0)
    #[serde(default)]
    pub theta_hat: Option<ParamList>,
}

/// `[ranges]`
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRanges {
    /// r
    pub danger: f64,
    /// R
    pub communication: f64,
}

/// `[gains]`
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawGains {
    /// C_i
    pub target: f64,
    /// C_ij
    pub collision: f64,
    /// C'_ij
    pub barrier: f64,
    /// κ_{·,1..m}
    pub kappa: Vec<f64>,
    /// Γ_i
    pub gamma: GammaSpec,
}

/// `[options]`
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawOptions {
    /// "exact" | "paper"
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
#[derive(Debug, Clone, Deserialize)]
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
        RawSimulation { t_end: d_t_end(), rtol: d_tol(), atol: d_tol(), output_dt: d_dt() }
    }
}

/// A scenario file as written.
#[derive(Debug, Clone, Deserialize)]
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

/// Command-line overrides of `[options]`.
#[derive(Debug, Clone, Default)]
pub struct Overrides {
    /// `--controller`
    pub controller: Option<String>,
    /// `--potentials`
    pub potentials: Option<String>,
    /// `--collision-pairs`
    pub collision_pairs: Option<String>,
}

/// Integration settings.
#[derive(Debug, Clone, PartialEq)]
pub struct SimSettings {
    /// end time (s)
    pub t_end: f64,
    /// relative tolerance
    pub rtol: f64,
    /// absolute tolerance
    pub atol: f64,
    /// output interval (s)
    pub output_dt: f64,
}

/// A validated scenario.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// name
    pub name: String,
    /// the closed loop
    pub system: System<BuiltinModel>,
    /// the initial state at t = 0
    pub initial: Point<f64>,
    /// integration settings
    pub sim: SimSettings,
    /// option names as selected (after overrides)
    pub options: RawOptions,
    /// warnings (printed on stderr by the CLI)
    pub warnings: Vec<String>,
    /// the file as read (kept so that a witness can carry its scenario)
    pub source: String,
}

fn finite(field: &str, v: f64) -> Result<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(CorralError::invalid(field, v, "must be a finite number"))
    }
}

fn positive(field: &str, v: f64) -> Result<f64> {
    finite(field, v)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(CorralError::invalid(field, v, "must be positive"))
    }
}

fn fmt_list(v: &[f64]) -> String {
    format!("{v:?}")
}

fn point2(field: &str, v: &[f64]) -> Result<[f64; 2]> {
    if v.len() != 2 {
        return Err(CorralError::invalid(field, fmt_list(v), "a point must have exactly 2 coordinates [x, y]"));
    }
    Ok([finite(field, v[0])?, finite(field, v[1])?])
}

/// Expand a one-for-all or per-agent parameter list to N·p numbers.
fn params(field: &str, list: &ParamList, n: usize, p: usize) -> Result<Vec<f64>> {
    let check = |f: &str, v: &[f64]| -> Result<()> {
        if v.len() != p {
            return Err(CorralError::invalid(f, fmt_list(v), format!("must have p = {p} entries, one per parameter")));
        }
        for (l, &x) in v.iter().enumerate() {
            finite(&format!("{f}[{l}]"), x)?;
        }
        Ok(())
    };
    match list {
        ParamList::Shared(v) => {
            check(field, v)?;
            Ok((0..n).flat_map(|_| v.iter().copied()).collect())
        }
        ParamList::PerAgent(vs) => {
            if vs.len() != n {
                return Err(CorralError::invalid(
                    field,
                    format!("{} lists", vs.len()),
                    format!("needs one list for all agents or one per agent (N = {n})"),
                ));
            }
            for (i, v) in vs.iter().enumerate() {
                check(&format!("{field}[{i}]"), v)?;
            }
            Ok(vs.iter().flatten().copied().collect())
        }
    }
}

fn option<T: Copy>(field: &str, value: &str, choices: &[(&str, T)]) -> Result<T> {
    choices.iter().find(|(n, _)| *n == value).map(|(_, t)| *t).ok_or_else(|| {
        let names: Vec<&str> = choices.iter().map(|(n, _)| *n).collect();
        CorralError::invalid(field, format!("\"{value}\""), format!("must be one of {}", names.join(", ")))
    })
}

fn check_axis(field: &str, a: &Axis) -> Result<()> {
    for (i, &c) in a.poly.iter().enumerate() {
        finite(&format!("{field}.poly[{i}]"), c)?;
    }
    for (i, s) in a.sin.iter().enumerate() {
        finite(&format!("{field}.sin[{i}].amp"), s.amp)?;
        finite(&format!("{field}.sin[{i}].freq"), s.freq)?;
        finite(&format!("{field}.sin[{i}].phase"), s.phase)?;
    }
    Ok(())
}

/// One line from a TOML error: `line L: message`.
pub(crate) fn toml_message(src: &str, e: &toml::de::Error) -> String {
    let msg = e.message().replace('\n', " ");
    match e.span() {
        Some(span) => {
            let line = src[..span.start.min(src.len())].matches('\n').count() + 1;
            format!("line {line}: {msg}")
        }
        None => msg,
    }
}

impl Scenario {
    /// Read and validate a scenario file.
    pub fn load(path: &Path, ov: &Overrides) -> Result<Scenario> {
        let src = std::fs::read_to_string(path).map_err(|e| CorralError::io(path, e))?;
        Self::parse(&src, ov).map_err(|e| match e {
            CorralError::Parse { message, .. } => CorralError::Parse { path: path.display().to_string(), message },
            other => other,
        })
    }

    /// Parse and validate scenario text.
    pub fn parse(src: &str, ov: &Overrides) -> Result<Scenario> {
        Self::build(Self::raw(src)?, ov, src)
    }

    /// Parse scenario text without validating it.
    pub fn raw(src: &str) -> Result<RawScenario> {
        toml::from_str(src).map_err(|e| CorralError::Parse { path: "scenario".into(), message: toml_message(src, &e) })
    }

    /// Apply overrides to a parsed scenario and validate it; `src` is kept as its source.
    pub fn build(mut raw: RawScenario, ov: &Overrides, src: &str) -> Result<Scenario> {
        if let Some(c) = &ov.controller {
            raw.options.controller = c.clone();
        }
        if let Some(c) = &ov.potentials {
            raw.options.potentials = c.clone();
        }
        if let Some(c) = &ov.collision_pairs {
            raw.options.collision_pairs = c.clone();
        }
        let mut s = Self::from_raw(raw)?;
        s.source = src.to_string();
        Ok(s)
    }

    /// Validate a parsed scenario.
    pub fn from_raw(raw: RawScenario) -> Result<Scenario> {
        let mut warnings = Vec::new();
        // dynamics
        if raw.dynamics.order < 1 || raw.dynamics.order > MAX_ORDER as i64 {
            return Err(CorralError::invalid(
                "dynamics.order",
                raw.dynamics.order,
                format!("must be an integer from 1 to {MAX_ORDER}"),
            ));
        }
        let m = raw.dynamics.order as usize;
        let model = match raw.dynamics.model.as_str() {
            "integrator-chain-lip" => BuiltinModel::Chain(IntegratorChainLip { m }),
            "vessel" => {
                if m != 3 {
                    return Err(CorralError::invalid("dynamics.order", m, "the vessel model has order 3"));
                }
                BuiltinModel::Vessel(Vessel)
            }
            other => {
                return Err(CorralError::invalid(
                    "dynamics.model",
                    format!("\"{other}\""),
                    format!("must be one of {}", BuiltinModel::NAMES.join(", ")),
                ))
            }
        };
        use crate::model::Dynamics;
        let p = model.n_params();

        // agents
        let n = raw.agents.positions.len();
        if n == 0 {
            return Err(CorralError::invalid("agents.positions", "[]", "needs at least one agent"));
        }
        let mut pos = Vec::with_capacity(n);
        for (i, v) in raw.agents.positions.iter().enumerate() {
            pos.push(point2(&format!("agents.positions[{i}]"), v)?);
        }
        let theta = params("dynamics.theta", &raw.dynamics.theta, n, p)?;
        let theta_hat = match &raw.agents.theta_hat {
            Some(l) => params("agents.theta_hat", l, n, p)?,
            None => vec![0.0; n * p],
        };
        let mut x = vec![[0.0; 2]; n * m];
        for (i, q) in pos.iter().enumerate() {
            x[i * m] = *q;
        }
        if let Some(h) = &raw.agents.higher_states {
            if h.len() != n {
                return Err(CorralError::invalid(
                    "agents.higher_states",
                    format!("{} lists", h.len()),
                    format!("needs one list per agent (N = {n})"),
                ));
            }
            for (i, hi) in h.iter().enumerate() {
                if hi.len() != m - 1 {
                    return Err(CorralError::invalid(
                        format!("agents.higher_states[{i}]"),
                        format!("{} points", hi.len()),
                        format!("needs m − 1 = {} points q_2..q_m", m - 1),
                    ));
                }
                for (k, q) in hi.iter().enumerate() {
                    x[i * m + k + 1] = point2(&format!("agents.higher_states[{i}][{k}]"), q)?;
                }
            }
        }

        // ranges and region
        let r = positive("ranges.danger", raw.ranges.danger)?;
        let big_r = positive("ranges.communication", raw.ranges.communication)?;
        if r >= big_r {
            return Err(CorralError::invalid(
                "ranges.danger",
                r,
                format!("must be smaller than ranges.communication = {big_r} (0 < r < R)"),
            ));
        }
        let r0 = positive("region.radius", raw.region.radius)?;
        if r0 <= big_r {
            return Err(CorralError::invalid(
                "region.radius",
                r0,
                format!("must exceed ranges.communication = {big_r}: the region must hold the agents and their communication ranges (Assumption 2.2)"),
            ));
        }
        check_axis("region.x", &raw.region.x)?;
        check_axis("region.y", &raw.region.y)?;

        // pairs at t = 0
        for (i, j) in graph::pairs_within(&pos, big_r, true) {
            let d = ((pos[i][0] - pos[j][0]).powi(2) + (pos[i][1] - pos[j][1]).powi(2)).sqrt();
            if d == 0.0 {
                return Err(CorralError::invalid(
                    format!("agents.positions[{j}]"),
                    fmt_list(&pos[j]),
                    format!("agents {} and {} are at distance 0 (a collision at t = 0)", i + 1, j + 1),
                ));
            }
            if (d - big_r).abs() <= 1e-12 * big_r {
                return Err(CorralError::invalid(
                    format!("agents.positions[{j}]"),
                    fmt_list(&pos[j]),
                    format!(
                        "agents {} and {} are at distance R = {big_r} at t = 0: the barrier potential (8) is infinite",
                        i + 1,
                        j + 1
                    ),
                ));
            }
        }
        let neighbors = graph::neighbors(&pos, big_r);
        if !graph::is_connected(&neighbors) {
            let comp = graph::ball(&neighbors, 0, usize::MAX);
            let out = (0..n).find(|k| !comp.contains(k)).unwrap_or(0);
            return Err(CorralError::invalid(
                "agents.positions",
                format!("agent {} at {:?}", out + 1, pos[out]),
                format!("the initial communication graph (pairs within R = {big_r}) is not connected (Assumption 2.1)"),
            ));
        }
        // Assumption 2.2: a hexagonal packing of spacing r fills (√3/2) r² per agent
        let needed = n as f64 * 3f64.sqrt() / 2.0 * r * r;
        let area = std::f64::consts::PI * r0 * r0;
        if needed > area {
            warnings.push(format!(
                "warning: region.radius = {r0}: a hexagonal packing of spacing r = {r} needs {needed:.3} m² for {n} agents, the region has {area:.3} m² (Assumption 2.2 in doubt)"
            ));
        }

        // gains
        let c_target = positive("gains.target", raw.gains.target)?;
        let c_collision = positive("gains.collision", raw.gains.collision)?;
        let c_barrier = positive("gains.barrier", raw.gains.barrier)?;
        if raw.gains.kappa.len() != m {
            return Err(CorralError::invalid(
                "gains.kappa",
                fmt_list(&raw.gains.kappa),
                format!("needs m = {m} entries κ_1..κ_m"),
            ));
        }
        for (k, &v) in raw.gains.kappa.iter().enumerate() {
            positive(&format!("gains.kappa[{k}]"), v)?;
        }
        let gamma = match &raw.gains.gamma {
            GammaSpec::Scalar(g) => {
                let g = positive("gains.gamma", *g)?;
                (0..p * p).map(|k| if k % (p + 1) == 0 { g } else { 0.0 }).collect::<Vec<f64>>()
            }
            GammaSpec::Matrix(rows) => {
                if rows.len() != p || rows.iter().any(|r| r.len() != p) {
                    return Err(CorralError::invalid(
                        "gains.gamma",
                        format!("{rows:?}"),
                        format!("must be a number or a {p}×{p} matrix"),
                    ));
                }
                let mut g = Vec::with_capacity(p * p);
                for (a, row) in rows.iter().enumerate() {
                    for (b, &v) in row.iter().enumerate() {
                        g.push(finite(&format!("gains.gamma[{a}][{b}]"), v)?);
                    }
                }
                g
            }
        };
        let gm = nalgebra::DMatrix::from_row_slice(p, p, &gamma);
        let asym = (&gm - gm.transpose()).abs().max();
        if asym > 1e-12 * gm.abs().max().max(1.0) {
            return Err(CorralError::invalid("gains.gamma", format!("{gamma:?}"), "must be symmetric (Γ_i = Γ_iᵀ)"));
        }
        let chol = nalgebra::Cholesky::new(gm.clone()).ok_or_else(|| {
            CorralError::invalid("gains.gamma", format!("{gamma:?}"), "must be positive definite (Γ_i > 0)")
        })?;
        let gi = chol.inverse();
        let gamma_inv: Vec<f64> = (0..p * p).map(|k| gi[(k / p, k % p)]).collect();

        // options
        let controller = option(
            "options.controller",
            &raw.options.controller,
            &[
                ("exact", ControllerKind::Exact),
                ("paper", ControllerKind::Paper),
                ("mutant-alpha2", ControllerKind::MutantAlpha2),
            ],
        )?;
        let shape = option(
            "options.potentials",
            &raw.options.potentials,
            &[("paper", Shape::Paper), ("smooth", Shape::Smooth { m })],
        )?;
        let collision_pairs = option(
            "options.collision_pairs",
            &raw.options.collision_pairs,
            &[("neighbors", CollisionPairs::Neighbors), ("sensed", CollisionPairs::Sensed)],
        )?;

        // simulation
        let sim = SimSettings {
            t_end: positive("simulation.t_end", raw.simulation.t_end)?,
            rtol: positive("simulation.rtol", raw.simulation.rtol)?,
            atol: positive("simulation.atol", raw.simulation.atol)?,
            output_dt: positive("simulation.output_dt", raw.simulation.output_dt)?,
        };
        if sim.output_dt > sim.t_end {
            return Err(CorralError::invalid(
                "simulation.output_dt",
                sim.output_dt,
                format!("must not exceed simulation.t_end = {}", sim.t_end),
            ));
        }

        let system = System {
            model,
            n,
            theta,
            region: Region { radius: r0, x: raw.region.x.clone(), y: raw.region.y.clone() },
            pot: Potentials { shape, c_target, c_collision, c_barrier, r0, r, big_r },
            kappa: raw.gains.kappa.clone(),
            gamma,
            gamma_inv,
            neighbors,
            collision_pairs,
            controller,
            jacobian: JacobianMode::Colored,
        };
        Ok(Scenario {
            name: raw.name.clone(),
            system,
            initial: Point { t: 0.0, x, th: theta_hat },
            sim,
            options: raw.options.clone(),
            warnings,
            source: String::new(),
        })
    }
}

/// The scenario text `src` with `[agents]` replaced by the state `pt` at t = 0 (positions,
/// higher states and estimates), every other field kept: the scenario of a witness whose
/// configuration defines its own graph G. Comments are not kept.
pub fn source_with_initial(src: &str, pt: &Point<f64>, m: usize, p: usize) -> Result<String> {
    let bad = |e: String| CorralError::Parse { path: "scenario".into(), message: e };
    let mut table: toml::Table = src.parse().map_err(|e: toml::de::Error| bad(e.to_string()))?;
    let n = pt.x.len() / m;
    let point = |q: [f64; 2]| toml::Value::Array(vec![toml::Value::Float(q[0]), toml::Value::Float(q[1])]);
    let mut agents = toml::Table::new();
    agents.insert("positions".into(), toml::Value::Array((0..n).map(|i| point(pt.x[i * m])).collect()));
    if m > 1 {
        agents.insert(
            "higher_states".into(),
            toml::Value::Array(
                (0..n).map(|i| toml::Value::Array((1..m).map(|k| point(pt.x[i * m + k])).collect())).collect(),
            ),
        );
    }
    agents.insert(
        "theta_hat".into(),
        toml::Value::Array(
            (0..n)
                .map(|i| toml::Value::Array(pt.th[i * p..(i + 1) * p].iter().map(|&v| toml::Value::Float(v)).collect()))
                .collect(),
        ),
    );
    table.insert("agents".into(), toml::Value::Table(agents));
    toml::to_string(&table).map_err(|e| bad(e.to_string()))
}
