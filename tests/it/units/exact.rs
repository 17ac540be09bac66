//! `corral::controller::exact`, tested from outside the library (moved from its source file: the
//! library is compiled once for the tests).
//!
//! The closed-form products through α_1 (`corral::controller::tower::level1`) against the
//! generic seeded products, for the vessel and for a plant whose G_1 and Φ_1 both
//! depend on the position (where the per-agent part of (∂α_1/∂X_1)ᵀ z is not zero).

use corral::controller::tower;
use corral::laws::Controller;
use corral::model::Dynamics;
use corral::point::Point;
use corral::scalar::L1;
use corral::scenario::{Overrides, Scenario};
use corral::system::System;

/// One level of an expression model from its G_k and Φ_k entries.
fn level(gain: [[&str; 2]; 2], phi: [[&str; 2]; 2]) -> corral::models::RawLevel {
    corral::models::RawLevel {
        gain: gain.iter().map(|r| r.iter().map(|e| e.to_string()).collect()).collect(),
        phi: phi.iter().map(|r| r.iter().map(|e| e.to_string()).collect()).collect(),
    }
}

/// The vessel scenario's agents, region, potentials and pairs with an expression plant of
/// p = 2 (θ = 0.4, Γ = [[0.5, 0.1], [0.1, 0.3]]) and gains κ, and its start: the vessel's
/// positions, every higher state and estimate 0.
fn on_the_vessel(model: corral::models::ExprModel, kappa: Vec<f64>) -> (System<corral::models::ExprModel>, Point<f64>) {
    let s = vessel();
    let sys = &s.system;
    let built = System {
        model,
        n: sys.n,
        theta: vec![0.4; sys.n * 2],
        region: sys.region.clone(),
        pot: sys.pot.clone(),
        kappa: corral::gains::PerAgent::shared(kappa),
        gamma: corral::gains::PerAgent::shared(vec![0.5, 0.1, 0.1, 0.3]),
        gamma_inv: corral::gains::PerAgent::shared(vec![0.0; 4]),
        neighbors: sys.neighbors.clone(),
        custom: None,
        implementation: Default::default(),
        collision_pairs: sys.collision_pairs,
        controller: sys.controller,
        jacobian: sys.jacobian,
    };
    let mut start = Point::zeros(built.layout());
    for i in 0..built.n {
        start.x[built.layout().pos(i)] = s.initial.x[sys.layout().pos(i)];
    }
    (built, start)
}

/// m = 3, p = 2: G_1(q) = [[1 + 0.3 sin q_x, 0.2 q_y], [−0.1, 1 + 0.2 cos q_y]],
/// Φ_1 = [(sin q_y, q_x q_y), 0], Φ_2 = [0, −q_2], Φ_3 = [−q_3, 0], G_2 = G_3 = I,
/// written as an expression model.
fn bent() -> corral::models::ExprModel {
    let levels = [
        level([["1 + 0.3*sin(x1)", "0.2*y1"], ["-0.1", "1 + 0.2*cos(y1)"]], [["sin(y1)", "0"], ["x1*y1", "0"]]),
        level([["1", "0"], ["0", "1"]], [["0", "-x2"], ["0", "-y2"]]),
        level([["1", "0"], ["0", "1"]], [["-x3", "0"], ["-y3", "0"]]),
    ];
    corral::models::ExprModel::new(&levels, 2, false).unwrap()
}

fn vessel() -> Scenario {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/vessel.toml");
    Scenario::load(&path, &Overrides::default()).unwrap()
}

/// States near the vessel's start (positions kept, so the pair sets stay), with
/// velocities, accelerations and estimates spread over a few units.
fn states(l: corral::point::Layout, start: &Point<f64>) -> Vec<Point<f64>> {
    (0..6u32)
        .map(|k| {
            let mut pt = start.clone();
            pt.t = 0.37 * k as f64;
            for (j, q) in pt.x.iter_mut().enumerate() {
                if j % l.m != 0 {
                    let s = (j as f64 + 1.0) * (k as f64 + 0.5);
                    *q = [(1.3 * s).sin() * 2.0, (0.7 * s).cos() * 1.5];
                }
            }
            for (j, th) in pt.th.iter_mut().enumerate() {
                *th = ((j + 3 * k as usize) as f64 * 0.9).sin();
            }
            pt
        })
        .collect()
}

