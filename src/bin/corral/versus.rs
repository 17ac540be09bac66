//! `corral versus`: certify the scenario under each of several controllers with the same
//! spec, seed and budget, and put the verdicts and the runs side by side (versus.json,
//! versus.md; each controller's report in DIR/CONTROLLER/).

use crate::args::ScenarioArgs;
use crate::Outcome;
use corral::certify;
use corral::certify::spec::PropertySpec;
use corral::error::{CorralError, Result};
use corral::laws::Controller;
use std::path::Path;

/// The controllers of `--controllers`: a comma-separated list of distinct names.
pub fn controllers(list: &str) -> Result<Vec<Controller>> {
    let mut out: Vec<Controller> = Vec::new();
    for name in list.split(',').map(str::trim) {
        let c = Controller::from_name(name).ok_or_else(|| {
            CorralError::invalid(
                "--controllers",
                format!("\"{name}\""),
                format!("is not a controller: give a comma-separated list of {}", Controller::names().join(", ")),
            )
        })?;
        if out.contains(&c) {
            return Err(CorralError::invalid("--controllers", format!("\"{name}\""), "is named twice"));
        }
        out.push(c);
    }
    if out.len() < 2 {
        return Err(CorralError::invalid(
            "--controllers",
            format!("\"{list}\""),
            "name at least two controllers (side by side: certify runs one)",
        ));
    }
    Ok(out)
}

pub fn run(
    args: &ScenarioArgs,
    list: &str,
    properties: Option<&Path>,
    ov: certify::into_dir::Overrides,
    out: &Path,
) -> Result<Outcome> {
    if args.controller.is_some() {
        return Err(CorralError::invalid("--controller", "given", "versus takes --controllers (a list) instead"));
    }
    let cs = controllers(list)?;
    let spec = match properties {
        Some(p) => PropertySpec::load(p)?,
        None => PropertySpec::parse(certify::spec::DEFAULT_SPEC)?,
    };
    // every scenario loads before anything runs: a bad file is refused at once
    let scenarios = cs
        .iter()
        .map(|c| ScenarioArgs { controller: Some(c.name().into()), ..args.clone() }.load())
        .collect::<Result<Vec<_>>>()?;
    let pb = crate::progress::Progress::new();
    let progress = |law: &str, name: &str, done: usize, total: usize| {
        pb.count(&format!("versus {law}: {name}"), done, total, "evaluations")
    };
    let done =
        certify::versus::versus_into(&scenarios, &spec, &ov, out, &progress, &corral::figures::witness::draw_all);
    pb.finish();
    let Some(c) = done? else {
        // all or nothing: an interrupted comparison writes nothing
        eprintln!("versus: interrupted; nothing written");
        return Ok(Outcome::Undecided);
    };
    crate::say!("{}", certify::report::versus::markdown(&c.versus).trim_end());
    Ok(crate::certify::outcome_of(c.reports.iter().flat_map(|r| &r.properties)))
}
