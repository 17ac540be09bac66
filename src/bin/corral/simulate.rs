//! `corral simulate`: run the closed loop; write DIR/trajectory.csv and DIR/summary.json.

use crate::args::{simulate_with_progress, ScenarioArgs};
use crate::Outcome;
use corral::error::Result;
use corral::{io, sim};
use std::path::Path;

pub fn run(args: &ScenarioArgs, out: &Path) -> Result<Outcome> {
    let s = args.load()?;
    io::ensure_dir(out)?;
    let run = simulate_with_progress(&s, "simulate");
    let summary = sim::summarize(&s.name, &s.system, &run);
    io::write_atomic(&out.join("trajectory.csv"), io::csv::trajectory(&s.system, &run).as_bytes())?;
    io::write_json(&out.join("summary.json"), &summary)?;
    println!("{}", io::to_json("summary", &summary)?);
    Ok(Outcome::Success)
}
