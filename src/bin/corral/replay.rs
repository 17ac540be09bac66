//! `corral replay`: re-check one counterexample from its witness file alone.

use crate::Outcome;
use corral::certify::{self, Witness};
use corral::error::Result;
use std::path::Path;

pub fn run(path: &Path) -> Result<Outcome> {
    let src = corral::io::read_text(path)?;
    let w: Witness = corral::io::from_json(&src, &format!("witness {}", path.display()))?;
    let r = certify::replay(&w)?;
    crate::say!(
        "{}: {} (violation {:.6e} ± {:.1e}, threshold {:.1e})",
        w.property,
        if r.confirmed { "confirmed" } else { "NOT confirmed" },
        r.violation,
        r.error,
        w.threshold
    );
    Ok(if r.confirmed { Outcome::Success } else { Outcome::Fails })
}
