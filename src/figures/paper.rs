//! The paper's Figs. 1–3: the agents' paths, the region and the agents at several times,
//! and the sums of the target and collision potentials.

use super::data::FigureData;
use super::style::*;
use crate::model::Dynamics;
use plotters::coord::Shift;
use plotters::prelude::*;

/// The extent of every position along the run, the region centre's path and the region's
/// circle at each time of `circles` (None: at every sample), padded.
pub fn plane_extent<M: Dynamics>(d: &FigureData<M>, circles: Option<&[f64]>) -> ((f64, f64), (f64, f64)) {
    let l = d.sys.layout();
    let r0 = d.sys.pot.r0;
    let all: Vec<f64> = d.run.samples.iter().map(|s| s.point.t).collect();
    let rings: Vec<[f64; 2]> = circles.unwrap_or(&all).iter().map(|&t| d.sys.region.centre(t)).collect();
    let pts = || {
        d.run.samples.iter().flat_map(|s| {
            let c = d.sys.region.centre(s.point.t);
            (0..d.sys.n).map(move |i| s.point.x[l.pos(i)]).chain([c])
        })
    };
    let xs = pts().map(|p| p[0]).chain(rings.iter().flat_map(|c| [c[0] - r0, c[0] + r0]));
    let ys = pts().map(|p| p[1]).chain(rings.iter().flat_map(|c| [c[1] - r0, c[1] + r0]));
    (range(xs, 0.03), range(ys, 0.06))
}

/// The legend column of Figs. 1–2 (px), at the right of the plane.
pub const PLANE_LEGEND: u32 = 250;

/// The times of Fig. 2's snapshots: fractions of the run's span, at samples.
fn snapshot_times<M: Dynamics>(d: &FigureData<M>) -> Vec<f64> {
    let t_last = d.run.samples.last().map(|s| s.point.t).unwrap_or(0.0);
    [0.0, 0.15, 0.3, 0.45, 0.6, 0.8, 1.0]
        .iter()
        .filter_map(|f| {
            let t = f * t_last;
            d.run.samples.iter().map(|s| s.point.t).min_by(|a, b| (a - t).abs().total_cmp(&(b - t).abs()))
        })
        .collect()
}

/// The size and the equal-aspect ranges of Fig. 1 (`snapshots` false: Ω drawn at the final
/// time) or Fig. 2 (Ω at each snapshot).
pub fn plane_layout<M: Dynamics>(d: &FigureData<M>, snapshots: bool) -> ((f64, f64), (f64, f64), (u32, u32)) {
    let times =
        if snapshots { snapshot_times(d) } else { d.run.samples.last().map(|s| s.point.t).into_iter().collect() };
    let (x, y) = plane_extent(d, Some(&times));
    plane_frame(x, y, 1200 + PLANE_LEGEND, PLANE_LEGEND)
}

/// The agents' legend entries: one per agent up to the palette's eight colours, else one
/// for all (the colours repeat).
fn agent_entries(n: usize, key: impl Fn(RGBColor) -> Key) -> Vec<Entry> {
    (0..n).map(|i| Entry { label: agent_label(n, i), key: key(color(i)) }).filter(|e| !e.label.is_empty()).collect()
}

