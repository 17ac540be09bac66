//! The rules of a scenario file, checked once when it is read; a [`RawScenario`] that
//! passes becomes a [`Scenario`] with its [`System`].

use super::rules::{finite, fmt_list, params, positive};
use super::schema::{AgentGain, GammaSpec, PairGain, ParamList, RawScenario};
use super::validated::{Options, Scenario};
use crate::controller::Controller;
use crate::error::{CorralError, Result};
use crate::gains::{PairGains, PerAgent};
use crate::graph;
use crate::model::Model;
use crate::models::BuiltinModel;
use crate::point::Point;
use crate::potential::{Potentials, Shape};
use crate::region::{Axis, Region};
use crate::scalar::MAX_ORDER;
use crate::sim::{Method, SimSettings};
use crate::system::law::UserLaw;
use crate::system::{CollisionPairs, JacobianMode, System};

/// The most agents a scenario may have.
pub const MAX_AGENTS: usize = 100_000;
/// The most output samples a simulation may keep (t_end / output_dt).
pub const MAX_OUTPUT_ROWS: usize = 10_000_000;
/// The most memory (bytes) a simulation's samples may take.
pub const MAX_OUTPUT_BYTES: f64 = 4.0 * (1u64 << 30) as f64;
pub use crate::io::files::MAX_MAGNITUDE;

/// A finite length, coordinate or time, at most [`MAX_MAGNITUDE`] in magnitude.
fn length(field: &str, v: f64) -> Result<f64> {
    finite(field, v)?;
    if v.abs() <= MAX_MAGNITUDE {
        Ok(v)
    } else {
        Err(CorralError::invalid(field, v, format!("must be at most {MAX_MAGNITUDE:e} in magnitude")))
    }
}

fn point2(field: &str, v: &[f64]) -> Result<[f64; 2]> {
    if v.len() != 2 {
        return Err(CorralError::invalid(field, fmt_list(v), "a point must have exactly 2 coordinates [x, y]"));
    }
    Ok([length(field, v[0])?, length(field, v[1])?])
}

/// A per-agent list must have N entries.
fn one_per_agent(field: &str, len: usize, n: usize, what: &str) -> Result<()> {
    if len == n {
        return Ok(());
    }
    Err(CorralError::invalid(field, format!("{len} entries"), format!("needs {what} (N = {n})")))
}

/// C_ij or C'_ij: one positive number, or a symmetric N×N table of them.
fn pair_gains(field: &str, g: &PairGain, n: usize) -> Result<PairGains> {
    let rows = match g {
        PairGain::Shared(c) => return Ok(PairGains::Shared(positive(field, *c)?)),
        PairGain::Table(rows) => rows,
        PairGain::Sparse { default, pairs } => return sparse_pair_gains(field, *default, pairs, n),
    };
    if n > MAX_DENSE_AGENTS {
        return Err(CorralError::invalid(
            field,
            format!("an N×N table (N = {n})"),
            format!("a dense table is for at most {MAX_DENSE_AGENTS} agents: give it in the sparse form {{ default = c, pairs = [[i, j, c_ij], …] }}"),
        ));
    }
    if rows.len() != n || rows.iter().any(|r| r.len() != n) {
        let shape = format!("{} rows of {:?} entries", rows.len(), rows.iter().map(|r| r.len()).collect::<Vec<_>>());
        return Err(CorralError::invalid(
            field,
            shape,
            format!("must be one number for every pair or an N×N table (N = {n}), table[i][j] the gain of agents i+1 and j+1"),
        ));
    }
    let mut c = Vec::with_capacity(n * n);
    for (i, row) in rows.iter().enumerate() {
        for (j, &v) in row.iter().enumerate() {
            c.push(positive(&format!("{field}[{i}][{j}]"), v)?);
        }
    }
    for i in 0..n {
        for j in (i + 1)..n {
            if c[i * n + j] != c[j * n + i] {
                return Err(CorralError::invalid(
                    format!("{field}[{i}][{j}]"),
                    c[i * n + j],
                    format!(
                        "must equal {field}[{j}][{i}] = {}: the table must be symmetric, since the pair terms of agents {} and {} cancel in V̇ (17) only when C_ij = C_ji",
                        c[j * n + i],
                        i + 1,
                        j + 1
                    ),
                ));
            }
        }
    }
    Ok(PairGains::Table { n, c })
}

