//! Shards: `certify --shard K/N` does a deterministic 1/N part of a certification — the
//! campaign's runs whose index k has k mod N = K − 1, and of the claims not decided by the
//! runs (the equilibrium search of region_convergence, then potential_properties,
//! pair_cancellation, lyapunov_identity, lyapunov_decrease and continuity, in that order)
//! those whose position j has j mod N = K − 1 — and writes `shard.json`. `corral merge`
//! reads the N shards and writes the report the whole certification writes: every claim
//! decided by the runs is decided again from the merged runs (its witnesses re-simulated),
//! the other claims are taken from the shard that searched them with their files.
//!
//! Nothing is assigned by timing: a run's initial condition and its record depend only on
//! the inputs, the seed and its index, and each claim's search only on the inputs and its
//! own seed stream. When no time limit cut a search, the merged report.json is byte for byte
//! the unsharded one, for any N.

use super::campaign::records::{check_parts, check_records_checksum, records_checksum, same_part, Runs, Shard};
use super::campaign::runs::{finish, verify};
use crate::certify::claims::region::{region_report, search_equilibria, EquilibriumPart};
use crate::certify::context::{inputs_checksum, Context, Plan, RunSettings};
use crate::certify::progress::Progress;
use crate::certify::property::{Property, PARTS};
use crate::certify::registry;
use crate::certify::report::report::Report;
use crate::certify::report::verdict::ClaimReport;
use crate::certify::report::witness::{options, Draw, WitnessPlot};
use crate::certify::run::assemble;
use crate::certify::spec::PropertySpec;
use crate::error::{CorralError, Result};
use crate::model::Model;
use crate::models::BuiltinModel;
use crate::scenario::{Overrides, Scenario};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The name of a shard's file in its output directory.
pub const SHARD_FILE: &str = "shard.json";

/// The format tag of shard.json.
pub const SHARD_FORMAT: &str = "corral-shard/1";

/// shard.json: one shard's part of a certification, with everything `corral merge` needs
/// to check that the shards belong together and to rebuild the scenario.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardFile {
    /// "corral-shard/1"
    pub format: String,
    /// corral version that wrote it
    pub corral_version: String,
    /// K/N
    pub shard: Shard,
    /// the checksum of the inputs ([`Report::inputs`])
    pub inputs: String,
    /// the scenario file's text (validated and serialised)
    pub scenario_source: String,
    /// controller, potentials, collision pairs
    pub options: BTreeMap<String, String>,
    /// the property spec, in full
    pub spec: PropertySpec,
    /// seed
    pub seed: u64,
    /// evaluations per claim
    pub budget: usize,
    /// wall-clock seconds per claim
    pub time_limit: f64,
    /// the shard's runs (None when no claim that reads runs is searched)
    pub runs: Option<Runs>,
    /// their checksum ([`records_checksum`]), when there are runs
    #[serde(default)]
    pub records_checksum: Option<String>,
    /// the reports of the claims this shard searched
    pub claims: Vec<ClaimReport>,
    /// region_convergence's equilibrium search, when this shard searched it
    pub equilibria: Option<EquilibriumPart>,
    /// whether SIGINT/SIGTERM stopped the shard (`--resume` continues it)
    pub interrupted: bool,
}

/// Certify shard `shard` of `s` into `run.out`: its runs and its claims, written as
/// shard.json beside the witnesses the claims found; `earlier` (the shard.json of an
/// interrupted run of the same shard) is continued. The runs continue `plan.earlier_runs`
/// (from `earlier`'s or a checkpoint's) and keep a checkpoint where `plan.checkpoint` says.
pub fn certify_shard<M: Model>(
    s: &Scenario<M>,
    spec: &PropertySpec,
    run: &RunSettings,
    progress: Progress,
    shard: Shard,
    earlier: Option<&ShardFile>,
    plan: Plan,
) -> Result<(ShardFile, Vec<WitnessPlot<M>>)> {
    crate::io::ensure_dir(&run.out)?;
    // the settings actually used, in the spec every witness embeds
    let spec = &spec.with_settings(run.seed, run.budget, run.time_limit);
    let inputs = inputs_checksum(s, spec, run)?;
    crate::certify::campaign::tube::settings_of(s, spec)?;
    if let Some(e) = earlier {
        same_part(SHARD_FILE, &e.inputs, e.shard, &inputs, shard)?;
    }
    let plan = Plan { shard: Some(shard), ..plan };
    let ctx = Context::new(s, spec, run, progress).planned(plan);
    let runs = Property::ALL.iter().any(|&p| p.reads_runs() && !spec.skips(p)).then(|| ctx.campaign().clone());
    if let Some(f) = runs.as_ref().and_then(|r| r.failure.clone()) {
        return Err(f.into());
    }
    let mut claims: Vec<ClaimReport> = Vec::new();
    let mut equilibria = None;
    for (j, &p) in PARTS.iter().enumerate() {
        if !shard.owns(j) || spec.skips(p) || crate::certify::run::user_law_skips(s, p).is_some() {
            continue;
        }
        if let Some(done) = earlier.and_then(|e| {
            if p == Property::RegionConvergence {
                e.equilibria.clone().map(Err)
            } else {
                e.claims.iter().find(|c| c.name == p).cloned().map(Ok)
            }
        }) {
            match done {
                Ok(c) => claims.push(c),
                Err(q) => equilibria = Some(q),
            }
            continue;
        }
        if crate::interrupt::requested() {
            break;
        }
        if p == Property::RegionConvergence {
            let q = search_equilibria(&ctx)?;
            if !crate::interrupt::requested() {
                equilibria = Some(q);
            }
        } else {
            let c = registry::search(p, &ctx)?;
            if !crate::interrupt::requested() {
                claims.push(c);
            }
        }
    }
    let file = ShardFile {
        format: SHARD_FORMAT.into(),
        corral_version: env!("CARGO_PKG_VERSION").into(),
        shard,
        inputs,
        scenario_source: s.to_toml()?,
        options: options(s),
        spec: spec.clone(),
        seed: run.seed,
        budget: run.budget,
        time_limit: run.time_limit,
        records_checksum: runs.as_ref().map(records_checksum),
        runs,
        claims,
        equilibria,
        interrupted: crate::interrupt::requested(),
    };
    crate::io::write_json(&run.out.join(SHARD_FILE), &file)?;
    Ok((file, ctx.plots.into_inner().unwrap_or_else(|e| e.into_inner())))
}

