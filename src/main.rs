//! The `corral` command line: see contract.md for every command and file.

use clap::{Args, Parser, Subcommand};
use corral::error::{CorralError, Result};
use corral::lyapunov;
use corral::scenario::{Overrides, Scenario};
use corral::state::StateFile;
use serde_json::json;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "corral",
    version,
    about = "Region tracking control for multi-agent systems with high-order dynamics: implement, simulate, check"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Options every command that reads a scenario takes.
#[derive(Args, Clone)]
struct ScenarioArgs {
    /// Scenario file (TOML).
    #[arg(long)]
    scenario: PathBuf,
    /// Override options.controller ("exact" | "paper").
    #[arg(long)]
    controller: Option<String>,
    /// Override options.potentials ("paper" | "smooth").
    #[arg(long)]
    potentials: Option<String>,
    /// Override options.collision_pairs ("neighbors" | "sensed").
    #[arg(long = "collision-pairs")]
    collision_pairs: Option<String>,
}

impl ScenarioArgs {
    fn load(&self) -> Result<Scenario> {
        let ov = Overrides {
            controller: self.controller.clone(),
            potentials: self.potentials.clone(),
            collision_pairs: self.collision_pairs.clone(),
        };
        let s = Scenario::load(&self.scenario, &ov)?;
        for w in &s.warnings {
            eprintln!("{w}");
        }
        Ok(s)
    }
}

#[derive(Subcommand)]
enum Command {
    /// Simulate the closed loop; write DIR/trajectory.csv and DIR/summary.json.
    Simulate {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// Output directory (created if missing).
        #[arg(long)]
        out: PathBuf,
    },
    /// Reproduce the paper: simulate, then write Figs. 1–3 and the verification figures
    /// (PNG and SVG) with trajectory.csv and summary.json into DIR.
    Figures {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// Output directory (created if missing).
        #[arg(long)]
        out: PathBuf,
    },
    /// Sample admissible states and print the residual of the Lyapunov identity (17) for
    /// both controllers and both potentials (a Markdown table).
    Residuals {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// States per (controller, potentials).
        #[arg(long, default_value_t = 500)]
        samples: usize,
        /// Seed of the sampler.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// For integrator-chain-lip scenarios: use this order m instead (θ and κ are cut
        /// or extended with their last entry).
        #[arg(long)]
        order: Option<usize>,
        /// How far (m, per coordinate) positions move from the initial formation.
        #[arg(long, default_value_t = 0.3)]
        jitter: f64,
    },
    /// Search for counterexamples to the claims of math.md §6; write DIR/report.json,
    /// DIR/report.md and DIR/counterexamples/*.json. Exit 1 when a claim is falsified.
    Certify {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// Property spec (TOML); default: properties/paper.toml (compiled in).
        #[arg(long)]
        properties: Option<PathBuf>,
        /// Evaluations per claim (overrides the spec).
        #[arg(long)]
        budget: Option<usize>,
        /// Seed (overrides the spec).
        #[arg(long)]
        seed: Option<u64>,
        /// Wall-clock seconds per claim (overrides the spec).
        #[arg(long = "time-limit")]
        time_limit: Option<f64>,
        /// Worker threads (default: all cores). The report does not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
    /// Evaluations to the first counterexample, a gradient method against pure random
    /// sampling, over seeds 1..=N under the same budget (Markdown table rows): SCP on
    /// states for lyapunov_identity / lyapunov_decrease; finite-difference-gradient SCP
    /// on initial positions for collision_avoidance / connectivity / region_convergence
    /// (evaluations are then simulations).
    Compare {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// lyapunov_identity, lyapunov_decrease, collision_avoidance, connectivity or region_convergence.
        #[arg(long)]
        property: String,
        /// Property spec (TOML); default: properties/paper.toml (compiled in).
        #[arg(long)]
        properties: Option<PathBuf>,
        /// Number of seeds.
        #[arg(long, default_value_t = 10)]
        seeds: u64,
        /// Evaluations per seed and method.
        #[arg(long, default_value_t = 2000)]
        budget: usize,
    },
    /// Re-check one counterexample from its witness file alone: exit 0 confirmed, 1 not.
    Replay {
        /// Witness file (JSON) written by certify.
        witness: PathBuf,
    },
    /// Print u, θ̂̇, V, V̇ (by differentiating V_m) and V̇ claimed by (17) at one state, as JSON.
    Eval {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// State file (JSON): {"t", "q", "theta_hat"}.
        #[arg(long)]
        state: PathBuf,
    },
}

fn pairs(v: &[[f64; 2]]) -> Vec<Vec<f64>> {
    v.iter().map(|a| a.to_vec()).collect()
}

fn eval(args: &ScenarioArgs, state: &std::path::Path) -> Result<()> {
    let s = args.load()?;
    let sys = &s.system;
    let pt = StateFile::load(state)?.to_point(sys)?;
    let ev = lyapunov::evaluate(sys, &pt);
    let (n, p) = (sys.n, sys.p());
    let c = &ev.control;
    let out = json!({
        "u": pairs(&c.u),
        "theta_hat_dot": (0..n).map(|i| c.theta_hat_dot[i * p..(i + 1) * p].to_vec()).collect::<Vec<_>>(),
        "V": ev.v,
        "V_dot": ev.v_dot,
        "V_dot_claimed": ev.v_dot_claimed,
        "g": pairs(&c.g),
        "z": (0..n).map(|i| c.z.iter().map(|zk| zk[i].to_vec()).collect::<Vec<_>>()).collect::<Vec<_>>(),
        "identity_residual": ev.identity_residual(),
        "identity_scale": ev.scale,
        "footprint": (0..n).map(|i| sys.footprint(&pt.x, i).iter().map(|j| j + 1).collect::<Vec<_>>()).collect::<Vec<_>>(),
    });
    println!("{}", serde_json::to_string(&out).map_err(|e| CorralError::invalid("output", "json", e.to_string()))?);
    Ok(())
}

/// A progress bar on a terminal, nothing otherwise.
fn progress_bar(total: f64, label: &str) -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let pb = indicatif::ProgressBar::new((total * 100.0).round() as u64);
    pb.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] t = {pos}/{len} cs ({elapsed})")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    pb.set_message(label.to_string());
    Some(pb)
}