/// The most agents a dense N×N pair table may have: past it the table is most of the file
/// (and of the memory its reading takes), and the sparse form says the same in the size
/// of its exceptions.
pub const MAX_DENSE_AGENTS: usize = 1000;

/// The sparse form of C_ij: `default` for every pair but the listed ones, agents numbered
/// from 1, each unordered pair listed at most once (so the table is symmetric by form).
fn sparse_pair_gains(field: &str, default: f64, pairs: &[(i64, i64, f64)], n: usize) -> Result<PairGains> {
    let default = positive(&format!("{field}.default"), default)?;
    let mut out: Vec<((u32, u32), f64)> = Vec::with_capacity(pairs.len());
    for (k, &(i, j, c)) in pairs.iter().enumerate() {
        let at = format!("{field}.pairs[{k}]");
        for a in [i, j] {
            if a < 1 || a > n as i64 {
                return Err(CorralError::invalid(
                    &at,
                    format!("[{i}, {j}, {c}]"),
                    format!("agents are numbered from 1 to N = {n}"),
                ));
            }
        }
        if i == j {
            return Err(CorralError::invalid(&at, format!("[{i}, {j}, {c}]"), "a pair is of two different agents"));
        }
        let c = positive(&format!("{at}[2]"), c)?;
        let (lo, hi) = ((i.min(j) - 1) as u32, (i.max(j) - 1) as u32);
        out.push(((lo, hi), c));
    }
    out.sort_by_key(|p| p.0);
    if let Some(w) = out.windows(2).find(|w| w[0].0 == w[1].0) {
        let (i, j) = (w[0].0 .0 + 1, w[0].0 .1 + 1);
        return Err(CorralError::invalid(
            format!("{field}.pairs"),
            format!("agents {i} and {j}"),
            "are listed twice: each pair once (C_ij = C_ji, so [i, j] and [j, i] are the same pair)",
        ));
    }
    Ok(PairGains::Sparse { n, default, pairs: out })
}

/// One Γ_i (a number γ, γ·I, or a p×p matrix) checked: finite, symmetric, positive
/// definite. Returns Γ_i and Γ_i⁻¹, p×p by rows.
fn gamma_block(field: &str, spec: &GammaSpec, p: usize) -> Result<(Vec<f64>, Vec<f64>)> {
    let gamma = match spec {
        GammaSpec::Scalar(g) => {
            let g = positive(field, *g)?;
            (0..p * p).map(|k| if k % (p + 1) == 0 { g } else { 0.0 }).collect::<Vec<f64>>()
        }
        GammaSpec::Matrix(rows) => {
            if rows.len() != p || rows.iter().any(|r| r.len() != p) {
                return Err(CorralError::invalid(
                    field,
                    format!("{rows:?}"),
                    format!("must be a number or a {p}×{p} matrix"),
                ));
            }
            let mut g = Vec::with_capacity(p * p);
            for (a, row) in rows.iter().enumerate() {
                for (b, &v) in row.iter().enumerate() {
                    g.push(finite(&format!("{field}[{a}][{b}]"), v)?);
                }
            }
            g
        }
        _ => unreachable!("one agent's Γ_i is a number or a matrix"),
    };
    let gm = nalgebra::DMatrix::from_row_slice(p, p, &gamma);
    let asym = (&gm - gm.transpose()).abs().max();
    if asym > 1e-12 * gm.abs().max().max(1.0) {
        return Err(CorralError::invalid(field, format!("{gamma:?}"), "must be symmetric (Γ_i = Γ_iᵀ)"));
    }
    let chol = nalgebra::Cholesky::new(gm.clone())
        .ok_or_else(|| CorralError::invalid(field, format!("{gamma:?}"), "must be positive definite (Γ_i > 0)"))?;
    let gi = chol.inverse();
    let gamma_inv: Vec<f64> = (0..p * p).map(|k| gi[(k / p, k % p)]).collect();
    Ok((gamma, gamma_inv))
}