fn agree<M: Dynamics + Clone>(sys: &System<M>, start: &Point<f64>) -> f64 {
    // the exact controller and the same law with the level-2 products seeded
    let (mut closed, mut generic) = (sys.clone(), sys.clone());
    closed.controller = Controller::Exact;
    generic.controller = Controller::ExactSeeded;
    let l = sys.layout();
    let mut worst = 0.0f64;
    let mut cmp = |a: f64, b: f64| worst = worst.max((a - b).abs() / (1.0 + a.abs().max(b.abs())));
    for pt in states(l, start) {
        let st = sys.structure(&pt.x);
        for rho in 1..=l.m {
            let (a, b) = (tower(&closed, &st, &pt, rho), tower(&generic, &st, &pt, rho));
            for (x, y) in a.alpha.iter().flatten().zip(b.alpha.iter().flatten()) {
                cmp(x[0], y[0]);
                cmp(x[1], y[1]);
            }
            a.tau.iter().zip(&b.tau).chain(a.beta.iter().zip(&b.beta)).for_each(|(&x, &y)| cmp(x, y));
        }
        // and their derivatives along a direction through every coordinate
        let mut dir = Point::zeros(l);
        dir.t = 0.3;
        dir.x.iter_mut().enumerate().for_each(|(j, q)| *q = [(j as f64).cos(), (2.0 * j as f64).sin()]);
        dir.th.iter_mut().enumerate().for_each(|(j, th)| *th = (j as f64 * 0.4).cos());
        let seeded = pt.seed(&dir);
        let (a, b) = (tower::<M, L1>(&closed, &st, &seeded, l.m), tower::<M, L1>(&generic, &st, &seeded, l.m));
        for (x, y) in a.alpha.iter().flatten().zip(b.alpha.iter().flatten()) {
            cmp(x[0].eps, y[0].eps);
            cmp(x[1].eps, y[1].eps);
        }
    }
    worst
}

#[test]
fn closed_level1_products_agree_with_the_seeded_ones() {
    let s = vessel();
    let start = s.initial.clone();
    let w = agree(&s.system, &start);
    assert!(w < 1e-12, "vessel: worst relative difference {w:e}");

    let (bent, start) = on_the_vessel(bent(), vec![0.5, 4.0, 4.0]);
    let w = agree(&bent, &start);
    assert!(w < 1e-12, "state-dependent G_1: worst relative difference {w:e}");
}

