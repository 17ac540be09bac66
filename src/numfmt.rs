//! Numbers in words: a quantity printed with the significant digits it needs, so that a
//! distance of 4.7e-6 m never reads "0.000 m".

/// `x` with `digits` significant digits: fixed notation for 1e-3 ≤ |x| < 1e4, else
/// scientific (`9.60e-5`); `0`, `NaN`, `inf` and `-inf` as such.
pub fn sig(x: f64, digits: usize) -> String {
    let digits = digits.max(1);
    if x == 0.0 {
        return "0".into();
    }
    if !x.is_finite() {
        return format!("{x}");
    }
    let e = x.abs().log10().floor() as i32;
    if (-3..4).contains(&e) {
        let decimals = (digits as i32 - 1 - e).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.*e}", digits - 1)
    }
}

#[cfg(test)]
mod tests {
    use super::sig;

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
}