fn option<T: Copy>(field: &str, value: &str, choices: &[(&str, T)]) -> Result<T> {
    choices.iter().find(|(n, _)| *n == value).map(|(_, t)| *t).ok_or_else(|| {
        let names: Vec<&str> = choices.iter().map(|(n, _)| *n).collect();
        CorralError::invalid(field, format!("\"{value}\""), format!("must be one of {}", names.join(", ")))
    })
}

fn check_axis(field: &str, a: &Axis) -> Result<()> {
    for (i, &c) in a.poly.iter().enumerate() {
        length(&format!("{field}.poly[{i}]"), c)?;
    }
    for (i, s) in a.sin.iter().enumerate() {
        length(&format!("{field}.sin[{i}].amp"), s.amp)?;
        length(&format!("{field}.sin[{i}].freq"), s.freq)?;
        length(&format!("{field}.sin[{i}].phase"), s.phase)?;
    }
    Ok(())
}

/// The order of `[dynamics]`, checked.
fn order(raw: &RawScenario) -> Result<usize> {
    if raw.dynamics.order < 1 || raw.dynamics.order > MAX_ORDER as i64 {
        return Err(CorralError::invalid(
            "dynamics.order",
            raw.dynamics.order,
            format!("must be an integer from 1 to {MAX_ORDER}"),
        ));
    }
    Ok(raw.dynamics.order as usize)
}

/// Validate a parsed scenario: every rule of the format, then the system it defines, with
/// the model `[dynamics]` names.
pub(super) fn validate(raw: RawScenario) -> Result<Scenario> {
    let m = order(&raw)?;
    let model = model_of(&raw.dynamics, m)?;
    validate_with(raw, model, None)
}