/// Two checks of the products the tower at a point takes in lanes (`Multi`), returning how
/// many numbers were compared:
/// - a `Multi` tower up to ρ ≤ 2 seeded with [`LANES`] directions is, lane by lane, bit for
///   bit the `Dual<f64>` tower seeded with each direction alone (what makes a product in
///   lanes the product one at a time);
/// - the tower at the point (its level-ρ products in lanes) agrees with the real parts of
///   the tower over `Dual<f64>`, whose products go one `Dual<Dual<f64>>` evaluation each,
///   to 1e-12 relative (not bit for bit: a dual's value of xⁿ is x·xⁿ⁻¹): a product given
///   to the wrong colour or parameter would be off by its size.
fn lanes_agree<M: Dynamics + Clone>(sys: &System<M>, start: &Point<f64>, what: &str) -> usize {
    use corral::scalar::{Multi, LANES};
    let l = sys.layout();
    let mut compared = 0;
    for (s, pt) in states(l, start).into_iter().enumerate() {
        let st = sys.structure(&pt.x);
        let dirs: Vec<Point<f64>> = (0..LANES)
            .map(|k| {
                let w = |j: usize| ((j * 7 + k * 13 + s) as f64 * 0.61).sin();
                let mut d = Point::zeros(l);
                d.t = if k % 3 == 0 { 0.0 } else { w(0) };
                d.x.iter_mut()
                    .enumerate()
                    .for_each(|(j, q)| *q = if (j + k) % 4 == 0 { [0.0; 2] } else { [w(j), w(j + 50)] });
                d.th.iter_mut().enumerate().for_each(|(j, th)| *th = w(j + 100));
                d
            })
            .collect();
        let lanes = Point {
            t: Multi::new(pt.t, std::array::from_fn(|k| dirs[k].t)),
            x: (0..pt.x.len())
                .map(|j| [0, 1].map(|c| Multi::new(pt.x[j][c], std::array::from_fn(|k| dirs[k].x[j][c]))))
                .collect(),
            th: (0..pt.th.len()).map(|j| Multi::new(pt.th[j], std::array::from_fn(|k| dirs[k].th[j]))).collect(),
        };
        for rho in 1..=l.m.min(corral::scalar::MULTI_LEVEL) {
            let m = tower::<M, Multi>(sys, &st, &lanes, rho);
            for (k, d) in dirs.iter().enumerate() {
                let one = tower::<M, L1>(sys, &st, &pt.seed(d), rho);
                let mv: Vec<Multi> = m.alpha.iter().flatten().flatten().chain(&m.tau).chain(&m.beta).copied().collect();
                let ov: Vec<L1> =
                    one.alpha.iter().flatten().flatten().chain(&one.tau).chain(&one.beta).copied().collect();
                assert_eq!(mv.len(), ov.len());
                for (e, (a, b)) in mv.iter().zip(&ov).enumerate() {
                    assert!(b.eps.is_finite(), "{what}: ρ = {rho}, entry {e}: {b:?}");
                    assert_eq!(
                        [a.re.to_bits(), a.eps[k].to_bits()],
                        [b.re.to_bits(), b.eps.to_bits()],
                        "{what}: ρ = {rho}, lane {k}, entry {e}: {a:?} against {b:?}"
                    );
                }
                compared += 2 * mv.len();
            }
        }
        let lifted = pt.seed(&Point::zeros(l));
        let (a, b) = (tower(sys, &st, &pt, l.m), tower::<M, L1>(sys, &st, &lifted, l.m));
        let av: Vec<f64> = a.alpha.iter().flatten().flatten().chain(&a.tau).copied().collect();
        let bv: Vec<f64> = b.alpha.iter().flatten().flatten().chain(&b.tau).map(|d| d.re).collect();
        for (e, (x, y)) in av.iter().zip(&bv).enumerate() {
            let rel = (x - y).abs() / (1.0 + x.abs().max(y.abs()));
            assert!(rel <= 1e-12, "{what}: level {}, entry {e}: {x:e} in lanes, {y:e} one at a time", l.m);
        }
        compared += av.len();
    }
    compared
}

#[test]
fn products_in_lanes_are_bit_for_bit_the_products_one_at_a_time() {
    // the vessel: 4 colours × 2 parameters, one evaluation of 8 lanes at level 3
    let s = vessel();
    let mut compared = 0;
    for law in [Controller::Exact, Controller::ExactSeeded, Controller::Paper] {
        let mut sys = s.system.clone();
        sys.controller = law;
        compared += lanes_agree(&sys, &s.initial, &format!("vessel, {law:?}"));
    }
    // seven vessels in a row with sensed pairs: more products than lanes (two evaluations,
    // the second partly filled), classes of several agents
    let row: Vec<[f64; 2]> = (0..7).map(|i| [4.0 + 0.7 * i as f64, 2.0 + 0.1 * (i % 2) as f64]).collect();
    let g = crate::common::generated("vessel", 3, &row, "smooth", "sensed");
    let l = g.system.layout();
    let st = g.system.structure(&g.initial.x);
    let products = st.colorings[1].as_ref().unwrap().classes.len() * 2;
    assert!(products > corral::scalar::LANES, "{products} products do not need two evaluations");
    compared += lanes_agree(&g.system, &g.initial, "seven vessels");
    assert_eq!(l.m, 3);
    assert!(compared > 1000, "only {compared} numbers compared");
}

