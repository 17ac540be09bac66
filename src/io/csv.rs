//! trajectory.csv: a header row and one row per output time (columns in docs of the
//! `simulate` command: t, the plant states q{i}_{k}_x/y, the estimates, then V_m, the
//! potential sums, the distances, then the control input u{i}_x/y the plant receives).

use crate::model::Dynamics;
use crate::sim::Run;
use crate::system::System;

/// The names of the integrator's coordinates (X then Θ̂), as trajectory.csv's columns
/// after t: q{i}_{k}_x, q{i}_{k}_y agent-major, then theta_hat{i}_{j}.
pub fn state_columns<M: Dynamics>(sys: &System<M>) -> Vec<String> {
    let (n, m, p) = (sys.n, sys.m(), sys.p());
    let mut h = Vec::with_capacity(sys.layout().state_len());
    for i in 1..=n {
        for k in 1..=m {
            h.push(format!("q{i}_{k}_x"));
            h.push(format!("q{i}_{k}_y"));
        }
    }
    for i in 1..=n {
        for j in 1..=p {
            h.push(format!("theta_hat{i}_{j}"));
        }
    }
    h
}

/// trajectory.csv of a run.
pub fn trajectory<M: Dynamics>(sys: &System<M>, run: &Run) -> String {
    let n = sys.n;
    let mut h = vec!["t".to_string()];
    h.extend(state_columns(sys));
    for c in ["V", "sum_target_potential", "sum_collision_potential", "min_pair_distance", "max_neighbor_distance"] {
        h.push(c.to_string());
    }
    for i in 1..=n {
        h.push(format!("u{i}_x"));
        h.push(format!("u{i}_y"));
    }
    let inputs = crate::sim::inputs(sys, run);
    let mut out = h.join(",");
    out.push('\n');
    for (s, u) in run.samples.iter().zip(&inputs) {
        let mut row = vec![format!("{}", s.point.t)];
        row.extend(s.point.x.iter().flat_map(|q| [format!("{}", q[0]), format!("{}", q[1])]));
        row.extend(s.point.th.iter().map(|v| format!("{v}")));
        let mp = if s.dist.min_pair.is_finite() { format!("{}", s.dist.min_pair) } else { String::new() };
        row.extend([
            format!("{}", s.v),
            format!("{}", s.sum_target),
            format!("{}", s.sum_collision),
            mp,
            format!("{}", s.dist.max_neighbor),
        ]);
        row.extend(u.iter().flat_map(|v| [format!("{}", v[0]), format!("{}", v[1])]));
        out.push_str(&row.join(","));
        out.push('\n');
    }
    out
}
