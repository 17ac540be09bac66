//! Enclosures at a box of states (`corral eval --radius`, `lyapunov::evaluate_over` over
//! intervals): every field contains the f64 evaluation at random points and at corners of
//! the box, for every shipped model and both potential shapes; and the widths shrink
//! linearly as the radius does.

use crate::common;
use corral::certify::sampling::SplitMix;
use corral::lyapunov::{self, Evaluation};
use corral::point::Point;
use corral::scalar::Interval;
use corral::scenario::Scenario;

/// Every number of an evaluation, flattened in one order (u, θ̂̇, V, V̇, V̇ claimed, g, z).
fn numbers<D: Copy>(e: &Evaluation<D>) -> Vec<D> {
    let c = &e.control;
    let mut v: Vec<D> = c.u.iter().flatten().copied().collect();
    v.extend(c.theta_hat_dot.iter().copied());
    v.extend([e.v, e.v_dot, e.v_dot_claimed]);
    v.extend(c.g.iter().flatten().copied());
    v.extend(c.z.iter().flatten().flatten().copied());
    v
}

/// A point of the box of radius `rho` around `pt`: each coordinate at an end (corner) or
/// uniformly inside.
fn inside(pt: &Point<f64>, rho: f64, rng: &mut SplitMix, corner: bool) -> Point<f64> {
    let mut move_by = |c: f64| common::in_box(c, rho, rng, corner);
    Point {
        t: pt.t,
        x: pt.x.iter().map(|q| [move_by(q[0]), move_by(q[1])]).collect(),
        th: pt.th.iter().map(|&a| move_by(a)).collect(),
    }
}

/// The scenarios: every shipped model, each with both shapes.
fn scenarios() -> Vec<(String, Scenario)> {
    let mut out = Vec::new();
    for name in ["paper", "vessel", "hovercraft", "ring"] {
        for shape in ["paper", "smooth"] {
            out.push((format!("{name}/{shape}"), common::shipped(name, None, Some(shape), None)));
        }
    }
    out
}

#[test]
fn box_enclosures_contain_every_point_evaluation() {
    let mut rng = SplitMix::stream(29, 1);
    let mut checked = 0;
    for (name, s) in scenarios() {
        for seed in 0..3u64 {
            let Some(pt) = common::state(&s, seed) else { continue };
            for rho in [1e-4, 1e-6] {
                let enc = numbers(&lyapunov::evaluate_over(&s.system, &pt.within(rho)));
                for k in 0..6 {
                    let p = inside(&pt, rho, &mut rng, k % 2 == 0);
                    let at = numbers(&lyapunov::evaluate(&s.system, &p));
                    assert_eq!(at.len(), enc.len());
                    for (j, (e, v)) in enc.iter().zip(&at).enumerate() {
                        // the f64 evaluation carries its own rounding: a relative 1e-9
                        let slack = 1e-9 * (1.0 + v.abs());
                        assert!(
                            v.is_finite() && e.lo - slack <= *v && *v <= e.hi + slack,
                            "{name}, seed {seed}, ρ = {rho}: number {j} = {v} not in {e:?}"
                        );
                        checked += 1;
                    }
                }
            }
        }
    }
    assert!(checked > 5000, "only {checked} numbers checked");
}

/// The widest enclosure of u and V̇ at radius ρ, for states away from the switching surfaces.
fn widest(s: &Scenario, pt: &Point<f64>, rho: f64) -> f64 {
    let e = lyapunov::evaluate_over(&s.system, &pt.within(rho));
    let mut v: Vec<Interval> = e.control.u.iter().flatten().copied().collect();
    v.push(e.v_dot);
    v.iter().map(|x| x.width()).fold(0.0, f64::max)
}

#[test]
fn enclosure_widths_shrink_linearly_with_the_radius() {
    // the width of an enclosure of a C¹ function over a box of radius ρ is O(ρ): from
    // ρ = 1e-5 to 1e-6 it falls tenfold (observed: order 1.000 on every scenario and shape,
    // `cargo test --release --test it -- enclosure_widths --nocapture` prints them)
    for (name, s) in scenarios() {
        let Some(pt) =
            (0..20).filter_map(|seed| common::state(&s, seed)).find(|p| common::distance_to_switching(&s, p) > 1e-3)
        else {
            continue;
        };
        let (a, b) = (widest(&s, &pt, 1e-5), widest(&s, &pt, 1e-6));
        let order = (a / b).log10();
        eprintln!("{name}: widest enclosure of u and V̇ {a:.3e} at ρ = 1e-5, {b:.3e} at 1e-6: order {order:.3}");
        assert!(
            a.is_finite() && b > 0.0 && order > 0.9,
            "{name}: widths {a:e} at 1e-5, {b:e} at 1e-6: order {order:.2}"
        );
    }
}
