//! `corral residuals`: the residual of the Lyapunov identity (17) over sampled admissible
//! states, for every controller and both potentials — the table of
//! proofs/paper-controller.md.

use crate::certify::search::sampling::{self, Domain, SplitMix};
use crate::controller::Controller;
use crate::error::{CorralError, Result};
use crate::lyapunov;
use crate::model::Model;
use crate::scenario::{GammaSpec, Overrides, ParamList, RawScenario, Scenario};

/// The sampling domain of `corral residuals`: states near the initial formation.
pub fn domain(jitter: f64) -> Domain {
    Domain { t_range: [0.0, 5.0], offset: 4.5, jitter, higher: 1.0, estimate: 1.0, eps: 0.02, switching_margin: 1e-3 }
}

/// One row of the table.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// scenario name
    pub scenario: String,
    /// order m
    pub m: usize,
    /// controller
    pub controller: &'static str,
    /// potentials
    pub potentials: &'static str,
    /// collision pairs
    pub collision_pairs: &'static str,
    /// states evaluated
    pub states: usize,
    /// largest residual (NaN with no states)
    pub max: f64,
    /// median residual
    pub median: f64,
    /// states with residual above 1e-8
    pub above: usize,
}

/// The schema with order m for an integrator-chain-lip scenario: θ and κ cut or extended
/// with their last entry, higher states and estimates reset.
pub fn with_order(mut raw: RawScenario, m: usize) -> Result<RawScenario> {
    if !(1..=crate::scalar::MAX_ORDER).contains(&m) {
        return Err(CorralError::invalid("--order", m, format!("must be from 1 to {}", crate::scalar::MAX_ORDER)));
    }
    if raw.dynamics.model != "integrator-chain-lip" {
        return Err(CorralError::invalid("--order", m, "applies to integrator-chain-lip scenarios only"));
    }
    let fit = |v: &mut Vec<f64>| {
        let last = v.last().copied().unwrap_or(1.0);
        v.resize(m, last);
    };
    raw.dynamics.order = m as i64;
    match &mut raw.gains.kappa {
        ParamList::Shared(v) => fit(v),
        ParamList::PerAgent(vs) => vs.iter_mut().for_each(fit),
    }
    match &mut raw.dynamics.theta {
        ParamList::Shared(v) => fit(v),
        ParamList::PerAgent(vs) => vs.iter_mut().for_each(fit),
    }
    raw.agents.theta_hat = None;
    raw.agents.higher_states = None;
    if let GammaSpec::Matrix(_) | GammaSpec::PerAgentMatrix(_) = raw.gains.gamma {
        return Err(CorralError::invalid("--order", m, "needs gains.gamma as numbers (γ·I), not matrices"));
    }
    Ok(raw)
}

/// The table for the scenario `base` (any model): for every controller in {exact, paper}
/// and potentials in {smooth, paper} (or only those the overrides name), `samples`
/// admissible states drawn with `seed` (for the paper's potentials at least 10⁻³ m from the
/// switching surfaces, where they are smooth).
pub fn table<M: Model>(base: &Scenario<M>, ov: &Overrides, samples: usize, seed: u64, jitter: f64) -> Result<Vec<Row>> {
    if !(jitter.is_finite() && (0.0..=1e3).contains(&jitter)) {
        return Err(CorralError::invalid("--jitter", jitter, "must be a number from 0 to 1000 (m)"));
    }
    if samples == 0 || samples > 1_000_000 {
        return Err(CorralError::invalid("--samples", samples, "must be from 1 to 1000000 states"));
    }
    let mut rows = Vec::new();
    let controllers: Vec<String> = match &ov.controller {
        Some(c) => vec![c.clone()],
        None => [Controller::Exact, Controller::Paper].iter().map(|c| c.name().to_string()).collect(),
    };
    let families: Vec<String> = match &ov.potentials {
        Some(p) => vec![p.clone()],
        None => vec!["smooth".into(), "paper".into()],
    };
    for controller in &controllers {
        for potentials in &families {
            let ov = Overrides {
                controller: Some(controller.clone()),
                potentials: Some(potentials.clone()),
                collision_pairs: ov.collision_pairs.clone(),
            };
            let s = base.with_options(&ov)?;
            let paper_potentials = s.options.potentials.name() == "paper";
            let sys = &s.system;
            let mut rng = SplitMix(seed);
            let dom = domain(jitter);
            let mut res = Vec::with_capacity(samples);
            let mut tries = 0;
            while res.len() < samples && tries < 100 * samples {
                tries += 1;
                let Some(pt) = sampling::draw(sys, &s.initial, &dom, &mut rng) else { continue };
                // the identity is claimed where the potentials are C^m: away from the switching
                // surfaces for the paper's potentials
                if paper_potentials && sampling::distance_to_switching(sys, &pt) < dom.switching_margin {
                    continue;
                }
                res.push(lyapunov::evaluate(sys, &pt).identity_residual());
            }
            res.sort_by(f64::total_cmp);
            rows.push(Row {
                scenario: s.name.clone(),
                m: sys.m(),
                controller: s.options.controller.name(),
                potentials: s.options.potentials.name(),
                collision_pairs: s.options.collision_pairs.name(),
                states: res.len(),
                max: res.last().copied().unwrap_or(f64::NAN),
                median: res.get(res.len() / 2).copied().unwrap_or(f64::NAN),
                above: res.iter().filter(|&&r| r > 1e-8).count(),
            });
        }
    }
    Ok(rows)
}

/// The table as Markdown (header and rows).
pub fn markdown(rows: &[Row]) -> String {
    let mut s = String::from("| scenario | m | controller | potentials | collision pairs | states | max residual | median residual | states with residual > 1e-8 |\n|---|---|---|---|---|---|---|---|---|\n");
    for r in rows {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {:.2e} | {:.2e} | {} |\n",
            r.scenario, r.m, r.controller, r.potentials, r.collision_pairs, r.states, r.max, r.median, r.above
        ));
    }
    s
}
