//! `corral residuals`: the residual of the Lyapunov identity (17) over sampled states, for
//! both controllers and both potentials (a Markdown table).

use crate::args::ScenarioArgs;
use crate::Outcome;
use corral::certify::measure::residuals;
use corral::error::{CorralError, Result};
use corral::scenario::{RawScenario, Scenario};

pub fn run(args: &ScenarioArgs, samples: usize, seed: u64, order: Option<usize>, jitter: f64) -> Result<Outcome> {
    let path = &args.scenario;
    let src = corral::io::read_text(path)?;
    let mut raw = RawScenario::parse(&src).map_err(|e| match e {
        CorralError::Parse { message, .. } => CorralError::Parse { path: path.display().to_string(), message },
        other => other,
    })?;
    if let Some(m) = order {
        raw = residuals::with_order(raw, m)?;
    }
    let s = Scenario::from_schema(raw, &args.overrides())?;
    let rows = residuals::table(&s, &args.overrides(), samples, seed, jitter)?;
    crate::say!("{}", residuals::markdown(&rows).trim_end());
    Ok(Outcome::Success)
}
