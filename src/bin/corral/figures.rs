//! `corral figures`: simulate the scenario and the same with the other potentials; write
//! the paper's Figs. 1–3, the verification figures, trajectory.csv and both summaries.

use crate::args::{simulate_with_progress, ScenarioArgs};
use crate::Outcome;
use corral::error::Result;
use corral::potential::Shape;
use corral::scenario::Overrides;
use corral::{io, sim};
use std::path::Path;

pub fn run(args: &ScenarioArgs, out: &Path) -> Result<Outcome> {
    let s = args.load()?;
    // every file of the run lands together, or none does
    let stage = io::staging::Staging::new(out, "figures", &[])?;
    let dir = stage.path().to_path_buf();
    let other_name = match s.options.potentials {
        Shape::Paper => "smooth",
        Shape::Smooth { .. } => "paper",
    };
    let other = s.with_options(&Overrides { potentials: Some(other_name.into()), ..Overrides::default() })?;
    let run = simulate_with_progress(&s, &format!("simulate ({} potentials)", s.options.potentials.name()));
    let other_run = simulate_with_progress(&other, &format!("simulate ({other_name} potentials)"));
    // the written summaries are reproducible to the byte: no wall-clock time in them
    let seconds = run.wall_seconds + other_run.wall_seconds;
    let summary = sim::Summary { wall_seconds: None, ..sim::summarize(&s.name, &s.system, &run) };
    let other_summary = sim::Summary { wall_seconds: None, ..sim::summarize(&other.name, &other.system, &other_run) };
    io::write_atomic(&dir.join("trajectory.csv"), io::csv::trajectory(&s.system, &run).as_bytes())?;
    io::write_json(&dir.join("summary.json"), &summary)?;
    io::write_json(&dir.join(format!("summary_{other_name}_potentials.json")), &other_summary)?;
    let data = corral::figures::FigureData {
        sys: &s.system,
        run: &run,
        summary: &summary,
        other: &other_run,
        shape: s.system.pot.shape,
    };
    corral::figures::write_all(&dir, &data)?;
    if corral::interrupt::requested() {
        // an interrupted run writes nothing: the staging directory goes with `stage`
        return Ok(Outcome::Fails);
    }
    stage.commit()?;
    crate::args::warn_close_approaches(&s, &summary);
    crate::say!("{}", io::to_json("summary", &summary)?);
    for f in corral::figures::FIGURES {
        eprintln!("wrote {}/{f}.png and .svg", out.display());
    }
    eprintln!("wrote {}/{}", out.display(), corral::figures::ANIMATION);
    eprintln!("simulated both runs in {seconds:.2} s of wall-clock time");
    Ok(crate::simulate::ended(&run))
}
