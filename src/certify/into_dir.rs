//! A certification into an output directory, as `corral certify` and the Python binding run
//! it: the overrides checked, every file staged and moved into place together
//! ([`crate::io::staging`]), an interrupted run resumed. The witness figures are drawn by
//! the caller's [`Draw`] (`corral::figures::witness::draw_all`) into the staging
//! directory, so that they land with the rest.

use super::campaign::checkpoint::{Checkpoint, CHECKPOINT_FILE};
use super::campaign::records::{Runs, Shard};
use super::context::{inputs_checksum, Plan, RunSettings};
use super::progress::Progress;
use super::report::report::Report;
use super::report::verdict::ClaimReport;
use super::report::witness::{Draw, WitnessPlot};
use super::run::{certify_planned, CAMPAIGN_FILE};
use super::shard::{certify_shard, files_of, read_shard, ShardFile, SHARD_FILE};
use super::spec::{PropertySpec, MAX_BUDGET, MAX_COUNT, MAX_TIME_LIMIT};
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
        if n > MAX_COUNT {
            return Err(CorralError::invalid("--runs", n, format!("must be at most {}", MAX_COUNT)));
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
    super::campaign::checkpoint::checkpoint_every()?;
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

/// A certification to run into a directory: the scenario, the property spec, what the
/// command line sets over them, and the directory.
#[derive(Debug)]
pub struct Job<'a, M: Model> {
    /// the scenario
    pub scenario: &'a Scenario<M>,
    /// the property spec
    pub spec: &'a PropertySpec,
    /// the command line's settings over the spec
    pub overrides: &'a Overrides,
    /// the output directory
    pub out: &'a Path,
}

impl<M: Model> Clone for Job<'_, M> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<M: Model> Copy for Job<'_, M> {}

/// What both kinds of run into a directory share before they start: the overrides checked
/// and applied, the inputs' checksum, and where the campaign keeps its checkpoint.
struct Start {
    spec: PropertySpec,
    inputs: String,
    checkpoint: std::path::PathBuf,
}

impl Start {
    fn new<M: Model>(s: &Scenario<M>, spec: &PropertySpec, ov: &Overrides, out: &Path) -> Result<Start> {
        check(ov)?;
        // what a run reads back from, or writes straight into, its directory: never through
        // a symbolic link
        for name in ["report.json", CAMPAIGN_FILE, CHECKPOINT_FILE, SHARD_FILE, "counterexamples"] {
            crate::io::staging::no_link(out, Path::new(name))?;
        }
        let spec = apply(spec, ov)?;
        // a tube the loop cannot have is refused before anything is written
        crate::certify::campaign::tube::settings_of(s, &spec)?;
        let inputs = inputs_checksum(s, &spec, &settings(&spec, ov, out))?;
        Ok(Start { spec, inputs, checkpoint: out.join(CHECKPOINT_FILE) })
    }
    /// The runs a killed run's checkpoint kept, if `dir` has one.
    fn checkpointed(&self, dir: &Path, shard: Shard) -> Result<Option<Runs>> {
        Checkpoint::read(dir, &self.inputs, shard, self.spec.sampled_runs())
    }
    /// The runs an interrupted run left are evidence: re-derived in part before they are
    /// continued ([`super::campaign::runs::verify`]).
    fn verify<M: Model>(
        &self,
        s: &Scenario<M>,
        spec: &PropertySpec,
        ov: &Overrides,
        runs: Option<&Runs>,
    ) -> Result<()> {
        if let Some(r) = runs {
            super::campaign::runs::verify(r, s, spec, ov.seed.unwrap_or(spec.seed), "--resume: runs")?;
        }
        Ok(())
    }

    /// An interrupted run commits nothing over a finished result: when `out/file` (report.json
    /// or shard.json) records a run that finished, the interrupted one's checkpoint is
    /// removed and it ends with [`CorralError::Interrupted`], the finished result in place.
    fn keep_finished(&self, out: &Path, file: &str) -> Result<()> {
        let finished = crate::io::read_text(&out.join(file))
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .is_some_and(|v| v.get("interrupted") == Some(&serde_json::Value::Bool(false)));
        if !finished {
            return Ok(());
        }
        let _ = std::fs::remove_file(&self.checkpoint);
        Err(CorralError::Interrupted {
            what: format!("{} holds a finished run, which is kept: nothing was written", out.display()),
        })
    }

    /// Draw the figures into the staging directory, commit it, then remove the checkpoint
    /// the committed outputs stand in for.
    fn finish<M: Model>(
        &self,
        stage: crate::io::staging::Staging,
        plots: &[WitnessPlot<M>],
        draw: Draw<M>,
    ) -> Result<()> {
        draw(stage.path(), plots)?;
        stage.commit()?;
        match std::fs::remove_file(&self.checkpoint) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(CorralError::io(&self.checkpoint, e)),
            _ => Ok(()),
        }
    }
}

