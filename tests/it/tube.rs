//! Validated integration (`corral::proof::tube`, proofs/validated-integration.md): tubes
//! hold the exact flow where it is known (a rotation, a square root reaching 0), a
//! tight-tolerance run from points of the box elsewhere (a forced Van der Pol oscillator, the
//! paper's closed loop), at every sampled time; the QR basis keeps a rotated box from
//! wrapping; a tube whose one bound is moved inward by one ulp is caught; a tube stops,
//! saying why, where the field leaves its domain.

use crate::common;
use corral::certify::sampling::SplitMix;
use corral::proof::tube::{self, End, Failure, Field, Settings, Tube};
use corral::scalar::{Interval, Scalar};

/// ẋ = y, ẏ = −x: the flow is the rotation by −t.
struct Rotation;
impl Field for Rotation {
    fn dim(&self) -> usize {
        2
    }
    fn eval<D: Scalar>(&self, _t: D, y: &[D]) -> Vec<D> {
        vec![y[1], -y[0]]
    }
}

/// ẋ = y, ẏ = (1 − x²)y − x + 0.3 sin t: nonlinear, time-dependent, a transcendental.
struct ForcedVanDerPol;
impl Field for ForcedVanDerPol {
    fn dim(&self) -> usize {
        2
    }
    fn eval<D: Scalar>(&self, t: D, y: &[D]) -> Vec<D> {
        vec![y[1], (D::one() - y[0] * y[0]) * y[1] - y[0] + t.sin() * 0.3]
    }
}

/// ẏ = −√y from y(0) = 1: y = (1 − t/2)², which reaches 0 (the edge of √'s domain) at t = 2.
struct Drain;
impl Field for Drain {
    fn dim(&self) -> usize {
        1
    }
    fn eval<D: Scalar>(&self, _t: D, y: &[D]) -> Vec<D> {
        vec![-y[0].sqrt()]
    }
}

/// The piece of the tube holding time t.
fn at(tube: &Tube, t: f64) -> &[Interval] {
    &tube.pieces.iter().find(|p| p.t[0] <= t && t <= p.t[1]).expect("a piece holds every time up to reached").hull
}

/// Whether y lies in the box widened by `slack` (the reference's own error).
fn holds(b: &[Interval], y: &[f64], slack: f64) -> bool {
    b.iter().zip(y).all(|(x, &v)| x.lo - slack <= v && v <= x.hi + slack)
}

/// Classical RK4 with a fixed step: the reference for fields without a closed form.
fn rk4<F: Field>(f: &F, t0: f64, y0: &[f64], t1: f64, steps: usize) -> Vec<f64> {
    let h = (t1 - t0) / steps as f64;
    let mut y = y0.to_vec();
    let add = |y: &[f64], k: &[f64], s: f64| -> Vec<f64> { y.iter().zip(k).map(|(a, b)| a + s * b).collect() };
    for i in 0..steps {
        let t = t0 + i as f64 * h;
        let k1 = f.eval(t, &y);
        let k2 = f.eval(t + h / 2.0, &add(&y, &k1, h / 2.0));
        let k3 = f.eval(t + h / 2.0, &add(&y, &k2, h / 2.0));
        let k4 = f.eval(t + h, &add(&y, &k3, h));
        for c in 0..y.len() {
            y[c] += h / 6.0 * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c]);
        }
    }
    y
}

/// Points of the box of radius rho around y: its corners' signs drawn at random, or
/// uniform inside.
fn points(y: &[f64], rho: f64, count: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = SplitMix::stream(seed, 0);
    (0..count).map(|k| y.iter().map(|&c| common::in_box(c, rho, &mut rng, k % 2 == 0)).collect()).collect()
}

fn width(b: &[Interval]) -> f64 {
    b.iter().map(Interval::width).fold(0.0, f64::max)
}

#[test]
fn a_rotated_box_is_held_without_wrapping() {
    let rho = 1e-3;
    let y0 = [1.0, 0.0];
    let set = Settings { tol: 1e-10, ..Settings::new(rho, std::f64::consts::TAU) };
    let tb = tube::enclose_field(&Rotation, 0.0, &y0, &set, |_| {});
    assert_eq!(tb.end, End::Reached);
    for y in points(&y0, rho, 8, 1) {
        for k in 0..=200 {
            let t = std::f64::consts::TAU * k as f64 / 200.0;
            let (s, c) = t.sin_cos();
            let exact = [c * y[0] + s * y[1], -s * y[0] + c * y[1]];
            assert!(holds(at(&tb, t), &exact, 1e-15), "t = {t}: {exact:?} outside {:?}", at(&tb, t));
        }
    }
    // a box re-boxed after every step of h grows by cos h + sin h ≈ 1 + h per step, so by
    // about e^{2π} ≈ 535 over the turn; the QR basis turns with the set: after a full turn
    // the box is the initial one to 1 % (0.4 % measured)
    let w = width(&tb.end_set.hull);
    assert!(w <= 2.0 * rho * 1.01, "end width {w:e} against the initial {:e}", 2.0 * rho);
}

