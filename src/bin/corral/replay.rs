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
        "{}: {} (margin {:.6e} ± {:.1e}, negative = violated; threshold {:.1e}){}",
        w.property,
        if r.confirmed && r.proved {
            "confirmed and proved again"
        } else if r.confirmed {
            "confirmed"
        } else if r.cut {
            "UNDECIDED (the re-simulation reached the spec's time_limit first)"
        } else {
            "NOT confirmed"
        },
        r.margin,
        r.error,
        w.threshold,
        r.detail.map(|d| format!("; {d}")).unwrap_or_default()
    );
    Ok(if r.confirmed {
        Outcome::Success
    } else if r.cut {
        Outcome::Undecided
    } else {
        Outcome::Fails
    })
}
