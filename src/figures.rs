//! The paper's Figs. 1–3 and the verification figures, as PNG and SVG (plotters, with
//! the DejaVu Sans font kept in the repository so text renders the same everywhere).

use crate::error::{CorralError, Result};
use crate::model::Dynamics;
use crate::potential::Shape;
use crate::sim::{Run, Summary};
use crate::system::System;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

const FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // the bytes are a valid TrueType font shipped with the crate
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Everything the figures are drawn from.
pub struct FigureData<'a, M: Dynamics> {
    /// the system
    pub sys: &'a System<M>,
    /// the run of the scenario as given
    pub run: &'a Run,
    /// its summary
    pub summary: &'a Summary,
    /// the same scenario with the other potentials (for the V_m comparison)
    pub other: &'a Run,
    /// which potentials the main run used
    pub shape: Shape,
}

type DResult = std::result::Result<(), String>;

/// How a series is drawn.
#[derive(Clone, Copy, PartialEq)]
enum Look {
    Line,
    Dashed,
    Points,
}

fn color(i: usize) -> RGBColor {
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

fn e2s<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

fn font(size: u32) -> TextStyle<'static> {
    ("sans-serif", size).into_font().into()
}

fn range(vals: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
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

fn circle_pts(c: [f64; 2], r: f64) -> Vec<(f64, f64)> {
    (0..=120)
        .map(|k| k as f64 / 120.0 * std::f64::consts::TAU)
        .map(|a| (c[0] + r * a.cos(), c[1] + r * a.sin()))
        .collect()
}

/// The extent of all positions and region circles, padded, with equal axis scales.
fn plane_extent<M: Dynamics>(d: &FigureData<M>) -> ((f64, f64), (f64, f64)) {
    let m = d.sys.m();
    let r0 = d.sys.pot.r0;
    let xs = d.run.samples.iter().flat_map(|s| {
        let c = d.sys.region.centre(s.point.t);
        (0..d.sys.n).map(move |i| s.point.x[i * m][0]).chain([c[0] - r0, c[0] + r0])
    });
    let ys = d.run.samples.iter().flat_map(|s| {
        let c = d.sys.region.centre(s.point.t);
        (0..d.sys.n).map(move |i| s.point.x[i * m][1]).chain([c[1] - r0, c[1] + r0])
    });
    (range(xs, 0.03), range(ys, 0.06))
}

fn plane_size(x: (f64, f64), y: (f64, f64), width: u32) -> (u32, u32) {
    let plot_w = width as f64 - 90.0;
    let h = plot_w * (y.1 - y.0) / (x.1 - x.0) + 110.0;
    (width, h.clamp(320.0, 1400.0) as u32)
}

/// [`plane_size`], with the shorter range widened about its middle where the height was
/// clamped, so that a metre is as long across as up (circles stay circles).
fn plane_frame(x: (f64, f64), y: (f64, f64), width: u32) -> ((f64, f64), (f64, f64), (u32, u32)) {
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

/// Fig. 1: paths of all agents and of the region centre, start and end marked.
fn fig1<DB: DrawingBackend, M: Dynamics>(root: DrawingArea<DB, Shift>, d: &FigureData<M>) -> DResult {
    let m = d.sys.m();
    let (xr, yr) = plane_extent(d);
    root.fill(&WHITE).map_err(e2s)?;
    let mut ch = ChartBuilder::on(&root)
        .caption("Trajectories of the agents and of the region centre", font(22))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(56)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
        .map_err(e2s)?;
    ch.configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style(font(15))
        .axis_desc_style(font(17))
        .light_line_style(RGBColor(238, 238, 238))
        .draw()
        .map_err(e2s)?;
    let centre: Vec<(f64, f64)> =
        d.run.samples.iter().map(|s| d.sys.region.centre(s.point.t)).map(|c| (c[0], c[1])).collect();
    ch.draw_series(DashedLineSeries::new(centre.clone(), 8, 5, BLACK.stroke_width(2)))
        .map_err(e2s)?
        .label("region centre q₀(t)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], BLACK.stroke_width(2)));
    if let Some(&end) = centre.last() {
        let last_t = d.run.samples.last().map(|s| s.point.t).unwrap_or(0.0);
        let c = d.sys.region.centre(last_t);
        ch.draw_series(LineSeries::new(circle_pts(c, d.sys.pot.r0), BLACK.mix(0.5).stroke_width(1))).map_err(e2s)?;
        let _ = end;
    }
    for i in 0..d.sys.n {
        let col = color(i);
        let path: Vec<(f64, f64)> = d.run.samples.iter().map(|s| (s.point.x[i * m][0], s.point.x[i * m][1])).collect();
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
    ch.configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(font(14))
        .draw()
        .map_err(e2s)?;
    root.draw(&Text::new("○ start   ▲ end   grey circle: Ω at the final time", (70, 40), font(14))).map_err(e2s)?;
    root.present().map_err(e2s)
}

/// Fig. 2: the region and the agents at several times.
fn fig2<DB: DrawingBackend, M: Dynamics>(root: DrawingArea<DB, Shift>, d: &FigureData<M>) -> DResult {
    let m = d.sys.m();
    let (xr, yr) = plane_extent(d);
    root.fill(&WHITE).map_err(e2s)?;
    let mut ch = ChartBuilder::on(&root)
        .caption("All agents converging into and moving with the target region", font(22))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(56)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
        .map_err(e2s)?;
    ch.configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style(font(15))
        .axis_desc_style(font(17))
        .light_line_style(RGBColor(238, 238, 238))
        .draw()
        .map_err(e2s)?;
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
            let q = s.point.x[i * m];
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
    ch.configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(font(14))
        .draw()
        .map_err(e2s)?;
    root.present().map_err(e2s)
}

/// A time-series panel.
#[allow(clippy::type_complexity)]
fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    y_desc: &str,
    series: &[(String, RGBColor, Vec<(f64, f64)>, Look)],
    log_y: bool,
) -> DResult {
    let (x0, x1) = range(series.iter().flat_map(|s| s.2.iter().map(|p| p.0)), 0.0);
    let mut b = ChartBuilder::on(area);
    b.caption(title, font(19)).margin(10).x_label_area_size(42).y_label_area_size(70);
    if log_y {
        let pos = series.iter().flat_map(|s| s.2.iter().map(|p| p.1)).filter(|v| *v > 0.0 && v.is_finite());
        let (lo, hi) = pos.fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
        let (lo, hi) = if lo.is_finite() { (lo / 2.0, hi * 2.0) } else { (1e-3, 1.0) };
        let mut ch = b.build_cartesian_2d(x0..x1, (lo..hi).log_scale()).map_err(e2s)?;
        ch.configure_mesh()
            .x_desc("t (s)")
            .y_desc(y_desc)
            .label_style(font(14))
            .axis_desc_style(font(16))
            .light_line_style(RGBColor(238, 238, 238))
            .draw()
            .map_err(e2s)?;
        for (name, col, pts, look) in series {
            let col = *col;
            let pts: Vec<(f64, f64)> = pts.iter().copied().filter(|p| p.1 > 0.0).collect();
            let s = match look {
                Look::Dashed => ch.draw_series(DashedLineSeries::new(pts, 7, 5, col.stroke_width(2))).map_err(e2s)?,
                Look::Line => ch.draw_series(LineSeries::new(pts, col.stroke_width(2))).map_err(e2s)?,
                Look::Points => {
                    ch.draw_series(pts.into_iter().map(|p| Circle::new(p, 3, col.filled()))).map_err(e2s)?
                }
            };
            s.label(name.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], col.stroke_width(2)));
        }
        ch.configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(font(13))
            .draw()
            .map_err(e2s)?;
    } else {
        let (y0, y1) = range(series.iter().flat_map(|s| s.2.iter().map(|p| p.1)), 0.08);
        let mut ch = b.build_cartesian_2d(x0..x1, y0..y1).map_err(e2s)?;
        ch.configure_mesh()
            .x_desc("t (s)")
            .y_desc(y_desc)
            .label_style(font(14))
            .axis_desc_style(font(16))
            .light_line_style(RGBColor(238, 238, 238))
            .draw()
            .map_err(e2s)?;
        for (name, col, pts, look) in series {
            let col = *col;
            let s = match look {
                Look::Dashed => {
                    ch.draw_series(DashedLineSeries::new(pts.clone(), 7, 5, col.stroke_width(2))).map_err(e2s)?
                }
                Look::Line => ch.draw_series(LineSeries::new(pts.clone(), col.stroke_width(2))).map_err(e2s)?,
                Look::Points => ch.draw_series(pts.iter().map(|&p| Circle::new(p, 3, col.filled()))).map_err(e2s)?,
            };
            s.label(name.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], col.stroke_width(2)));
        }
        ch.configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(font(13))
            .draw()
            .map_err(e2s)?;
    }
    Ok(())
}

