//! A tube.json re-checked from its contents alone (`corral replay FILE`): the scenario
//! text, options and settings it carries rebuild the tube, and every number that decides
//! what the file says — each segment's box, the box at `reached`, the enclosures and the
//! words of `proves`, how far it reached and whether it is complete — is recomputed; the
//! file is confirmed only if each of its boxes and enclosures holds the recomputed one and
//! its words are the recomputed words.

use super::report::tube_json;
use super::request::{self, Names};
use super::run::{enclose, End, Settings, Tube};
use crate::error::{CorralError, Result};
use crate::model::Model;
use crate::scenario::{Overrides, Scenario};
use serde_json::{json, Value};

/// tube.json for a tube of `s`'s closed loop from its initial state: [`tube_json`] with the
/// scenario's text and options, so that the file can be re-checked alone.
pub fn document<M: Model>(s: &Scenario<M>, tube: &Tube) -> Result<Value> {
    let mut doc = tube_json(&s.name, &s.system, &s.initial, tube, s.sim.output_dt);
    doc["scenario_source"] = json!(s.to_toml()?);
    doc["options"] = json!({
        "controller": s.system.law_name(),
        "potentials": s.options.potentials.name(),
        "collision_pairs": s.options.collision_pairs.name(),
    });
    Ok(doc)
}

/// What a replay of a tube.json found.
#[derive(Debug, Clone, PartialEq)]
pub struct TubeReplay {
    /// every box, enclosure and word of the file holds the recomputed one
    pub confirmed: bool,
    /// the recomputation was stopped (the time limit, a signal) before the file's `reached`
    pub cut: bool,
    /// the first discrepancy, or what was compared
    pub detail: String,
}

const NAMES: Names = Names { radius: "tube.radius", t_end: "tube.t_end", tol: "tube.settings.tol" };

fn field<'a>(doc: &'a Value, path: &str) -> Result<&'a Value> {
    doc.pointer(&format!("/{}", path.replace('.', "/"))).ok_or_else(|| {
        CorralError::invalid(
            format!("tube.{path}"),
            "missing",
            "is required (a tube.json of corral enclose or certify)",
        )
    })
}

fn number(doc: &Value, path: &str) -> Result<f64> {
    field(doc, path)?.as_f64().ok_or_else(|| {
        CorralError::invalid(
            format!("tube.{path}"),
            field(doc, path).map(|v| v.to_string()).unwrap_or_default(),
            "must be a number",
        )
    })
}

/// [lo, hi] from a file's pair, null ends read as ∓∞.
fn pair(v: &Value) -> Option<[f64; 2]> {
    let a = v.as_array().filter(|a| a.len() == 2)?;
    let end = |x: &Value, inf: f64| if x.is_null() { Some(inf) } else { x.as_f64() };
    Some([end(&a[0], f64::NEG_INFINITY)?, end(&a[1], f64::INFINITY)?])
}

/// Whether the file's [lo, hi] `a` holds the recomputed `b` (both as written).
fn holds(a: &Value, b: &Value) -> bool {
    match (pair(a), pair(b)) {
        (Some(a), Some(b)) => a[0] <= b[0] && b[1] <= a[1],
        _ => false,
    }
}

