//! A certification into an output directory, as `corral certify` and the Python binding run
//! it: the overrides checked, every file staged and moved into place together
//! ([`crate::io::staging`]), an interrupted run resumed.

use super::spec::{PropertySpec, MAX_BUDGET, MAX_TIME_LIMIT};
use super::{Progress, Report, RunSettings};
use crate::error::{CorralError, Result};
use crate::model::Model;
use crate::scenario::Scenario;
use std::path::Path;

/// What the command line (or a caller) sets over the spec.
#[derive(Debug, Clone, Default)]
pub struct Overrides {
    /// evaluations per claim
    pub budget: Option<usize>,
    /// seed
    pub seed: Option<u64>,
    /// wall-clock seconds per claim
    pub time_limit: Option<f64>,
    /// continue the interrupted run in the output directory
    pub resume: bool,
    /// the campaign's sampled runs (`--runs`, over `campaign.runs`)
    pub runs: Option<usize>,
}

/// The spec with the overrides that change it (`--runs`) applied, checked.
pub fn apply(spec: &PropertySpec, ov: &Overrides) -> Result<PropertySpec> {
    let mut spec = spec.clone();
    if let Some(n) = ov.runs {
        if n > super::spec::MAX_COUNT {
            return Err(CorralError::invalid("--runs", n, format!("must be at most {}", super::spec::MAX_COUNT)));
        }
        spec.campaign.runs = Some(n);
    }
    Ok(spec)
}

fn check(ov: &Overrides) -> Result<()> {
    if let Some(t) = ov.time_limit {
        check_time_limit(t)?;
    }
    if let Some(b) = ov.budget {
        if b == 0 || b > MAX_BUDGET {
            return Err(CorralError::invalid("--budget", b, format!("must be from 1 to {MAX_BUDGET} evaluations")));
        }
    }
    Ok(())
}

/// Certify `s` against `spec` into `out`: report.json, report.md, the witnesses and their
/// figures and manifest.json land together or not at all; witnesses of an earlier run that
/// this one does not find again are removed. With `resume`, the interrupted run in `out`
/// is continued ([`super::certify_resumed`]).
pub fn into_dir<M: Model>(
    s: &Scenario<M>,
    spec: &PropertySpec,
    ov: &Overrides,
    out: &Path,
    progress: Progress,
) -> Result<Report> {
    check(ov)?;
    let spec = &apply(spec, ov)?;
    let earlier = if ov.resume { Some(interrupted_report(out)?) } else { None };
    // the campaign's runs the interrupted run finished
    let earlier_runs = match &earlier {
        Some(_) if out.join(super::CAMPAIGN_FILE).is_file() => {
            let path = out.join(super::CAMPAIGN_FILE);
            let runs: super::campaign::Runs =
                crate::io::from_json(&crate::io::read_text(&path)?, &path.display().to_string())?;
            Some(runs)
        }
        _ => None,
    };
    let stage = crate::io::staging::Staging::new(out, "certify", &["counterexamples"])?;
    if let Some(e) = &earlier {
        carry_finished(e, out, stage.path())?;
    }
    let run = RunSettings {
        seed: ov.seed.unwrap_or(spec.seed),
        budget: ov.budget.unwrap_or(spec.budget),
        time_limit: ov.time_limit.unwrap_or(spec.time_limit),
        out: stage.path().to_path_buf(),
    };
    let plan = super::Plan { shard: None, earlier_runs };
    let done = super::certify_planned(s, spec, &run, progress, earlier.as_ref(), plan)?;
    crate::figures::witness::draw_all(stage.path(), &done.plots)?;
    stage.commit()?;
    Ok(done.report)
}

/// Certify shard `shard` of `s` into `out` (shard.json, the witnesses of its claims and
/// their figures, all-or-nothing); with `ov.resume`, the interrupted shard in `out` is
/// continued.
pub fn shard_into_dir<M: Model>(
    s: &Scenario<M>,
    spec: &PropertySpec,
    ov: &Overrides,
    shard: super::campaign::Shard,
    out: &Path,
    progress: Progress,
) -> Result<super::shard::ShardFile> {
    check(ov)?;
    let spec = &apply(spec, ov)?;
    let earlier = if ov.resume {
        let e = super::shard::read_shard(out)?;
        if !e.interrupted {
            return Err(CorralError::invalid(
                "--resume: shard.json interrupted",
                "false",
                "the shard in this directory finished: there is nothing to resume",
            ));
        }
        Some(e)
    } else {
        None
    };
    let stage = crate::io::staging::Staging::new(out, "certify --shard", &["counterexamples"])?;
    if let Some(e) = &earlier {
        // the files of the claims it finished
        let mut files: Vec<String> = Vec::new();
        for c in &e.claims {
            files.extend(c.figures.iter().cloned());
            if let Some(w) = &c.witness {
                files.push(w.clone());
                files.push(Path::new(w).with_extension("png").display().to_string());
            }
        }
        if let Some((w, _)) = e.equilibria.as_ref().and_then(|q| q.witness.as_ref()) {
            files.push(w.clone());
            files.push(Path::new(w).with_extension("png").display().to_string());
        }
        for f in files {
            let (from, to) = (out.join(&f), stage.path().join(&f));
            if from.is_file() {
                if let Some(parent) = to.parent() {
                    crate::io::ensure_dir(parent)?;
                }
                std::fs::copy(&from, &to).map_err(|e| CorralError::io(&to, e))?;
            }
        }
    }
    let run = RunSettings {
        seed: ov.seed.unwrap_or(spec.seed),
        budget: ov.budget.unwrap_or(spec.budget),
        time_limit: ov.time_limit.unwrap_or(spec.time_limit),
        out: stage.path().to_path_buf(),
    };
    let (file, plots) = super::shard::certify_shard(s, spec, &run, progress, shard, earlier.as_ref())?;
    crate::figures::witness::draw_all(stage.path(), &plots)?;
    stage.commit()?;
    Ok(file)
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
fn interrupted_report(dir: &Path) -> Result<Report> {
    let path = dir.join("report.json");
    if !path.is_file() {
        return Err(CorralError::invalid(
            "--resume",
            dir.display(),
            "holds no report.json of an interrupted certify run",
        ));
    }
    let text = crate::io::read_text(&path)?;
    let report: Report = crate::io::from_json(&text, &path.display().to_string())?;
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
fn carry_finished(earlier: &Report, dir: &Path, stage: &Path) -> Result<()> {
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
                crate::io::ensure_dir(parent)?;
            }
            std::fs::copy(&from, &to).map_err(|e| CorralError::io(&to, e))?;
        }
    }
    Ok(())
}
