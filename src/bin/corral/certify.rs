//! `corral certify`: search every claim; write DIR/report.json, DIR/report.md and
//! DIR/counterexamples/*.json with their figures.

use crate::args::ScenarioArgs;
use crate::Outcome;
use corral::certify::report::Group;
use corral::certify::spec::PropertySpec;
use corral::certify::{self, Status};
use corral::error::{CorralError, Result};
use std::path::Path;

pub fn run(
    args: &ScenarioArgs,
    properties: Option<&Path>,
    budget: Option<usize>,
    seed: Option<u64>,
    time_limit: Option<f64>,
    threads: Option<usize>,
    out: &Path,
    resume: bool,
) -> Result<Outcome> {
    let s = args.load()?;
    let spec = match properties {
        Some(p) => PropertySpec::load(p)?,
        None => PropertySpec::parse(certify::spec::DEFAULT_SPEC)?,
    };
    if let Some(t) = threads {
        if t == 0 || t > 1024 {
            return Err(CorralError::invalid("--threads", t, "must be from 1 to 1024"));
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build_global()
            .map_err(|e| CorralError::invalid("--threads", t, e.to_string()))?;
    }
    let pb = crate::progress::Progress::new();
    let progress = |name: &str, done: usize, total: usize| {
        // what each search counts: simulated runs, equilibrium-search starts, or
        // evaluations of its budget (docs/formats.md §4)
        let unit = match name {
            "trajectories" => "runs",
            "equilibria" => "starts",
            _ => "evaluations",
        };
        pb.count(&format!("certify {name}"), done, total, unit);
    };
    let ov = certify::into_dir::Overrides { budget, seed, time_limit, resume };
    let report = certify::into_dir::into_dir(&s, &spec, &ov, out, &progress);
    pb.finish();
    let report = report?;
    crate::say!(
        "{:<25} {:<11} {:<15} {:>8}  {:>11}  witness",
        "property",
        "group",
        "status",
        "checked",
        "worst margin"
    );
    for p in &report.properties {
        crate::say!(
            "{:<25} {:<11} {:<15} {:>8}  {:>11}  {}",
            p.name.name(),
            match p.group {
                Group::Conclusion => "conclusion",
                Group::ProofStep => "proof step",
            },
            p.status.name(),
            p.checked,
            p.worst.map(|w| format!("{w:.3e}")).unwrap_or("–".into()),
            p.witness.as_deref().unwrap_or("–")
        );
    }
    let any = |s: Status| report.properties.iter().any(|p| p.status == s);
    Ok(if any(Status::Falsified) {
        Outcome::Fails
    } else if any(Status::NotChecked) || any(Status::Inconclusive) {
        Outcome::Undecided
    } else {
        Outcome::Success
    })
}
