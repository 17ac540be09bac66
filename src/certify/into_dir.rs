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

/// The run's settings: the spec's, with the overrides over them, writing into `out`.
fn settings(spec: &PropertySpec, ov: &Overrides, out: &Path) -> RunSettings {
    RunSettings {
        seed: ov.seed.unwrap_or(spec.seed),
        budget: ov.budget.unwrap_or(spec.budget),
        time_limit: ov.time_limit.unwrap_or(spec.time_limit),
        out: out.to_path_buf(),
    }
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
    let settings = |out: &Path| settings(spec, ov, out);
    let inputs = super::inputs_checksum(s, spec, &settings(out))?;
    let checkpoint = out.join(super::campaign::CHECKPOINT_FILE);
    // what an earlier run left: the report of an interrupted run (its finished claims, its
    // runs in campaign.json), or only the checkpoint of a killed one
    let (earlier, earlier_runs) = if !ov.resume {
        (None, None)
    } else if out.join("report.json").is_file() || !checkpoint.is_file() {
        let e = interrupted_report(out)?;
        let path = out.join(super::CAMPAIGN_FILE);
        let runs = if path.is_file() {
            let r: super::campaign::Runs =
                crate::io::from_json(&crate::io::read_text(&path)?, &path.display().to_string())?;
            r.check(super::CAMPAIGN_FILE, spec.sampled_runs(), super::campaign::Shard::WHOLE)?;
            Some(r)
        } else {
            super::campaign::Checkpoint::read(out, &inputs, super::campaign::Shard::WHOLE, spec.sampled_runs())?
        };
        (Some(e), runs)
    } else {
        (None, super::campaign::Checkpoint::read(out, &inputs, super::campaign::Shard::WHOLE, spec.sampled_runs())?)
    };
    let stage = crate::io::staging::Staging::new(out, "certify", &["counterexamples"])?;
    if let Some(e) = &earlier {
        carry_finished(e, out, stage.path())?;
    }
    let run = settings(stage.path());
    let plan = super::Plan { shard: None, earlier_runs, checkpoint: Some(checkpoint.clone()) };
    let done = super::certify_planned(s, spec, &run, progress, earlier.as_ref(), plan)?;
    crate::figures::witness::draw_all(stage.path(), &done.plots)?;
    stage.commit()?;
    remove_checkpoint(&checkpoint)?;
    Ok(done.report)
}

/// Remove a campaign's checkpoint once the outputs it stood in for are in place.
fn remove_checkpoint(path: &Path) -> Result<()> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(CorralError::io(path, e)),
        _ => Ok(()),
    }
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
    let settings = |out: &Path| settings(spec, ov, out);
    let inputs = super::inputs_checksum(s, spec, &settings(out))?;
    let checkpoint = out.join(super::campaign::CHECKPOINT_FILE);
    let (earlier, earlier_runs) = if !ov.resume {
        (None, None)
    } else if out.join(super::shard::SHARD_FILE).is_file() || !checkpoint.is_file() {
        let e = super::shard::read_shard(out)?;
        if !e.interrupted {
            return Err(CorralError::invalid(
                "--resume: shard.json interrupted",
                "false",
                "the shard in this directory finished: there is nothing to resume",
            ));
        }
        let runs = match e.runs.clone() {
            Some(r) => {
                r.check("--resume: shard.json runs", spec.sampled_runs(), shard)?;
                Some(r)
            }
            None => super::campaign::Checkpoint::read(out, &inputs, shard, spec.sampled_runs())?,
        };
        (Some(e), runs)
    } else {
        (None, super::campaign::Checkpoint::read(out, &inputs, shard, spec.sampled_runs())?)
    };
    let stage = crate::io::staging::Staging::new(out, "certify --shard", &["counterexamples"])?;
    if let Some(e) = &earlier {
        // the files of the claims it finished
        for c in &e.claims {
            let field = format!("--resume: shard.json {}.witness", c.name.name());
            crate::io::staging::carry(&super::shard::files_of(c), out, stage.path(), &field, c.witness.as_deref())?;
        }
        if let Some((w, _)) = e.equilibria.as_ref().and_then(|q| q.witness.as_ref()) {
            let png = Path::new(w).with_extension("png").display().to_string();
            crate::io::staging::carry(
                &[w.clone(), png],
                out,
                stage.path(),
                "--resume: shard.json equilibria.witness",
                Some(w),
            )?;
        }
    }
    let run = settings(stage.path());
    let plan = super::Plan { shard: Some(shard), earlier_runs, checkpoint: Some(checkpoint.clone()) };
    let (file, plots) = super::shard::certify_shard_planned(s, spec, &run, progress, shard, earlier.as_ref(), plan)?;
    crate::figures::witness::draw_all(stage.path(), &plots)?;
    stage.commit()?;
    remove_checkpoint(&checkpoint)?;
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
            "holds no report.json of an interrupted certify run, nor the campaign.checkpoint.json of a killed one",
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
        let field = format!("--resume: {}.witness", c.name.name());
        crate::io::staging::carry(&super::shard::files_of(c), dir, stage, &field, c.witness.as_deref())?;
    }
    Ok(())
}
