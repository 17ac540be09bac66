//! `corral versus`: certify the scenario under each of several controllers with the same
//! spec, seed and budget, and put the verdicts and the runs side by side (versus.json,
//! versus.md; each controller's report in DIR/CONTROLLER/).

use crate::args::ScenarioArgs;
use crate::Outcome;
use corral::certify;
use corral::certify::report::versus::{markdown, versus};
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
    let owned: Vec<&str> = cs.iter().map(|c| c.name()).collect();
    let stage = corral::io::staging::Staging::new(out, "versus", &owned)?;
    let pb = crate::progress::Progress::new();
    let mut entries = Vec::new();
    for (c, s) in cs.iter().zip(&scenarios) {
        let progress = |name: &str, done: usize, total: usize| {
            pb.count(&format!("versus {}: {name}", c.name()), done, total, "evaluations")
        };
        let dir = stage.path().join(c.name());
        let job = certify::into_dir::Job { scenario: s, spec: &spec, overrides: &ov, out: &dir };
        let report = certify::into_dir::into_dir(&job, &progress, &corral::figures::witness::draw_all);
        let report = match report {
            Ok(r) => r,
            Err(e) => {
                pb.finish();
                return Err(e);
            }
        };
        if corral::interrupt::requested() || report.interrupted {
            // all or nothing: an interrupted comparison writes nothing
            pb.finish();
            eprintln!("versus: interrupted during {}; nothing written", c.name());
            return Ok(Outcome::Undecided);
        }
        let run = corral::sim::simulate(&s.system, &s.initial, &s.sim, |_| {});
        let summary = corral::sim::Summary { wall_seconds: None, ..corral::sim::summarize(&s.name, &s.system, &run) };
        entries.push((c.name().to_string(), report, summary));
    }
    pb.finish();
    let v = versus(&entries, |c| c.to_string());
    corral::io::write_json(&stage.path().join("versus.json"), &v)?;
    let md = markdown(&v);
    corral::io::write_atomic(&stage.path().join("versus.md"), md.as_bytes())?;
    stage.commit()?;
    crate::say!("{}", md.trim_end());
    Ok(crate::certify::outcome_of(entries.iter().flat_map(|e| &e.1.properties)))
}
