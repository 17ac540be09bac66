//! Controllers side by side, into an output directory: the same scenario closed by each
//! law — registered ones by name, or a library user's ([`Scenario::with_law`]) — certified
//! with the same spec, seed and budget (so the same sampled states and runs: common random
//! numbers), each into `DIR/LAW/`, then versus.json and versus.md beside them. What
//! `corral versus` runs, and what a library user runs with their own laws.

use super::into_dir::{into_dir, Job, Overrides};
use super::report::report::Report;
use super::report::versus::{markdown, versus, Versus};
use super::report::witness::Draw;
use super::spec::PropertySpec;
use crate::error::{CorralError, Result};
use crate::model::Model;
use crate::scenario::Scenario;
use std::path::Path;

/// What a comparison produced: versus.json, and each law's report in the order given.
#[derive(Debug, Clone)]
pub struct Comparison {
    /// versus.json
    pub versus: Versus,
    /// the reports, one per law
    pub reports: Vec<Report>,
}

/// Refuse a list of scenarios that are not one scenario under distinct laws.
pub fn check_laws<M: Model>(scenarios: &[Scenario<M>]) -> Result<()> {
    let names: Vec<&str> = scenarios.iter().map(|s| s.system.law_name()).collect();
    if names.len() < 2 {
        return Err(CorralError::invalid(
            "--controllers",
            format!("\"{}\"", names.join(",")),
            "name at least two controllers (side by side: certify runs one)",
        ));
    }
    for (k, name) in names.iter().enumerate() {
        if names[..k].contains(name) {
            return Err(CorralError::invalid("--controllers", format!("\"{name}\""), "is named twice"));
        }
    }
    let text = |s: &Scenario<M>| {
        let mut raw = s.schema.clone();
        raw.options.controller.clear();
        raw.to_toml()
    };
    let first = text(&scenarios[0])?;
    for s in &scenarios[1..] {
        if text(s)? != first || s.system.model.name() != scenarios[0].system.model.name() {
            return Err(CorralError::invalid(
                "versus scenarios",
                format!("\"{}\" under {}", s.name, s.system.law_name()),
                format!("differs from \"{}\" in more than its controller: compare one scenario", scenarios[0].name),
            ));
        }
    }
    Ok(())
}

/// Certify each scenario into `out/LAW/` and write versus.json and versus.md into `out`,
/// all staged and moved into place together; `progress(law, stage, done, total)`. `None`
/// when a signal interrupted a certification: then nothing is written.
pub fn versus_into<M: Model>(
    scenarios: &[Scenario<M>],
    spec: &PropertySpec,
    ov: &Overrides,
    out: &Path,
    progress: &(dyn Fn(&str, &str, usize, usize) + Sync),
    draw: Draw<M>,
) -> Result<Option<Comparison>> {
    check_laws(scenarios)?;
    let owned: Vec<&str> = scenarios.iter().map(|s| s.system.law_name()).collect();
    let stage = crate::io::staging::Staging::new(out, "versus", &owned)?;
    let mut entries = Vec::new();
    for s in scenarios {
        let law = s.system.law_name();
        let each = |stage: &str, done: usize, total: usize| progress(law, stage, done, total);
        let dir = stage.path().join(law);
        let report = into_dir(&Job { scenario: s, spec, overrides: ov, out: &dir }, &each, draw)?;
        if crate::interrupt::requested() || report.interrupted {
            return Ok(None);
        }
        let run = crate::sim::simulate(&s.system, &s.initial, &s.sim, |_| {});
        if let Some(f) = run.failure {
            return Err(f.into());
        }
        let summary = crate::sim::Summary { wall_seconds: None, ..crate::sim::summarize(&s.name, &s.system, &run) };
        entries.push((law.to_string(), report, summary));
    }
    let v = versus(&entries, |c| c.to_string());
    crate::io::write_json(&stage.path().join("versus.json"), &v)?;
    crate::io::write_atomic(&stage.path().join("versus.md"), markdown(&v).as_bytes())?;
    stage.commit()?;
    Ok(Some(Comparison { versus: v, reports: entries.into_iter().map(|e| e.1).collect() }))
}
