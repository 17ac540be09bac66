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

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Eval { scenario, state } => eval(scenario, state),
        Command::Simulate { scenario, out } => simulate(scenario, out),
        Command::Figures { scenario, out } => figures(scenario, out),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
