//! The heatmap of a gain sweep: one cell per grid point, coloured by the statistic, with
//! its value written in it (one row for a single vary).

use super::style::*;
use crate::certify::campaign::sweep_files::Heatmap;
use crate::error::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// A colour from dark blue (0) through green to yellow (1), a viridis-like ramp.
fn ramp(t: f64) -> RGBColor {
    const STOPS: [(f64, [f64; 3]); 5] = [
        (0.0, [68.0, 1.0, 84.0]),
        (0.25, [59.0, 82.0, 139.0]),
        (0.5, [33.0, 145.0, 140.0]),
        (0.75, [94.0, 201.0, 98.0]),
        (1.0, [253.0, 231.0, 37.0]),
    ];
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    let k = STOPS.iter().position(|s| s.0 >= t).unwrap_or(4).max(1);
    let (a, b) = (STOPS[k - 1], STOPS[k]);
    let u = (t - a.0) / (b.0 - a.0);
    let c = |i: usize| (a.1[i] + u * (b.1[i] - a.1[i])).round() as u8;
    RGBColor(c(0), c(1), c(2))
}

/// Draw a sweep's heatmap into `path` (the [`DrawHeatmap`] that `corral sweep` and
/// `corral merge` pass to certify).
///
/// [`DrawHeatmap`]: crate::certify::campaign::sweep_files::DrawHeatmap
pub fn draw(path: &Path, map: &Heatmap) -> Result<()> {
    heatmap(path, map)
}

/// The colour bar: the ramp from `lo` (bottom) to `hi` (top) with five values marked.
fn colour_bar<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, lo: f64, hi: f64, label: &str) -> DResult {
    let (_, h) = area.dim_in_pixel();
    let (top, bottom) = (50i32, h as i32 - 60);
    let (x0, x1) = (20i32, 44i32);
    // one pixel row at a time, so that no row is left white
    for y in top..=bottom {
        let f = (bottom - y) as f64 / (bottom - top).max(1) as f64;
        area.draw(&PathElement::new(vec![(x0, y), (x1, y)], ramp(f))).map_err(e2s)?;
    }
    area.draw(&Rectangle::new([(x0, top), (x1, bottom)], BLACK.stroke_width(1))).map_err(e2s)?;
    for k in 0..=4 {
        let f = k as f64 / 4.0;
        let y = bottom - (f * (bottom - top) as f64).round() as i32;
        area.draw(&PathElement::new(vec![(x1, y), (x1 + 5, y)], BLACK)).map_err(e2s)?;
        let v = lo + f * (hi - lo);
        area.draw(&Text::new(crate::numfmt::sig(v, 3), (x1 + 8, y), font(12).pos(Pos::new(HPos::Left, VPos::Center))))
            .map_err(e2s)?;
    }
    area.draw(&Text::new(label.to_string(), (x0 - 8, top - 28), font(12))).map_err(e2s)?;
    Ok(())
}

/// Draw `path`: `map.cells[i][j]` is the value at x = `xs[i]`, y = `ys[j]` (None:
/// undefined, drawn grey), with its notes below the value; the colour scale's range is
/// `map.fixed` or the values' own, drawn as a colour bar at the right.
pub fn heatmap(path: &Path, map: &Heatmap) -> Result<()> {
    register_font();
    let (xname, xs) = (&map.x.0, &map.x.1);
    let (yname, ys) = (&map.y.0, &map.y.1);
    let cells = &map.cells;
    let vals: Vec<f64> = cells.iter().flatten().flatten().copied().filter(|v| v.is_finite()).collect();
    let (lo, hi) = map.fixed.unwrap_or_else(|| {
        let lo = vals.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = vals.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if lo.is_finite() {
            (lo, if hi > lo { hi } else { lo + 1.0 })
        } else {
            (0.0, 1.0)
        }
    });
    let (nx, ny) = (xs.len(), ys.len().max(1));
    let lines = map.notes.iter().flatten().map(|n| n.len()).max().unwrap_or(0);
    let h = (160 + (40 + 16 * lines) * ny).clamp(320, 1400) as u32;
    let bar_w = 130u32;
    png(path, (1000 + bar_w, h), |root| {
        let (main, bar) = root.split_horizontally(1000);
        colour_bar(&bar, lo, hi, &map.scale)?;
        let mut chart = ChartBuilder::on(&main)
            .caption(&map.title, font(15))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(-0.5..nx as f64 - 0.5, -0.5..ny as f64 - 0.5)
            .map_err(e2s)?;
        let label = |v: &[f64], x: &f64| {
            let k = x.round();
            if (x - k).abs() < 1e-6 && k >= 0.0 && (k as usize) < v.len() {
                format!("{}", v[k as usize])
            } else {
                String::new()
            }
        };
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(nx.min(20))
            .y_labels(ny.min(20))
            .x_label_formatter(&|x| label(xs, x))
            .y_label_formatter(&|y| if ys.is_empty() { String::new() } else { label(ys, y) })
            .x_desc(xname)
            .y_desc(yname)
            .label_style(font(13))
            .axis_desc_style(font(15))
            .draw()
            .map_err(e2s)?;
        for (i, col) in cells.iter().enumerate() {
            for (j, v) in col.iter().enumerate() {
                let (x, y) = (i as f64, j as f64);
                let fill = match v {
                    Some(v) if v.is_finite() => ramp((v - lo) / (hi - lo)),
                    _ => RGBColor(200, 200, 200),
                };
                chart
                    .draw_series([Rectangle::new([(x - 0.5, y - 0.5), (x + 0.5, y + 0.5)], fill.filled())])
                    .map_err(e2s)?;
                let ink = if v.is_some_and(|v| (v - lo) / (hi - lo) > 0.6) { BLACK } else { WHITE };
                let mut text = vec![v.map(|v| crate::numfmt::sig(v, 3)).unwrap_or_else(|| "–".into())];
                text.extend(map.notes.get(i).and_then(|c| c.get(j)).cloned().unwrap_or_default());
                let first = -(8 * (text.len() as i32 - 1));
                for (k, t) in text.into_iter().enumerate() {
                    let size = if k == 0 { 14 } else { 12 };
                    let at = EmptyElement::at((x, y))
                        + Text::new(
                            t,
                            (0, first + 16 * k as i32),
                            font(size).color(&ink).pos(Pos::new(HPos::Center, VPos::Center)),
                        );
                    chart.draw_series([at]).map_err(e2s)?;
                }
            }
        }
        Ok(())
    })
}
