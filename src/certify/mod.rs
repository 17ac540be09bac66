//! The certificate checker: for each claim either a counterexample that replays, or an
//! exact statement of what was searched and found nothing.
//!
//! [`certify`] runs every [`Property`] of the registry in [`property`]; each claim's file
//! holds its search and its replay: [`potentials`], [`pointwise`] (sampling, then
//! sequential convex programming with Clarabel subproblems, [`scp`]), [`continuity`]
//! (the switching surfaces), [`trajectory`] (simulated runs) and [`equilibrium`]
//! (spurious equilibria for region convergence). Every candidate is re-checked
//! independently before it is reported; one that does not survive is counted as
//! spurious. [`compare`](mod@compare) measures the gradient searches against random sampling and
//! [`residuals`] tabulates the identity (17) over sampled states.

pub mod campaign;
pub mod compare;
pub mod continuity;
pub mod decay;
pub mod equilibrium;
pub mod into_dir;
pub mod pointwise;
pub mod potentials;
pub mod property;
pub mod report;
pub mod residuals;
pub mod sampling;
pub mod scp;
pub mod shard;
pub mod spec;
pub mod stats;
pub mod sweep;
pub mod trajectory;
pub mod witness;

pub use compare::{compare, compare_trajectory, CompareRow};
pub use property::{Claim, Kind, Property};
pub use report::{Certified, ClaimReport, DrawBound, Report, Status};
pub use witness::{replay, replay_with, EquilibriumEvidence, Replay, View, Witness, WitnessPlot};

use crate::error::{CorralError, Result};
use crate::model::Model;
use crate::models::BuiltinModel;
use crate::scenario::Scenario;
use spec::PropertySpec;
use std::path::PathBuf;
use std::sync::{Mutex, OnceLock};
use std::time::Instant;

/// Settings from the command line.
#[derive(Debug, Clone)]
pub struct RunSettings {
    /// seed
    pub seed: u64,
    /// evaluations per claim
    pub budget: usize,
    /// seconds per claim
    pub time_limit: f64,
    /// output directory
    pub out: PathBuf,
}

/// Progress callback: (claim, done, total).
pub type Progress<'a> = &'a (dyn Fn(&str, usize, usize) + Sync);

/// Everything a claim's search reads, and what the searches share: the simulated runs of
/// the trajectory claims (computed once, by the first claim that needs them) and the
/// witness figures to draw.
pub struct Context<'a, M: Model = BuiltinModel> {
    /// the scenario
    pub scenario: &'a Scenario<M>,
    /// the property spec
    pub spec: &'a PropertySpec,
    /// seed, budget, time limit, output directory
    pub run: &'a RunSettings,
    /// progress callback
    pub progress: Progress<'a>,
    runs: OnceLock<campaign::Runs>,
    plan: Plan,
    plots: Mutex<Vec<WitnessPlot<M>>>,
}

/// Which part of a certification to do: a shard of it, continuing the runs of an
/// interrupted one.
#[derive(Debug, Clone, Default)]
pub struct Plan {
    /// the shard (the whole certification when None)
    pub shard: Option<campaign::Shard>,
    /// the campaign's runs an interrupted run finished
    pub earlier_runs: Option<campaign::Runs>,
    /// where the campaign keeps its checkpoint while it runs
    pub checkpoint: Option<std::path::PathBuf>,
}

impl Plan {
    /// The shard, or the whole.
    pub fn shard(&self) -> campaign::Shard {
        self.shard.unwrap_or(campaign::Shard::WHOLE)
    }
}

impl<'a, M: Model> Context<'a, M> {
    /// A context for one certification.
    pub fn new(
        scenario: &'a Scenario<M>,
        spec: &'a PropertySpec,
        run: &'a RunSettings,
        progress: Progress<'a>,
    ) -> Self {
        Context {
            scenario,
            spec,
            run,
            progress,
            runs: OnceLock::new(),
            plan: Plan::default(),
            plots: Mutex::new(Vec::new()),
        }
    }
    /// A context for part of a certification (a shard, a resumed run).
    pub fn planned(mut self, plan: Plan) -> Self {
        self.plan = plan;
        self
    }
    /// A context whose campaign's runs are given (merged from shards): they are not
    /// simulated.
    pub fn with_runs(self, runs: campaign::Runs) -> Self {
        let _ = self.runs.set(runs);
        self
    }
    /// The campaign's runs (the trajectory claims'), simulated on first use.
    pub fn campaign(&self) -> &campaign::Runs {
        self.runs.get_or_init(|| {
            let checkpoint = self.plan.checkpoint.as_ref().and_then(|path| {
                let inputs = inputs_checksum(self.scenario, self.spec, self.run).ok()?;
                Some(campaign::CheckpointTo { path: path.clone(), inputs })
            });
            campaign::run(
                self.scenario,
                self.spec,
                self.run.seed,
                self.run.time_limit,
                self.plan.shard(),
                self.plan.earlier_runs.as_ref(),
                self.progress,
                checkpoint.as_ref(),
            )
        })
    }
    /// Ask for a witness figure.
    pub fn plot(&self, p: WitnessPlot<M>) {
        self.plots.lock().unwrap_or_else(|e| e.into_inner()).push(p);
    }
}

