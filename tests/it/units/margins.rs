//! `corral::certify::campaign::margins`, tested from outside the library (moved from its source file: the
//! library is compiled once for the tests).

use corral::certify::campaign::margins::Encounter;

fn series(f: impl Fn(f64) -> f64) -> Vec<(f64, f64)> {
    (0..=200).map(|k| k as f64 * 0.1).map(|t| (t, f(t))).collect()
}

#[test]
fn a_pair_that_parts_passes_close_and_one_still_within_the_safety_distance_converges() {
    let safety = 0.05;
    // meets once at t = 8 s and parts to 1 m
    let parts = series(|t| 1e-3 + (t - 8.0).abs() * 0.2);
    assert!(
        matches!(Encounter::from_distances([1, 2], &parts, safety), Some(Encounter::PassesClose { at, .. }) if (at - 8.0).abs() < 1e-9)
    );
    // closing exponentially to one point
    let closes = series(|t| 0.5 * (-0.5 * t).exp());
    assert!(
        matches!(Encounter::from_distances([1, 2], &closes, safety), Some(Encounter::Converges { log_rate, .. }) if log_rate < 0.0)
    );
    // the review's run: 4.7e-6 m at 19.89 s, 9.6e-5 m at t_end — together, not passing
    let mut jitter = series(|t| 1e-2 * (-0.25 * t).exp());
    jitter.retain(|x| x.0 < 19.85);
    jitter.extend([(19.89, 4.7e-6), (20.0, 9.6e-5)]);
    let e = Encounter::from_distances([1, 3], &jitter, safety).unwrap();
    assert!(matches!(e, Encounter::Converges { .. }), "{e:?}");
    assert!(
        e.describe().contains("9.60e-5 m apart at t_end") && e.describe().contains("closest 4.70e-6 m"),
        "{}",
        e.describe()
    );
    // exactly the safety distance at the end is apart again
    let at_safety = series(|t| if t < 20.0 { 1e-3 } else { safety });
    assert!(matches!(Encounter::from_distances([1, 2], &at_safety, safety), Some(Encounter::PassesClose { .. })));
    // no samples, or a non-finite distance, is no encounter
    assert_eq!(Encounter::from_distances([1, 2], &[], safety), None);
    assert_eq!(Encounter::from_distances([1, 2], &[(0.0, f64::NAN)], safety), None);
}
