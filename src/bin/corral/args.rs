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
    /// Override options.controller: "exact" | "exact-seeded" | "paper" | the planted bugs
    /// "mutant-alpha2", "mutant-b-gamma-tau", "mutant-tau-sign", "mutant-gamma-inverse",
    /// "mutant-own-agent".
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

/// The scenario generators of `corral generate`.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum Generated {
    /// N agents on a square lattice (corral::scenario::generate::lattice).
    Lattice,
}

/// The collision pairs a generated scenario names (`options.collision_pairs`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Pairs {
    /// Every agent within r.
    Sensed,
    /// Neighbours closer than r, as the paper.
    Neighbors,
}

impl Pairs {
    /// The library's name for the choice.
    pub fn pairs(self) -> corral::system::CollisionPairs {
        match self {
            Pairs::Sensed => corral::system::CollisionPairs::Sensed,
            Pairs::Neighbors => corral::system::CollisionPairs::Neighbors,
        }
    }
}

#[derive(Subcommand)]
pub enum Command {
    /// Print a commented scenario to start from (scenarios/template.toml), or write it to
    /// FILE (refused if FILE exists).
    Template {
        /// Write here instead of stdout.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Write a generated scenario to stdout, or to FILE (refused if FILE exists):
    /// `lattice`, N agents of the paper's model on a square lattice herded into a moving
    /// disc (docs/formats.md, "Generated scenarios").
    Generate {
        /// What to generate.
        #[arg(value_enum)]
        kind: Generated,
        /// Number of agents N.
        #[arg(long)]
        n: usize,
        /// Distance between lattice rows and columns (m), strictly between r = 0.5 and R = 1.
        #[arg(long, default_value_t = 0.8)]
        spacing: f64,
        /// The collision pairs written (`options.collision_pairs`): every pair within r
        /// (`sensed`), or as the paper only neighbours closer than r (`neighbors`).
        #[arg(long, value_enum, default_value_t = Pairs::Sensed)]
        pairs: Pairs,
        /// Write here instead of stdout.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Simulate the closed loop; write DIR/trajectory.csv and DIR/summary.json (formats:
    /// docs/formats.md) and print the summary.
    Simulate {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// Output directory (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// Print the summary as one line of JSON (default: indented).
        #[arg(long)]
        compact: bool,
    },
    /// Enclose every trajectory of the closed loop from a box of initial states over [0, T]
    /// in validated interval arithmetic (Lohner's method); write DIR/tube.json
    /// (docs/formats.md) and print what the tube proves. Exit 0 when the tube reaches T,
    /// 1 when it stops before (tube.json says why and holds what was reached).
    Enclose {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// Every coordinate of the initial state (positions, higher states, estimates)
        /// within this distance of the scenario's; 0 encloses the one run.
        #[arg(long, default_value_t = 0.0)]
        radius: f64,
        /// The horizon T (s), at most the scenario's simulation.t_end (its default).
        #[arg(long = "t-end")]
        t_end: Option<f64>,
        /// Step size control: the centre's Taylor remainder at most tol·h per step
        /// (default 1e-8, so about 1e-8 of width per simulated second).
        /// It sets the width and the cost, never the soundness.
        #[arg(long)]
        tol: Option<f64>,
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
    /// both controllers and both potentials, or only those --controller and --potentials
    /// name (a Markdown table).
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
    /// Each claim ends proved (holds with a proof in interval arithmetic, over the set
    /// the report names), falsified (a replayed counterexample, with a witness; "falsified
    /// (proved)" when the counterexample is proved too), holds (searched, nothing found;
    /// what was searched is reported), inconclusive (a finite search cannot decide: an
    /// asymptotic claim, a search cut by the time limit), not_checked (not one check made)
    /// or not_applicable (with the reason). Margins are negative when violated.
    ///
    /// Exit 0 when every claim holds, is proved or does not apply, 1 when one is falsified, 3 when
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
        /// Sampled runs of the campaign of the trajectory claims (overrides the spec's
        /// campaign.runs; the scenario's own initial state is simulated besides).
        #[arg(long)]
        runs: Option<usize>,
        /// Do part K of N (K = 1..N): the runs whose index k has k mod N = K − 1 and the
        /// claims not decided by runs at the positions with that residue; writes
        /// DIR/shard.json. `corral merge` combines the N shard directories.
        #[arg(long, value_name = "K/N")]
        shard: Option<String>,
    },
    /// Controllers side by side: certify the scenario under each controller of
    /// --controllers with the same spec, seed and budget (the same sampled states, initial
    /// conditions and runs for each); write DIR/versus.json, DIR/versus.md (one table, a
    /// column per controller: each claim's verdict and worst margin, then the scenario's own
    /// run with its control effort) and each controller's report in DIR/CONTROLLER/. Exit 1
    /// if a claim is falsified under some controller, 3 if one is undecided.
    Versus {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// Comma-separated controller names, at least two (e.g. exact,paper).
        #[arg(long)]
        controllers: String,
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
        /// Sampled runs of the campaign of the trajectory claims (overrides the spec's
        /// campaign.runs).
        #[arg(long)]
        runs: Option<usize>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
    /// The margin to failure of one number of the scenario file: by bisection with the same
    /// campaign (seed, initial conditions, noise draws) at every value, the value up to which
    /// --claim's violation probability has its Clopper–Pearson upper bound ≤ --p-max; write
    /// DIR/margin.json and DIR/margin.md (the bracketing values with their intervals, the
    /// monotonicity assumed and what the evaluated values say of it).
    Margin {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// KEY=LO..HI — the number varied (e.g. implementation.delay=0..0.2); the end that
        /// passes is taken as the safe one.
        #[arg(long)]
        vary: String,
        /// The trajectory claim: collision_avoidance, collision_pair_avoidance, connectivity
        /// or lyapunov_along_runs.
        #[arg(long)]
        claim: String,
        /// The bound on the violation probability.
        #[arg(long = "p-max")]
        p_max: f64,
        /// Sampled runs per value (overrides the spec's campaign.runs).
        #[arg(long)]
        runs: Option<usize>,
        /// Confidence of the (two-sided) Clopper–Pearson interval.
        #[arg(long, default_value_t = 0.95)]
        confidence: f64,
        /// Bisection steps after the two ends.
        #[arg(long, default_value_t = 6)]
        steps: usize,
        /// Property spec (TOML; its [campaign] is the campaign at each value); default:
        /// properties/paper.toml (compiled in).
        #[arg(long)]
        properties: Option<PathBuf>,
        /// Seed (overrides the spec); the same at every value.
        #[arg(long)]
        seed: Option<u64>,
        /// Wall-clock seconds per value's campaign (overrides the spec).
        #[arg(long = "time-limit")]
        time_limit: Option<f64>,
        /// Worker threads (default: all cores). The outputs do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
    /// The parameter drift of the three adaptation laws on the scenario's loop (its sample
    /// period, noise, delay… as the file has them): under the tuning-function law,
    /// σ-modification (--sigma) and projection onto --box, the scenario's own run and a
    /// campaign of bounded_estimates; write DIR/drift.json, DIR/drift.csv (max |θ̂| of the
    /// own runs against time), DIR/drift.md and DIR/drift.png. Exit 3: bounded for all time
    /// is inconclusive on a finite horizon.
    Drift {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// σ of the σ-modification law (Θ̂̇ = Γ(τ − σΘ̂)).
        #[arg(long)]
        sigma: f64,
        /// LO..HI — the projection's box, for every parameter of every agent.
        #[arg(long = "box", allow_hyphen_values = true)]
        bounds: String,
        /// Sampled runs of each law's campaign (overrides the spec's campaign.runs; 0: the
        /// scenario's own run only).
        #[arg(long)]
        runs: Option<usize>,
        /// Property spec (TOML; its [campaign] is each law's campaign); default:
        /// properties/paper.toml (compiled in).
        #[arg(long)]
        properties: Option<PathBuf>,
        /// Seed (overrides the spec); the same under every law.
        #[arg(long)]
        seed: Option<u64>,
        /// Wall-clock seconds per law's own run and per law's campaign (overrides the spec).
        #[arg(long = "time-limit")]
        time_limit: Option<f64>,
        /// Worker threads (default: all cores). The outputs do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
    /// Run the campaign of the trajectory claims at every point of a grid over one or two
    /// numbers of the scenario file; write DIR/sweep.csv, DIR/sweep.md (per point: the
    /// violation probability of each trajectory claim with its 95 % interval, the smallest
    /// separation, the median time to enter Ω, the median V_m(0)) and DIR/sweep.png (a
    /// heatmap of --statistic).
    Sweep {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// PATH=LO..HI:K — K values from LO to HI of the number at PATH in the scenario
        /// file (e.g. gains.collision=0.1..1.0:10); once or twice.
        #[arg(long, required = true)]
        vary: Vec<String>,
        /// Property spec (TOML; its [campaign] is the campaign at each point); default:
        /// properties/paper.toml (compiled in).
        #[arg(long)]
        properties: Option<PathBuf>,
        /// Sampled runs per point (overrides campaign.runs).
        #[arg(long)]
        runs: Option<usize>,
        /// Seed (overrides the spec); the same initial conditions at every point.
        #[arg(long)]
        seed: Option<u64>,
        /// Wall-clock seconds per point's campaign (overrides the spec).
        #[arg(long = "time-limit")]
        time_limit: Option<f64>,
        /// The heatmap's statistic: violation_probability (of --claim), min_separation,
        /// time_to_enter or v0.
        #[arg(long, default_value = "violation_probability")]
        statistic: String,
        /// The claim of violation_probability.
        #[arg(long, default_value = "collision_avoidance")]
        claim: String,
        /// Worker threads (default: all cores). The outputs do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Do part K of N: the grid points p with p mod N = K − 1; writes
        /// DIR/sweep-shard.json for `corral merge`.
        #[arg(long, value_name = "K/N")]
        shard: Option<String>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
    /// Combine the N directories of a `certify --shard K/N` run into the report the
    /// unsharded run writes (report.json, report.md, campaign.json, witnesses, figures),
    /// or those of a `sweep --shard K/N` run into its sweep.csv, sweep.md and sweep.png.
    /// Refuses shards of different scenarios, specs, seeds or versions, and a missing or
    /// repeated shard.
    Merge {
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
        /// The shard directories, in any order.
        #[arg(required = true, value_name = "SHARD_DIR")]
        shards: Vec<PathBuf>,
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
    /// that decides it from the scenario and spec it embeds — or a tube.json (of enclose,
    /// or beside a certify report), recomputing the tube from the scenario and settings it
    /// carries: exit 0 confirmed, 1 not confirmed, 3 undecided (a re-simulation cut by the
    /// time limit or a signal), 2 refused (malformed, or inconsistent with its own spec).
    Replay {
        /// Witness file (JSON) written by certify, or a tube.json.
        witness: PathBuf,
        /// Wall-clock seconds for the re-simulation (default: the embedded spec's
        /// time_limit). More time can only decide more: it never changes what a confirmed
        /// or refuted witness says.
        #[arg(long = "time-limit")]
        time_limit: Option<f64>,
    },
    /// Print u, θ̂̇, V, V̇ (by differentiating V_m) and V̇ claimed by (17) at one state, as JSON.
    Eval {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// State file (JSON): {"t": time, "q": q[agent][order][x, y], "theta_hat":
        /// θ̂[agent][parameter]}; docs/formats.md, examples in scenarios/states/.
        #[arg(long)]
        state: PathBuf,
        /// Enclose every field over the box of states within this distance of the state
        /// file's in every coordinate (positions, higher states, estimates; t exact): each
        /// field is printed as [lo, hi], in outward-rounded interval arithmetic.
        #[arg(long)]
        radius: Option<f64>,
        /// Print one line of JSON (default: indented).
        #[arg(long)]
        compact: bool,
    },
}

/// Simulate with progress on stderr (simulated time against t_end).
pub fn simulate_with_progress(s: &Scenario, label: &str) -> corral::sim::Run {
    let p = crate::progress::Progress::new();
    let t_end = s.sim.t_end;
    let run = corral::sim::simulate(&s.system, &s.initial, &s.sim, |t| p.time(label, t, t_end));
    p.finish();
    run
}

/// A warning line on stderr for each pair of a run that came closer than the danger radius
/// r (the first five, then how many more), saying whether a collision potential protects it.
pub fn warn_close_approaches(s: &Scenario, summary: &corral::sim::Summary) {
    let r = s.system.pot.r;
    let v = &summary.pairs_within_danger;
    for a in v.iter().take(5) {
        eprintln!(
            "warning: agents {} and {} came within {} m (r = {r} m) at t = {:.2} s: {}",
            a.agents[0],
            a.agents[1],
            corral::numfmt::sig(a.min_distance, 3),
            a.time,
            if a.protected {
                "a protected pair (it carries a collision potential)"
            } else {
                "not protected (no collision potential acts on it; --collision-pairs sensed adds one)"
            }
        );
    }
    if v.len() > 5 {
        eprintln!("warning: and {} more pairs within r (summary.json: pairs_within_danger)", v.len() - 5);
    }
}

/// Parse the command line; a usage error is one line and a pointer to `--help` (exit 2),
/// `--help` and `--version` print as clap prints them.
pub fn parse() -> std::result::Result<Cli, std::process::ExitCode> {
    use clap::error::ErrorKind;
    use clap::{CommandFactory, FromArgMatches};
    use std::process::ExitCode;
    const MORE: &str = "File formats (scenario, state, spec, outputs, exit codes): docs/formats.md. \
                        Notation, formulas and the claims: docs/maths.md. A scenario to start from: corral template.";
    let cmd = Cli::command().after_help(MORE).mut_subcommands(|c| c.after_help(MORE));
    cmd.try_get_matches().and_then(|m| Cli::from_arg_matches(&m)).map_err(|e| match e.kind() {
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
            // the subcommand's own help when the error is inside one
            let names = ["template", "simulate", "figures", "residuals", "certify", "compare", "replay", "eval"];
            let help = match std::env::args().nth(1).filter(|a| names.contains(&a.as_str())) {
                Some(c) => format!("corral {c} --help"),
                None => "corral --help".into(),
            };
            eprintln!("error: {} (see `{help}`)", if line.is_empty() { "bad usage" } else { line });
            ExitCode::from(2)
        }
    })
}
