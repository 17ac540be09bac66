//! tube.json (docs/formats.md): the tube's boxes on an output grid, named as
//! trajectory.csv's columns, and what they prove.

use super::run::{proves, End, Tube};
use crate::model::Dynamics;
use crate::point::Point;
use crate::scalar::Interval;
use crate::system::System;
use serde_json::{json, Map, Value};

/// [lo, hi], an end that is not finite written null.
pub fn ends(x: Interval) -> Value {
    let end = |v: f64| if v.is_finite() { json!(v) } else { Value::Null };
    json!([end(x.lo), end(x.hi)])
}

fn named(columns: &[String], b: &[Interval]) -> Value {
    Value::Object(columns.iter().zip(b).map(|(c, &x)| (c.clone(), ends(x))).collect::<Map<_, _>>())
}

/// The boxes over consecutive intervals of length `every` (the last one shorter), each the
/// hull of the pieces that overlap it: coarser than the pieces, as sound.
pub fn on_grid(tube: &Tube, t0: f64, every: f64) -> Vec<([f64; 2], Vec<Interval>)> {
    let mut out: Vec<([f64; 2], Vec<Interval>)> = Vec::new();
    let end = tube.reached();
    let mut k = 0usize;
    let mut i = 0usize;
    while i < tube.pieces.len() {
        let a = (t0 + k as f64 * every).max(t0);
        let b = (t0 + (k + 1) as f64 * every).min(end);
        let mut hull: Option<Vec<Interval>> = None;
        let mut j = i;
        while j < tube.pieces.len() && tube.pieces[j].t[0] < b {
            let p = &tube.pieces[j];
            hull = Some(match hull {
                None => p.hull.clone(),
                Some(h) => h.iter().zip(&p.hull).map(|(&x, &y)| x.hull(y)).collect(),
            });
            j += 1;
        }
        if let Some(h) = hull {
            out.push(([a, b], h));
        }
        // the piece reaching past b also overlaps the next interval
        i = if j > i && tube.pieces[j - 1].t[1] > b { j - 1 } else { j };
        k += 1;
        if b >= end {
            break;
        }
    }
    out
}

/// A claim's word from an enclosure: `proved` when every value lies on the good side,
/// `falsified (proved)` when every value lies on the bad side, else `undecided` (and
/// always when the tube has no piece: nothing was shown).
fn word(checked: bool, good: bool, bad: bool) -> &'static str {
    if !checked {
        "undecided"
    } else if good {
        "proved"
    } else if bad {
        "falsified (proved)"
    } else {
        "undecided"
    }
}

/// tube.json of a tube of `sys`'s closed loop from `initial` (its radius and horizon in
/// the tube's settings), with `every` the output grid.
pub fn tube_json<M: Dynamics>(name: &str, sys: &System<M>, initial: &Point<f64>, tube: &Tube, every: f64) -> Value {
    let columns = crate::io::csv::state_columns(sys);
    let set = &tube.settings;
    let pr = proves(sys, tube);
    let big_r = sys.pot.big_r;
    let some = !tube.pieces.is_empty();
    let stop = match &tube.end {
        End::Reached => Value::Null,
        End::Interrupted => json!("interrupted by a signal: the segments up to reached hold"),
        End::TimeLimit => json!("stopped by the time limit: the segments up to reached hold"),
        End::Budget => json!(format!("stopped at the budget of {} intervals held in memory: the segments up to reached hold (a larger tol, a shorter horizon)", tube.settings.max_intervals)),
        End::Stuck(f) => json!(format!("no step from t = {} could be validated: {}", tube.reached(), f.describe())),
    };
    let v0 = crate::lyapunov::evaluate_over(sys, &initial.within(set.radius)).v;
    let span = format!("on [{}, {}], for every initial condition in the box", initial.t, tube.reached());
    let segments: Vec<Value> =
        on_grid(tube, initial.t, every).into_iter().map(|(t, b)| json!({"t": t, "box": named(&columns, &b)})).collect();
    let end = &tube.end_set;
    let widest = |pos: bool| {
        let l = sys.layout();
        (0..end.hull.len())
            .filter(|&c| !pos || (c < 2 * l.plane_states() && (c / 2) % l.m == 0))
            .map(|c| end.hull[c].width())
            .fold(0.0, f64::max)
    };
    json!({
        "scenario": name,
        "radius": set.radius,
        "t_end": set.t_end,
        "reached": tube.reached(),
        "complete": tube.end == End::Reached,
        "stop": stop,
        "encloses": format!("each segment's box holds the state at every time of [t0, t1] of every trajectory of the closed loop from the box of initial states within radius of the scenario's initial state in every coordinate (positions, higher states, estimates) at t = {}", initial.t),
        "method": "Lohner's method (proofs/validated-integration.md): Picard a-priori boxes, the centre by a Taylor polynomial of degree 2 with a Lagrange remainder of order 3, the rest of the set by the mean-value form with an enclosure of the variational equation, a QR basis; every operation in outward-rounded interval arithmetic",
        "settings": {"tol": set.tol, "first_step": set.first_step, "max_step": set.max_step, "max_intervals": set.max_intervals},
        "steps": tube.pieces.len(),
        "failed_steps": tube.failed_steps,
        "width_at_reached": {"position": widest(true), "any": widest(false)},
        "proves": {
            "span": span,
            "min_pair_distance": ends(pr.min_pair_distance),
            "min_collision_pair_distance": ends(pr.min_collision_pair_distance),
            "max_neighbor_distance": ends(pr.max_neighbor_distance),
            "no_collision": word(some, pr.min_pair_distance.lo > 0.0, pr.min_pair_distance.hi <= 0.0),
            "connectivity": word(some, pr.max_neighbor_distance.hi < big_r, pr.max_neighbor_distance.lo >= big_r),
            "all_inside": pr.all_inside,
            "V_m0": ends(v0),
        },
        "columns": columns,
        "segments": segments,
        "end": {"t": end.t, "box": named(&columns, &end.hull)},
    })
}

/// The widest coordinate of the set's box at the end t1 of each validated step, by kind:
/// (t1, [positions, higher states, estimates]) — what the tube figure draws (the width of
/// the tube itself, without the motion over a step that the pieces' boxes also hold).
pub fn widths<M: Dynamics>(sys: &System<M>, tube: &Tube) -> Vec<(f64, [f64; 3])> {
    let l = sys.layout();
    let planes = 2 * l.plane_states();
    tube.pieces
        .iter()
        .map(|p| {
            let mut w = [0.0f64; 3];
            for (c, b) in p.end.iter().enumerate() {
                let kind = if c >= planes {
                    2
                } else if (c / 2) % l.m == 0 {
                    0
                } else {
                    1
                };
                w[kind] = w[kind].max(b.width());
            }
            (p.t[1], w)
        })
        .collect()
}