/// Re-check a tube.json (`doc`) from its contents alone; `time_limit` (s) bounds the
/// recomputation (more time decides more, never differently). An error is a file that
/// cannot be re-checked as it stands: malformed, or settings the scenario refuses.
pub fn replay(doc: &Value, time_limit: Option<f64>) -> Result<TubeReplay> {
    let source = field(doc, "scenario_source")?.as_str().ok_or_else(|| {
        CorralError::invalid("tube.scenario_source", "not a string", "must be the scenario's TOML text")
    })?;
    let opt = |k: &str| doc.pointer(&format!("/options/{k}")).and_then(Value::as_str).map(str::to_string);
    let ov = Overrides {
        controller: opt("controller"),
        potentials: opt("potentials"),
        collision_pairs: opt("collision_pairs"),
    };
    let s = Scenario::parse(source, &ov).map_err(|e| match e {
        CorralError::Invalid { field, value, rule } => {
            CorralError::Invalid { field: format!("tube.scenario_source.{field}"), value, rule }
        }
        other => other,
    })?;
    let mut set = request::settings(
        &s,
        number(doc, "radius")?,
        Some(number(doc, "t_end")?),
        Some(number(doc, "settings.tol")?),
        NAMES,
    )?;
    for (path, v) in [("settings.first_step", &mut set.first_step), ("settings.max_step", &mut set.max_step)] {
        let x = number(doc, path)?;
        if !(x.is_finite() && x > 0.0) {
            return Err(CorralError::invalid(format!("tube.{path}"), x, "must be a positive finite number"));
        }
        *v = x;
    }
    let budget = number(doc, "settings.max_intervals")?;
    if !(budget >= 1.0 && budget <= super::run::MAX_INTERVALS as f64 && budget.fract() == 0.0) {
        return Err(CorralError::invalid(
            "tube.settings.max_intervals",
            budget,
            format!("must be a whole number from 1 to {}", super::run::MAX_INTERVALS),
        ));
    }
    set.max_intervals = budget as usize;
    let reached = number(doc, "reached")?;
    let set = Settings {
        deadline: time_limit.map(|t| std::time::Instant::now() + std::time::Duration::from_secs_f64(t)),
        ..set
    };
    let again = enclose(&s.system, &s.initial, &set, |_| {}).ok_or_else(|| {
        CorralError::invalid("tube.options.controller", "a user's law", "a tube needs the scenario's own law")
    })?;
    // the file may end before the recomputation does (its own time limit, a signal): the
    // tube is deterministic, so its pieces are the recomputed ones up to its `reached`
    let upto = again.pieces.iter().take_while(|p| p.t[1] <= reached).count();
    let short = again.reached() < reached;
    if short && matches!(again.end, End::TimeLimit | End::Interrupted) {
        return Ok(TubeReplay {
            confirmed: false,
            cut: true,
            detail: format!(
                "the recomputation was stopped at t = {} before the file's reached = {reached}",
                again.reached()
            ),
        });
    }
    let truncated = if upto < again.pieces.len() {
        let mut t = again.clone();
        t.pieces.truncate(upto);
        t.end = End::Interrupted;
        if let Some(last) = t.pieces.last() {
            t.end_set.t = last.t[1];
            t.end_set.hull = last.end.clone();
        }
        t
    } else {
        again
    };
    let fresh = document(&s, &truncated)?;
    let not = |detail: String| Ok(TubeReplay { confirmed: false, cut: false, detail });
    if fresh["reached"] != doc["reached"] {
        return not(format!("reached {} in the file, {} recomputed", doc["reached"], fresh["reached"]));
    }
    let complete = truncated.end == End::Reached;
    if doc["complete"] != json!(complete) {
        return not(format!("complete = {} in the file, {complete} recomputed", doc["complete"]));
    }
    if doc["columns"] != fresh["columns"] {
        return not("the columns are not the scenario's state columns".into());
    }
    let columns: Vec<String> =
        fresh["columns"].as_array().into_iter().flatten().filter_map(|c| c.as_str().map(str::to_string)).collect();
    let (mine, theirs) = (field(doc, "segments")?.as_array(), fresh["segments"].as_array());
    let (Some(mine), Some(theirs)) = (mine, theirs) else { return not("segments is not a list".into()) };
    if mine.len() != theirs.len() {
        return not(format!("{} segments in the file, {} recomputed", mine.len(), theirs.len()));
    }
    for (k, (a, b)) in mine.iter().zip(theirs).enumerate() {
        if a["t"] != b["t"] {
            return not(format!("segment {k}: t = {} in the file, {} recomputed", a["t"], b["t"]));
        }
        if let Some(c) = columns.iter().find(|c| !holds(&a["box"][c.as_str()], &b["box"][c.as_str()])) {
            return not(format!(
                "segment {k} (t ∈ {}), {c}: {} does not hold the recomputed {}",
                a["t"],
                a["box"][c.as_str()],
                b["box"][c.as_str()]
            ));
        }
    }
    if let Some(c) = columns.iter().find(|c| !holds(&doc["end"]["box"][c.as_str()], &fresh["end"]["box"][c.as_str()])) {
        return not(format!(
            "the box at reached, {c}: {} does not hold the recomputed {}",
            doc["end"]["box"][c.as_str()],
            fresh["end"]["box"][c.as_str()]
        ));
    }
    for key in ["min_pair_distance", "min_collision_pair_distance", "max_neighbor_distance", "V_m0"] {
        if !holds(&doc["proves"][key], &fresh["proves"][key]) {
            return not(format!(
                "proves.{key}: {} does not hold the recomputed {}",
                doc["proves"][key], fresh["proves"][key]
            ));
        }
    }
    for key in ["no_collision", "connectivity", "all_inside"] {
        if doc["proves"][key] != fresh["proves"][key] {
            return not(format!(
                "proves.{key}: {} in the file, {} recomputed",
                doc["proves"][key], fresh["proves"][key]
            ));
        }
    }
    Ok(TubeReplay {
        confirmed: true,
        cut: false,
        detail: format!(
            "{} segments over [{}, {reached}], the box at reached and every enclosure of proves hold the recomputed ones; no_collision {}, connectivity {}",
            mine.len(),
            s.initial.t,
            fresh["proves"]["no_collision"],
            fresh["proves"]["connectivity"]
        ),
    })
}