#[test]
fn a_forced_van_der_pol_tube_holds_runs_from_its_box() {
    let rho = 1e-4;
    let y0 = [2.0, 0.0];
    let t_end = 3.0;
    let tb = tube::enclose_field(&ForcedVanDerPol, 0.0, &y0, &Settings::new(rho, t_end), |_| {});
    assert_eq!(tb.end, End::Reached);
    let steps = 3000;
    for y in points(&y0, rho, 6, 2) {
        for k in 1..=30 {
            let t = t_end * k as f64 / 30.0;
            let fine = rk4(&ForcedVanDerPol, 0.0, &y, t, steps * k / 30);
            let coarse = rk4(&ForcedVanDerPol, 0.0, &y, t, steps * k / 60);
            // RK4's error at the finer step, bounded by its difference from the coarser
            // (16× the error for a fourth-order method), with a factor 10 to spare
            let slack = 10.0 * fine.iter().zip(&coarse).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / 15.0;
            assert!(slack < 1e-8, "reference too coarse: {slack:e}");
            assert!(holds(at(&tb, t), &fine, slack), "t = {t}: {fine:?} outside {:?}", at(&tb, t));
        }
    }
    // not vacuous: the box at T is a few times the initial one, not the plane
    let w = width(&tb.end_set.hull);
    assert!(w < 100.0 * rho, "end width {w:e}");
}

#[test]
fn a_tube_stops_where_the_field_leaves_its_domain_and_holds_up_to_there() {
    let tb = tube::enclose_field(&Drain, 0.0, &[1.0], &Settings::new(0.0, 3.0), |_| {});
    assert!(matches!(tb.end, End::Stuck(Failure::Field | Failure::Derivative | Failure::APriori)), "{:?}", tb.end);
    assert!(tb.reached() < 2.0 && tb.reached() > 1.9, "reached {}", tb.reached());
    for p in &tb.pieces {
        for t in [p.t[0], 0.5 * (p.t[0] + p.t[1]), p.t[1]] {
            let exact = (1.0 - t / 2.0).powi(2);
            assert!(p.hull[0].contains(exact), "t = {t}: {exact} outside {:?}", p.hull[0]);
        }
    }
}

#[test]
fn a_bound_moved_inward_by_one_ulp_is_caught() {
    let y0 = [2.0, 0.0];
    let set = Settings::new(1e-4, 0.5);
    let tb = tube::enclose_field(&ForcedVanDerPol, 0.0, &y0, &set, |_| {});
    tube::verify_field(&ForcedVanDerPol, 0.0, &y0, &tb).expect("the honest tube");
    for (piece, coord, low) in [(0, 0, true), (tb.pieces.len() / 2, 1, false), (tb.pieces.len() - 1, 0, false)] {
        let mut planted = tb.clone();
        let b = &mut planted.pieces[piece].hull[coord];
        if low {
            b.lo = b.lo.next_up();
        } else {
            b.hi = b.hi.next_down();
        }
        let err = tube::verify_field(&ForcedVanDerPol, 0.0, &y0, &planted).expect_err("one ulp too tight");
        assert!(err.contains(&format!("piece {piece} ")) && err.contains(&format!("coordinate {coord}")), "{err}");
    }
}