/// Certify `s` against `spec` into `out`: report.json, report.md, the witnesses and their
/// figures and manifest.json land together or not at all; witnesses of an earlier run that
/// this one does not find again are removed. With `resume`, the interrupted run in `out`
/// is continued ([`super::run::certify_planned`]).
pub fn into_dir<M: Model>(job: &Job<M>, progress: Progress, draw: Draw<M>) -> Result<Report> {
    let Job { scenario: s, spec, overrides: ov, out } = *job;
    let start = Start::new(s, spec, ov, out)?;
    let spec = &start.spec;
    // what an earlier run left: the report of an interrupted run (its finished claims, its
    // runs in campaign.json), or only the checkpoint of a killed one
    let (earlier, earlier_runs) = if !ov.resume {
        (None, None)
    } else if out.join("report.json").is_file() || !start.checkpoint.is_file() {
        let e = interrupted_report(out)?;
        let path = out.join(CAMPAIGN_FILE);
        let runs = if path.is_file() {
            let r: Runs = crate::io::from_json(&crate::io::read_text(&path)?, &path.display().to_string())?;
            r.check(CAMPAIGN_FILE, spec.sampled_runs(), Shard::WHOLE)?;
            Some(r)
        } else {
            start.checkpointed(out, Shard::WHOLE)?
        };
        (Some(e), runs)
    } else {
        (None, start.checkpointed(out, Shard::WHOLE)?)
    };
    start.verify(s, spec, ov, earlier_runs.as_ref())?;
    let stage = crate::io::staging::Staging::new(out, "certify", &["counterexamples"])?;
    if let Some(e) = &earlier {
        carry_finished(e, spec, out, stage.path())?;
    }
    let run = settings(spec, ov, stage.path());
    let plan = Plan { shard: None, earlier_runs, checkpoint: Some(start.checkpoint.clone()) };
    let done = certify_planned(s, spec, &run, progress, earlier.as_ref(), plan)?;
    if done.report.interrupted {
        start.keep_finished(out, "report.json")?;
    }
    start.finish(stage, &done.plots, draw)?;
    Ok(done.report)
}

/// Certify shard `shard` of `s` into `out` (shard.json, the witnesses of its claims and
/// their figures, all-or-nothing); with `ov.resume`, the interrupted shard in `out` is
/// continued.
pub fn shard_into_dir<M: Model>(job: &Job<M>, shard: Shard, progress: Progress, draw: Draw<M>) -> Result<ShardFile> {
    let Job { scenario: s, spec, overrides: ov, out } = *job;
    let start = Start::new(s, spec, ov, out)?;
    let spec = &start.spec;
    let (earlier, earlier_runs) = if !ov.resume {
        (None, None)
    } else if out.join(SHARD_FILE).is_file() || !start.checkpoint.is_file() {
        let e = read_shard(out)?;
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
            None => start.checkpointed(out, shard)?,
        };
        (Some(e), runs)
    } else {
        (None, start.checkpointed(out, shard)?)
    };
    start.verify(s, spec, ov, earlier_runs.as_ref())?;
    let stage = crate::io::staging::Staging::new(out, "certify --shard", &["counterexamples"])?;
    if let Some(e) = &earlier {
        // the files of the claims it finished
        for c in &e.claims {
            let field = format!("--resume: shard.json {}.witness", c.name.name());
            crate::io::staging::carry(&files_of(c), out, stage.path(), &field)?;
        }
        if let Some((w, _)) = e.equilibria.as_ref().and_then(|q| q.witness.as_ref()) {
            let png = Path::new(w).with_extension("png").display().to_string();
            crate::io::staging::carry(&[w.clone(), png], out, stage.path(), "--resume: shard.json equilibria.witness")?;
        }
    }
    let run = settings(spec, ov, stage.path());
    let plan = Plan { shard: Some(shard), earlier_runs, checkpoint: Some(start.checkpoint.clone()) };
    let (file, plots) = certify_shard(s, spec, &run, progress, shard, earlier.as_ref(), plan)?;
    if file.interrupted {
        start.keep_finished(out, SHARD_FILE)?;
    }
    start.finish(stage, &plots, draw)?;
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
fn carry_finished(earlier: &Report, spec: &PropertySpec, dir: &Path, stage: &Path) -> Result<()> {
    let again = |c: &ClaimReport| crate::certify::campaign::tube::searched_again(spec, c.name);
    for c in earlier.properties.iter().filter(|c| !c.interrupted && !again(c)) {
        let field = format!("--resume: {}.witness", c.name.name());
        crate::io::staging::carry(&files_of(c), dir, stage, &field)?;
    }
    Ok(())
}
