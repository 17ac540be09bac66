//! The command line: the commands, their flags, and what every scenario-reading command
//! shares.

use clap::{Args, Parser, Subcommand};
use corral::error::Result;
use corral::scenario::{Overrides, Scenario};
use std::path::PathBuf;

#[derive(Parser)]
#[command(
    name = "corral",
    version,
    about = "Region tracking control for multi-agent systems with high-order dynamics: implement, simulate, check"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// Options every command that reads a scenario takes.
#[derive(Args, Clone)]
pub struct ScenarioArgs {
    /// Scenario file (TOML).
    #[arg(long)]
    pub scenario: PathBuf,
    /// Override options.controller: "exact" | "paper" | the planted bugs "mutant-alpha2",
    /// "mutant-b-gamma-tau".
    #[arg(long)]
    pub controller: Option<String>,
    /// Override options.potentials ("paper" | "smooth").
    #[arg(long)]
    pub potentials: Option<String>,
    /// Override options.collision_pairs ("neighbors" | "sensed").
    #[arg(long = "collision-pairs")]
    pub collision_pairs: Option<String>,
}

impl ScenarioArgs {
    /// The overrides of the scenario's options.
    pub fn overrides(&self) -> Overrides {
        Overrides {
            controller: self.controller.clone(),
            potentials: self.potentials.clone(),
            collision_pairs: self.collision_pairs.clone(),
        }
    }
    /// Read and validate the scenario; print its warnings.
    pub fn load(&self) -> Result<Scenario> {
        let s = Scenario::load(&self.scenario, &self.overrides())?;
        for w in &s.warnings {
            eprintln!("{w}");
        }
        Ok(s)
    }
}

#[derive(Subcommand)]
pub enum Command {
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
    /// Search for counterexamples to the claims of docs/maths.md §6 (Theorem 1's
    /// conclusions and the steps of its proof); write DIR/report.json, DIR/report.md and
    /// DIR/counterexamples/*.json.
    ///
    /// Each claim ends falsified (a replayed counterexample, with a witness), holds
    /// (searched, nothing found; what was searched is reported), inconclusive (a finite
    /// search cannot decide: an asymptotic claim, a search cut by the time limit),
    /// not_checked (not one check made) or not_applicable (with the reason). Margins are
    /// negative when violated.
    ///
    /// Exit 0 when every claim holds or does not apply, 1 when one is falsified, 3 when
    /// none is falsified but one is inconclusive or not checked, 2 on bad input, 130 when
    /// interrupted (the report of the claims done is written; `--resume DIR` continues).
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
        #[arg(long, required_unless_present = "resume")]
        out: Option<PathBuf>,
        /// Continue the interrupted run in DIR (instead of --out DIR), with the same
        /// scenario, options, spec, seed, budget and time limit: the claims it finished are
        /// kept, the others searched; the report is the one an uninterrupted run writes.
        #[arg(long, value_name = "DIR", conflicts_with = "out")]
        resume: Option<PathBuf>,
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
        /// Wall-clock seconds for the whole comparison (default: the spec's time_limit);
        /// seeds it cuts are counted apart.
        #[arg(long = "time-limit")]
        time_limit: Option<f64>,
    },
    /// Re-check one counterexample from its witness file alone, recomputing every number
    /// that decides it from the scenario and spec it embeds: exit 0 confirmed, 1 not
    /// confirmed, 3 undecided (a re-simulation cut by the spec's time_limit or a signal),
    /// 2 refused (malformed, or inconsistent with its own spec).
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

/// A progress bar on a terminal, nothing otherwise.
pub fn progress_bar(total: f64, label: &str) -> Option<indicatif::ProgressBar> {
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

/// Simulate with a progress bar on a terminal.
pub fn simulate_with_progress(s: &Scenario, label: &str) -> corral::sim::Run {
    let pb = progress_bar(s.sim.t_end, label);
    let run = corral::sim::simulate(&s.system, &s.initial, &s.sim, |t| {
        if let Some(pb) = &pb {
            pb.set_position((t * 100.0).round() as u64);
        }
    });
    if let Some(pb) = pb {
        pb.finish_and_clear();
    }
    run
}

/// Parse the command line; a usage error is one line and a pointer to `--help` (exit 2),
/// `--help` and `--version` print as clap prints them.
pub fn parse() -> std::result::Result<Cli, std::process::ExitCode> {
    use clap::error::ErrorKind;
    use std::process::ExitCode;
    Cli::try_parse().map_err(|e| match e.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
            let _ = e.print();
            ExitCode::SUCCESS
        }
        ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            let _ = e.print();
            ExitCode::from(2)
        }
        _ => {
            // clap's message up to its usage block, on one line (a list of missing
            // arguments follows the first line)
            let text = e.render().to_string();
            let parts: Vec<&str> = text
                .lines()
                .map(str::trim)
                .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
                .filter(|l| !l.is_empty())
                .collect();
            let line = parts.join(" ");
            let line = line.trim_start_matches("error: ");
            eprintln!("error: {} (see `corral --help`)", if line.is_empty() { "bad usage" } else { line });
            ExitCode::from(2)
        }
    })
}
