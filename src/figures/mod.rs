//! The figures, as PNG and SVG (plotters): the paper's Figs. 1–3 (`paper`), the
//! verification figures (`verification`), the witness figures of `certify`
//! ([`witness`]), a sweep's heatmap ([`sweep`]), the adaptation laws' [`drift`] and a tube's
//! widths ([`tube`]); what they share is in `style`.

pub mod animation;
pub mod data;
pub mod drift;
pub mod paper;
pub mod style;
pub mod sweep;
pub mod tube;
mod verification;
pub mod witness;

pub use data::FigureData;

use crate::error::{CorralError, Result};
use crate::model::Dynamics;
use paper::{fig1, fig2, fig3, plane_layout};
use plotters::prelude::*;
use std::path::Path;
use style::register_font;
use verification::{fig_control, fig_distances, fig_estimates, fig_lyapunov};

macro_rules! render {
    ($dir:expr, $name:expr, $size:expr, $f:ident, $d:expr) => {{
        let png = $dir.join(format!("{}.png", $name));
        let svg = $dir.join(format!("{}.svg", $name));
        let tmp_png = $dir.join(format!(".{}.tmp.png", $name));
        let tmp_svg = $dir.join(format!(".{}.tmp.svg", $name));
        let fail = |e: String| CorralError::output(format!("figure {}", $name), e);
        // every figure on a white page, presented once drawn (the backend written out when
        // its area is dropped, before the rename)
        {
            let area = BitMapBackend::new(&tmp_png, $size).into_drawing_area();
            area.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
            $f(area.clone(), $d).map_err(fail)?;
            area.present().map_err(|e| fail(e.to_string()))?;
        }
        {
            let area = SVGBackend::new(&tmp_svg, $size).into_drawing_area();
            area.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
            $f(area.clone(), $d).map_err(fail)?;
            area.present().map_err(|e| fail(e.to_string()))?;
        }
        std::fs::rename(&tmp_png, &png).map_err(|e| CorralError::io(&png, e))?;
        std::fs::rename(&tmp_svg, &svg).map_err(|e| CorralError::io(&svg, e))?;
    }};
}

/// The names of the figures written, without extension.
pub const FIGURES: [&str; 7] = [
    "fig1_trajectories",
    "fig2_region_snapshots",
    "fig3_potentials",
    "fig4_lyapunov",
    "fig5_distances",
    "fig6_estimates",
    "fig7_control",
];

/// The animation of the run that `write_all` writes beside the figures.
pub const ANIMATION: &str = "animation.svg";

/// Write every figure as PNG and SVG into `dir`, and the animation.
pub fn write_all<M: Dynamics>(dir: &Path, d: &FigureData<M>) -> Result<()> {
    register_font();
    render!(dir, FIGURES[0], plane_layout(d, false).2, fig1, d);
    render!(dir, FIGURES[1], plane_layout(d, true).2, fig2, d);
    render!(dir, FIGURES[2], (900, 700), fig3, d);
    render!(dir, FIGURES[3], (1200, 450), fig_lyapunov, d);
    render!(dir, FIGURES[4], (1200, 450), fig_distances, d);
    render!(dir, FIGURES[5], (1200, 420), fig_estimates, d);
    render!(dir, FIGURES[6], (1200, 450), fig_control, d);
    crate::io::write_atomic(&dir.join(ANIMATION), animation::svg(d).as_bytes())?;
    Ok(())
}
