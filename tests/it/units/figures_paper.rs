//! `corral::figures::paper`, tested from outside the library (moved from its source file: the
//! library is compiled once for the tests).

use corral::figures::paper::*;
use corral::figures::FigureData;
use corral::scenario::{Overrides, Scenario};

/// The paper's scenario over its first `t_end` seconds, drawn from.
fn with_data(t_end: f64, f: impl FnOnce(&FigureData<corral::models::BuiltinModel>)) {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/paper.toml")).unwrap();
    let mut s = Scenario::parse(&text, &Overrides::default()).unwrap();
    s.sim.t_end = t_end;
    let run = corral::sim::simulate(&s.system, &s.initial, &s.sim, |_| {});
    let summary = corral::sim::summarize(&s.name, &s.system, &run);
    f(&FigureData { sys: &s.system, run: &run, summary: &summary, other: &run, shape: s.system.pot.shape });
}

#[test]
fn the_plane_spans_the_drawn_data_with_a_margin_and_nothing_more() {
    with_data(4.0, |d| {
        let l = d.sys.layout();
        let t_last = d.run.samples.last().unwrap().point.t;
        let c = d.sys.region.centre(t_last);
        let r0 = d.sys.pot.r0;
        // what Fig. 1 draws: every path, the centre's path, Ω at the final time
        let ys: Vec<f64> = d
            .run
            .samples
            .iter()
            .flat_map(|s| (0..d.sys.n).map(move |i| s.point.x[l.pos(i)][1]).chain([d.sys.region.centre(s.point.t)[1]]))
            .chain([c[1] - r0, c[1] + r0])
            .collect();
        let (lo, hi) =
            (ys.iter().copied().fold(f64::INFINITY, f64::min), ys.iter().copied().fold(f64::NEG_INFINITY, f64::max));
        let (x, y, size) = plane_layout(d, false);
        let (x0, y0) = plane_extent(d, Some(&[t_last]));
        // the y range is the data's with its 6 % margin, unless widened for equal aspect
        assert!((y0.0 - (lo - 0.06 * (hi - lo))).abs() < 1e-9 && (y0.1 - (hi + 0.06 * (hi - lo))).abs() < 1e-9);
        assert!(y.0 <= y0.0 + 1e-12 && y.1 >= y0.1 - 1e-12 && x.0 <= x0.0 + 1e-12 && x.1 >= x0.1 - 1e-12);
        // equal aspect: a metre is as long across as up, to a pixel
        let (pw, ph) = (size.0 as f64 - 90.0 - PLANE_LEGEND as f64, size.1 as f64 - 110.0);
        assert!(((x.1 - x.0) / pw - (y.1 - y.0) / ph).abs() * pw.max(ph) < 1.0 + 1e-9, "{x:?} {y:?} {size:?}");
    });
}
