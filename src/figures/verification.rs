//! The verification figures: V_m(t) for both potentials, the distances against r, R and the
//! bounds from V_m(0), and the estimates θ̂(t) against θ.

use super::data::FigureData;
use super::style::*;
use crate::model::Dynamics;
use crate::potential::Shape;
use plotters::coord::Shift;
use plotters::prelude::*;

/// V_m(t) on a log axis, paper and smooth potentials side by side.
pub(super) fn fig_lyapunov<DB: DrawingBackend, M: Dynamics>(
    root: DrawingArea<DB, Shift>,
    d: &FigureData<M>,
) -> DResult {
    let parts = root.split_evenly((1, 2));
    let (paper, smooth) = match d.shape {
        Shape::Paper => (d.run, d.other),
        Shape::Smooth { .. } => (d.other, d.run),
    };
    for (area, run, name) in
        [(&parts[0], paper, "paper potentials φ = s²"), (&parts[1], smooth, "smooth potentials φₘ")]
    {
        let rises: Vec<(f64, f64)> =
            run.samples.windows(2).filter(|w| w[1].v > w[0].v).map(|w| (w[1].point.t, w[1].v)).collect();
        let mut series = vec![("Vₘ(t)".to_string(), color(0), ts(run, |s| s.v), Look::Line)];
        if !rises.is_empty() {
            series.push((format!("{} samples where Vₘ rose", rises.len()), color(1), rises, Look::Points));
        }
        panel(area, &format!("Vₘ(t), {name}"), "Vₘ", &series, true, &[])?;
    }
    Ok(())
}

/// Distances against r, R and the bounds from V_m(0).
pub(super) fn fig_distances<DB: DrawingBackend, M: Dynamics>(
    root: DrawingArea<DB, Shift>,
    d: &FigureData<M>,
) -> DResult {
    let parts = root.split_evenly((1, 2));
    let t: Vec<f64> = d.run.samples.iter().map(|s| s.point.t).collect();
    let flat = |v: f64| t.iter().map(|&x| (x, v)).collect::<Vec<_>>();
    // the ranges solid, the bounds dashed over them: a bound equal to its range (the
    // neighbour bound is R when V_m(0) allows it) still shows both
    let closest = match d.summary.pairs_within_danger.iter().find(|a| !a.protected) {
        Some(a) => format!("all pairs (closest unprotected: {}–{})", a.agents[0], a.agents[1]),
        None => "all pairs".into(),
    };
    let status = match d.summary.bounds_status {
        crate::sim::summary::BoundsStatus::Proved => "proved bound from Vₘ(0):",
        crate::sim::summary::BoundsStatus::Conditional => "bound from Vₘ(0), premise sampled:",
        crate::sim::summary::BoundsStatus::Observed => "bound from Vₘ(0), premise not established:",
    };
    // each panel: its distance against its range and its bound from V_m(0) (dashed)
    let bounds = [
        (
            "Smallest pair distance",
            "danger range r",
            d.sys.pot.r,
            format!("{status} {:.2e}", d.summary.min_separation_bound),
            d.summary.min_separation_bound,
        ),
        (
            "Largest neighbour distance",
            "communication range R",
            d.sys.pot.big_r,
            format!("{status} {:.6}", d.summary.max_neighbor_distance_bound),
            d.summary.max_neighbor_distance_bound,
        ),
    ];
    let measured = [
        vec![
            (closest, color(0), ts(d.run, |s| s.dist.min_pair), Look::Line),
            ("collision pairs".into(), color(2), ts(d.run, |s| s.dist.min_collision_pair), Look::Line),
        ],
        vec![("neighbour pairs".into(), color(0), ts(d.run, |s| s.dist.max_neighbor), Look::Line)],
    ];
    for (k, ((title, range, value, label, bound), mut series)) in bounds.into_iter().zip(measured).enumerate() {
        series.push((format!("{range} = {value}"), color(1), flat(value), Look::Line));
        series.push((label, color(6), flat(bound), Look::Dashed));
        panel(&parts[k], title, "distance (m)", &series, false, &[])?;
    }
    Ok(())
}

/// θ̂(t) against θ.
pub(super) fn fig_estimates<DB: DrawingBackend, M: Dynamics>(
    root: DrawingArea<DB, Shift>,
    d: &FigureData<M>,
) -> DResult {
    let lay = d.sys.layout();
    let p = lay.p;
    let parts = root.split_evenly((1, p));
    for l in 0..p {
        let mut series = Vec::new();
        for i in 0..d.sys.n {
            series.push((
                format!("θ̂{}", sub(&format!("{},{}", i + 1, l + 1))),
                color(i),
                ts(d.run, |s| s.point.th[lay.theta(i, l)]),
                Look::Line,
            ));
        }
        let t: Vec<(f64, f64)> = d.run.samples.iter().map(|s| (s.point.t, d.sys.theta[l])).collect();
        series.push((format!("θ{} = {}", sub(&(l + 1).to_string()), d.sys.theta[l]), BLACK, t, Look::Dashed));
        panel(&parts[l], &format!("Estimates of θ{}", sub(&(l + 1).to_string())), "estimate", &series, false, &[])?;
    }
    Ok(())
}
