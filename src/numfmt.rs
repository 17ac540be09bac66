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
