//! The paper's Figs. 1–3: the agents' paths, the region and the agents at several times,
//! and the sums of the target and collision potentials.

use super::style::*;
use super::FigureData;
use crate::model::Dynamics;
use plotters::coord::Shift;
use plotters::prelude::*;

/// The extent of all positions and region circles, padded, with equal axis scales.
pub(super) fn plane_extent<M: Dynamics>(d: &FigureData<M>) -> ((f64, f64), (f64, f64)) {
    let l = d.sys.layout();
    let r0 = d.sys.pot.r0;
    let xs = d.run.samples.iter().flat_map(|s| {
        let c = d.sys.region.centre(s.point.t);
        (0..d.sys.n).map(move |i| s.point.x[l.pos(i)][0]).chain([c[0] - r0, c[0] + r0])
    });
    let ys = d.run.samples.iter().flat_map(|s| {
        let c = d.sys.region.centre(s.point.t);
        (0..d.sys.n).map(move |i| s.point.x[l.pos(i)][1]).chain([c[1] - r0, c[1] + r0])
    });
    (range(xs, 0.03), range(ys, 0.06))
}

/// Fig. 1: paths of all agents and of the region centre, start and end marked.
pub(super) fn fig1<DB: DrawingBackend, M: Dynamics>(root: DrawingArea<DB, Shift>, d: &FigureData<M>) -> DResult {
    let l = d.sys.layout();
    let (xr, yr) = plane_extent(d);
    root.fill(&WHITE).map_err(e2s)?;
    let mut ch = plane_chart(&root, "Trajectories of the agents and of the region centre", xr, yr, Scale::Figure)?;

    let centre: Vec<(f64, f64)> =
        d.run.samples.iter().map(|s| d.sys.region.centre(s.point.t)).map(|c| (c[0], c[1])).collect();
    ch.draw_series(DashedLineSeries::new(centre.clone(), 8, 5, BLACK.stroke_width(2)))
        .map_err(e2s)?
        .label("region centre q₀(t)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], BLACK.stroke_width(2)));
    if !centre.is_empty() {
        let last_t = d.run.samples.last().map(|s| s.point.t).unwrap_or(0.0);
        let c = d.sys.region.centre(last_t);
        ch.draw_series(LineSeries::new(circle_pts(c, d.sys.pot.r0), BLACK.mix(0.5).stroke_width(1))).map_err(e2s)?;
    }
    for i in 0..d.sys.n {
        let col = color(i);
        let path: Vec<(f64, f64)> =
            d.run.samples.iter().map(|s| (s.point.x[l.pos(i)][0], s.point.x[l.pos(i)][1])).collect();
        ch.draw_series(LineSeries::new(path.clone(), col.stroke_width(2)))
            .map_err(e2s)?
            .label(format!("agent {}", i + 1))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], col.stroke_width(2)));
        if let (Some(&a), Some(&b)) = (path.first(), path.last()) {
            ch.draw_series([Circle::new(a, 6, col.stroke_width(2))]).map_err(e2s)?;
            ch.draw_series([Rectangle::new([(b.0, b.1), (b.0, b.1)], col.filled())]).map_err(e2s)?;
            ch.draw_series([TriangleMarker::new(b, 7, col.filled())]).map_err(e2s)?;
        }
    }
    legend(&mut ch, SeriesLabelPosition::LowerRight, 14)?;
    root.draw(&Text::new("○ start   ▲ end   grey circle: Ω at the final time", (70, 40), font(14))).map_err(e2s)?;
    root.present().map_err(e2s)
}

/// Fig. 2: the region and the agents at several times.
pub(super) fn fig2<DB: DrawingBackend, M: Dynamics>(root: DrawingArea<DB, Shift>, d: &FigureData<M>) -> DResult {
    let l = d.sys.layout();
    let (xr, yr) = plane_extent(d);
    root.fill(&WHITE).map_err(e2s)?;
    let mut ch =
        plane_chart(&root, "All agents converging into and moving with the target region", xr, yr, Scale::Figure)?;

    let t_last = d.run.samples.last().map(|s| s.point.t).unwrap_or(0.0);
    let times: Vec<f64> = [0.0, 0.15, 0.3, 0.45, 0.6, 0.8, 1.0].iter().map(|f| f * t_last).collect();
    for &t in &times {
        let s = d
            .run
            .samples
            .iter()
            .min_by(|a, b| (a.point.t - t).abs().total_cmp(&(b.point.t - t).abs()))
            .expect("samples");
        let c = d.sys.region.centre(s.point.t);
        ch.draw_series(LineSeries::new(circle_pts(c, d.sys.pot.r0), BLACK.stroke_width(1))).map_err(e2s)?;
        ch.draw_series([Text::new(
            format!("t = {:.1} s", s.point.t),
            (c[0] - 0.6 * d.sys.pot.r0, c[1] + 1.08 * d.sys.pot.r0),
            font(14),
        )])
        .map_err(e2s)?;
        for i in 0..d.sys.n {
            let q = s.point.x[l.pos(i)];
            ch.draw_series([Circle::new((q[0], q[1]), 5, color(i).filled())]).map_err(e2s)?;
        }
    }
    for i in 0..d.sys.n {
        let col = color(i);
        ch.draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
            .map_err(e2s)?
            .label(format!("agent {}", i + 1))
            .legend(move |(x, y)| Circle::new((x + 10, y), 5, col.filled()));
    }
    legend(&mut ch, SeriesLabelPosition::LowerRight, 14)?;
    root.present().map_err(e2s)
}

/// Fig. 3: Σ_i P_{i,0}(t) and the sum of collision potentials.
pub(super) fn fig3<DB: DrawingBackend, M: Dynamics>(root: DrawingArea<DB, Shift>, d: &FigureData<M>) -> DResult {
    root.fill(&WHITE).map_err(e2s)?;
    let parts = root.split_evenly((2, 1));
    panel(
        &parts[0],
        "Sum of agent target potential energies",
        "Σ P_i0 (m⁴)",
        &[("Σ_i P_i0".into(), color(0), ts(d.run, |s| s.sum_target), Look::Line)],
        false,
    )?;
    panel(
        &parts[1],
        "Sum of agent collision avoidance potential energies",
        "Σ P_ij",
        &[("Σ_i Σ_j∈H_i P_ij".into(), color(1), ts(d.run, |s| s.sum_collision), Look::Line)],
        false,
    )?;
    root.present().map_err(e2s)
}
