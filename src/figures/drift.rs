//! The drift figure of `corral drift`: max_{i,l} |θ̂_{i,l}| of the scenario's own run
//! against time under each adaptation law, on a logarithmic axis.

use super::style::*;
use crate::certify::campaign::drift::Drift;
use crate::error::Result;
use std::path::Path;

/// Draw a drift comparison into `path` (the [`DrawDrift`] that `corral drift` passes to
/// certify).
///
/// [`DrawDrift`]: crate::certify::campaign::drift::DrawDrift
pub fn draw(path: &Path, d: &Drift) -> Result<()> {
    let series: Vec<_> = d
        .laws
        .iter()
        .enumerate()
        .map(|(k, l)| {
            let pts = l.t.iter().copied().zip(l.max_theta_hat.iter().copied()).collect();
            (format!("{} — {}", l.label, l.stop), color(k), pts, Look::Line)
        })
        .collect();
    // the loop's departures are drift.md's: a caption holds the comparison only
    let title = format!("{}: the estimates under three adaptation laws (own run)", d.scenario);
    png(path, (1000, 620), |root| panel(root, &title, "max |θ̂_i,l|", &series, true, &[]))
}
