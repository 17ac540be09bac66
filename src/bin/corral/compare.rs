//! `corral compare`: evaluations to the first counterexample, a gradient method against
//! random sampling, over seeds (Markdown table rows).

use crate::args::ScenarioArgs;
use crate::Outcome;
use corral::certify::{self, spec::PropertySpec};
use corral::error::{CorralError, Result};
use std::path::Path;

pub fn run(
    args: &ScenarioArgs,
    properties: Option<&Path>,
    property: &str,
    seeds: u64,
    budget: usize,
    time_limit: Option<f64>,
) -> Result<Outcome> {
    if seeds == 0 || seeds > 10_000 {
        return Err(CorralError::invalid("--seeds", seeds, "must be from 1 to 10000"));
    }
    if budget == 0 || budget > 1_000_000 {
        return Err(CorralError::invalid("--budget", budget, "must be from 1 to 1000000 evaluations per seed"));
    }
    let s = args.load()?;
    let spec = match properties {
        Some(p) => PropertySpec::load(p)?,
        None => PropertySpec::parse(certify::spec::DEFAULT_SPEC)?,
    };
    if let Some(t) = time_limit {
        corral::certify::into_dir::check_time_limit(t)?;
    }
    let b = certify::Budget { seeds, budget, time_limit: time_limit.unwrap_or(spec.time_limit) };
    let rows =
        match property {
            "collision_avoidance" | "connectivity" | "region_convergence" => {
                certify::compare_trajectory(&s, &spec, property, &b)?
            }
            "lyapunov_identity" | "lyapunov_decrease" => certify::compare(&s, &spec, property, &b)?,
            other => return Err(CorralError::invalid(
                "--property",
                format!("\"{other}\""),
                "must be lyapunov_identity, lyapunov_decrease, collision_avoidance, connectivity or region_convergence",
            )),
        };
    crate::say!("| scenario | controller | potentials | property | method | seeds falsified | median evaluations |");
    crate::say!("|---|---|---|---|---|---|---|");
    for r in &rows {
        crate::say!(
            "| {} | {} | {} | {} | {} | {}/{}{} | {} |",
            s.name,
            s.options.controller.name(),
            s.options.potentials.name(),
            // a run outside Ω at t_end counts here; certify calls it inconclusive
            if property == "region_convergence" { "region_convergence (outside Ω at t_end)" } else { property },
            r.method,
            r.falsified,
            r.seeds,
            if r.cut > 0 { format!(" ({} cut by the time limit)", r.cut) } else { String::new() },
            r.median_evaluations.map(|m| format!("{m}")).unwrap_or("–".into())
        );
    }
    Ok(Outcome::Success)
}
