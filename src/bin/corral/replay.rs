//! `corral replay`: re-check one counterexample from its witness file alone.

use crate::Outcome;
use corral::certify::{self, Witness};
use corral::error::{CorralError, Result};
use std::path::Path;

pub fn run(path: &Path) -> Result<Outcome> {
    let src = std::fs::read_to_string(path).map_err(|e| CorralError::io(path, e))?;
    let w: Witness = serde_json::from_str(&src)
        .map_err(|e| CorralError::Parse { path: path.display().to_string(), message: e.to_string() })?;
    let r = certify::replay(&w)?;
    println!(
        "{}: {} (violation {:.6e} ± {:.1e}, threshold {:.1e})",
        w.property,
        if r.confirmed { "confirmed" } else { "NOT confirmed" },
        r.violation,
        r.error,
        w.threshold
    );
    Ok(if r.confirmed { Outcome::Success } else { Outcome::Fails })
}