/// Validate a parsed scenario whose plant is `model` (a model of the library's user:
/// `dynamics.model` is then only its name, `dynamics.order` must be its order), with the
/// user's `law` in force where `options.controller` names it.
pub(super) fn validate_with<M: Model>(raw: RawScenario, model: M, law: Option<UserLaw<M>>) -> Result<Scenario<M>> {
    let mut warnings = Vec::new();
    let m = order(&raw)?;
    if model.order() != m {
        return Err(CorralError::invalid(
            "dynamics.order",
            m,
            format!("must be the order of the model \"{}\", {}", model.name(), model.order()),
        ));
    }
    let p = model.n_params();

    // agents
    let n = raw.agents.positions.len();
    if n == 0 {
        return Err(CorralError::invalid("agents.positions", "[]", "needs at least one agent"));
    }
    if n > MAX_AGENTS {
        return Err(CorralError::invalid(
            "agents.positions",
            format!("{n} agents"),
            format!("at most {MAX_AGENTS} agents"),
        ));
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
    let r = length("ranges.danger", positive("ranges.danger", raw.ranges.danger)?)?;
    let big_r = length("ranges.communication", positive("ranges.communication", raw.ranges.communication)?)?;
    if r >= big_r {
        return Err(CorralError::invalid(
            "ranges.danger",
            r,
            format!("must be smaller than ranges.communication = {big_r} (0 < r < R)"),
        ));
    }
    let r0 = length("region.radius", positive("region.radius", raw.region.radius)?)?;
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
        let d = crate::geometry::dist(pos[i], pos[j]);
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
    let c_target = match &raw.gains.target {
        AgentGain::Shared(c) => PerAgent::shared(vec![positive("gains.target", *c)?]),
        AgentGain::PerAgent(cs) => {
            one_per_agent("gains.target", cs.len(), n, "a number for all agents or one per agent")?;
            let mut v = Vec::with_capacity(n);
            for (i, &c) in cs.iter().enumerate() {
                v.push(vec![positive(&format!("gains.target[{i}]"), c)?]);
            }
            PerAgent::each(v)
        }
    };
    let c_collision = pair_gains("gains.collision", &raw.gains.collision, n)?;
    let c_barrier = pair_gains("gains.barrier", &raw.gains.barrier, n)?;
    let kappa_list = |field: &str, v: &[f64]| -> Result<Vec<f64>> {
        if v.len() != m {
            return Err(CorralError::invalid(field, fmt_list(v), format!("needs m = {m} entries κ_1..κ_m")));
        }
        v.iter().enumerate().map(|(k, &x)| positive(&format!("{field}[{k}]"), x)).collect()
    };
    let kappa = match &raw.gains.kappa {
        ParamList::Shared(v) => PerAgent::shared(kappa_list("gains.kappa", v)?),
        ParamList::PerAgent(vs) => {
            one_per_agent("gains.kappa", vs.len(), n, "one list of m numbers for all agents or one per agent")?;
            let lists: Result<Vec<Vec<f64>>> =
                vs.iter().enumerate().map(|(i, v)| kappa_list(&format!("gains.kappa[{i}]"), v)).collect();
            PerAgent::each(lists?)
        }
    };
    // one Γ_i for all agents, or one per agent: each checked by the same rule
    let per_agent: Option<Vec<GammaSpec>> = match &raw.gains.gamma {
        GammaSpec::Scalar(_) | GammaSpec::Matrix(_) => None,
        GammaSpec::PerAgentScalar(gs) => Some(gs.iter().map(|&g| GammaSpec::Scalar(g)).collect()),
        GammaSpec::PerAgentMatrix(ms) => Some(ms.iter().cloned().map(GammaSpec::Matrix).collect()),
    };
    let (gamma, gamma_inv) = match per_agent {
        None => {
            let (g, gi) = gamma_block("gains.gamma", &raw.gains.gamma, p)?;
            (PerAgent::shared(g), PerAgent::shared(gi))
        }
        Some(specs) => {
            one_per_agent("gains.gamma", specs.len(), n, "a number or a p×p matrix for all agents, or one per agent")?;
            let blocks: Result<Vec<_>> =
                specs.iter().enumerate().map(|(i, g)| gamma_block(&format!("gains.gamma[{i}]"), g, p)).collect();
            let (g, gi): (Vec<_>, Vec<_>) = blocks?.into_iter().unzip();
            (PerAgent::each(g), PerAgent::each(gi))
        }
    };

    // options
    let controllers: Vec<(&str, Controller)> = Controller::ALL.iter().map(|c| (c.name(), *c)).collect();
    let custom = law.filter(|l| l.name() == raw.options.controller);
    let controller = if custom.is_some() {
        Controller::Exact
    } else {
        option("options.controller", &raw.options.controller, &controllers)?
    };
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
        t_end: length("simulation.t_end", positive("simulation.t_end", raw.simulation.t_end)?)?,
        rtol: positive("simulation.rtol", raw.simulation.rtol)?,
        atol: positive("simulation.atol", raw.simulation.atol)?,
        output_dt: length("simulation.output_dt", positive("simulation.output_dt", raw.simulation.output_dt)?)?,
        method: option("simulation.method", &raw.simulation.method, &Method::NAMES)?,
    };
    if sim.output_dt > sim.t_end {
        return Err(CorralError::invalid(
            "simulation.output_dt",
            sim.output_dt,
            format!("must not exceed simulation.t_end = {}", sim.t_end),
        ));
    }
    let rows = sim.t_end / sim.output_dt;
    if rows > MAX_OUTPUT_ROWS as f64 {
        return Err(CorralError::invalid(
            "simulation.output_dt",
            sim.output_dt,
            format!(
                "gives {rows:.3e} output samples over t_end = {}: at most {MAX_OUTPUT_ROWS} (a larger output_dt, or a shorter run)",
                sim.t_end
            ),
        ));
    }
    let samples_bytes = rows * (n * (2 * m + p) + 8) as f64 * 8.0;
    if samples_bytes > MAX_OUTPUT_BYTES {
        return Err(CorralError::invalid(
            "simulation.output_dt",
            sim.output_dt,
            format!(
                "the {rows:.0} samples of {n} agents would hold {:.1} GiB in memory: at most {:.0} GiB",
                samples_bytes / f64::from(1 << 30),
                MAX_OUTPUT_BYTES / f64::from(1 << 30)
            ),
        ));
    }

    let implementation = super::implementation::implementation(&raw, n, p, &gamma, &theta_hat, custom.is_some())?;
    let system = System {
        model,
        n,
        theta,
        region: Region { radius: r0, x: raw.region.x.clone(), y: raw.region.y.clone() },
        pot: Potentials { shape, c_target, c_collision, c_barrier, r0, r, big_r },
        kappa,
        gamma,
        gamma_inv,
        neighbors,
        collision_pairs,
        controller,
        implementation,
        custom,
        jacobian: JacobianMode::Colored,
    };
    let initial = Point { t: 0.0, x, th: theta_hat };
    for i in 0..n {
        system.model.check_state(&initial.x[i * m..(i + 1) * m], &format!("agent {}'s initial state", i + 1))?;
    }
    super::validated::finite_at_start(&system, &initial)?;
    Ok(Scenario {
        name: raw.name.clone(),
        system,
        initial,
        sim,
        options: Options { controller, potentials: shape, collision_pairs },
        warnings,
        schema: raw,
    })
}

