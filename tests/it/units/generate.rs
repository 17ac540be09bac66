//! `corral::scenario::generate`, tested from outside the library (moved from its source file: the
//! library is compiled once for the tests).

use corral::scenario::check::MAX_AGENTS;
use corral::scenario::generate::*;
use corral::scenario::{Overrides, Scenario};
use corral::system::CollisionPairs;

#[test]
fn every_size_reads_back_as_a_valid_connected_scenario() {
    for (n, pairs) in [1usize, 2, 3, 7, 64, 100, 1024]
        .into_iter()
        .flat_map(|n| [(n, CollisionPairs::Sensed), (n, CollisionPairs::Neighbors)])
    {
        let text = lattice(n, 0.8, pairs).unwrap();
        let s = Scenario::parse(&text, &Overrides::default()).unwrap_or_else(|e| panic!("N = {n}: {e}"));
        assert_eq!(s.system.n, n);
        assert_eq!(s.system.collision_pairs, pairs, "N = {n}");
        // four lattice neighbours at most, and the interior ones have all four
        let deg: Vec<usize> = s.system.neighbors.iter().map(|g| g.len()).collect();
        assert!(deg.iter().all(|&d| d <= 4), "N = {n}: {deg:?}");
        if n == 1024 {
            assert_eq!(deg.iter().filter(|&&d| d == 4).count(), 30 * 30);
        }
    }
}

#[test]
fn the_corners_start_outside_and_the_centre_inside() {
    let s = Scenario::parse(&lattice(1024, 0.8, CollisionPairs::Sensed).unwrap(), &Overrides::default()).unwrap();
    let c = s.system.region.centre::<f64>(0.0);
    let r0 = s.system.pot.r0;
    let d = |q: [f64; 2]| ((q[0] - c[0]).powi(2) + (q[1] - c[1]).powi(2)).sqrt();
    let l = s.system.layout();
    let dist: Vec<f64> = (0..1024).map(|i| d(s.initial.x[l.pos(i)])).collect();
    assert!(dist.iter().any(|&x| x > r0) && dist.iter().any(|&x| x < r0));
}

#[test]
fn refuses_sizes_and_spacings_outside_the_rules() {
    for (n, sp, field) in [
        (0, 0.8, "--n"),
        (MAX_AGENTS + 1, 0.8, "--n"),
        (4, 0.5, "--spacing"),
        (4, 1.0, "--spacing"),
        (4, f64::NAN, "--spacing"),
        // rounds to pairs at R: what is written must be readable
        (4, 0.9999999999, "--spacing"),
    ] {
        let e = lattice(n, sp, CollisionPairs::Sensed).unwrap_err().to_string();
        assert!(e.contains(field), "{e}");
    }
}