/// Read a shard directory's shard.json.
pub fn read_shard(dir: &Path) -> Result<ShardFile> {
    let path = dir.join(SHARD_FILE);
    if !path.is_file() {
        return Err(CorralError::invalid("shard", dir.display(), "holds no shard.json of a `certify --shard` run"));
    }
    let text = crate::io::read_text(&path)?;
    let f: ShardFile = crate::io::from_json(&text, &path.display().to_string())?;
    if f.format != SHARD_FORMAT {
        return Err(CorralError::invalid(
            format!("{}: format", path.display()),
            format!("\"{}\"", f.format),
            format!("must be \"{SHARD_FORMAT}\""),
        ));
    }
    Ok(f)
}

/// The files of a claim's report (its witness and its classes' witnesses, each with its
/// figure, and its other figures), relative to the output directory.
pub fn files_of(c: &ClaimReport) -> Vec<String> {
    let mut files = c.figures.clone();
    if let Some(t) = c.proof.as_ref().and_then(|p| p.tube.as_ref()) {
        files.push(t.file.clone());
    }
    // the claim's witness and the witness of each class of violations, each with its figure
    let witnesses = c.witness.iter().chain(c.outcomes.iter().filter_map(|o| o.witness.as_ref()));
    for w in witnesses {
        if !files.contains(w) {
            files.push(w.clone());
            files.push(Path::new(w).with_extension("png").display().to_string());
        }
    }
    files
}

/// Check that `shards` are the N parts of one certification: one version, one set of
/// inputs, every K of 1..=N once, nothing interrupted, every run in its own shard.
pub fn check_shards(shards: &[(PathBuf, ShardFile)]) -> Result<()> {
    let parts: Vec<(&Path, Shard)> = shards.iter().map(|(d, f)| (d.as_path(), f.shard)).collect();
    check_parts(SHARD_FILE, &parts)?;
    let (dir0, first) = &shards[0];
    for (dir, f) in shards {
        let here = |field: &str| format!("{}/shard.json {field}", dir.display());
        let differs = |field: &str, was: String, now: String| {
            Err(CorralError::invalid(
                here(field),
                now,
                format!(
                    "differs from {}/shard.json's {was}: the shards are not parts of one certification",
                    dir0.display()
                ),
            ))
        };
        if f.corral_version != first.corral_version {
            return differs("corral_version", first.corral_version.clone(), f.corral_version.clone());
        }
        if f.scenario_source != first.scenario_source || f.options != first.options {
            return differs("scenario_source", "scenario".into(), "another scenario or options".into());
        }
        // the settings first: the spec embeds them too, and a different seed is the reason to name
        for (field, was, now) in [
            ("seed", first.seed.to_string(), f.seed.to_string()),
            ("budget", first.budget.to_string(), f.budget.to_string()),
            ("time_limit", first.time_limit.to_string(), f.time_limit.to_string()),
        ] {
            if was != now {
                return differs(field, was, now);
            }
        }
        if f.spec != first.spec {
            return differs("spec", "property spec".into(), "another property spec".into());
        }
        if f.inputs != first.inputs {
            return differs("inputs", first.inputs.clone(), f.inputs.clone());
        }
        if f.interrupted {
            return Err(CorralError::invalid(
                here("interrupted"),
                "true",
                "the shard was interrupted: complete it with `certify --shard K/N --resume DIR` first",
            ));
        }
        if let Some(r) = &f.runs {
            check_records_checksum(r, f.records_checksum.as_deref().unwrap_or(""), &here("records_checksum"))?;
            r.check(&here("runs"), f.spec.sampled_runs(), f.shard)?;
        }
    }
    Ok(())
}

