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

/// The colour of line `i` (agent i, …), cycling through eight.
pub fn color(i: usize) -> RGBColor {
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

pub(super) fn plane_size(x: (f64, f64), y: (f64, f64), width: u32, legend: u32) -> (u32, u32) {
    let plot_w = width as f64 - 90.0 - legend as f64;
    let h = plot_w * (y.1 - y.0) / (x.1 - x.0) + 110.0;
    (width, h.clamp(320.0, 1400.0) as u32)
}

/// [`plane_size`], with the shorter range widened about its middle where the height was
/// clamped, so that a metre is as long across as up (circles stay circles); `legend` px at
/// the right are the legend's column.
pub(super) fn plane_frame(
    x: (f64, f64),
    y: (f64, f64),
    width: u32,
    legend: u32,
) -> ((f64, f64), (f64, f64), (u32, u32)) {
    let size = plane_size(x, y, width, legend);
    let (pw, ph) = (size.0 as f64 - 90.0 - legend as f64, size.1 as f64 - 110.0);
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

/// Agent `i`'s (0-based) legend label among `n`: one entry per agent up to the palette's
/// eight colours, else one for all on the first agent and none (empty) for the others.
pub(super) fn agent_label(n: usize, i: usize) -> String {
    match (n <= 8, i) {
        (true, _) => format!("agent {}", i + 1),
        (false, 0) => format!("agents 1–{n} (8 colours, repeating)"),
        (false, _) => String::new(),
    }
}

/// How a legend entry is keyed.
#[derive(Clone, Copy)]
pub enum Key {
    /// a solid line of this width
    Line(RGBColor, u32),
    /// a dashed line
    Dashed(RGBColor),
    /// a filled dot
    Dot(RGBColor),
    /// a ring
    Ring(RGBColor),
    /// a filled triangle
    Triangle(RGBColor),
}

impl Key {
    /// The key of a series drawn with `look`.
    pub(super) fn of(look: Look, c: RGBColor) -> Key {
        match look {
            Look::Line => Key::Line(c, 2),
            Look::Dashed => Key::Dashed(c),
            Look::Points => Key::Dot(c),
        }
    }
}

/// One entry of a legend drawn outside the data (beside a chart of the plane, below a
/// panel), so that it never covers a curve and never stretches an axis past the data.
pub struct Entry {
    /// What the entry names.
    pub label: String,
    /// How it is drawn.
    pub key: Key,
}

/// The legend's row height and key width at font `size` (px).
pub fn legend_metrics(size: u32) -> (i32, i32) {
    (size as i32 + 9, 30)
}

/// The width of `text` at font `size` (px), from the font's own metrics.
pub fn text_width(text: &str, size: u32) -> u32 {
    register_font();
    font(size).font.box_size(text).map_or(size * text.chars().count() as u32 * 3 / 5, |b| b.0)
}

/// The width of a legend column holding `entries` (px).
pub fn legend_width(entries: &[Entry], size: u32) -> u32 {
    let (_, key) = legend_metrics(size);
    entries.iter().map(|e| text_width(&e.label, size)).max().unwrap_or(0) + key as u32 + 24
}

/// The height the legend of `entries` takes below a panel `width` px wide (px).
pub fn legend_height(entries: &[Entry], size: u32, width: u32) -> u32 {
    if entries.is_empty() {
        return 0;
    }
    let cols = (width.saturating_sub(20) / legend_width(entries, size).max(1)).max(1) as usize;
    let rows = entries.len().div_ceil(cols);
    rows as u32 * legend_metrics(size).0 as u32 + 12
}

/// Draw `entries` into `area` in `cols` columns from its top left.
pub(super) fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[Entry],
    size: u32,
    cols: usize,
) -> DResult {
    let (row, key) = legend_metrics(size);
    let colw = legend_width(entries, size) as i32;
    for (k, e) in entries.iter().enumerate() {
        let (x, y) = (10 + (k % cols.max(1)) as i32 * colw, 6 + (k / cols.max(1)) as i32 * row + row / 2);
        match e.key {
            Key::Line(c, w) => area.draw(&PathElement::new(vec![(x, y), (x + key - 6, y)], c.stroke_width(w))),
            Key::Dashed(c) => {
                for s in [0, 10, 20] {
                    area.draw(&PathElement::new(vec![(x + s, y), (x + s + 6, y)], c.stroke_width(2))).map_err(e2s)?;
                }
                Ok(())
            }
            Key::Dot(c) => area.draw(&Circle::new((x + key / 2 - 3, y), 5, c.filled())),
            Key::Ring(c) => area.draw(&Circle::new((x + key / 2 - 3, y), 6, c.stroke_width(2))),
            Key::Triangle(c) => area.draw(&TriangleMarker::new((x + key / 2 - 3, y), 7, c.filled())),
        }
        .map_err(e2s)?;
        area.draw(&Text::new(
            e.label.clone(),
            (x + key, y),
            font(size).pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Left,
                plotters::style::text_anchor::VPos::Center,
            )),
        ))
        .map_err(e2s)?;
    }
    Ok(())
}