/// Fig. 1: paths of all agents and of the region centre, start and end marked.
pub(super) fn fig1<DB: DrawingBackend, M: Dynamics>(root: DrawingArea<DB, Shift>, d: &FigureData<M>) -> DResult {
    let l = d.sys.layout();
    let (xr, yr, _) = plane_layout(d, false);
    let mut entries = vec![Entry { label: "region centre q₀(t)".into(), key: Key::Dashed(BLACK) }];
    entries.extend(agent_entries(d.sys.n, |c| Key::Line(c, 2)));
    entries.push(Entry { label: "start".into(), key: Key::Ring(BLACK) });
    entries.push(Entry { label: "end".into(), key: Key::Triangle(BLACK) });
    entries.push(Entry { label: "Ω at the final time".into(), key: Key::Line(RGBColor(128, 128, 128), 1) });
    let area = with_legend_beside(&root, &entries, 15, PLANE_LEGEND, 60)?;
    let mut ch = plane_chart(&area, "Trajectories of the agents and of the region centre", xr, yr, Scale::Figure)?;

    let centre: Vec<(f64, f64)> =
        d.run.samples.iter().map(|s| d.sys.region.centre(s.point.t)).map(|c| (c[0], c[1])).collect();
    ch.draw_series(DashedLineSeries::new(centre.clone(), 8, 5, BLACK.stroke_width(2))).map_err(e2s)?;
    if !centre.is_empty() {
        let last_t = d.run.samples.last().map(|s| s.point.t).unwrap_or(0.0);
        let c = d.sys.region.centre(last_t);
        ch.draw_series(LineSeries::new(circle_pts(c, d.sys.pot.r0), BLACK.mix(0.5).stroke_width(1))).map_err(e2s)?;
    }
    for i in 0..d.sys.n {
        let col = color(i);
        let path: Vec<(f64, f64)> =
            d.run.samples.iter().map(|s| (s.point.x[l.pos(i)][0], s.point.x[l.pos(i)][1])).collect();
        ch.draw_series(LineSeries::new(path.clone(), col.stroke_width(2))).map_err(e2s)?;
        if let (Some(&a), Some(&b)) = (path.first(), path.last()) {
            ch.draw_series([Circle::new(a, 6, col.stroke_width(2))]).map_err(e2s)?;
            ch.draw_series([TriangleMarker::new(b, 7, col.filled())]).map_err(e2s)?;
        }
    }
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
    let (xr, yr, _) = plane_layout(d, true);
    let snaps: Vec<&crate::sim::Sample> =
        snapshot_times(d).into_iter().filter_map(|t| d.run.samples.iter().find(|s| s.point.t == t)).collect();
    let grey = RGBColor(150, 150, 150);
    let mut entries = vec![Entry { label: "centre path q₀(t)".into(), key: Key::Dashed(grey) }];
    for (k, s) in snaps.iter().enumerate() {
        entries.push(Entry {
            label: format!("Ω at t = {:.1} s", s.point.t),
            key: Key::Line(time_color(k, snaps.len()), 2),
        });
    }
    entries.push(Entry { label: "agents at that time".into(), key: Key::Dot(time_color(0, snaps.len())) });
    let area = with_legend_beside(&root, &entries, 15, PLANE_LEGEND, 60)?;
    let title = format!("Ω(t) and the agents at {} times; {}", snaps.len(), inside_fact(d));
    let mut ch = plane_chart(&area, &title, xr, yr, Scale::Figure)?;
    let centre: Vec<(f64, f64)> =
        d.run.samples.iter().map(|s| d.sys.region.centre(s.point.t)).map(|c| (c[0], c[1])).collect();
    ch.draw_series(DashedLineSeries::new(centre, 6, 5, grey.stroke_width(1))).map_err(e2s)?;
    for (k, s) in snaps.iter().enumerate() {
        let col = time_color(k, snaps.len());
        let c = d.sys.region.centre(s.point.t);
        ch.draw_series(LineSeries::new(circle_pts(c, d.sys.pot.r0), col.stroke_width(2))).map_err(e2s)?;
        ch.draw_series([Cross::new((c[0], c[1]), 6, col.stroke_width(2))]).map_err(e2s)?;
        for i in 0..d.sys.n {
            let q = s.point.x[l.pos(i)];
            ch.draw_series([Circle::new((q[0], q[1]), 5, col.filled()), Circle::new((q[0], q[1]), 5, WHITE)])
                .map_err(e2s)?;
        }
    }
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
        &[("sum over the agents of the target potential".into(), color(0), ts(d.run, |s| s.sum_target), Look::Line)],
        true,
        &marks,
    )?;
    let mut series = vec![(
        "sum over the collision pairs (j in H_i) of the collision potential".to_string(),
        color(1),
        ts(d.run, |s| s.sum_collision),
        Look::Line,
    )];
    // what the collision potentials do not cover: the closest unprotected pair, in the legend
    if let Some(a) = d.summary.pairs_within_danger.iter().find(|a| !a.protected) {
        let text = format!(
            "no collision potential acts on agents {} and {}: they come to {} m < r = {} m (Fig. 5)",
            a.agents[0],
            a.agents[1],
            crate::numfmt::sig(a.min_distance, 3),
            d.sys.pot.r
        );
        series.push((text, RED, Vec::new(), Look::Line));
    }
    panel(&parts[1], "Sum of the collision potentials", &sub("Σ P_ij"), &series, false, &[])?;
    Ok(())
}