/// Whether more than `limit` seconds passed since `start`, or a stop was asked for
/// ([`crate::interrupt`]): every search loop stops on either.
pub(crate) fn elapsed_over(start: &Instant, limit: f64) -> bool {
    crate::interrupt::requested() || start.elapsed().as_secs_f64() > limit
}

/// What a certification produced: the report (also written as report.json and report.md)
/// and the witness figures to draw beside the witnesses.
#[derive(Debug, Clone)]
pub struct Certification<M: Model = BuiltinModel> {
    /// report.json
    pub report: Report,
    /// figures of the witnesses
    pub plots: Vec<WitnessPlot<M>>,
}

/// Run every claim; write report.json, report.md and the witnesses into `run.out`.
pub fn certify<M: Model>(
    s: &Scenario<M>,
    spec: &PropertySpec,
    run: &RunSettings,
    progress: Progress,
) -> Result<Certification<M>> {
    certify_resumed(s, spec, run, progress, None)
}

/// The checksum of everything a certification's verdicts depend on ([`Report::inputs`]).
pub fn inputs_checksum<M: Model>(s: &Scenario<M>, spec: &PropertySpec, run: &RunSettings) -> Result<String> {
    let text = serde_json::json!({
        "scenario": s.to_toml()?,
        "options": format!("{:?}", s.options),
        "spec": spec,
        "seed": run.seed,
        "budget": run.budget,
        "time_limit": run.time_limit,
    })
    .to_string();
    Ok(format!("{:016x}", crate::io::staging::fnv1a64(text.as_bytes())))
}

/// [`certify`], continuing an interrupted run: the claims `earlier` finished (its report,
/// with the same [`Report::inputs`]) are taken from it as they stand, the others are
/// searched. Each claim's search depends only on the inputs and its own seed stream, so the
/// result is the report an uninterrupted run writes; the caller carries the finished
/// claims' witness files over.
pub fn certify_resumed<M: Model>(
    s: &Scenario<M>,
    spec: &PropertySpec,
    run: &RunSettings,
    progress: Progress,
    earlier: Option<&Report>,
) -> Result<Certification<M>> {
    certify_planned(s, spec, run, progress, earlier, Plan::default())
}

/// Refuse to resume from a report of other inputs.
pub(crate) fn check_resume<M: Model>(s: &Scenario<M>, e: &Report, run: &RunSettings, inputs: &str) -> Result<()> {
    // the inputs the report names, then the rest by the checksum
    for (field, was, now) in [
        ("seed", e.seed.to_string(), run.seed.to_string()),
        ("budget", e.budget.to_string(), run.budget.to_string()),
        ("time_limit", e.time_limit.to_string(), run.time_limit.to_string()),
        ("controller", e.controller.clone(), s.options.controller.name().to_string()),
        ("potentials", e.potentials.clone(), s.options.potentials.name().to_string()),
        ("collision_pairs", e.collision_pairs.clone(), s.options.collision_pairs.name().to_string()),
    ] {
        if was != now {
            return Err(CorralError::invalid(
                format!("--resume: report.json {field}"),
                was,
                format!("differs from this run's {now}: resume with the interrupted run's inputs"),
            ));
        }
    }
    if e.inputs != inputs {
        return Err(CorralError::invalid(
            "--resume: report.json inputs",
            format!("\"{}\"", e.inputs),
            format!("differs from this run's \"{inputs}\": the scenario or the property spec changed"),
        ));
    }
    Ok(())
}

/// The name of the campaign's runs in an output directory: every run's record, by index
/// (what `--resume` continues and what `corral merge` rebuilds).
pub const CAMPAIGN_FILE: &str = "campaign.json";

