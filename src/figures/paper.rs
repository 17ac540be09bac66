//! The paper's Figs. 1–3: the agents' paths, the region and the agents at several times,
//! and the sums of the target and collision potentials.

use super::data::FigureData;
use super::style::*;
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
    let (x, y) = (range(xs, 0.03), range(ys, 0.06));
    // room below the data for the legend (lower right), so that it covers nothing
    (x, (y.0 - 0.35 * (y.1 - y.0), y.1))
}

/// Fig. 1: paths of all agents and of the region centre, start and end marked.
pub(super) fn fig1<DB: DrawingBackend, M: Dynamics>(root: DrawingArea<DB, Shift>, d: &FigureData<M>) -> DResult {
    let l = d.sys.layout();
    let (xr, yr) = plane_extent(d);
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
    Ok(())
}

/// A sequential palette (dark blue to yellow, after viridis) for `k` of `n` snapshots.
fn time_color(k: usize, n: usize) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] =
        [(68.0, 1.0, 84.0), (59.0, 82.0, 139.0), (33.0, 145.0, 140.0), (94.0, 201.0, 98.0), (220.0, 190.0, 20.0)];
    let f = if n <= 1 { 0.0 } else { k as f64 / (n - 1) as f64 } * (STOPS.len() - 1) as f64;
    let (a, b) = (f.floor() as usize, (f.floor() as usize + 1).min(STOPS.len() - 1));
    let w = f - a as f64;
    let mix = |x: f64, y: f64| (x + w * (y - x)).round() as u8;
    RGBColor(mix(STOPS[a].0, STOPS[b].0), mix(STOPS[a].1, STOPS[b].1), mix(STOPS[a].2, STOPS[b].2))
}

/// What the run shows about entering Ω, as a fact of the run (for titles).
pub(super) fn inside_fact<M: Dynamics>(d: &FigureData<M>) -> String {
    let t_last = d.run.samples.last().map(|s| s.point.t).unwrap_or(0.0);
    match d.summary.all_inside_time {
        Some(t) => format!("every agent inside Ω from t = {t:.2} s"),
        None => format!("not every agent inside Ω at t = {t_last:.1} s"),
    }
}

/// Fig. 2: the region and the agents at several times, one colour per time; the centre's
/// path dashed, each snapshot's centre marked.
pub(super) fn fig2<DB: DrawingBackend, M: Dynamics>(root: DrawingArea<DB, Shift>, d: &FigureData<M>) -> DResult {
    let l = d.sys.layout();
    let (xr, yr) = plane_extent(d);
    let t_last = d.run.samples.last().map(|s| s.point.t).unwrap_or(0.0);
    let fractions = [0.0, 0.15, 0.3, 0.45, 0.6, 0.8, 1.0];
    let title = format!("Ω(t) and the agents at {} times; {}", fractions.len(), inside_fact(d));
    let mut ch = plane_chart(&root, &title, xr, yr, Scale::Figure)?;
    let centre: Vec<(f64, f64)> =
        d.run.samples.iter().map(|s| d.sys.region.centre(s.point.t)).map(|c| (c[0], c[1])).collect();
    ch.draw_series(DashedLineSeries::new(centre, 6, 5, RGBColor(150, 150, 150).stroke_width(1)))
        .map_err(e2s)?
        .label("centre path q₀(t)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], RGBColor(150, 150, 150)));
    for (k, f) in fractions.iter().enumerate() {
        let t = f * t_last;
        let s = d
            .run
            .samples
            .iter()
            .min_by(|a, b| (a.point.t - t).abs().total_cmp(&(b.point.t - t).abs()))
            .expect("samples");
        let col = time_color(k, fractions.len());
        let c = d.sys.region.centre(s.point.t);
        ch.draw_series(LineSeries::new(circle_pts(c, d.sys.pot.r0), col.stroke_width(2)))
            .map_err(e2s)?
            .label(format!("t = {:.1} s", s.point.t))
            .legend(move |(x, y)| Circle::new((x + 10, y), 5, col.filled()));
        ch.draw_series([Cross::new((c[0], c[1]), 6, col.stroke_width(2))]).map_err(e2s)?;
        for i in 0..d.sys.n {
            let q = s.point.x[l.pos(i)];
            ch.draw_series([Circle::new((q[0], q[1]), 5, col.filled()), Circle::new((q[0], q[1]), 5, WHITE)])
                .map_err(e2s)?;
        }
    }
    legend(&mut ch, SeriesLabelPosition::LowerRight, 14)?;
    root.draw(&Text::new("circles: Ω at each time, × its centre; dots: the agents then", (70, 40), font(14)))
        .map_err(e2s)?;
    Ok(())
}

/// Fig. 3: Σ_i P_{i,0}(t) on a logarithmic axis with the time from which every agent is
/// inside Ω, and the sum of collision potentials with what it does not cover.
pub(super) fn fig3<DB: DrawingBackend, M: Dynamics>(root: DrawingArea<DB, Shift>, d: &FigureData<M>) -> DResult {
    let parts = root.split_evenly((2, 1));
    let marks: Vec<Mark> = d
        .summary
        .all_inside_time
        .map(|t| Mark { t, label: format!("all inside Ω from {t:.2} s") })
        .into_iter()
        .collect();
    panel(
        &parts[0],
        "Sum of the agents' target potentials (logarithmic; 0 once all are inside)",
        &sub("Σ P_i0"),
        &[(sub("Σ_i P_i0"), color(0), ts(d.run, |s| s.sum_target), Look::Line)],
        true,
        &marks,
    )?;
    panel(
        &parts[1],
        "Sum of the collision potentials",
        &sub("Σ P_ij"),
        &[(format!("{} over j ∈ Hᵢ", sub("Σ_i Σ_j P_ij")), color(1), ts(d.run, |s| s.sum_collision), Look::Line)],
        false,
        &[],
    )?;
    // what the collision potentials do not cover: the closest unprotected pair
    if let Some(a) = d.summary.pairs_within_danger.iter().find(|a| !a.protected) {
        let text = format!(
            "no collision potential acts on agents {} and {}: they come to {:.3} m < r = {} m (Fig. 5)",
            a.agents[0], a.agents[1], a.min_distance, d.sys.pot.r
        );
        parts[1].draw(&Text::new(text, (90, 42), font(14).color(&RED))).map_err(e2s)?;
    }
    Ok(())
}
