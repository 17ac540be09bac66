//! What every figure shares: the font (DejaVu Sans, kept in the repository so text renders
//! the same everywhere), the colours, ranges with equal aspect for the plane, the chart of
//! the plane, the time-series panel and the legend box.

use crate::sim::Run;
use plotters::coord::ranged1d::{Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

pub(super) fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // the bytes are a valid TrueType font shipped with the crate
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

pub(super) type DResult = std::result::Result<(), String>;

/// How a series is drawn.
#[derive(Clone, Copy, PartialEq)]
pub(super) enum Look {
    Line,
    Dashed,
    Points,
}

pub(super) fn color(i: usize) -> RGBColor {
    const C: [RGBColor; 8] = [
        RGBColor(0, 114, 178),
        RGBColor(213, 94, 0),
        RGBColor(0, 158, 115),
        RGBColor(204, 121, 167),
        RGBColor(230, 159, 0),
        RGBColor(86, 180, 233),
        RGBColor(120, 120, 120),
        RGBColor(240, 228, 66),
    ];
    C[i % C.len()]
}

/// Draw a PNG of `size` into `path` with `draw` on a white page: into a temporary file
/// beside it, renamed into place once drawn (a failed figure never leaves a half-drawn one).
pub(super) fn png(
    path: &std::path::Path,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend, Shift>) -> DResult,
) -> crate::error::Result<()> {
    register_font();
    let tmp = path.with_extension("tmp.png");
    let drawn = (|| -> DResult {
        let root = BitMapBackend::new(&tmp, size).into_drawing_area();
        root.fill(&WHITE).map_err(e2s)?;
        draw(&root)?;
        root.present().map_err(e2s)
    })();
    drawn.map_err(|e| crate::error::CorralError::output(path.display().to_string(), e))?;
    std::fs::rename(&tmp, path).map_err(|e| crate::error::CorralError::io(path, e))
}

pub(super) fn e2s<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

pub(super) fn font(size: u32) -> TextStyle<'static> {
    ("sans-serif", size).into_font().into()
}

pub(super) fn range(vals: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in vals.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let span = (hi - lo).max(1e-9);
    (lo - pad * span, hi + pad * span)
}

/// A circle as a closed polyline fine enough to look round at any size a figure is drawn.
pub(super) fn circle_pts(c: [f64; 2], r: f64) -> Vec<(f64, f64)> {
    (0..=720)
        .map(|k| k as f64 / 720.0 * std::f64::consts::TAU)
        .map(|a| (c[0] + r * a.cos(), c[1] + r * a.sin()))
        .collect()
}

pub(super) fn plane_size(x: (f64, f64), y: (f64, f64), width: u32) -> (u32, u32) {
    let plot_w = width as f64 - 90.0;
    let h = plot_w * (y.1 - y.0) / (x.1 - x.0) + 110.0;
    (width, h.clamp(320.0, 1400.0) as u32)
}

/// [`plane_size`], with the shorter range widened about its middle where the height was
/// clamped, so that a metre is as long across as up (circles stay circles).
pub(super) fn plane_frame(x: (f64, f64), y: (f64, f64), width: u32) -> ((f64, f64), (f64, f64), (u32, u32)) {
    let size = plane_size(x, y, width);
    let (pw, ph) = (size.0 as f64 - 90.0, size.1 as f64 - 110.0);
    let (ux, uy) = ((x.1 - x.0) / pw, (y.1 - y.0) / ph);
    let widen = |r: (f64, f64), span: f64| {
        let mid = 0.5 * (r.0 + r.1);
        (mid - 0.5 * span, mid + 0.5 * span)
    };
    if uy < ux {
        (x, widen(y, ux * ph), size)
    } else {
        (widen(x, uy * pw), y, size)
    }
}

/// Digits and the letters i, j, m written as subscripts ("P_i0" reads "Pᵢ₀").
pub(super) fn sub(s: &str) -> String {
    s.chars()
        .map(|c| match c {
            '0'..='9' => char::from_u32('₀' as u32 + (c as u32 - '0' as u32)).unwrap_or(c),
            'i' => 'ᵢ',
            'j' => 'ⱼ',
            'm' => 'ₘ',
            other => other,
        })
        .filter(|&c| c != '_')
        .collect()
}

/// A vertical marker of a time-series panel: a dashed line at t with a label at its top.
pub(super) struct Mark {
    pub t: f64,
    pub label: String,
}

/// The share of a panel's height above the data kept free for the legend, so that the
/// legend never covers a curve.
fn legend_room(n: usize) -> f64 {
    (0.06 + 0.075 * n as f64).min(0.5)
}

