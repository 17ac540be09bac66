//! An animation of a run as one SVG file (SMIL `<animate>`, which browsers play in an
//! `<img>`): the region Ω(t) with its centre, the agents with their trails, the neighbour
//! links, and a time bar, at 10 frames per simulated second, played in real time.

use super::data::FigureData;
use super::style::color;
use crate::model::Dynamics;
use std::fmt::Write;

/// Frames per simulated second.
const FPS: f64 = 10.0;

/// The SVG text of the animation of `d.run` (positions to the millimetre).
pub fn svg<M: Dynamics>(d: &FigureData<M>) -> String {
    let (sys, run) = (d.sys, d.run);
    let l = sys.layout();
    let t_end = run.samples.last().map(|s| s.point.t).unwrap_or(0.0);
    let frames = ((t_end * FPS).round() as usize).max(1);
    // the sample nearest each frame time
    let picks: Vec<&crate::sim::Sample> = (0..=frames)
        .map(|k| {
            let t = t_end * k as f64 / frames as f64;
            let i = run.samples.partition_point(|s| s.point.t < t).min(run.samples.len() - 1);
            &run.samples[i]
        })
        .collect();
    let (xr, yr) = super::paper::plane_extent(d, None);
    let (w, h) = (xr.1 - xr.0, yr.1 - yr.0);
    let px = 1000.0;
    let scale = px / w;
    let (width, height) = (px, (h * scale).round());
    // plane → picture: x right, y up
    let x = |v: f64| (v - xr.0) * scale;
    let y = |v: f64| (yr.1 - v) * scale;
    let values = |f: &dyn Fn(&crate::sim::Sample) -> f64| {
        picks.iter().map(|s| format!("{:.1}", f(s))).collect::<Vec<_>>().join(";")
    };
    let dur = format!("{:.1}s", t_end.max(0.1));
    let anim = |attr: &str, vals: String| {
        format!(
            r#"<animate attributeName="{attr}" dur="{dur}" repeatCount="indefinite" calcMode="linear" values="{vals}"/>"#
        )
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{}" viewBox="0 0 {width} {}" font-family="DejaVu Sans, sans-serif">"#,
        height + 40.0,
        height + 40.0
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="10" y="{:.0}" font-size="15">{} — {} controller, {} potentials; played at 1 simulated second per second</text>"#,
        height + 28.0,
        d.summary.scenario,
        d.summary.controller,
        d.summary.potentials
    );
    // the centre's whole path, faint
    let path: Vec<String> = run
        .samples
        .iter()
        .step_by(5)
        .map(|smp| {
            let c = sys.region.centre(smp.point.t);
            format!("{:.1},{:.1}", x(c[0]), y(c[1]))
        })
        .collect();
    let _ =
        writeln!(s, r##"<polyline points="{}" fill="none" stroke="#999" stroke-dasharray="6 5"/>"##, path.join(" "));
    // Ω(t) and its centre
    let cx = values(&|smp| x(sys.region.centre(smp.point.t)[0]));
    let cy = values(&|smp| y(sys.region.centre(smp.point.t)[1]));
    let _ = writeln!(
        s,
        r#"<circle r="{:.1}" fill="rgb(0,114,178)" fill-opacity="0.06" stroke="black" stroke-width="1.5">{}{}</circle>"#,
        sys.pot.r0 * scale,
        anim("cx", cx.clone()),
        anim("cy", cy.clone())
    );
    let _ = writeln!(s, r#"<circle r="3" fill="black">{}{}</circle>"#, anim("cx", cx), anim("cy", cy));
    // neighbour links of the initial graph (kept by the barrier while the claims hold)
    for i in 0..sys.n {
        for &j in sys.neighbors[i].iter().filter(|&&j| j > i) {
            let _ = writeln!(
                s,
                r##"<line stroke="#aaa" stroke-width="1">{}{}{}{}</line>"##,
                anim("x1", values(&|smp| x(smp.point.x[l.pos(i)][0]))),
                anim("y1", values(&|smp| y(smp.point.x[l.pos(i)][1]))),
                anim("x2", values(&|smp| x(smp.point.x[l.pos(j)][0]))),
                anim("y2", values(&|smp| y(smp.point.x[l.pos(j)][1])))
            );
        }
    }
    // the agents: a danger disc of radius r and a dot
    for i in 0..sys.n {
        let c = color(i);
        let rgb = format!("rgb({},{},{})", c.0, c.1, c.2);
        let ax = values(&|smp| x(smp.point.x[l.pos(i)][0]));
        let ay = values(&|smp| y(smp.point.x[l.pos(i)][1]));
        let _ = writeln!(
            s,
            r#"<circle r="{:.1}" fill="none" stroke="{rgb}" stroke-opacity="0.5">{}{}</circle>"#,
            sys.pot.r * scale,
            anim("cx", ax.clone()),
            anim("cy", ay.clone())
        );
        let _ = writeln!(
            s,
            r#"<circle r="6" fill="{rgb}" stroke="white" stroke-width="1.5">{}{}</circle>"#,
            anim("cx", ax),
            anim("cy", ay)
        );
    }
    // the time bar
    let _ = writeln!(
        s,
        r#"<rect x="0" y="{height:.0}" height="6" fill="rgb(213,94,0)"><animate attributeName="width" dur="{dur}" repeatCount="indefinite" values="0;{width}"/></rect>"#
    );
    s.push_str("</svg>\n");
    s
}
