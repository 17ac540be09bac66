//! `corral replay`: re-check one counterexample from its witness file alone, or a tube
//! from its tube.json alone.

use crate::Outcome;
use corral::certify::{self, Witness};
use corral::error::Result;
use std::path::Path;

pub fn run(path: &Path, time_limit: Option<f64>) -> Result<Outcome> {
    if let Some(t) = time_limit {
        certify::into_dir::check_time_limit(t)?;
    }
    let src = corral::io::read_text(path)?;
    // a tube.json (corral enclose, certify's [proof]) is re-checked as a tube
    if let Ok(doc) = serde_json::from_str::<serde_json::Value>(&src) {
        if doc.get("segments").is_some() {
            return tube(&doc, time_limit);
        }
    }
    let mut w: Witness = corral::io::from_json(&src, &format!("witness {}", path.display()))?;
    // the limit bounds only how long the re-simulation may run, never what it decides
    if let Some(t) = time_limit {
        w.spec.time_limit = t;
    }
    let r = certify::replay(&w)?;
    crate::say!(
        "{}: {} (margin {:.6e} ± {:.1e}, negative = violated; threshold {:.1e}){}",
        w.property,
        if r.confirmed && r.proved {
            "confirmed and proved again"
        } else if r.confirmed {
            "confirmed"
        } else if r.cut {
            "UNDECIDED (the re-simulation reached the time limit first: give it more with --time-limit)"
        } else {
            "NOT confirmed"
        },
        r.margin,
        r.error,
        w.threshold,
        r.detail.map(|d| format!("; {d}")).unwrap_or_default()
    );
    Ok(outcome(r.confirmed, r.cut))
}

/// A tube.json recomputed from the scenario and settings it carries.
fn tube(doc: &serde_json::Value, time_limit: Option<f64>) -> Result<Outcome> {
    let r = corral::proof::tube::replay::replay(doc, time_limit)?;
    crate::say!(
        "tube: {}; {}",
        if r.confirmed {
            "confirmed"
        } else if r.cut {
            "UNDECIDED (the recomputation reached the time limit first: give it more with --time-limit)"
        } else {
            "NOT confirmed"
        },
        r.detail
    );
    Ok(outcome(r.confirmed, r.cut))
}

/// The exit of a replay: confirmed, undecided (cut by the time limit), or not confirmed.
fn outcome(confirmed: bool, cut: bool) -> Outcome {
    if confirmed {
        Outcome::Success
    } else if cut {
        Outcome::Undecided
    } else {
        Outcome::Fails
    }
}
