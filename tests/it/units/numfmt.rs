//! `corral::numfmt`, tested from outside the library (moved from its source file: the
//! library is compiled once for the tests).

use corral::numfmt::sig;

#[test]
fn small_and_large_numbers_keep_their_significant_digits() {
    for (x, s) in [
        (9.6e-5, "9.60e-5"),
        (4.7e-6, "4.70e-6"),
        (0.0123, "0.0123"),
        (0.5, "0.500"),
        (-0.123, "-0.123"),
        (12.345, "12.3"),
        (1234.4, "1234"),
        (12345.0, "1.23e4"),
        (0.0, "0"),
        (f64::NAN, "NaN"),
        (f64::INFINITY, "inf"),
    ] {
        assert_eq!(sig(x, 3), s, "{x}");
    }
    // no value prints as zero unless it is zero
    for k in -300..300 {
        let x = 1.234 * 10f64.powi(k);
        assert!(sig(x, 2).chars().any(|c| ('1'..='9').contains(&c)), "{x}: {}", sig(x, 2));
    }
}