fn simulate(args: &ScenarioArgs, out: &std::path::Path) -> Result<()> {
    let s = args.load()?;
    let pb = progress_bar(s.sim.t_end, "simulate");
    let (_, summary) = corral::sim::simulate_to_dir(&s, out, |t| {
        if let Some(pb) = &pb {
            pb.set_position((t * 100.0).round() as u64);
        }
    })?;
    if let Some(pb) = pb {
        pb.finish_and_clear();
    }
    println!(
        "{}",
        serde_json::to_string_pretty(&summary).map_err(|e| CorralError::invalid("summary", "json", e.to_string()))?
    );
    Ok(())
}

fn to_json<T: serde::Serialize>(v: &T) -> Result<String> {
    serde_json::to_string_pretty(v).map_err(|e| CorralError::invalid("output", "json", e.to_string()))
}

fn figures(args: &ScenarioArgs, out: &std::path::Path) -> Result<()> {
    use corral::sim;
    let s = args.load()?;
    sim::ensure_dir(out)?;
    let other_name = if s.options.potentials == "paper" { "smooth" } else { "paper" };
    let mut ov = Overrides {
        controller: args.controller.clone(),
        potentials: Some(other_name.into()),
        collision_pairs: args.collision_pairs.clone(),
    };
    ov.controller = Some(s.options.controller.clone());
    let other = Scenario::parse(&s.source, &ov)?;
    let mut runs = Vec::new();
    for (label, sc) in [(s.options.potentials.as_str(), &s), (other_name, &other)] {
        let pb = progress_bar(sc.sim.t_end, &format!("simulate ({label} potentials)"));
        let run = sim::simulate(&sc.system, &sc.initial, &sc.sim, |t| {
            if let Some(pb) = &pb {
                pb.set_position((t * 100.0).round() as u64);
            }
        });
        if let Some(pb) = pb {
            pb.finish_and_clear();
        }
        runs.push(run);
    }
    let summary = sim::summarize(&s, &s.system, &runs[0]);
    let other_summary = sim::summarize(&other, &other.system, &runs[1]);
    sim::write_atomic(&out.join("trajectory.csv"), sim::trajectory_csv(&s.system, &runs[0]).as_bytes())?;
    sim::write_atomic(&out.join("summary.json"), to_json(&summary)?.as_bytes())?;
    sim::write_atomic(&out.join(format!("summary_{other_name}_potentials.json")), to_json(&other_summary)?.as_bytes())?;
    let data = corral::figures::FigureData {
        sys: &s.system,
        run: &runs[0],
        summary: &summary,
        other: &runs[1],
        shape: s.system.pot.shape,
    };
    corral::figures::write_all(out, &data)?;
    println!("{}", to_json(&summary)?);
    for f in corral::figures::FIGURES {
        eprintln!("wrote {}/{f}.png and .svg", out.display());
    }
    Ok(())
}

