//! The tube figure of `corral enclose`: the widest coordinate of the set's box at the end
//! of each step against time — positions, higher states, estimates — on a logarithmic axis.

use super::style::*;
use crate::error::Result;
use std::path::Path;

/// Draw the widths (t, [positions, higher states, estimates]) of a tube of `scenario` from
/// a box of `radius` into `path`.
pub fn draw(path: &Path, scenario: &str, radius: f64, widths: &[(f64, [f64; 3])]) -> Result<()> {
    let names = ["positions q_i,1", "higher states q_i,k (k ≥ 2)", "estimates θ̂_i"];
    let series: Vec<_> = names
        .iter()
        .enumerate()
        .map(|(k, name)| {
            let pts = widths.iter().map(|(t, w)| (*t, w[k])).filter(|(_, w)| *w > 0.0).collect();
            (name.to_string(), color(k), pts, Look::Line)
        })
        .collect();
    let title = format!("{scenario}: width of the tube from the box of radius {radius} (widest coordinate)");
    png(path, (1000, 620), |root| panel(root, &title, "width", &series, true, &[]))
}