#[test]
fn above_the_levels_of_multi_the_products_go_one_at_a_time() {
    // an expression plant of order 4 with uncertainty at every order: at level 4 the
    // products through α_3 need 3 levels over `Multi`, which has 2, so they go one at a
    // time (a wrong guard would reach the top level's unreachable lift and panic)
    let identity = [["1", "0"], ["0", "1"]];
    let levels = [
        level([["1 + 0.3*sin(x1)", "0.2*y1"], ["-0.1", "1 + 0.2*cos(y1)"]], [["sin(y1)", "0"], ["x1*y1", "0"]]),
        level(identity, [["0", "-x2"], ["0", "-y2"]]),
        level(identity, [["-x3", "0"], ["-y3", "0"]]),
        level(identity, [["0", "-x4"], ["0", "-y4"]]),
    ];
    let (order4, start) =
        on_the_vessel(corral::models::ExprModel::new(&levels, 2, false).unwrap(), vec![0.5, 4.0, 4.0, 4.0]);
    assert!(order4.unmatched_below(4) && corral::scalar::MULTI_LEVEL < 3);
    assert!(lanes_agree(&order4, &start, "order 4") > 100);
}

#[test]
fn colourings_follow_the_pairs_of_each_state() {
    // a line of five vessels, then the fourth moved next to the first (a sensed collision
    // pair the line does not have), then back: each state's colourings are the ones a
    // fresh thread (nothing remembered) builds
    let row: Vec<[f64; 2]> = (0..5).map(|i| [4.0 + 0.8 * i as f64, 2.0]).collect();
    let g = crate::common::generated("vessel", 3, &row, "smooth", "sensed");
    let sys = g.system.clone();
    let l = sys.layout();
    let line = g.initial.clone();
    let mut near = line.clone();
    near.x[l.pos(3)] = [4.3, 2.2];
    let fresh = |pt: &Point<f64>| {
        let (sys, pt) = (sys.clone(), pt.clone());
        std::thread::spawn(move || sys.structure(&pt.x).colorings).join().unwrap()
    };
    let (c_line, c_near) = (fresh(&line), fresh(&near));
    assert_ne!(c_line, c_near, "the two states must colour differently for this test to mean anything");
    for pt in [&line, &near, &near, &line, &near] {
        let want = if std::ptr::eq(pt, &line) { &c_line } else { &c_near };
        assert_eq!(&sys.structure(&pt.x).colorings, want);
    }
}

#[test]
fn a_gain_said_to_be_the_identity_is_the_identity() {
    // every model and level that skips its solves (`gain_is_identity`) has G_k = I at
    // sampled states, and one that does not keeps them
    let identity = [[1.0, 0.0], [0.0, 1.0]];
    let models: Vec<(&str, corral::models::BuiltinModel)> = vec![
        ("chain", vessel_like("integrator-chain-lip", 3)),
        ("vessel", vessel_like("vessel", 3)),
        ("bent", corral::models::BuiltinModel::Expr(bent())),
    ];
    let mut skipped = 0;
    for (name, model) in &models {
        for k in 1..=model.order() {
            for s in 0..20 {
                let q: Vec<[f64; 2]> = (0..k)
                    .map(|j| [(1.7 * (s * 3 + j) as f64).sin() * 3.0, (0.9 * (s + j) as f64).cos() * 2.0])
                    .collect();
                let g = model.gain(k, &q);
                if model.gain_is_identity(k) {
                    assert_eq!(g, identity, "{name}: G_{k} said to be I at {q:?}");
                    let a = [0.37 * s as f64 - 2.0, 1.1];
                    assert_eq!(model.gain_solve(k, &q, a), a);
                    assert_eq!(model.gain_tr_mul(k, &q, a), a);
                    skipped += 1;
                } else {
                    assert_ne!(g, identity, "{name}: G_{k} is not state-dependent here, yet not said to be I");
                }
            }
        }
    }
    // bent's G_1 is not the identity; its G_2, G_3 are (constant expressions)
    assert!(!models[2].1.gain_is_identity(1) && models[2].1.gain_is_identity(2));
    assert!(skipped >= 20 * 8);
}

fn vessel_like(model: &str, m: usize) -> corral::models::BuiltinModel {
    let positions = [[4.5, 2.0], [5.2, 2.4]];
    crate::common::generated(model, m, &positions, "smooth", "neighbors").system.model
}
