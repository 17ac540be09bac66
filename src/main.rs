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

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Eval { scenario, state } => eval(scenario, state),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
