//! `corral enclose`: a tube holding every trajectory from a box of initial states over
//! [0, T], written as DIR/tube.json, with DIR/tube.png (its widths over time).

use crate::args::ScenarioArgs;
use crate::Outcome;
use corral::error::Result;
use corral::io;
use corral::proof::tube::{self, request};
use std::path::Path;

pub fn run(args: &ScenarioArgs, radius: f64, t_end: Option<f64>, tol: Option<f64>, out: &Path) -> Result<Outcome> {
    let s = args.load()?;
    let set = request::settings(&s, radius, t_end, tol, request::Names::FLAGS)?;
    let stage = io::staging::Staging::new(out, "enclose", &[])?;
    let p = crate::progress::Progress::new();
    let tb = tube::enclose(&s.system, &s.initial, &set, |t| p.time("enclose", t, set.t_end))
        .expect("settings() refuses a user's law");
    p.finish();
    let doc = tube::document(&s, &tb)?;
    // an interrupted tube is written too: what it reached holds, and it says where it stopped
    io::write_json(&stage.path().join("tube.json"), &doc)?;
    let widths = tube::report::widths(&s.system, &tb);
    corral::figures::tube::draw(&stage.path().join("tube.png"), &s.name, set.radius, &widths)?;
    stage.commit()?;
    let summary = serde_json::json!({
        "reached": doc["reached"], "complete": doc["complete"], "stop": doc["stop"], "steps": doc["steps"],
        "width_at_reached": doc["width_at_reached"], "proves": doc["proves"],
    });
    crate::say!("{}", io::to_json("tube", &summary)?);
    Ok(if tb.end == tube::End::Reached { Outcome::Success } else { Outcome::Fails })
}