/// The plant of `[dynamics]`: a compiled model by name, or the tables of `model = "expr"`.
fn model_of(d: &super::schema::RawDynamics, m: usize) -> Result<BuiltinModel> {
    use crate::models::ExprModel;
    let expr = d.model == <ExprModel as crate::models::Builtin>::NAME;
    if !expr {
        if d.level.is_some() {
            return Err(CorralError::invalid(
                "dynamics.level",
                format!("{} tables", d.level.as_ref().map_or(0, |l| l.len())),
                format!("is read only with model = \"expr\" (this scenario has model = \"{}\")", d.model),
            ));
        }
        if d.accept_nonsmooth {
            return Err(CorralError::invalid(
                "dynamics.accept_nonsmooth",
                true,
                format!("is read only with model = \"expr\" (this scenario has model = \"{}\")", d.model),
            ));
        }
        return BuiltinModel::from_name(&d.model, m);
    }
    let Some(levels) = &d.level else {
        return Err(CorralError::invalid(
            "dynamics.level",
            "none",
            format!("model = \"expr\" needs one [[dynamics.level]] table per order k = 1..m (m = {m})"),
        ));
    };
    if levels.len() != m {
        return Err(CorralError::invalid(
            "dynamics.level",
            format!("{} tables", levels.len()),
            format!("needs one [[dynamics.level]] table per order k = 1..m (dynamics.order = {m})"),
        ));
    }
    let p = match &d.theta {
        ParamList::Shared(v) => v.len(),
        ParamList::PerAgent(vs) => vs.first().map_or(0, |v| v.len()),
    };
    if p == 0 {
        return Err(CorralError::invalid(
            "dynamics.theta",
            "[]",
            "needs at least one parameter: the columns of Φ_k are counted by it",
        ));
    }
    Ok(BuiltinModel::Expr(ExprModel::new(levels, p, d.accept_nonsmooth)?))
}