#[test]
fn the_paper_closed_loop_tube_holds_runs_from_its_box() {
    let s = common::shipped("paper", None, Some("smooth"), Some("sensed"));
    let sys = &s.system;
    let rho = 1e-7;
    let t_end = 0.004;
    let set = Settings { tol: 1e-6, ..Settings::new(rho, t_end) };
    let tb = tube::enclose(sys, &s.initial, &set, |_| {}).expect("the scenario's own law");
    assert_eq!(tb.end, End::Reached, "{:?}", tb.end);
    let l = sys.layout();
    let y0 = s.initial.to_state();
    let sim = |y: &[f64], rtol: f64| {
        let pt = corral::point::Point::from_state(l, 0.0, y);
        let settings =
            corral::sim::SimSettings { t_end, rtol, atol: rtol * 1e-2, output_dt: t_end / 20.0, ..s.sim.clone() };
        corral::sim::simulate(sys, &pt, &settings, |_| {})
    };
    let pr = tube::proves(sys, &tb);
    for y in points(&y0, rho, 5, 3) {
        let (fine, coarse) = (sim(&y, 1e-12), sim(&y, 1e-10));
        assert_eq!(fine.samples.len(), 21);
        for (a, b) in fine.samples.iter().zip(&coarse.samples) {
            let (ya, yb) = (a.point.to_state(), b.point.to_state());
            let slack = 10.0 * ya.iter().zip(&yb).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
            assert!(holds(at(&tb, a.point.t), &ya, slack), "t = {}", a.point.t);
            assert!(pr.min_pair_distance.lo <= a.dist.min_pair + slack);
            assert!(a.dist.max_neighbor <= pr.max_neighbor_distance.hi + slack);
        }
        let v0 = corral::lyapunov::evaluate(sys, &corral::point::Point::from_state(l, 0.0, &y)).v;
        let doc = tube::tube_json(&s.name, sys, &s.initial, &tb, s.sim.output_dt);
        let enc = &doc["proves"]["V_m0"];
        assert!(enc[0].as_f64().unwrap() <= v0 && v0 <= enc[1].as_f64().unwrap(), "V_m(0) = {v0} outside {enc}");
    }
    // the positions' box at T: a few times the initial one
    let pos_width = (0..sys.n)
        .flat_map(|i| [2 * l.pos(i), 2 * l.pos(i) + 1])
        .map(|c| tb.end_set.hull[c].width())
        .fold(0.0, f64::max);
    assert!(pos_width < 10.0 * 2.0 * rho, "position width at T {pos_width:e}");
    assert_eq!(tube::tube_json(&s.name, sys, &s.initial, &tb, s.sim.output_dt)["proves"]["no_collision"], "proved");
}

#[test]
fn a_tube_with_no_piece_proves_nothing() {
    let s = common::paper();
    let mut tb = tube::enclose_field(&Rotation, 0.0, &[1.0, 0.0], &Settings::new(0.0, 0.1), |_| {});
    tb.pieces.clear();
    tb.end_set = tube::Set::from_box(0.0, &s.initial.to_state(), 0.0);
    tb.end = End::Stuck(Failure::APriori);
    let doc = tube::tube_json(&s.name, &s.system, &s.initial, &tb, 0.01);
    assert_eq!(doc["proves"]["no_collision"], "undecided");
    assert_eq!(doc["proves"]["connectivity"], "undecided");
    assert_eq!(doc["segments"].as_array().map(Vec::len), Some(0));
}

#[test]
#[ignore = "slow (about 12 s): the committed tube of the paper run again; .ci/run runs it"]
fn the_committed_tube_is_what_its_command_writes() {
    // README's and proofs/validated-integration.md's figure: results/tube-paper/
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tube");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_corral"))
        .args([
            "enclose",
            "--scenario",
            "scenarios/paper.toml",
            "--potentials",
            "smooth",
            "--collision-pairs",
            "sensed",
        ])
        .args(["--t-end", "0.05", "--tol", "1e-5", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["tube.json", "tube.png"] {
        let (now, kept) =
            (std::fs::read(out.join(f)).unwrap(), std::fs::read(format!("results/tube-paper/{f}")).unwrap());
        assert!(now == kept, "results/tube-paper/{f} is stale: regenerate it with the command above");
    }
}

#[test]
fn a_tube_stops_at_its_memory_budget_and_its_steps_never_vanish() {
    // a budget of 10 pieces of the 2-D rotation: the tube stops there, saying so, and what it
    // reached holds the exact flow
    let set = Settings { max_intervals: 10 * 2 * 2, ..Settings::new(1e-6, 10.0) };
    let tb = tube::enclose_field(&Rotation, 0.0, &[1.0, 0.0], &set, |_| {});
    assert_eq!(tb.end, End::Budget);
    assert_eq!(tb.pieces.len(), 10);
    let t = tb.reached();
    assert!(t > 0.0 && t < 10.0);
    let exact = [t.cos(), -t.sin()];
    assert!(tb.end_set.hull.iter().zip(exact).all(|(b, x)| b.lo <= x && x <= b.hi), "{:?}", tb.end_set.hull);
    // a tolerance far below what the field allows: the steps shrink to the smallest step,
    // not below it, so the tube still advances
    let set = Settings { tol: 1e-300, max_intervals: 200 * 2 * 2, ..Settings::new(0.0, 1.0) };
    let tb = tube::enclose_field(&ForcedVanDerPol, 0.0, &[1.0, 0.0], &set, |_| {});
    assert_eq!(tb.end, End::Budget);
    let h_min = tb.pieces.iter().map(|p| p.t[1] - p.t[0]).fold(f64::INFINITY, f64::min);
    // (a step's length is t1 − t0 of doubles near t: the smallest step to a few ulps of t)
    assert!(h_min >= set.min_step() * (1.0 - 1e-6), "{h_min:e}");
}