/// [`certify_resumed`] under a [`Plan`]: the campaign's runs continue `plan.earlier_runs`.
/// (A shard is certified by [`shard::certify_shard`].)
pub fn certify_planned<M: Model>(
    s: &Scenario<M>,
    spec: &PropertySpec,
    run: &RunSettings,
    progress: Progress,
    earlier: Option<&Report>,
    plan: Plan,
) -> Result<Certification<M>> {
    crate::io::ensure_dir(&run.out)?;
    let inputs = inputs_checksum(s, spec, run)?;
    if let Some(e) = earlier {
        check_resume(s, e, run, &inputs)?;
    }
    let ctx = Context::new(s, spec, run, progress).planned(Plan { shard: None, ..plan });
    let mut props = Vec::new();
    for &p in Property::ALL {
        let finished = earlier.and_then(|e| e.properties.iter().find(|c| c.name == p && !c.interrupted));
        props.push(if let Some(c) = finished {
            c.clone()
        } else if spec.skips(p) {
            ClaimReport::not_applicable(p, "skipped by the property spec")
        } else if crate::interrupt::requested() {
            ClaimReport::interrupted(p)
        } else {
            let r = p.search(&ctx)?;
            if crate::interrupt::requested() {
                r.cut_by_interrupt()
            } else {
                r
            }
        });
    }
    // the campaign's runs are part of the outputs whenever a claim reads them, also when
    // every such claim was carried over from an interrupted run
    if !crate::interrupt::requested() && Property::ALL.iter().any(|&p| shard::reads_runs(p) && !spec.skips(p)) {
        ctx.campaign();
    }
    assemble(ctx, props, inputs)
}

/// Write report.json, report.md and campaign.json for the claims' reports `props`.
pub(crate) fn assemble<M: Model>(ctx: Context<M>, props: Vec<ClaimReport>, inputs: String) -> Result<Certification<M>> {
    let (s, spec, run) = (ctx.scenario, ctx.spec, ctx.run);
    let sys = &s.system;
    // the bounds of docs/maths.md §5 at the initial state; certified only when this
    // certification established their premise
    let failed: Vec<String> =
        [Property::LyapunovIdentity, Property::LyapunovDecrease, Property::Continuity, Property::LyapunovAlongRuns]
            .iter()
            .filter_map(|&p| {
                let c = props.iter().find(|c| c.name == p)?;
                (!c.status.established()).then(|| format!("{p} is {}", c.status))
            })
            .collect();
    let premise_failed = if s.system.controller != crate::laws::Controller::Exact {
        Some(format!("the controller is {}, not the exact one", s.system.controller.name()))
    } else {
        (!failed.is_empty()).then(|| failed.join(", "))
    };
    let v0 = crate::lyapunov::lyapunov(sys, &sys.structure(&s.initial.x), &s.initial);
    let certified = Certified {
        v0,
        min_collision_pair_distance: sys.pot.certified_min_separation(v0),
        max_neighbor_distance: sys.pot.certified_max_neighbor_distance(v0),
        note: format!(
            "from V_m(t) ≤ V_m(0); the separation bound covers collision pairs ({}), the distance bound neighbour pairs; other pairs get no bound",
            s.options.collision_pairs.name()
        ),
        status: if premise_failed.is_none() {
            crate::sim::summary::BoundsStatus::Certified
        } else {
            crate::sim::summary::BoundsStatus::Observed
        },
        premise_failed,
    };
    let report = Report {
        scenario: s.name.clone(),
        controller: s.options.controller.name().into(),
        potentials: s.options.potentials.name().into(),
        collision_pairs: s.options.collision_pairs.name().into(),
        seed: run.seed,
        budget: run.budget,
        time_limit: run.time_limit,
        corral_version: env!("CARGO_PKG_VERSION").into(),
        nonsmooth_model: sys.model.nonsmooth(),
        certified,
        time_limit_cut: props.iter().any(|p| p.time_limit_cut),
        interrupted: props.iter().any(|c| c.interrupted),
        inputs,
        campaign: ctx.runs.get().map(|r| campaign::CampaignReport::of(r, spec)),
        proof: report::proof_status(&props, s.system.collision_pairs),
        properties: props,
    };
    crate::io::write_json(&run.out.join("report.json"), &report)?;
    crate::io::write_atomic(&run.out.join("report.md"), report::markdown(&report).as_bytes())?;
    if let Some(runs) = ctx.runs.get() {
        // one line: a machine file of thousands of records
        let text = serde_json::to_string(runs).map_err(|e| CorralError::output(CAMPAIGN_FILE, e.to_string()))?;
        crate::io::write_atomic(&run.out.join(CAMPAIGN_FILE), text.as_bytes())?;
    }
    let plots = ctx.plots.into_inner().unwrap_or_else(|e| e.into_inner());
    Ok(Certification { report, plots })
}
