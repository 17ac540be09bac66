//! A certification from start to report: every claim of the registry searched (or taken
//! from an interrupted run), report.json, report.md and campaign.json written; and
//! [`replay`], which re-checks a witness from its contents alone.

use super::campaign::outcomes::CampaignReport;
use super::context::{inputs_checksum, Context, Plan, RunSettings};
use super::progress::Progress;
use super::property::Property;
use super::registry;
use super::report::markdown;
use super::report::report::{proof_status, Bounds, Report};
use super::report::verdict::ClaimReport;
use super::report::witness::{Replay, Witness, WitnessPlot};
use super::spec::PropertySpec;
use crate::error::{CorralError, Result};
use crate::model::Model;
use crate::models::BuiltinModel;
use crate::scenario::Scenario;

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
    certify_planned(s, spec, run, progress, None, Plan::default())
}

/// Refuse to resume from a report of other inputs.
pub(crate) fn check_resume<M: Model>(s: &Scenario<M>, e: &Report, run: &RunSettings, inputs: &str) -> Result<()> {
    // the inputs the report names, then the rest by the checksum
    for (field, was, now) in [
        ("seed", e.seed.to_string(), run.seed.to_string()),
        ("budget", e.budget.to_string(), run.budget.to_string()),
        ("time_limit", e.time_limit.to_string(), run.time_limit.to_string()),
        ("controller", e.controller.clone(), s.system.law_name().to_string()),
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

/// [`certify`], continuing an interrupted run under a [`Plan`]: the claims `earlier`
/// finished (its report, with the same [`Report::inputs`]) are taken from it as they
/// stand, the others are searched, and the campaign's runs continue `plan.earlier_runs`.
/// Each claim's search depends only on the inputs and its own seed stream, so the result
/// is the report an uninterrupted run writes; the caller carries the finished claims'
/// witness files over. (A shard is certified by [`super::shard::certify_shard`].)
pub fn certify_planned<M: Model>(
    s: &Scenario<M>,
    spec: &PropertySpec,
    run: &RunSettings,
    progress: Progress,
    earlier: Option<&Report>,
    plan: Plan,
) -> Result<Certification<M>> {
    crate::io::ensure_dir(&run.out)?;
    // the settings actually used, in the spec every witness embeds
    let spec = &spec.with_settings(run.seed, run.budget, run.time_limit);
    let inputs = inputs_checksum(s, spec, run)?;
    crate::certify::campaign::tube::settings_of(s, spec)?;
    if let Some(e) = earlier {
        check_resume(s, e, run, &inputs)?;
    }
    let ctx = Context::new(s, spec, run, progress).planned(Plan { shard: None, ..plan });
    let mut props = Vec::new();
    for &p in Property::ALL {
        let finished = earlier
            .filter(|_| !crate::certify::campaign::tube::searched_again(spec, p))
            .and_then(|e| e.properties.iter().find(|c| c.name == p && !c.interrupted));
        props.push(if let Some(c) = finished {
            c.clone()
        } else if spec.skips(p) {
            ClaimReport::not_applicable(p, "skipped by the property spec")
        } else if let Some(why) = user_law_skips(s, p) {
            ClaimReport::not_applicable(p, why)
        } else if crate::interrupt::requested() {
            ClaimReport::interrupted(p)
        } else {
            let r = registry::search(p, &ctx)?;
            if crate::interrupt::requested() {
                r.cut_by_interrupt()
            } else {
                r
            }
        });
    }
    // the campaign's runs are part of the outputs whenever a claim reads them, also when
    // every such claim was carried over from an interrupted run
    if !crate::interrupt::requested() && Property::ALL.iter().any(|&p| p.reads_runs() && !spec.skips(p)) {
        if let Some(f) = &ctx.campaign().failure {
            return Err(f.clone().into());
        }
    }
    assemble(ctx, props, inputs)
}

/// Why claim `p` is not searched on the scenario's loop, if it is not: on a sampled loop the
/// steps of the proof taken at a state, for a user's law [`Property::not_for_user_law`].
pub(crate) fn user_law_skips<M: Model>(s: &Scenario<M>, p: Property) -> Option<&'static str> {
    let at_a_state =
        [Property::PairCancellation, Property::LyapunovIdentity, Property::LyapunovDecrease, Property::Continuity];
    let imp = &s.system.implementation;
    if imp.sample_period.is_some() && at_a_state.contains(&p) {
        return Some("the loop is sampled (implementation.sample_period): the input at a state is the one held since the last sample, not a function of the state, so this step of the proof, taken at a state, does not describe the loop; the trajectory claims are measured on its runs");
    }
    if imp.delay.is_some() && at_a_state.contains(&p) {
        return Some("the links are delayed (implementation.delay): the input at a state depends on the other agents' past, not on the state, so this step of the proof, taken at a state, does not describe the loop; the trajectory claims are measured on its runs");
    }
    let law = s.system.custom.as_ref()?;
    p.not_for_user_law(law.states_lyapunov(&s.system, &s.initial))
}

/// Write report.json, report.md and campaign.json for the claims' reports `props`.
pub(crate) fn assemble<M: Model>(ctx: Context<M>, props: Vec<ClaimReport>, inputs: String) -> Result<Certification<M>> {
    let (s, spec, run) = (ctx.scenario, ctx.spec, ctx.run);
    let sys = &s.system;
    // the bounds of docs/maths.md §5 at the initial state: proved when the written proof's
    // premise holds (the exact controller in the theorem's loop, potentials C^m) and no
    // search of its steps falsified it; else observed
    let failed: Vec<String> =
        [Property::LyapunovIdentity, Property::LyapunovDecrease, Property::Continuity, Property::LyapunovAlongRuns]
            .iter()
            .filter_map(|&p| {
                let c = props.iter().find(|c| c.name == p)?;
                (c.status == crate::certify::report::verdict::Status::Falsified).then(|| format!("{p} is {}", c.status))
            })
            .collect();
    let premise_failed =
        crate::sim::summary::written_premise(sys).or_else(|| (!failed.is_empty()).then(|| failed.join(", ")));
    // what the premise was checked on: each premise claim's verdict and its count of checks
    let premise =
        [Property::LyapunovIdentity, Property::LyapunovDecrease, Property::Continuity, Property::LyapunovAlongRuns]
            .iter()
            .map(|&p| match props.iter().find(|c| c.name == p) {
                Some(c) => format!("{p} {} on {} checks", c.status, c.checked),
                None => format!("{p} not searched"),
            })
            .collect::<Vec<_>>()
            .join("; ");
    let v0 = crate::lyapunov::lyapunov(sys, &sys.structure(&s.initial.x), &s.initial);
    let v0_hi = crate::lyapunov::enclose_v(sys, &s.initial).hi;
    let bounds = Bounds {
        v0,
        min_collision_pair_distance: sys.pot.proved_min_separation_bound(v0_hi),
        max_neighbor_distance: sys.pot.proved_max_neighbor_distance_bound(v0_hi),
        note: format!(
            "from V_m(t) ≤ V_m(0); the separation bound covers collision pairs ({}), the distance bound neighbour pairs; other pairs get no bound",
            s.options.collision_pairs.name()
        ),
        status: if premise_failed.is_none() {
            crate::sim::summary::BoundsStatus::Proved
        } else {
            crate::sim::summary::BoundsStatus::Observed
        },
        premise,
        premise_failed,
    };
    let report = Report {
        scenario: s.name.clone(),
        controller: s.system.law_name().into(),
        potentials: s.options.potentials.name().into(),
        collision_pairs: s.options.collision_pairs.name().into(),
        implementation: sys.implementation.departures(),
        seed: run.seed,
        budget: run.budget,
        time_limit: run.time_limit,
        corral_version: env!("CARGO_PKG_VERSION").into(),
        nonsmooth_model: sys.model.nonsmooth(),
        bounds,
        time_limit_cut: props.iter().any(|p| p.time_limit_cut),
        interrupted: props.iter().any(|c| c.interrupted),
        inputs,
        campaign: ctx.runs.get().map(|r| CampaignReport::of(r, spec)),
        proof: proof_status(&props, s.system.collision_pairs),
        properties: props,
    };
    crate::io::write_json(&run.out.join("report.json"), &report)?;
    crate::io::write_atomic(&run.out.join("report.md"), markdown::markdown(&report).as_bytes())?;
    if let Some(runs) = ctx.runs.get() {
        // one line: a machine file of thousands of records
        let text = serde_json::to_string(runs).map_err(|e| CorralError::output(CAMPAIGN_FILE, e.to_string()))?;
        crate::io::write_atomic(&run.out.join(CAMPAIGN_FILE), text.as_bytes())?;
    }
    let plots = ctx.plots.into_inner().unwrap_or_else(|e| e.into_inner());
    Ok(Certification { report, plots })
}

/// Re-check a witness from its contents alone: the scenario, the options and the property
/// spec it embeds are validated as if read from their files, then the claim's replay
/// recomputes every number that decides the verdict. An error (bad input) is a witness
/// that cannot be replayed as it stands: malformed, inconsistent with its spec, or with a
/// state outside the claim's domain.
pub fn replay(w: &Witness) -> Result<Replay> {
    let claim = w.claim()?;
    w.spec.validate().map_err(|e| within("witness.spec", e))?;
    let s = w.scenario().map_err(|e| within("witness.scenario_source", e))?;
    registry::replay(claim, &s, w).map_err(|e| within("witness", e))
}

/// [`replay`] for a witness of a model written in Rust: its scenario is rebuilt with
/// `model` ([`Witness::scenario_with`]), every number is recomputed as for a named model.
pub fn replay_with<M: Model>(w: &Witness, model: M) -> Result<Replay> {
    let claim = w.claim()?;
    w.spec.validate().map_err(|e| within("witness.spec", e))?;
    let s = w.scenario_with(model).map_err(|e| within("witness.scenario_source", e))?;
    registry::replay(claim, &s, w).map_err(|e| within("witness", e))
}

/// [`replay`] for a witness of a control law of the library's user (or of a model written
/// in Rust): its scenario is rebuilt with `like`'s model and law ([`Witness::scenario_like`]),
/// and every number is recomputed with that law.
pub fn replay_like<M: Model>(w: &Witness, like: &Scenario<M>) -> Result<Replay> {
    let claim = w.claim()?;
    w.spec.validate().map_err(|e| within("witness.spec", e))?;
    let s = w.scenario_like(like).map_err(|e| within("witness.scenario_source", e))?;
    registry::replay(claim, &s, w).map_err(|e| within("witness", e))
}

/// An error inside a witness, said to be so.
fn within(prefix: &str, e: CorralError) -> CorralError {
    match e {
        CorralError::Invalid { field, value, rule } if !field.starts_with("witness") => {
            CorralError::Invalid { field: format!("{prefix}.{field}"), value, rule }
        }
        CorralError::Parse { path, message } => CorralError::Parse { path: format!("{prefix} ({path})"), message },
        other => other,
    }
}