/// Split `area` into the chart (above) and its legend (below), the legend drawn.
pub(super) fn with_legend_below<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[Entry],
    size: u32,
    at_least: u32,
) -> Result<DrawingArea<DB, Shift>, String> {
    let (w, h) = area.dim_in_pixel();
    let lh = legend_height(entries, size, w).max(at_least).min(h / 2);
    if lh == 0 {
        return Ok(area.clone());
    }
    let (top, bottom) = area.split_vertically(h - lh);
    let cols = (w.saturating_sub(20) / legend_width(entries, size).max(1)).max(1) as usize;
    draw_legend(&bottom, entries, size, cols)?;
    Ok(top)
}

/// Split `area` into the chart (left) and a legend column `width` px wide (right), the
/// legend drawn below `top` px.
pub(super) fn with_legend_beside<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[Entry],
    size: u32,
    width: u32,
    top: u32,
) -> Result<DrawingArea<DB, Shift>, String> {
    let (w, h) = area.dim_in_pixel();
    let (left, right) = area.split_horizontally(w.saturating_sub(width));
    let (_, below) = right.split_vertically(top.min(h));
    draw_legend(&below, entries, size, 1)?;
    Ok(left)
}

/// What a series' legend label adds when some of its points are not drawn: every line
/// that ends or breaks says why.
pub fn gaps_note(pts: &[(f64, f64)], log: bool) -> &'static str {
    if pts.iter().any(|p| !p.1.is_finite()) {
        " (undefined where not drawn)"
    } else if log && pts.iter().any(|p| p.1 <= 0.0) {
        " (0 where not drawn)"
    } else {
        ""
    }
}

/// A time-series panel (linear or logarithmic y axis) with vertical markers (none: `&[]`);
/// the axes span the data with a margin, the legend is below the chart, and the series
/// are drawn in order (references first, the measured last and on top); a series with an
/// empty name has no legend entry.
#[allow(clippy::type_complexity)]
pub(super) fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    y_desc: &str,
    series: &[(String, RGBColor, Vec<(f64, f64)>, Look)],
    log_y: bool,
    marks: &[Mark],
) -> DResult {
    panel_in_row(area, title, y_desc, series, log_y, marks, 0)
}

/// The legend entries of a panel's series.
#[allow(clippy::type_complexity)]
fn panel_entries(series: &[(String, RGBColor, Vec<(f64, f64)>, Look)], log_y: bool) -> Vec<Entry> {
    series
        .iter()
        .filter(|s| !s.0.is_empty())
        .map(|(n, c, pts, l)| Entry { label: format!("{n}{}", gaps_note(pts, log_y)), key: Key::of(*l, *c) })
        .collect()
}

/// One panel of a row of panels: its series, whether its y axis is logarithmic, its marks.
pub(super) type PanelSeries = Vec<(String, RGBColor, Vec<(f64, f64)>, Look)>;

