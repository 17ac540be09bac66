//! The `corral` command line: dispatch only; each command is a file of its own.

mod args;
mod certify;
mod compare;
mod eval;
mod figures;
mod replay;
mod residuals;
mod simulate;

use args::{Cli, Command};
use clap::Parser;
use std::process::ExitCode;

/// Print a line on stdout; a closed stdout (`corral … | head`) ends the output quietly
/// instead of panicking.
#[macro_export]
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write;
        let mut out = std::io::stdout().lock();
        if let Err(e) = writeln!(out, $($arg)*) {
            if e.kind() != std::io::ErrorKind::BrokenPipe {
                eprintln!("error: stdout: {e}");
            }
        }
    }};
}

/// What a command ended with, beyond success: the exit status it asks for.
pub enum Outcome {
    /// exit 0
    Success,
    /// exit 1: a claim falsified (certify) or a witness not confirmed (replay)
    Fails,
    /// exit 3 (certify): nothing falsified, but some claim could not be decided
    Undecided,
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                let _ = e.print();
                return if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                    ExitCode::from(2)
                } else {
                    ExitCode::SUCCESS
                };
            }
            // one line: clap's first, and where to look
            let text = e.render().to_string();
            let first = text.lines().next().unwrap_or("bad usage").trim_start_matches("error: ");
            eprintln!("error: {first} (see `corral --help`)");
            return ExitCode::from(2);
        }
    };
    let result = match &cli.command {
        Command::Eval { scenario, state } => eval::run(scenario, state),
        Command::Simulate { scenario, out } => simulate::run(scenario, out),
        Command::Figures { scenario, out } => figures::run(scenario, out),
        Command::Certify { scenario, properties, budget, seed, time_limit, threads, out } => {
            certify::run(scenario, properties.as_deref(), *budget, *seed, *time_limit, *threads, out)
        }
        Command::Compare { scenario, properties, property, seeds, budget } => {
            compare::run(scenario, properties.as_deref(), property, *seeds, *budget)
        }
        Command::Replay { witness } => replay::run(witness),
        Command::Residuals { scenario, samples, seed, order, jitter } => {
            residuals::run(scenario, *samples, *seed, *order, *jitter)
        }
    };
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
