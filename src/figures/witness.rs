//! Witness figures: the agents at a witness state, or a witness run's paths with the
//! agents and the region at the worst time; the pair in question in red.

use super::style::*;
use crate::certify::report::witness::{View, WitnessPlot};
use crate::error::{CorralError, Result};
use crate::model::Dynamics;
use crate::model::Model;
use crate::point::Point;
use crate::system::System;
use plotters::prelude::*;
use std::path::Path;

/// Draw every figure a certification asked for, as `DIR/{file}.png`.
pub fn draw_all<M: Model>(out: &Path, plots: &[WitnessPlot<M>]) -> Result<()> {
    for p in plots {
        let png = out.join(format!("{}.png", p.file));
        match &p.view {
            View::State(pt) => state_figure(&png, &p.system, pt, &p.title)?,
            View::Run { run, at, mark } => run_figure(&png, &p.system, run, *at, *mark, &p.title)?,
            View::Decay { distance, fit } => decay_figure(&png, distance, fit.as_ref(), &p.title)?,
            View::Histogram { margins, unit } => histogram_figure(&png, margins, unit, &p.title)?,
        }
    }
    Ok(())
}

/// The distance to Ω of a run's farthest agent against time, on a logarithmic axis (the
/// times it is inside Ω are left out), with the decay law fitted to the second half.
pub fn decay_figure(
    path: &Path,
    distance: &[(f64, f64)],
    fit: Option<&crate::certify::campaign::decay::DecayFit>,
    title: &str,
) -> Result<()> {
    register_font();
    let mut series = vec![("distance to Ω (m)".to_string(), color(0), distance.to_vec(), Look::Line)];
    if let Some(f) = fit {
        let pts: Vec<(f64, f64)> = distance.iter().filter(|p| p.0 >= f.window[0]).map(|p| (p.0, f.at(p.0))).collect();
        series.push((format!("fit: {:?}, R² = {:.4}", f.law, f.r2), RED, pts, Look::Dashed));
    }
    png(path, (1000, 600), |root| panel(root, title, "distance to Ω (m)", &series, true, &[]))
}

/// A histogram of a claim's margins over a campaign's runs: √n bins (from 5 to 60) over
/// the finite margins, the violations (margin < 0) in red, a dashed line at 0.
pub fn histogram_figure(path: &Path, margins: &[f64], unit: &str, title: &str) -> Result<()> {
    register_font();
    let v: Vec<f64> = margins.iter().copied().filter(|m| m.is_finite()).collect();
    let (lo, hi) = range(v.iter().copied().chain([0.0]), 0.02);
    let bins = ((v.len() as f64).sqrt().round() as usize).clamp(5, 60);
    let width = (hi - lo) / bins as f64;
    let mut count = vec![0usize; bins];
    for m in &v {
        count[(((m - lo) / width) as usize).min(bins - 1)] += 1;
    }
    let top = count.iter().copied().max().unwrap_or(1).max(1) as f64 * 1.1;
    png(path, (1000, 600), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(title, font(20))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(lo..hi, 0.0..top)
            .map_err(e2s)?;
        chart
            .configure_mesh()
            .x_desc(unit)
            .y_desc("runs")
            .label_style(font(14))
            .axis_desc_style(font(16))
            .draw()
            .map_err(e2s)?;
        chart
            .draw_series(count.iter().enumerate().filter(|(_, c)| **c > 0).map(|(b, &c)| {
                let (x0, x1) = (lo + b as f64 * width, lo + (b + 1) as f64 * width);
                let fill = if x1 <= 0.0 { RED } else { color(0) };
                Rectangle::new([(x0, 0.0), (x1, c as f64)], fill.mix(0.7).filled())
            }))
            .map_err(e2s)?;
        chart.draw_series(DashedLineSeries::new([(0.0, 0.0), (0.0, top)], 6, 4, BLACK.stroke_width(2))).map_err(e2s)?;
        Ok(())
    })
}

/// A witness's figure: the agents at the witness state, neighbour links, the region and
/// the danger discs, the closest pair marked.
pub fn state_figure<M: Dynamics>(path: &Path, sys: &System<M>, pt: &Point<f64>, title: &str) -> Result<()> {
    let d = sys.distances(&pt.x);
    witness_plot(path, sys, pt, &[], &[], (sys.n > 1).then_some(d.min_pair_agents), title)
}

/// A trajectory witness's figure: every agent's path and the region centre's, the agents
/// and the region at the worst time `at`, the pair `mark` (0-based) in red.
pub fn run_figure<M: Dynamics>(
    path: &Path,
    sys: &System<M>,
    run: &crate::sim::Run,
    at: f64,
    mark: Option<(usize, usize)>,
    title: &str,
) -> Result<()> {
    let l = sys.layout();
    let paths: Vec<Vec<(f64, f64)>> = (0..sys.n)
        .map(|i| run.samples.iter().map(|s| (s.point.x[l.pos(i)][0], s.point.x[l.pos(i)][1])).collect())
        .collect();
    let centre: Vec<(f64, f64)> = run
        .samples
        .iter()
        .map(|s| {
            let c = sys.region.centre(s.point.t);
            (c[0], c[1])
        })
        .collect();
    let worst = run
        .samples
        .iter()
        .min_by(|a, b| (a.point.t - at).abs().total_cmp(&(b.point.t - at).abs()))
        .map(|s| s.point.clone())
        .ok_or_else(|| CorralError::output(path.display().to_string(), "the run has no samples"))?;
    witness_plot(path, sys, &worst, &paths, &centre, mark, title)
}