/// Panels side by side in `parts`, `(title, y_desc, series, log_y)` each, their legends
/// given one height so that the charts line up.
pub(super) fn panel_row<DB: DrawingBackend>(
    parts: &[DrawingArea<DB, Shift>],
    panels: &[(String, String, PanelSeries, bool)],
) -> DResult {
    let height = parts
        .iter()
        .zip(panels)
        .map(|(a, p)| legend_height(&panel_entries(&p.2, p.3), 14, a.dim_in_pixel().0))
        .max()
        .unwrap_or(0);
    for (a, p) in parts.iter().zip(panels) {
        panel_in_row(a, &p.0, &p.1, &p.2, p.3, &[], height)?;
    }
    Ok(())
}

/// [`panel`] with its legend at least `legend_h` px high.
#[allow(clippy::type_complexity)]
fn panel_in_row<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    y_desc: &str,
    series: &[(String, RGBColor, Vec<(f64, f64)>, Look)],
    log_y: bool,
    marks: &[Mark],
    legend_h: u32,
) -> DResult {
    let entries = panel_entries(series, log_y);
    let chart_area = with_legend_below(area, &entries, 14, legend_h)?;
    let (x0, x1) = range(series.iter().flat_map(|s| s.2.iter().map(|p| p.0)), 0.0);
    let mut b = ChartBuilder::on(&chart_area);
    b.caption(title, font(19)).margin(10).margin_right(28).x_label_area_size(42).y_label_area_size(70);
    // room above the data for the markers' labels
    let head = if marks.is_empty() { 0.0 } else { 0.12 };
    if log_y {
        let pos = series.iter().flat_map(|s| s.2.iter().map(|p| p.1)).filter(|v| *v > 0.0 && v.is_finite());
        let (lo, hi) = pos.fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
        let (lo, hi) = if lo.is_finite() {
            // a margin of 5 % of the decades spanned, at least a factor 1.2
            let pad = (hi / lo).powf(0.05).max(1.2);
            (lo / pad, hi * pad)
        } else {
            (1e-3, 1.0)
        };
        let hi = lo * (hi / lo).powf(1.0 / (1.0 - head));
        let mut ch = b.build_cartesian_2d(x0..x1, (lo..hi).log_scale()).map_err(e2s)?;
        let positive: Vec<_> = series
            .iter()
            .map(|(n, c, pts, l)| {
                (n.clone(), *c, pts.iter().map(|&p| if p.1 > 0.0 { p } else { (p.0, f64::NAN) }).collect(), *l)
            })
            .collect();
        draw_marks(&mut ch, marks, lo, hi, true)?;
        draw_series(&mut ch, y_desc, &positive, true)
    } else {
        let (y0, y1) = range(series.iter().flat_map(|s| s.2.iter().map(|p| p.1)), 0.08);
        let y1 = y0 + (y1 - y0) / (1.0 - head);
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
        // the label just right of the line, in the room above the data
        let y = if log { lo * (hi / lo).powf(0.95) } else { lo + 0.95 * (hi - lo) };
        ch.draw_series([Text::new(format!(" {}", m.label), (m.t, y), font(13).color(&grey))]).map_err(e2s)?;
    }
    Ok(())
}

/// The mesh and the series of a time-series panel, splitting each line where it is not
/// finite.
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
    for (_, col, pts, look) in series {
        let col = *col;
        for piece in pts.split(|p| !p.1.is_finite()).filter(|p| !p.is_empty()) {
            match look {
                Look::Dashed => {
                    ch.draw_series(DashedLineSeries::new(piece.to_vec(), 7, 5, col.stroke_width(2))).map_err(e2s)?;
                }
                Look::Line => {
                    ch.draw_series(LineSeries::new(piece.to_vec(), col.stroke_width(2))).map_err(e2s)?;
                }
                Look::Points => {
                    ch.draw_series(piece.iter().map(|&p| Circle::new(p, 3, col.filled()))).map_err(e2s)?;
                }
            }
        }
    }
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

/// A series of a run's samples against time.
pub(super) fn ts(run: &Run, f: impl Fn(&crate::sim::Sample) -> f64) -> Vec<(f64, f64)> {
    run.samples.iter().map(|s| (s.point.t, f(s))).collect()
}
