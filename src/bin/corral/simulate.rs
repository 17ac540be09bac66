//! `corral simulate`: run the closed loop; write DIR/trajectory.csv and DIR/summary.json.

use crate::args::{simulate_with_progress, warn_close_approaches, ScenarioArgs};
use crate::Outcome;
use corral::error::Result;
use corral::{io, sim};
use std::path::Path;

pub fn run(args: &ScenarioArgs, out: &Path, compact: bool) -> Result<Outcome> {
    let s = args.load()?;
    // every file of the run lands together, or none does
    let stage = io::staging::Staging::new(out, "simulate", &[])?;
    let run = simulate_with_progress(&s, "simulate");
    let summary = sim::summarize(&s.name, &s.system, &run);
    io::write_atomic(&stage.path().join("trajectory.csv"), io::csv::trajectory(&s.system, &run).as_bytes())?;
    io::write_json(&stage.path().join("summary.json"), &summary)?;
    if corral::interrupt::requested() {
        // an interrupted run writes nothing: the staging directory goes with `stage`
        return Ok(Outcome::Fails);
    }
    stage.commit()?;
    warn_close_approaches(&s, &summary);
    if compact {
        crate::say!(
            "{}",
            serde_json::to_string(&summary).map_err(|e| corral::CorralError::output("summary", e.to_string()))?
        );
    } else {
        crate::say!("{}", io::to_json("summary", &summary)?);
    }
    Ok(ended(&run))
}

/// Exit 0 when the run reached t_end, 1 when it stopped before (a barrier breach, a
/// non-finite state, a collapsed step size): the summary's `stop` says which.
pub fn ended(run: &sim::Run) -> Outcome {
    if run.stop == sim::Stop::ReachedEnd {
        Outcome::Success
    } else {
        eprintln!("the run stopped before t_end: {:?}", run.stop);
        Outcome::Fails
    }
}
