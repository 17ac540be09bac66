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

/// m = 3, p = 2: G_1(q) = [[1 + 0.3 sin q_x, 0.2 q_y], [−0.1, 1 + 0.2 cos q_y]],
/// Φ_1 = [(sin q_y, q_x q_y), 0], Φ_2 = [0, −q_2], Φ_3 = [−q_3, 0], G_2 = G_3 = I,
/// written as an expression model.
fn bent() -> corral::models::ExprModel {
    let level = |gain: [[&str; 2]; 2], phi: [[&str; 2]; 2]| corral::models::RawLevel {
        gain: gain.iter().map(|r| r.iter().map(|e| e.to_string()).collect()).collect(),
        phi: phi.iter().map(|r| r.iter().map(|e| e.to_string()).collect()).collect(),
    };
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

    let sys = &s.system;
    let bent = System {
        model: bent(),
        n: sys.n,
        theta: vec![0.4; sys.n * 2],
        region: sys.region.clone(),
        pot: sys.pot.clone(),
        kappa: sys.kappa.clone(),
        gamma: corral::gains::PerAgent::shared(vec![0.5, 0.1, 0.1, 0.3]),
        gamma_inv: corral::gains::PerAgent::shared(vec![0.0; 4]),
        neighbors: sys.neighbors.clone(),
        custom: None,
        implementation: Default::default(),
        collision_pairs: sys.collision_pairs,
        controller: sys.controller,
        jacobian: sys.jacobian,
    };
    let mut start = Point::zeros(bent.layout());
    for i in 0..bent.n {
        start.x[bent.layout().pos(i)] = s.initial.x[sys.layout().pos(i)];
    }
    let w = agree(&bent, &start);
    assert!(w < 1e-12, "state-dependent G_1: worst relative difference {w:e}");
}
