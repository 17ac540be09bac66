//! `corral certify`: search every claim; write DIR/report.json, DIR/report.md and
//! DIR/counterexamples/*.json with their figures.

use crate::args::{progress_bar, ScenarioArgs};
use crate::Outcome;
use corral::certify::report::Group;
use corral::certify::spec::{PropertySpec, MAX_BUDGET, MAX_TIME_LIMIT};
use corral::certify::{self, RunSettings, Status};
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
    if let Some(t) = time_limit {
        check_time_limit(t)?;
    }
    if let Some(b) = budget {
        if b == 0 || b > MAX_BUDGET {
            return Err(CorralError::invalid("--budget", b, format!("must be from 1 to {MAX_BUDGET} evaluations")));
        }
    }
    // every file of the run lands together, or none does; witnesses of an earlier run that
    // this one does not find again are removed
    let stage = corral::io::staging::Staging::new(out, "certify", &["counterexamples"])?;
    let run = RunSettings {
        seed: seed.unwrap_or(spec.seed),
        budget: budget.unwrap_or(spec.budget),
        time_limit: time_limit.unwrap_or(spec.time_limit),
        out: stage.path().to_path_buf(),
    };
    let pb = progress_bar(0.0, "certify");
    let progress = |name: &str, done: usize, total: usize| {
        if let Some(pb) = &pb {
            pb.set_length(total as u64);
            pb.set_position(done as u64);
            pb.set_message(name.to_string());
        }
    };
    let done = certify::certify(&s, &spec, &run, &progress)?;
    if let Some(pb) = pb {
        pb.finish_and_clear();
    }
    corral::figures::witness::draw_all(stage.path(), &done.plots)?;
    stage.commit()?;
    crate::say!(
        "{:<25} {:<11} {:<15} {:>8}  {:>11}  witness",
        "property",
        "group",
        "status",
        "checked",
        "worst margin"
    );
    for p in &done.report.properties {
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
    let any = |s: Status| done.report.properties.iter().any(|p| p.status == s);
    Ok(if any(Status::Falsified) {
        Outcome::Fails
    } else if any(Status::NotChecked) || any(Status::Inconclusive) {
        Outcome::Undecided
    } else {
        Outcome::Success
    })
}

/// `--time-limit` of certify and compare: positive seconds, at most a week.
pub fn check_time_limit(t: f64) -> Result<()> {
    if !(t.is_finite() && t > 0.0 && t <= MAX_TIME_LIMIT) {
        return Err(CorralError::invalid(
            "--time-limit",
            t,
            format!("must be a positive number of seconds, at most {MAX_TIME_LIMIT} (a week)"),
        ));
    }
    Ok(())
}
