//! `corral certify`: search every claim; write DIR/report.json, DIR/report.md and
//! DIR/counterexamples/*.json with their figures.

use crate::args::ScenarioArgs;
use crate::Outcome;
use corral::certify::property::Group;
use corral::certify::spec::PropertySpec;
use corral::certify::{self, Status};
use corral::error::{CorralError, Result};
use corral::figures::witness::draw_all;
use std::path::Path;

pub fn run(
    args: &ScenarioArgs,
    properties: Option<&Path>,
    ov: certify::into_dir::Overrides,
    threads: Option<usize>,
    shard: Option<&str>,
    out: &Path,
) -> Result<Outcome> {
    let shard = shard.map(certify::campaign::records::Shard::parse).transpose()?;
    let s = args.load()?;
    let spec = match properties {
        Some(p) => PropertySpec::load(p)?,
        None => PropertySpec::parse(certify::spec::DEFAULT_SPEC)?,
    };
    set_threads(threads)?;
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
    let job = certify::into_dir::Job { scenario: &s, spec: &spec, overrides: &ov, out };
    if let Some(shard) = shard {
        let done = certify::into_dir::shard_into_dir(&job, shard, &progress, &draw_all);
        pb.finish();
        let done = done?;
        let runs = done.runs.as_ref().map_or(0, |r| r.records.len());
        let claims: Vec<&str> = done.claims.iter().map(|c| c.name.name()).collect();
        crate::say!(
            "shard {}: {runs} runs, {}{}; wrote {}",
            done.shard,
            if claims.is_empty() { "no pointwise claims".to_string() } else { claims.join(", ") },
            if done.equilibria.is_some() { ", the equilibrium search" } else { "" },
            out.join(certify::shard::SHARD_FILE).display()
        );
        return Ok(if done.interrupted { Outcome::Undecided } else { Outcome::Success });
    }
    let report = certify::into_dir::into_dir(&job, &progress, &draw_all);
    pb.finish();
    print_report(&report?)
}

/// `corral merge`: the shards' report, printed as certify prints its own (or a sweep's
/// table, for sweep shards).
pub fn merge(shards: &[std::path::PathBuf], out: &Path) -> Result<Outcome> {
    if shards.first().is_some_and(|d| d.join(certify::campaign::sweep_files::SWEEP_SHARD_FILE).is_file()) {
        let points = certify::campaign::sweep_files::merge(shards, out, &corral::figures::sweep::draw)?;
        crate::say!("merged {} grid points into {}", points.len(), out.display());
        return Ok(Outcome::Success);
    }
    let pb = crate::progress::Progress::new();
    let progress = |name: &str, done: usize, total: usize| pb.count(&format!("merge {name}"), done, total, "runs");
    let merged = certify::shard::merge(shards, out, &progress, &corral::figures::witness::draw_all);
    pb.finish();
    let (report, resimulated) = merged?;
    if let Some(c) = &report.campaign {
        eprintln!(
            "merge: {resimulated} of the shards' {} runs simulated again to check them, all equal to the shards'",
            c.simulated + 1
        );
    }
    print_report(&report)
}