fn witness_plot<M: Dynamics>(
    path: &Path,
    sys: &System<M>,
    pt: &Point<f64>,
    paths: &[Vec<(f64, f64)>],
    centre: &[(f64, f64)],
    mark: Option<(usize, usize)>,
    title: &str,
) -> Result<()> {
    register_font();
    let pos = pt.positions(sys.layout());
    let c = sys.region.centre(pt.t);
    let r0 = sys.pot.r0;
    let grey = RGBColor(160, 160, 160);
    // the legend, in a column at the right: it covers no agent, path or circle, and the
    // axes span the data only
    let mut entries = Vec::new();
    if !centre.is_empty() {
        entries.push(Entry { label: "centre path q₀(t)".into(), key: Key::Line(RGBColor(100, 100, 100), 1) });
    }
    if !paths.is_empty() {
        entries.push(Entry { label: "agents' paths".into(), key: Key::Line(color(0), 1) });
    }
    entries.push(Entry { label: format!("Ω at t = {:.2} s", pt.t), key: Key::Line(BLACK, 1) });
    if sys.neighbors.iter().any(|g| !g.is_empty()) {
        entries.push(Entry { label: "neighbour link".into(), key: Key::Line(grey, 1) });
    }
    entries.push(Entry { label: format!("danger disc r = {} m", sys.pot.r), key: Key::Ring(color(0)) });
    let dist = mark.map(|(a, b)| crate::geometry::dist(pos[a], pos[b]));
    if let (Some((a, b)), Some(dist)) = (mark, dist) {
        entries.push(Entry {
            label: format!("closest pair {}–{}: {} m", a + 1, b + 1, crate::numfmt::sig(dist, 3)),
            key: Key::Line(RED, 3),
        });
    }
    entries.push(Entry { label: "agent (number beside it)".into(), key: Key::Dot(color(0)) });
    let legend_w = legend_width(&entries, 13);
    let xs = paths.iter().flatten().chain(centre).map(|p| p.0);
    let ys = paths.iter().flatten().chain(centre).map(|p| p.1);
    let xr = range(pos.iter().map(|p| p[0]).chain([c[0] - r0, c[0] + r0]).chain(xs), 0.05);
    let yr = range(pos.iter().map(|p| p[1]).chain([c[1] - r0, c[1] + r0]).chain(ys), 0.05);
    let width = if paths.is_empty() { 800 } else { 1200 } + legend_w;
    let (xr, yr, size) = plane_frame(xr, yr, width, legend_w);
    png(path, size, |root| {
        let area = with_legend_beside(root, &entries, 13, legend_w, 50)?;
        let mut ch = plane_chart(&area, title, xr, yr, Scale::Witness)?;
        if !centre.is_empty() {
            ch.draw_series(LineSeries::new(centre.iter().copied(), BLACK.mix(0.4).stroke_width(1))).map_err(e2s)?;
        }
        for (i, p) in paths.iter().enumerate() {
            ch.draw_series(LineSeries::new(p.iter().copied(), color(i).mix(0.7).stroke_width(1))).map_err(e2s)?;
        }
        ch.draw_series(LineSeries::new(circle_pts(c, r0), BLACK.stroke_width(1))).map_err(e2s)?;
        for i in 0..sys.n {
            for &j in sys.neighbors[i].iter().filter(|&&j| j > i) {
                let link = vec![(pos[i][0], pos[i][1]), (pos[j][0], pos[j][1])];
                ch.draw_series(LineSeries::new(link, grey)).map_err(e2s)?;
            }
        }
        for (i, p) in pos.iter().enumerate() {
            ch.draw_series(LineSeries::new(circle_pts(*p, sys.pot.r), color(i).mix(0.5))).map_err(e2s)?;
        }
        if let Some((a, b)) = mark {
            // a segment between the pair and a ring around each: visible even when the two
            // agents are at one point
            ch.draw_series(LineSeries::new(vec![(pos[a][0], pos[a][1]), (pos[b][0], pos[b][1])], RED.stroke_width(3)))
                .map_err(e2s)?;
            for k in [a, b] {
                ch.draw_series([Circle::new((pos[k][0], pos[k][1]), 12, RED.stroke_width(2))]).map_err(e2s)?;
            }
        }
        // agents at one point (to 4 px) are drawn as concentric rings; agents whose labels
        // would touch (within 22 px) share one label, so that no two labels overlap
        let px = (xr.1 - xr.0) / (size.0 - legend_w).max(1) as f64;
        let mut drawn = vec![false; pos.len()];
        for i in 0..pos.len() {
            if drawn[i] {
                continue;
            }
            let group: Vec<usize> =
                (i..pos.len()).filter(|&j| !drawn[j] && crate::geometry::dist(pos[i], pos[j]) <= 4.0 * px).collect();
            let p = pos[i];
            for (k, &j) in group.iter().enumerate().rev() {
                drawn[j] = true;
                let radius = 5 + 3 * k as i32;
                let style = if k == 0 { color(j).filled() } else { color(j).stroke_width(2) };
                ch.draw_series([Circle::new((p[0], p[1]), radius, style)]).map_err(e2s)?;
            }
        }
        let mut labelled = vec![false; pos.len()];
        for i in 0..pos.len() {
            if labelled[i] {
                continue;
            }
            let group: Vec<usize> = (i..pos.len())
                .filter(|&j| !labelled[j] && crate::geometry::dist(pos[i], pos[j]) <= 22.0 * px)
                .collect();
            for &j in &group {
                labelled[j] = true;
            }
            let names: Vec<String> = group.iter().map(|j| (j + 1).to_string()).collect();
            let label = EmptyElement::at((pos[i][0], pos[i][1])) + Text::new(names.join(", "), (9, -20), font(14));
            ch.draw_series([label]).map_err(e2s)?;
        }
        Ok(())
    })
}