fn ts(run: &Run, f: impl Fn(&crate::sim::Sample) -> f64) -> Vec<(f64, f64)> {
    run.samples.iter().map(|s| (s.point.t, f(s))).collect()
}

/// Fig. 3: Σ_i P_{i,0}(t) and the sum of collision potentials.
fn fig3<DB: DrawingBackend, M: Dynamics>(root: DrawingArea<DB, Shift>, d: &FigureData<M>) -> DResult {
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

/// V_m(t) on a log axis, paper and smooth potentials side by side.
fn fig_lyapunov<DB: DrawingBackend, M: Dynamics>(root: DrawingArea<DB, Shift>, d: &FigureData<M>) -> DResult {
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
fn fig_distances<DB: DrawingBackend, M: Dynamics>(root: DrawingArea<DB, Shift>, d: &FigureData<M>) -> DResult {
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
fn fig_estimates<DB: DrawingBackend, M: Dynamics>(root: DrawingArea<DB, Shift>, d: &FigureData<M>) -> DResult {
    root.fill(&WHITE).map_err(e2s)?;
    let p = d.sys.p();
    let parts = root.split_evenly((1, p));
    for l in 0..p {
        let mut series = Vec::new();
        for i in 0..d.sys.n {
            series.push((format!("θ̂_{},{}", i + 1, l + 1), color(i), ts(d.run, |s| s.point.th[i * p + l]), Look::Line));
        }
        let t: Vec<(f64, f64)> = d.run.samples.iter().map(|s| (s.point.t, d.sys.theta[l])).collect();
        series.push((format!("θ_{} = {}", l + 1, d.sys.theta[l]), BLACK, t, Look::Dashed));
        panel(&parts[l], &format!("Estimates of θ_{}", l + 1), "estimate", &series, false)?;
    }
    root.present().map_err(e2s)
}

macro_rules! render {
    ($dir:expr, $name:expr, $size:expr, $f:ident, $d:expr) => {{
        let png = $dir.join(format!("{}.png", $name));
        let svg = $dir.join(format!("{}.svg", $name));
        let tmp_png = $dir.join(format!(".{}.tmp.png", $name));
        let tmp_svg = $dir.join(format!(".{}.tmp.svg", $name));
        let fail = |e: String| CorralError::invalid(format!("figure {}", $name), $dir.display(), e);
        $f(BitMapBackend::new(&tmp_png, $size).into_drawing_area(), $d).map_err(fail)?;
        $f(SVGBackend::new(&tmp_svg, $size).into_drawing_area(), $d).map_err(fail)?;
        std::fs::rename(&tmp_png, &png).map_err(|e| CorralError::io(&png, e))?;
        std::fs::rename(&tmp_svg, &svg).map_err(|e| CorralError::io(&svg, e))?;
    }};
}

/// The names of the figures written, without extension.
pub const FIGURES: [&str; 6] = [
    "fig1_trajectories",
    "fig2_region_snapshots",
    "fig3_potentials",
    "fig4_lyapunov",
    "fig5_distances",
    "fig6_estimates",
];

/// Write every figure as PNG and SVG into `dir`.
pub fn write_all<M: Dynamics>(dir: &Path, d: &FigureData<M>) -> Result<()> {
    register_font();
    let (xr, yr) = plane_extent(d);
    let plane = plane_size(xr, yr, 1200);
    render!(dir, FIGURES[0], plane, fig1, d);
    render!(dir, FIGURES[1], plane, fig2, d);
    render!(dir, FIGURES[2], (900, 700), fig3, d);
    render!(dir, FIGURES[3], (1200, 450), fig_lyapunov, d);
    render!(dir, FIGURES[4], (1200, 450), fig_distances, d);
    render!(dir, FIGURES[5], (1200, 420), fig_estimates, d);
    Ok(())
}

/// A witness's figure: the agents at the witness state, neighbour links, the region and
/// the danger discs, the closest pair marked.
pub fn witness_figure<M: Dynamics>(
    path: &Path,
    sys: &System<M>,
    pt: &crate::system::Point<f64>,
    title: &str,
) -> Result<()> {
    let d = crate::sim::distances(sys, &pt.x);
    witness_plot(path, sys, pt, &[], &[], (sys.n > 1).then_some(d.min_pair_agents), title)
}

/// A trajectory witness's figure: every agent's path and the region centre's, the agents
/// and the region at the worst time `at`, the pair `mark` (0-based) in red.
pub fn trajectory_witness_figure<M: Dynamics>(
    path: &Path,
    sys: &System<M>,
    run: &crate::sim::Run,
    at: f64,
    mark: Option<(usize, usize)>,
    title: &str,
) -> Result<()> {
    let m = sys.m();
    let paths: Vec<Vec<(f64, f64)>> =
        (0..sys.n).map(|i| run.samples.iter().map(|s| (s.point.x[i * m][0], s.point.x[i * m][1])).collect()).collect();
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
        .ok_or_else(|| CorralError::invalid("witness figure", path.display(), "the run has no samples"))?;
    witness_plot(path, sys, &worst, &paths, &centre, mark, title)
}

fn witness_plot<M: Dynamics>(
    path: &Path,
    sys: &System<M>,
    pt: &crate::system::Point<f64>,
    paths: &[Vec<(f64, f64)>],
    centre: &[(f64, f64)],
    mark: Option<(usize, usize)>,
    title: &str,
) -> Result<()> {
    register_font();
    let m = sys.m();
    let pos: Vec<[f64; 2]> = (0..sys.n).map(|i| pt.x[i * m]).collect();
    let c = sys.region.centre(pt.t);
    let r0 = sys.pot.r0;
    let xs = paths.iter().flatten().chain(centre).map(|p| p.0);
    let ys = paths.iter().flatten().chain(centre).map(|p| p.1);
    let xr = range(pos.iter().map(|p| p[0]).chain([c[0] - r0, c[0] + r0]).chain(xs), 0.08);
    let yr = range(pos.iter().map(|p| p[1]).chain([c[1] - r0, c[1] + r0]).chain(ys), 0.08);
    let (xr, yr, size) = plane_frame(xr, yr, if paths.is_empty() { 800 } else { 1200 });
    let tmp = path.with_extension("tmp.png");
    let draw = || -> DResult {
        let root = BitMapBackend::new(&tmp, size).into_drawing_area();
        root.fill(&WHITE).map_err(e2s)?;
        let mut ch = ChartBuilder::on(&root)
            .caption(title, font(16))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
            .map_err(e2s)?;
        ch.configure_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .label_style(font(13))
            .light_line_style(RGBColor(238, 238, 238))
            .draw()
            .map_err(e2s)?;
        if !centre.is_empty() {
            ch.draw_series(LineSeries::new(centre.iter().copied(), BLACK.mix(0.4).stroke_width(1))).map_err(e2s)?;
        }
        for (i, p) in paths.iter().enumerate() {
            ch.draw_series(LineSeries::new(p.iter().copied(), color(i).mix(0.7).stroke_width(1))).map_err(e2s)?;
        }
        ch.draw_series(LineSeries::new(circle_pts(c, r0), BLACK.stroke_width(1))).map_err(e2s)?;
        for i in 0..sys.n {
            for &j in sys.neighbors[i].iter().filter(|&&j| j > i) {
                ch.draw_series(LineSeries::new(
                    vec![(pos[i][0], pos[i][1]), (pos[j][0], pos[j][1])],
                    RGBColor(160, 160, 160),
                ))
                .map_err(e2s)?;
            }
        }
        if let Some((a, b)) = mark {
            ch.draw_series(LineSeries::new(vec![(pos[a][0], pos[a][1]), (pos[b][0], pos[b][1])], RED.stroke_width(3)))
                .map_err(e2s)?;
        }
        for (i, p) in pos.iter().enumerate() {
            ch.draw_series(LineSeries::new(circle_pts(*p, sys.pot.r), color(i).mix(0.5))).map_err(e2s)?;
            ch.draw_series([Circle::new((p[0], p[1]), 5, color(i).filled())]).map_err(e2s)?;
            ch.draw_series([Text::new(format!("{}", i + 1), (p[0] + 0.05, p[1] + 0.05), font(14))]).map_err(e2s)?;
        }
        root.present().map_err(e2s)
    };
    draw().map_err(|e| CorralError::invalid("witness figure", path.display(), e))?;
    std::fs::rename(&tmp, path).map_err(|e| CorralError::io(path, e))
}
