//! `corral certify`: search every claim; write DIR/report.json, DIR/report.md and
//! DIR/counterexamples/*.json with their figures.

use crate::args::ScenarioArgs;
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
    let earlier = if resume { Some(interrupted_report(out)?) } else { None };
    let stage = corral::io::staging::Staging::new(out, "certify", &["counterexamples"])?;
    if let Some(e) = &earlier {
        carry_finished(e, out, stage.path())?;
    }
    let run = RunSettings {
        seed: seed.unwrap_or(spec.seed),
        budget: budget.unwrap_or(spec.budget),
        time_limit: time_limit.unwrap_or(spec.time_limit),
        out: stage.path().to_path_buf(),
    };
    let pb = crate::progress::Progress::new();
    let progress = |name: &str, done: usize, total: usize| {
        // what each search counts: simulated runs, equilibrium-search starts, evaluations
        // of the crossing's one-sided limits, sampled states
        let unit = match name {
            "trajectories" => "runs",
            "equilibria" => "starts",
            "continuity" => "evaluations",
            _ => "states",
        };
        pb.count(&format!("certify {name}"), done, total, unit);
    };
    let done = certify::certify_resumed(&s, &spec, &run, &progress, earlier.as_ref())?;
    pb.finish();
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

/// The report of the interrupted run in `dir`, for `--resume DIR`.
fn interrupted_report(dir: &Path) -> Result<certify::Report> {
    let path = dir.join("report.json");
    if !path.is_file() {
        return Err(CorralError::invalid(
            "--resume",
            dir.display(),
            "holds no report.json of an interrupted certify run",
        ));
    }
    let text = corral::io::read_text(&path)?;
    let report: certify::Report = corral::io::from_json(&text, &path.display().to_string())?;
    if !report.interrupted {
        return Err(CorralError::invalid(
            "--resume: report.json interrupted",
            "false",
            "the run in this directory finished: there is nothing to resume",
        ));
    }
    Ok(report)
}

/// Copy the files of the claims `earlier` finished (their witnesses, the witnesses' figures
/// and their other figures) from `dir` into the staging directory, so that the resumed run
/// lists them as its own.
fn carry_finished(earlier: &certify::Report, dir: &Path, stage: &Path) -> Result<()> {
    for c in earlier.properties.iter().filter(|c| !c.interrupted) {
        let mut files: Vec<String> = c.figures.clone();
        if let Some(w) = &c.witness {
            files.push(w.clone());
            files.push(Path::new(w).with_extension("png").display().to_string());
        }
        for f in files {
            let from = dir.join(&f);
            if !from.is_file() {
                if c.witness.as_deref() == Some(f.as_str()) {
                    return Err(CorralError::invalid(
                        format!("--resume: {}.witness", c.name.name()),
                        f,
                        "is missing from the directory: the finished claims cannot be carried over",
                    ));
                }
                continue;
            }
            let to = stage.join(&f);
            if let Some(parent) = to.parent() {
                corral::io::ensure_dir(parent)?;
            }
            std::fs::copy(&from, &to).map_err(|e| CorralError::io(&to, e))?;
        }
    }
    Ok(())
}