fn set_threads(threads: Option<usize>) -> Result<()> {
    if let Some(t) = threads {
        if t == 0 || t > 1024 {
            return Err(CorralError::invalid("--threads", t, "must be from 1 to 1024"));
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build_global()
            .map_err(|e| CorralError::invalid("--threads", t, e.to_string()))?;
    }
    Ok(())
}

fn print_report(report: &certify::Report) -> Result<Outcome> {
    crate::say!(
        "{:<25} {:<11} {:<24} {:>8}  {:>11}  witness",
        "property",
        "group",
        "status",
        "checked",
        "worst margin"
    );
    for p in &report.properties {
        crate::say!(
            "{:<25} {:<11} {:<24} {:>8}  {:>11}  {}",
            p.name.name(),
            match p.group {
                Group::Conclusion => "conclusion",
                Group::ProofStep => "proof step",
            },
            p.verdict_words(),
            p.checked,
            p.worst.map(|w| format!("{w:.3e}")).unwrap_or("–".into()),
            p.witness.as_deref().unwrap_or("–")
        );
    }
    if let Some(c) = &report.campaign {
        // what every probability above rests on, undrawn draws included
        crate::say!(
            "trajectory claims: {} sampled runs simulated of {} asked for, {} undrawn (no admissible initial condition kept), law {}",
            c.simulated,
            c.runs,
            c.undrawn,
            match c.law {
                corral::certify::spec::Law::PerAgent => "per_agent",
                corral::certify::spec::Law::Rejection => "rejection",
            }
        );
    }
    Ok(outcome_of(&report.properties))
}

/// The exit of a certification from its verdicts: 1 if a claim is falsified, 3 if none is
/// and one is inconclusive or not checked, else 0.
pub fn outcome_of<'a>(claims: impl IntoIterator<Item = &'a certify::ClaimReport> + Clone) -> Outcome {
    let any = |s: Status| claims.clone().into_iter().any(|p| p.status == s);
    if any(Status::Falsified) {
        Outcome::Fails
    } else if any(Status::NotChecked) || any(Status::Inconclusive) {
        Outcome::Undecided
    } else {
        Outcome::Success
    }
}

/// The flags of `corral sweep`.
pub struct SweepArgs<'a> {
    pub vary: &'a [String],
    pub properties: Option<&'a Path>,
    pub runs: Option<usize>,
    pub seed: Option<u64>,
    pub time_limit: Option<f64>,
    pub statistic: &'a str,
    pub claim: &'a str,
    pub threads: Option<usize>,
    pub shard: Option<&'a str>,
}

/// `corral sweep`.
pub fn sweep(args: &ScenarioArgs, a: SweepArgs, out: &Path) -> Result<Outcome> {
    use certify::campaign::sweep::{Statistic, Vary};
    use certify::campaign::sweep_files::{self as sweep, SweepSettings};
    let shard = a.shard.map(certify::campaign::records::Shard::parse).transpose()?;
    let varies = a.vary.iter().map(|v| Vary::parse(v)).collect::<Result<Vec<_>>>()?;
    let statistic = Statistic::parse(a.statistic)?;
    let claim = certify::Property::from_name(a.claim).ok_or_else(|| {
        CorralError::invalid(
            "--claim",
            format!("\"{}\"", a.claim),
            "must be collision_avoidance, collision_pair_avoidance, connectivity or lyapunov_along_runs",
        )
    })?;
    let spec = campaign_spec(a.properties, a.runs, a.time_limit)?;
    set_threads(a.threads)?;
    // the scenario as given is read first: its own errors are said as such
    let s = args.load()?;
    let text = corral::io::read_text(&args.scenario)?;
    let set = SweepSettings {
        varies,
        seed: a.seed.unwrap_or(spec.seed),
        time_limit: a.time_limit.unwrap_or(spec.campaign_time_limit(spec.time_limit)),
        statistic,
        claim,
    };
    drop(s);
    let pb = crate::progress::Progress::new();
    let progress = |name: &str, done: usize, total: usize| pb.count(name, done, total, "points");
    let points =
        sweep::into_dir(&text, &args.overrides(), &spec, &set, shard, out, &progress, &corral::figures::sweep::draw);
    pb.finish();
    let points = points?;
    if corral::interrupt::requested() {
        eprintln!(
            "sweep interrupted after {} grid points: nothing written (a sweep's outputs are all-or-nothing)",
            points.len()
        );
        return Ok(Outcome::Undecided);
    }
    if shard.is_some() {
        crate::say!("{} grid points; wrote {}", points.len(), out.join(sweep::SWEEP_SHARD_FILE).display());
    } else {
        crate::say!("{}", certify::campaign::sweep::markdown(&set.varies, &points, &spec).trim_end());
    }
    Ok(Outcome::Success)
}

/// The flags of `corral margin`.
pub struct MarginArgs<'a> {
    pub vary: &'a str,
    pub claim: &'a str,
    pub p_max: f64,
    pub runs: Option<usize>,
    pub confidence: f64,
    pub steps: usize,
    pub properties: Option<&'a Path>,
    pub seed: Option<u64>,
    pub time_limit: Option<f64>,
    pub threads: Option<usize>,
}

