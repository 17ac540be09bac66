//! The `corral` command line: dispatch only; each command is a file of its own.

mod args;
mod certify;
mod compare;
mod enclose;
mod eval;
mod figures;
mod output;
mod progress;
mod replay;
mod residuals;
mod simulate;
mod versus;

use args::Command;
pub use output::Outcome;
use std::process::ExitCode;

fn main() -> ExitCode {
    corral::alloc::keep_freed_memory();
    let cli = match args::parse() {
        Ok(cli) => cli,
        Err(code) => return code,
    };
    // SIGINT/SIGTERM: every long loop stops at its next check and says so; a second
    // signal ends the process at once
    let _ = ctrlc::set_handler(|| {
        if corral::interrupt::requested() {
            std::process::exit(130);
        }
        corral::interrupt::request();
        eprintln!("interrupted: finishing what is in progress (again to stop at once)");
    });
    let result = match &cli.command {
        Command::Template { out } => template(out.as_deref()),
        Command::Generate { kind: args::Generated::Lattice, n, spacing, pairs, out } => {
            corral::scenario::generate::lattice(*n, *spacing, pairs.pairs())
                .and_then(|text| write_new(out.as_deref(), &text))
        }
        Command::Eval { scenario, state, radius, compact } => match radius {
            None => eval::run(scenario, state, *compact),
            Some(r) => eval::enclose(scenario, state, *r, *compact),
        },
        Command::Enclose { scenario, radius, t_end, tol, out } => enclose::run(scenario, *radius, *t_end, *tol, out),
        Command::Simulate { scenario, out, compact } => simulate::run(scenario, out, *compact),
        Command::Figures { scenario, out } => figures::run(scenario, out),
        Command::Certify { scenario, properties, budget, seed, time_limit, threads, out, resume, runs, shard } => {
            let Some(dir) = resume.as_ref().or(out.as_ref()) else {
                eprintln!("error: certify needs --out DIR or --resume DIR (see corral certify --help)");
                return ExitCode::from(2);
            };
            let ov = corral::certify::into_dir::Overrides {
                budget: *budget,
                seed: *seed,
                time_limit: *time_limit,
                resume: resume.is_some(),
                runs: *runs,
            };
            certify::run(scenario, properties.as_deref(), ov, *threads, shard.as_deref(), dir)
        }
        Command::Merge { out, shards } => certify::merge(shards, out),
        Command::Versus { scenario, controllers, properties, budget, seed, time_limit, runs, out } => {
            let ov = corral::certify::into_dir::Overrides {
                budget: *budget,
                seed: *seed,
                time_limit: *time_limit,
                resume: false,
                runs: *runs,
            };
            versus::run(scenario, controllers, properties.as_deref(), ov, out)
        }
        Command::Sweep {
            scenario,
            vary,
            properties,
            runs,
            seed,
            time_limit,
            statistic,
            claim,
            threads,
            shard,
            out,
        } => certify::sweep(
            scenario,
            certify::SweepArgs {
                vary,
                properties: properties.as_deref(),
                runs: *runs,
                seed: *seed,
                time_limit: *time_limit,
                statistic,
                claim,
                threads: *threads,
                shard: shard.as_deref(),
            },
            out,
        ),
        Command::Margin {
            scenario,
            vary,
            claim,
            p_max,
            runs,
            confidence,
            steps,
            properties,
            seed,
            time_limit,
            threads,
            out,
        } => certify::margin(
            scenario,
            certify::MarginArgs {
                vary,
                claim,
                p_max: *p_max,
                runs: *runs,
                confidence: *confidence,
                steps: *steps,
                properties: properties.as_deref(),
                seed: *seed,
                time_limit: *time_limit,
                threads: *threads,
            },
            out,
        ),
        Command::Drift { scenario, sigma, bounds, runs, properties, seed, time_limit, threads, out } => certify::drift(
            scenario,
            certify::DriftArgs {
                sigma: *sigma,
                bounds,
                runs: *runs,
                properties: properties.as_deref(),
                seed: *seed,
                time_limit: *time_limit,
                threads: *threads,
            },
            out,
        ),
        Command::Compare { scenario, properties, property, seeds, budget, time_limit } => {
            compare::run(scenario, properties.as_deref(), property, *seeds, *budget, *time_limit)
        }
        Command::Replay { witness, time_limit } => replay::run(witness, *time_limit),
        Command::Residuals { scenario, samples, seed, order, jitter } => {
            residuals::run(scenario, *samples, *seed, *order, *jitter)
        }
    };
    if corral::interrupt::requested() {
        // certify has written its report of the claims done (unless that would have
        // replaced a finished result); nothing else wrote anything
        return match result {
            Err(e @ corral::CorralError::Interrupted { .. }) => {
                eprintln!("{e}");
                ExitCode::from(130)
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(2)
            }
            Ok(_) => ExitCode::from(130),
        };
    }
    if output::STDOUT_FAILED.load(std::sync::atomic::Ordering::Relaxed) && result.is_ok() {
        return ExitCode::from(2);
    }
    match result {
        Ok(Outcome::Success) => ExitCode::SUCCESS,
        Ok(Outcome::Fails) => ExitCode::from(1),
        Ok(Outcome::Undecided) => ExitCode::from(3),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

/// `corral template`: the commented starting scenario, on stdout or into a new file.
fn template(out: Option<&std::path::Path>) -> corral::Result<Outcome> {
    write_new(out, include_str!("../../../scenarios/template.toml"))
}

/// A scenario text to stdout, or to a file that must not exist yet.
fn write_new(out: Option<&std::path::Path>, text: &str) -> corral::Result<Outcome> {
    match out {
        None => say!("{}", text.trim_end()),
        Some(p) if p.exists() => {
            return Err(corral::CorralError::invalid("--out", p.display(), "exists: a scenario is never overwritten"))
        }
        Some(p) => corral::io::write_atomic(p, text.as_bytes())?,
    }
    Ok(Outcome::Success)
}