fn residuals(args: &ScenarioArgs, samples: usize, seed: u64, order: Option<usize>, jitter: f64) -> Result<()> {
    if !(jitter.is_finite() && jitter >= 0.0) {
        return Err(CorralError::invalid("--jitter", jitter, "must be a non-negative number"));
    }
    use corral::sampling::{self, Domain, SplitMix};
    use corral::scenario::ParamList;
    let src = std::fs::read_to_string(&args.scenario).map_err(|e| CorralError::io(&args.scenario, e))?;
    let mut raw = Scenario::raw(&src).map_err(|e| match e {
        CorralError::Parse { message, .. } => CorralError::Parse { path: args.scenario.display().to_string(), message },
        other => other,
    })?;
    if let Some(m) = order {
        if raw.dynamics.model != "integrator-chain-lip" {
            return Err(CorralError::invalid("--order", m, "applies to integrator-chain-lip scenarios only"));
        }
        let fit = |v: &mut Vec<f64>| {
            let last = v.last().copied().unwrap_or(1.0);
            v.resize(m, last);
        };
        raw.dynamics.order = m as i64;
        fit(&mut raw.gains.kappa);
        match &mut raw.dynamics.theta {
            ParamList::Shared(v) => fit(v),
            ParamList::PerAgent(vs) => vs.iter_mut().for_each(fit),
        }
        raw.agents.theta_hat = None;
        raw.agents.higher_states = None;
        if let corral::scenario::GammaSpec::Matrix(_) = raw.gains.gamma {
            return Err(CorralError::invalid("--order", m, "needs a scalar gains.gamma"));
        }
    }
    println!("| scenario | m | controller | potentials | collision pairs | states | max residual | median residual | states with residual > 1e-8 |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for controller in ["exact", "paper"] {
        for potentials in ["smooth", "paper"] {
            let ov = Overrides {
                controller: Some(controller.into()),
                potentials: Some(potentials.into()),
                collision_pairs: args.collision_pairs.clone(),
            };
            let s = Scenario::build(raw.clone(), &ov, &src)?;
            let sys = &s.system;
            let mut rng = SplitMix(seed);
            let dom = Domain { jitter, ..Domain::default() };
            let mut res = Vec::with_capacity(samples);
            let mut tries = 0;
            while res.len() < samples && tries < 100 * samples {
                tries += 1;
                let Some(pt) = sampling::draw(sys, &s.initial, &dom, &mut rng) else { continue };
                // the identity is claimed where the potentials are C^m: away from the switching
                // surfaces for the paper's potentials
                if potentials == "paper" && sampling::distance_to_switching(sys, &pt) < 1e-3 {
                    continue;
                }
                res.push(lyapunov::evaluate(sys, &pt).identity_residual());
            }
            res.sort_by(f64::total_cmp);
            let max = res.last().copied().unwrap_or(f64::NAN);
            let med = res.get(res.len() / 2).copied().unwrap_or(f64::NAN);
            let bad = res.iter().filter(|&&r| r > 1e-8).count();
            println!(
                "| {} | {} | {controller} | {potentials} | {} | {} | {max:.2e} | {med:.2e} | {bad} |",
                s.name,
                sys.m(),
                s.options.collision_pairs,
                res.len()
            );
        }
    }
    Ok(())
}

