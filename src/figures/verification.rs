//! The verification figures: V_m(t) for both potentials, the distances against r, R and the
//! bounds from V_m(0), and the estimates θ̂(t) against θ.

use super::style::*;
use super::FigureData;
use crate::model::Dynamics;
use crate::potential::Shape;
use plotters::coord::Shift;
use plotters::prelude::*;

/// V_m(t) on a log axis, paper and smooth potentials side by side.
pub(super) fn fig_lyapunov<DB: DrawingBackend, M: Dynamics>(
    root: DrawingArea<DB, Shift>,
    d: &FigureData<M>,
) -> DResult {
    root.fill(&WHITE).map_err(e2s)?;
    let parts = root.split_evenly((1, 2));
    let (paper, smooth) = match d.shape {
        Shape::Paper => (d.run, d.other),
        Shape::Smooth { .. } => (d.other, d.run),
    };
    for (area, run, name) in
        [(&parts[0], paper, "paper potentials φ = s²"), (&parts[1], smooth, "smooth potentials φ_m")]
    {
        let rises: Vec<(f64, f64)> =
            run.samples.windows(2).filter(|w| w[1].v > w[0].v).map(|w| (w[1].point.t, w[1].v)).collect();
        let mut series = vec![("V_m(t)".to_string(), color(0), ts(run, |s| s.v), Look::Line)];
        if !rises.is_empty() {
            series.push(("samples where V_m rose".to_string(), color(1), rises, Look::Points));
        }
        panel(area, &format!("V_m(t), {name}"), "V_m", &series, true)?;
    }
    root.present().map_err(e2s)
}

/// Distances against r, R and the certified bounds.
pub(super) fn fig_distances<DB: DrawingBackend, M: Dynamics>(
    root: DrawingArea<DB, Shift>,
    d: &FigureData<M>,
) -> DResult {
    root.fill(&WHITE).map_err(e2s)?;
    let parts = root.split_evenly((1, 2));
    let t: Vec<f64> = d.run.samples.iter().map(|s| s.point.t).collect();
    let flat = |v: f64| t.iter().map(|&x| (x, v)).collect::<Vec<_>>();
    panel(
        &parts[0],
        "Smallest pair distance",
        "distance (m)",
        &[
            ("all pairs".into(), color(0), ts(d.run, |s| s.dist.min_pair), Look::Line),
            ("collision pairs".into(), color(2), ts(d.run, |s| s.dist.min_collision_pair), Look::Line),
            ("danger range r".into(), color(1), flat(d.sys.pot.r), Look::Dashed),
            (
                format!("certified bound {:.2e}", d.summary.certified_min_separation),
                color(6),
                flat(d.summary.certified_min_separation),
                Look::Dashed,
            ),
        ],
        false,
    )?;
    panel(
        &parts[1],
        "Largest neighbour distance",
        "distance (m)",
        &[
            ("neighbour pairs".into(), color(0), ts(d.run, |s| s.dist.max_neighbor), Look::Line),
            ("communication range R".into(), color(1), flat(d.sys.pot.big_r), Look::Dashed),
            (
                format!("certified bound {:.6}", d.summary.certified_max_neighbor_distance),
                color(6),
                flat(d.summary.certified_max_neighbor_distance),
                Look::Dashed,
            ),
        ],
        false,
    )?;
    root.present().map_err(e2s)
}

/// θ̂(t) against θ.
pub(super) fn fig_estimates<DB: DrawingBackend, M: Dynamics>(
    root: DrawingArea<DB, Shift>,
    d: &FigureData<M>,
) -> DResult {
    root.fill(&WHITE).map_err(e2s)?;
    let lay = d.sys.layout();
    let p = lay.p;
    let parts = root.split_evenly((1, p));
    for l in 0..p {
        let mut series = Vec::new();
        for i in 0..d.sys.n {
            series.push((
                format!("θ̂_{},{}", i + 1, l + 1),
                color(i),
                ts(d.run, |s| s.point.th[lay.theta(i, l)]),
                Look::Line,
            ));
        }
        let t: Vec<(f64, f64)> = d.run.samples.iter().map(|s| (s.point.t, d.sys.theta[l])).collect();
        series.push((format!("θ_{} = {}", l + 1, d.sys.theta[l]), BLACK, t, Look::Dashed));
        panel(&parts[l], &format!("Estimates of θ_{}", l + 1), "estimate", &series, false)?;
    }
    root.present().map_err(e2s)
}