/// A time-series panel (linear or logarithmic y axis) with vertical markers (none: `&[]`).
#[allow(clippy::type_complexity)]
pub(super) fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    y_desc: &str,
    series: &[(String, RGBColor, Vec<(f64, f64)>, Look)],
    log_y: bool,
    marks: &[Mark],
) -> DResult {
    let (x0, x1) = range(series.iter().flat_map(|s| s.2.iter().map(|p| p.0)), 0.0);
    let mut b = ChartBuilder::on(area);
    b.caption(title, font(19)).margin(10).margin_right(28).x_label_area_size(42).y_label_area_size(70);
    let room = legend_room(series.len());
    if log_y {
        let pos = series.iter().flat_map(|s| s.2.iter().map(|p| p.1)).filter(|v| *v > 0.0 && v.is_finite());
        let (lo, hi) = pos.fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
        let (lo, hi) = if lo.is_finite() { (lo / 2.0, hi * 2.0) } else { (1e-3, 1.0) };
        // the legend's room in decades
        let hi = lo * (hi / lo).powf(1.0 / (1.0 - room));
        let mut ch = b.build_cartesian_2d(x0..x1, (lo..hi).log_scale()).map_err(e2s)?;
        let positive: Vec<_> = series
            .iter()
            .map(|(n, c, pts, l)| (n.clone(), *c, pts.iter().copied().filter(|p| p.1 > 0.0).collect(), *l))
            .collect();
        draw_marks(&mut ch, marks, lo, hi, true)?;
        draw_series(&mut ch, y_desc, &positive, true)
    } else {
        let (y0, y1) = range(series.iter().flat_map(|s| s.2.iter().map(|p| p.1)), 0.08);
        let y1 = y0 + (y1 - y0) / (1.0 - room);
        let mut ch = b.build_cartesian_2d(x0..x1, y0..y1).map_err(e2s)?;
        draw_marks(&mut ch, marks, y0, y1, false)?;
        draw_series(&mut ch, y_desc, series, false)
    }
}

/// The vertical markers of a panel, from `lo` to `hi` on its y axis.
fn draw_marks<'a, DB: DrawingBackend + 'a, Y>(
    ch: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, Y>>,
    marks: &[Mark],
    lo: f64,
    hi: f64,
    log: bool,
) -> DResult
where
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    for m in marks {
        let grey = RGBColor(90, 90, 90);
        ch.draw_series(DashedLineSeries::new(vec![(m.t, lo), (m.t, hi)], 6, 4, grey.stroke_width(1))).map_err(e2s)?;
        // the label just right of the line, in the legend's room at the top
        let y = if log { lo * (hi / lo).powf(0.93) } else { lo + 0.93 * (hi - lo) };
        ch.draw_series([Text::new(format!(" {}", m.label), (m.t, y), font(13).color(&grey))]).map_err(e2s)?;
    }
    Ok(())
}

/// The mesh, the series and the legend of a time-series panel.
#[allow(clippy::type_complexity)]
fn draw_series<'a, DB: DrawingBackend + 'a, Y>(
    ch: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, Y>>,
    y_desc: &str,
    series: &[(String, RGBColor, Vec<(f64, f64)>, Look)],
    log: bool,
) -> DResult
where
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    // decades on a logarithmic axis read as 1e-4, not 9.99999999e-5
    let decade = |v: &f64| format!("{:.0e}", v);
    let mut mesh = ch.configure_mesh();
    mesh.x_desc("t (s)")
        .y_desc(y_desc)
        .x_labels(6)
        .y_labels(6)
        .label_style(font(14))
        .axis_desc_style(font(16))
        .light_line_style(RGBColor(238, 238, 238));
    if log {
        mesh.y_label_formatter(&decade);
    }
    mesh.draw().map_err(e2s)?;
    for (name, col, pts, look) in series {
        let col = *col;
        let s = match look {
            Look::Dashed => {
                ch.draw_series(DashedLineSeries::new(pts.clone(), 7, 5, col.stroke_width(2))).map_err(e2s)?
            }
            Look::Line => ch.draw_series(LineSeries::new(pts.clone(), col.stroke_width(2))).map_err(e2s)?,
            Look::Points => ch.draw_series(pts.iter().map(|&p| Circle::new(p, 3, col.filled()))).map_err(e2s)?,
        };
        s.label(name.clone()).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], col.stroke_width(2)));
    }
    ch.configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font(font(13))
        .draw()
        .map_err(e2s)?;
    Ok(())
}

/// How large the text and margins of a chart of the plane are.
#[derive(Clone, Copy, PartialEq)]
pub(super) enum Scale {
    /// the paper's figures
    Figure,
    /// a witness figure
    Witness,
}

/// A chart of the plane with the given ranges (made equal-aspect by the caller), its mesh
/// drawn.
pub(super) fn plane_chart<'a, DB: DrawingBackend>(
    root: &'a DrawingArea<DB, Shift>,
    title: &str,
    xr: (f64, f64),
    yr: (f64, f64),
    scale: Scale,
) -> Result<ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>, String> {
    let (caption, margin, xa, ya, label) = match scale {
        Scale::Figure => (22, 12, 44, 56, 15),
        Scale::Witness => (16, 10, 40, 50, 13),
    };
    let mut ch = ChartBuilder::on(root)
        .caption(title, font(caption))
        .margin(margin)
        .x_label_area_size(xa)
        .y_label_area_size(ya)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
        .map_err(e2s)?;
    let mut mesh = ch.configure_mesh();
    mesh.x_desc("x (m)").y_desc("y (m)").label_style(font(label)).light_line_style(RGBColor(238, 238, 238));
    if scale == Scale::Figure {
        mesh.axis_desc_style(font(17));
    }
    mesh.draw().map_err(e2s)?;
    Ok(ch)
}

/// The legend box at `pos`.
pub(super) fn legend<'a, DB: DrawingBackend + 'a>(
    ch: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    pos: SeriesLabelPosition,
    size: u32,
) -> DResult {
    ch.configure_series_labels()
        .position(pos)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(font(size))
        .draw()
        .map_err(e2s)?;
    Ok(())
}

/// A series of a run's samples against time.
pub(super) fn ts(run: &Run, f: impl Fn(&crate::sim::Sample) -> f64) -> Vec<(f64, f64)> {
    run.samples.iter().map(|s| (s.point.t, f(s))).collect()
}
