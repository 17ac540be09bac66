//! `corral::sim::summary`, tested from outside the library (moved from its source file: the
//! library is compiled once for the tests).

use corral::sim::summary::ControlEffort;

#[test]
fn the_effort_is_the_largest_norm_and_the_trapezoid_of_its_square() {
    let t = [0.0, 1.0, 3.0];
    let u = vec![vec![[3.0, 4.0], [0.0, 1.0]], vec![[0.0, 0.0], [6.0, 8.0]], vec![[1.0, 0.0], [0.0, 0.0]]];
    let e = ControlEffort::of(&t, &u);
    assert_eq!((e.max_norm, e.max_agent, e.max_time), (10.0, 2, 1.0));
    // agent 1: |u|² = 25, 0, 1 → ½·1·25 + ½·2·1; agent 2: 1, 100, 0 → ½·101 + ½·2·100
    assert_eq!(e.integral_squared, vec![13.5, 150.5]);
    // an undefined input is never hidden behind a finite one
    let mut bad = u.clone();
    bad[2][0] = [f64::NAN, 0.0];
    let e = ControlEffort::of(&t, &bad);
    assert!(e.max_norm.is_nan() && (e.max_agent, e.max_time) == (1, 3.0));
    assert!(e.integral_squared[0].is_nan());
}
