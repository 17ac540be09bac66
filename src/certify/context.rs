//! What a claim's search reads: the scenario, the property spec, the run's settings and
//! the campaign's runs (simulated once, by the first claim that needs them), and where it
//! asks for witness figures ([`Context`]).

use super::campaign::checkpoint::{checkpoint_every, CheckpointTo, CHECKPOINT_EVERY};
use super::campaign::records::{Runs, Shard};
use super::campaign::runs;
use super::progress::Progress;
use super::report::witness::WitnessPlot;
use super::spec::PropertySpec;
use crate::error::Result;
use crate::model::Model;
use crate::models::BuiltinModel;
use crate::scenario::Scenario;
use std::path::PathBuf;
use std::sync::{Mutex, OnceLock};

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
    pub(crate) runs: OnceLock<Runs>,
    tube: OnceLock<Option<crate::certify::campaign::tube::TubeRun>>,
    plan: Plan,
    pub(crate) plots: Mutex<Vec<WitnessPlot<M>>>,
}

/// Which part of a certification to do: a shard of it, continuing the runs of an
/// interrupted one.
#[derive(Debug, Clone, Default)]
pub struct Plan {
    /// the shard (the whole certification when None)
    pub shard: Option<Shard>,
    /// the campaign's runs an interrupted run finished
    pub earlier_runs: Option<Runs>,
    /// where the campaign keeps its checkpoint while it runs
    pub checkpoint: Option<std::path::PathBuf>,
}

impl Plan {
    /// The shard, or the whole.
    pub fn shard(&self) -> Shard {
        self.shard.unwrap_or(Shard::WHOLE)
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
            tube: OnceLock::new(),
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
    pub fn with_runs(self, runs: Runs) -> Self {
        let _ = self.runs.set(runs);
        self
    }
    /// The campaign's runs (the trajectory claims'), simulated on first use.
    pub fn campaign(&self) -> &Runs {
        self.runs.get_or_init(|| {
            let checkpoint = self.plan.checkpoint.as_ref().and_then(|path| {
                let inputs = inputs_checksum(self.scenario, self.spec, self.run).ok()?;
                Some(CheckpointTo { path: path.clone(), inputs, every: checkpoint_every().unwrap_or(CHECKPOINT_EVERY) })
            });
            runs::run(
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
    /// The tube of the spec's `[proof]` (None without one), computed on first use within
    /// the spec's per-claim time limit (the settings were checked when the certification
    /// began).
    pub fn tube(&self) -> Option<&crate::certify::campaign::tube::TubeRun> {
        use crate::certify::campaign::tube;
        self.tube
            .get_or_init(|| {
                let set = tube::settings_of(self.scenario, self.spec).ok().flatten()?;
                tube::compute(self.scenario, set, self.run.time_limit)
            })
            .as_ref()
    }
    /// Ask for a witness figure.
    pub fn plot(&self, p: WitnessPlot<M>) {
        self.plots.lock().unwrap_or_else(|e| e.into_inner()).push(p);
    }
}

/// The checksum of everything a certification's verdicts depend on
/// ([`Report::inputs`](crate::certify::report::report::Report::inputs)).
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
