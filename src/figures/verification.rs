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
    let mut panels = Vec::new();
    for (run, name) in [(paper, "paper potentials φ = s²"), (smooth, "smooth potentials φₘ")] {
        let rises: Vec<(f64, f64)> =
            run.samples.windows(2).filter(|w| w[1].v > w[0].v).map(|w| (w[1].point.t, w[1].v)).collect();
        let mut series = vec![("Vₘ(t)".to_string(), color(0), ts(run, |s| s.v), Look::Line)];
        if !rises.is_empty() {
            series.push((format!("{} samples where Vₘ rose", rises.len()), color(1), rises, Look::Points));
        }
        panels.push((format!("Vₘ(t), {name}"), "Vₘ".into(), series, true));
    }
    panel_row(&parts, &panels)?;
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
    // what the second curve is, in words: drawn over r where a neighbour pair sits at r
    let collision_label = match d.sys.collision_pairs {
        crate::system::CollisionPairs::Neighbors => "closest neighbour pair (a collision pair when closer than r)",
        crate::system::CollisionPairs::Sensed => "closest collision pair (every pair closer than r: the curve above)",
    }
    .to_string();
    let status = match d.summary.bounds_status {
        crate::sim::summary::BoundsStatus::Proved => "proved bound from Vₘ(0):",
        crate::sim::summary::BoundsStatus::Conditional => "bound from Vₘ(0), premise sampled:",
        crate::sim::summary::BoundsStatus::Observed => "bound from Vₘ(0), premise not established:",
    };
    // a bound within 0.1 % of its range reads as the range minus the gap
    let near = |b: f64, range: f64, name: &str| {
        if b == range {
            format!("{name} itself (drawn on its line)")
        } else if b.is_finite() && range > 0.0 && (range - b).abs() < 1e-3 * range {
            format!("{name} − {} m", crate::numfmt::sig(range - b, 2))
        } else {
            format!("{} m", crate::numfmt::sig(b, 3))
        }
    };
    let (r, big_r) = (d.sys.pot.r, d.sys.pot.big_r);
    // each panel: its range and its bound from V_m(0) (dashed over the range, so that a
    // bound equal to it still shows), then the measured distances on top
    // a range (solid) and its bound from V_m(0) (dashed)
    let refs = |range: String, value: f64, bound: f64, name: &str| {
        vec![
            (format!("{range} = {value} m"), color(1), flat(value), Look::Line),
            (format!("{status} {}", near(bound, value, name)), color(6), flat(bound), Look::Dashed),
        ]
    };
    let references = [
        refs("danger range r".into(), r, d.summary.min_separation_bound, "r"),
        refs("communication range R".into(), big_r, d.summary.max_neighbor_distance_bound, "R"),
    ];
    let measured = [
        vec![
            (closest, color(0), ts(d.run, |s| s.dist.min_pair), Look::Line),
            (collision_label, color(2), ts(d.run, |s| s.dist.min_collision_pair), Look::Line),
        ],
        vec![("neighbour pairs".into(), color(0), ts(d.run, |s| s.dist.max_neighbor), Look::Line)],
    ];
    let titles = ["Smallest pair distance", "Largest neighbour distance"];
    let panels: Vec<(String, String, PanelSeries, bool)> = references
        .into_iter()
        .zip(measured)
        .zip(titles)
        .map(|((mut series, measured), title)| {
            series.extend(measured);
            (title.to_string(), "distance (m)".to_string(), series, false)
        })
        .collect();
    panel_row(&parts, &panels)?;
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
    let mut panels = Vec::new();
    for l in 0..p {
        let t: Vec<(f64, f64)> = d.run.samples.iter().map(|s| (s.point.t, d.sys.theta[l])).collect();
        let mut series =
            vec![(format!("true value θ{} = {}", sub(&(l + 1).to_string()), d.sys.theta[l]), BLACK, t, Look::Dashed)];
        for i in 0..d.sys.n {
            let label = agent_label(d.sys.n, i);
            series.push((label, color(i), ts(d.run, |s| s.point.th[lay.theta(i, l)]), Look::Line));
        }
        panels.push((
            format!("Estimates of θ{} by each agent", sub(&(l + 1).to_string())),
            "estimate".into(),
            series,
            false,
        ));
    }
    panel_row(&parts, &panels)?;
    Ok(())
}

/// Fig. 7: the control input's norm |u_i(t)| per agent, on a logarithmic axis, with the
/// largest marked.
pub(super) fn fig_control<DB: DrawingBackend, M: Dynamics>(root: DrawingArea<DB, Shift>, d: &FigureData<M>) -> DResult {
    let u = crate::sim::inputs(d.sys, d.run);
    let norm = |v: [f64; 2]| (v[0] * v[0] + v[1] * v[1]).sqrt();
    // a sampled loop holds u between sample instants: drawn as steps, each output's input
    // held until the next output time
    let sampled = d.sys.implementation.sample_period.is_some();
    let mut series = Vec::new();
    for i in 0..d.sys.n {
        let label = agent_label(d.sys.n, i);
        let pts: Vec<(f64, f64)> = d.run.samples.iter().zip(&u).map(|(s, x)| (s.point.t, norm(x[i]))).collect();
        let pts = if sampled { steps(&pts) } else { pts };
        series.push((label, color(i), pts, Look::Line));
    }
    let e = &d.summary.control_effort;
    let marks = [Mark {
        t: e.max_time,
        label: format!("max |u| = {} (agent {})", crate::numfmt::sig(e.max_norm, 3), e.max_agent),
    }];
    let title = if sampled {
        "Control input |uᵢ(t)| per agent (held between samples: steps at the output times)"
    } else {
        "Control input |uᵢ(t)| per agent (at the output times)"
    };
    panel(&root, title, "|u|", &series, true, &marks)
}

/// A staircase through the points: each value held until the next point's time.
fn steps(pts: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(2 * pts.len());
    for (k, &(t, v)) in pts.iter().enumerate() {
        if k > 0 {
            out.push((t, pts[k - 1].1));
        }
        out.push((t, v));
    }
    out
}
