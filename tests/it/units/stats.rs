//! `corral::certify::campaign::stats`, tested from outside the library (moved from its source file: the
//! library is compiled once for the tests).

use corral::certify::campaign::stats::*;

#[test]
fn the_ends_are_the_outward_ends_of_their_brackets() {
    // lo: P(X ≥ k | lo) ≤ a/2 (lo not above the exact end); hi: P(X ≤ k | hi) ≤ a/2
    for (k, n) in [(1, 7), (5, 10), (31, 100), (3, 2000), (1999, 2000)] {
        let [lo, hi] = clopper_pearson(k, n, 0.95).unwrap();
        let lf = ln_factorials(n);
        assert!(upper_tail(&lf, n, k, lo) <= 0.025, "{k}/{n}: lo {lo}");
        assert!(1.0 - upper_tail(&lf, n, k + 1, hi) <= 0.025 + 1e-15, "{k}/{n}: hi {hi}");
    }
}

#[test]
fn known_intervals() {
    // binom.test(5, 10) in R: 0.1870860 0.8129140
    let [lo, hi] = clopper_pearson(5, 10, 0.95).unwrap();
    assert!((lo - 0.1870860).abs() < 1e-6 && (hi - 0.8129140).abs() < 1e-6, "{lo} {hi}");
    // k = 0: the upper end has the closed form 1 − (a/2)^(1/n)
    let [lo, hi] = clopper_pearson(0, 10, 0.95).unwrap();
    assert_eq!(lo, 0.0);
    assert!((hi - (1.0 - 0.025f64.powf(0.1))).abs() < 1e-9, "{hi}");
    // k = n mirrors it
    let [lo, hi] = clopper_pearson(10, 10, 0.95).unwrap();
    assert!((lo - 0.025f64.powf(0.1)).abs() < 1e-9 && hi == 1.0);
    // symmetry: [lo, hi](k) = [1 − hi, 1 − lo](n − k)
    for (k, n) in [(1, 7), (31, 100), (3, 2000)] {
        let a = clopper_pearson(k, n, 0.95).unwrap();
        let b = clopper_pearson(n - k, n, 0.95).unwrap();
        assert!((a[0] - (1.0 - b[1])).abs() < 1e-9 && (a[1] - (1.0 - b[0])).abs() < 1e-9, "{k}/{n}");
        assert!(a[0] < k as f64 / n as f64 && (k as f64 / n as f64) < a[1]);
    }
    assert!(clopper_pearson(0, 0, 0.95).is_none() && clopper_pearson(3, 2, 0.95).is_none());
}

#[test]
fn the_tails_are_what_the_interval_says() {
    // at the ends, the tails equal a/2 (the definition), for a large n too
    let (k, n) = (620, 2000);
    let [lo, hi] = clopper_pearson(k, n, 0.95).unwrap();
    let lf = ln_factorials(n);
    assert!((upper_tail(&lf, n, k, lo) - 0.025).abs() < 1e-9);
    assert!(((1.0 - upper_tail(&lf, n, k + 1, hi)) - 0.025).abs() < 1e-9);
}