/// Returns whether a claim was falsified.
fn certify(
    args: &ScenarioArgs,
    properties: Option<&std::path::Path>,
    budget: Option<usize>,
    seed: Option<u64>,
    time_limit: Option<f64>,
    threads: Option<usize>,
    out: &std::path::Path,
) -> Result<bool> {
    use corral::certify::{self, spec::PropertySpec, RunSettings, Status};
    let s = args.load()?;
    let spec = match properties {
        Some(p) => PropertySpec::load(p)?,
        None => PropertySpec::parse(certify::spec::DEFAULT_SPEC)?,
    };
    if let Some(t) = threads {
        if t == 0 {
            return Err(CorralError::invalid("--threads", 0, "must be at least 1"));
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build_global()
            .map_err(|e| CorralError::invalid("--threads", t, e.to_string()))?;
    }
    if let Some(t) = time_limit {
        if !(t.is_finite() && t > 0.0) {
            return Err(CorralError::invalid("--time-limit", t, "must be a positive number of seconds"));
        }
    }
    if budget == Some(0) {
        return Err(CorralError::invalid("--budget", 0, "must be at least 1 evaluation"));
    }
    let run = RunSettings {
        seed: seed.unwrap_or(spec.seed),
        budget: budget.unwrap_or(spec.budget),
        time_limit: time_limit.unwrap_or(spec.time_limit),
        out: out.to_path_buf(),
    };
    let pb = progress_bar(0.0, "certify");
    let progress = |name: &str, done: usize, total: usize| {
        if let Some(pb) = &pb {
            pb.set_length(total as u64);
            pb.set_position(done as u64);
            pb.set_message(name.to_string());
        }
    };
    let report = certify::certify(&s, &spec, &run, &progress)?;
    if let Some(pb) = pb {
        pb.finish_and_clear();
    }
    for p in &report.properties {
        println!(
            "{:<22} {:<15} checked {:>6}  worst {}",
            p.name,
            format!("{:?}", p.status),
            p.checked,
            p.worst.map(|w| format!("{w:.3e}")).unwrap_or("–".into())
        );
    }
    Ok(report.properties.iter().any(|p| p.status == Status::Falsified))
}

fn compare(
    args: &ScenarioArgs,
    properties: Option<&std::path::Path>,
    property: &str,
    seeds: u64,
    budget: usize,
) -> Result<()> {
    if seeds == 0 || budget == 0 {
        return Err(CorralError::invalid("--seeds/--budget", format!("{seeds}/{budget}"), "must be at least 1"));
    }
    let s = args.load()?;
    let spec = match properties {
        Some(p) => corral::certify::spec::PropertySpec::load(p)?,
        None => corral::certify::spec::PropertySpec::parse(corral::certify::spec::DEFAULT_SPEC)?,
    };
    let rows = match property {
        "collision_avoidance" | "connectivity" | "region_convergence" => {
            corral::certify::compare_trajectory(&s, &spec, property, seeds, budget)?
        }
        _ => corral::certify::compare(&s, &spec, property, seeds, budget)?,
    };
    for r in rows {
        println!(
            "| {} | {} | {} | {} | {} | {}/{} | {} |",
            s.name,
            s.options.controller,
            s.options.potentials,
            property,
            r.method,
            r.falsified,
            r.seeds,
            r.median_evaluations.map(|m| format!("{m}")).unwrap_or("–".into())
        );
    }
    Ok(())
}

/// Returns whether the witness was confirmed.
fn replay(path: &std::path::Path) -> Result<bool> {
    let src = std::fs::read_to_string(path).map_err(|e| CorralError::io(path, e))?;
    let w: corral::certify::Witness = serde_json::from_str(&src)
        .map_err(|e| CorralError::Parse { path: path.display().to_string(), message: e.to_string() })?;
    let (ok, v, err) = corral::certify::replay(&w)?;
    println!(
        "{}: {} (violation {v:.6e} ± {err:.1e}, threshold {:.1e})",
        w.property,
        if ok { "confirmed" } else { "NOT confirmed" },
        w.threshold
    );
    Ok(ok)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Eval { scenario, state } => eval(scenario, state),
        Command::Simulate { scenario, out } => simulate(scenario, out),
        Command::Figures { scenario, out } => figures(scenario, out),
        Command::Certify { scenario, properties, budget, seed, time_limit, threads, out } => {
            match certify(scenario, properties.as_deref(), *budget, *seed, *time_limit, *threads, out) {
                Ok(true) => return ExitCode::from(1),
                Ok(false) => Ok(()),
                Err(e) => Err(e),
            }
        }
        Command::Compare { scenario, properties, property, seeds, budget } => {
            compare(scenario, properties.as_deref(), property, *seeds, *budget)
        }
        Command::Replay { witness } => match replay(witness) {
            Ok(true) => Ok(()),
            Ok(false) => return ExitCode::from(1),
            Err(e) => Err(e),
        },
        Command::Residuals { scenario, samples, seed, order, jitter } => {
            residuals(scenario, *samples, *seed, *order, *jitter)
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