/// Merge the shard directories `dirs` into `out`: report.json, report.md, campaign.json,
/// the witnesses and figures, all-or-nothing. Only named models (a scenario file's
/// `dynamics.model`) can be merged: the scenario is rebuilt from the shards' text.
/// Returns the report and how many of the shards' runs merge simulated again to check them
/// ([`super::campaign::runs::verify`]).
pub fn merge(dirs: &[PathBuf], out: &Path, progress: Progress, draw: Draw<BuiltinModel>) -> Result<(Report, usize)> {
    crate::io::staging::refuse_out_among(out, dirs)?;
    let mut shards = Vec::new();
    for d in dirs {
        shards.push((d.clone(), read_shard(d)?));
    }
    check_shards(&shards)?;
    shards.sort_by_key(|(_, f)| f.shard.index);
    let first = &shards[0].1;
    first.spec.validate()?;
    let ov = Overrides {
        controller: first.options.get("controller").cloned(),
        potentials: first.options.get("potentials").cloned(),
        collision_pairs: first.options.get("collision_pairs").cloned(),
    };
    let s = Scenario::parse(&first.scenario_source, &ov)?;
    let spec = first.spec.clone();
    crate::certify::campaign::tube::settings_of(&s, &spec)?;
    let stage = crate::io::staging::Staging::new(out, "merge", &["counterexamples"])?;
    let run = RunSettings {
        seed: first.seed,
        budget: first.budget,
        time_limit: first.time_limit,
        out: stage.path().to_path_buf(),
    };
    let inputs = inputs_checksum(&s, &spec, &run)?;
    if inputs != first.inputs {
        return Err(CorralError::invalid(
            "shard.json inputs",
            format!("\"{}\"", first.inputs),
            format!("does not match the embedded scenario and spec (\"{inputs}\"): the shard files were altered"),
        ));
    }
    let mut ctx = Context::new(&s, &spec, &run, progress);
    let mut resimulated = 0;
    if shards.iter().all(|(_, f)| f.runs.is_some()) {
        let mut runs = Runs {
            records: Vec::new(),
            undrawn: Vec::new(),
            planned: spec.sampled_runs() + 1,
            cut: false,
            sequential: None,
            failure: None,
        };
        for (dir, f) in &shards {
            let r = f.runs.as_ref().expect("checked above");
            // the runs are evidence: re-derived in part before anything rests on them
            resimulated += verify(r, &s, &spec, first.seed, &format!("{}/{SHARD_FILE} runs", dir.display()))?;
            runs.records.extend(r.records.iter().cloned());
            runs.undrawn.extend(r.undrawn.iter().copied());
            runs.cut |= r.cut;
        }
        runs.records.sort_by_key(|r| r.index);
        runs.undrawn.sort_unstable();
        finish(&mut runs, &spec);
        ctx = ctx.with_runs(runs);
    }
    let owner = |p: Property| -> Option<&(PathBuf, ShardFile)> {
        let j = PARTS.iter().position(|&q| q == p)?;
        shards.iter().find(|(_, f)| f.shard.owns(j))
    };
    let mut props = Vec::new();
    for &p in Property::ALL {
        let c = if spec.skips(p) {
            ClaimReport::not_applicable(p, "skipped by the property spec")
        } else if let Some(why) = crate::certify::run::user_law_skips(&s, p) {
            ClaimReport::not_applicable(p, why)
        } else if p == Property::RegionConvergence {
            let (dir, f) = owner(p).expect("every part has an owner");
            let part = f.equilibria.as_ref().ok_or_else(|| {
                CorralError::invalid(
                    format!("{}/shard.json equilibria", dir.display()),
                    "null",
                    "the shard that owns region_convergence's equilibrium search has none",
                )
            })?;
            if let Some((w, _)) = &part.witness {
                let png = Path::new(w).with_extension("png").display().to_string();
                let field = format!("{}/shard.json equilibria.witness", dir.display());
                crate::io::staging::carry(&[w.clone(), png], dir, stage.path(), &field)?;
            }
            registry::on_the_loop(p, &ctx, region_report(&ctx, part))
        } else if p.reads_runs() {
            registry::search(p, &ctx)?
        } else {
            let (dir, f) = owner(p).expect("every part has an owner");
            let c = f.claims.iter().find(|c| c.name == p).cloned().ok_or_else(|| {
                CorralError::invalid(
                    format!("{}/shard.json claims", dir.display()),
                    p.name(),
                    "is missing: the shard that owns it did not search it",
                )
            })?;
            let field = format!("{}/shard.json {}.witness", dir.display(), p.name());
            crate::io::staging::carry(&files_of(&c), dir, stage.path(), &field)?;
            c
        };
        props.push(c);
    }
    let done = assemble(ctx, props, inputs)?;
    // a merge is all or nothing: interrupted, it writes nothing (its claims would be cut)
    if crate::interrupt::requested() {
        return Err(CorralError::Interrupted { what: format!("the merge into {} wrote nothing", out.display()) });
    }
    draw(stage.path(), &done.plots)?;
    if crate::interrupt::requested() {
        return Err(CorralError::Interrupted { what: format!("the merge into {} wrote nothing", out.display()) });
    }
    stage.commit()?;
    Ok((done.report, resimulated))
}