/// `corral margin`.
pub fn margin(args: &ScenarioArgs, a: MarginArgs, out: &Path) -> Result<Outcome> {
    use certify::campaign::failure_margin::{self as fm, MarginSettings};
    let vary = fm::parse_vary(a.vary)?;
    let spec = campaign_spec(a.properties, a.runs, a.time_limit)?;
    let set = MarginSettings {
        vary,
        claim: a.claim.to_string(),
        p_max: a.p_max,
        confidence: a.confidence,
        steps: a.steps,
        seed: a.seed.unwrap_or(spec.seed),
        time_limit: a.time_limit.unwrap_or(spec.campaign_time_limit(spec.time_limit)),
    };
    fm::check(&set)?;
    set_threads(a.threads)?;
    drop(args.load()?);
    let text = corral::io::read_text(&args.scenario)?;
    let pb = crate::progress::Progress::new();
    let progress = |name: &str, done: usize, total: usize| pb.count(name, done, total, "values");
    let m = fm::into_dir(&text, &args.overrides(), &spec, &set, out, &progress);
    pb.finish();
    let m = m?;
    if corral::interrupt::requested() {
        eprintln!(
            "margin interrupted after {} values: nothing written (its outputs are all-or-nothing)",
            m.evaluated.len()
        );
        eprintln!("{}", fm::markdown(&m).trim_end());
        return Ok(Outcome::Undecided);
    }
    crate::say!("{}", fm::markdown(&m).trim_end());
    Ok(if matches!(m.finding, fm::Finding::Bracketed { .. }) { Outcome::Success } else { Outcome::Undecided })
}

/// The flags of `corral drift`.
pub struct DriftArgs<'a> {
    pub sigma: f64,
    pub bounds: &'a str,
    pub runs: Option<usize>,
    pub properties: Option<&'a Path>,
    pub seed: Option<u64>,
    pub time_limit: Option<f64>,
    pub threads: Option<usize>,
}

/// `corral drift`.
pub fn drift(args: &ScenarioArgs, a: DriftArgs, out: &Path) -> Result<Outcome> {
    use certify::campaign::drift::{self as dr, DriftSettings};
    let spec = campaign_spec(a.properties, a.runs, a.time_limit)?;
    let set = DriftSettings {
        sigma: a.sigma,
        bounds: dr::parse_box(a.bounds)?,
        seed: a.seed.unwrap_or(spec.seed),
        time_limit: a.time_limit.unwrap_or(spec.campaign_time_limit(spec.time_limit)),
    };
    dr::check(&set)?;
    set_threads(a.threads)?;
    drop(args.load()?);
    let text = corral::io::read_text(&args.scenario)?;
    let pb = crate::progress::Progress::new();
    let progress = |name: &str, done: usize, total: usize| pb.count(name, done, total, "laws");
    let d = dr::into_dir(&text, &args.overrides(), &spec, &set, out, &corral::figures::drift::draw, &progress);
    pb.finish();
    let d = d?;
    if corral::interrupt::requested() {
        eprintln!("drift interrupted after {} laws: nothing written (its outputs are all-or-nothing)", d.laws.len());
        eprintln!("{}", dr::markdown(&d).trim_end());
        return Ok(Outcome::Undecided);
    }
    crate::say!("{}", dr::markdown(&d).trim_end());
    Ok(Outcome::Undecided)
}

/// The spec of a campaign at every point (`sweep`, `margin`): `--properties` or the
/// compiled-in one, with `--runs` and `--time-limit` applied.
fn campaign_spec(properties: Option<&Path>, runs: Option<usize>, time_limit: Option<f64>) -> Result<PropertySpec> {
    let spec = match properties {
        Some(p) => PropertySpec::load(p)?,
        None => PropertySpec::parse(certify::spec::DEFAULT_SPEC)?,
    };
    let ov = certify::into_dir::Overrides { runs, ..Default::default() };
    let mut spec = certify::into_dir::apply(&spec, &ov)?;
    if let Some(t) = time_limit {
        certify::into_dir::check_time_limit(t)?;
        spec.campaign.time_limit = Some(t);
    }
    Ok(spec)
}
