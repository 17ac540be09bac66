//! Enclosures of sin, cos, tan, tanh, sinh, cosh, atan and powers over an [`Interval`]
//! (proofs/interval-arithmetic.md §1). Each is built from the outward-rounded operations and
//! [`exp_point`]: sin and cos by an exact-in-intervals reduction modulo π/2 and Taylor
//! polynomials with a rigorous remainder; the hyperbolic functions from enclosures of eˣ;
//! atan as the platform's value widened and verified through tan. Over an interval, a
//! function is evaluated at its ends and the interior extrema it may hold are added
//! (conservatively: an extremum that might lie inside is included).

use super::interval::{exp_point, ln_point, Interval};

/// π/2 ∈ [FRAC_PI_2, next_up(FRAC_PI_2)]: the double is 1.5707963267948965579989817…,
/// below π/2 = 1.5707963267948966192313216…, and the next double up is above it.
pub fn half_pi() -> Interval {
    Interval::new(std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2.next_up())
}

/// Beyond this |x| the reduction is not attempted: sin and cos are enclosed by [−1, 1].
const REDUCE_LIMIT: f64 = 1.0e9;

/// Taylor terms of sin and cos on |r| ≤ 0.8: the remainder 0.8^{2N+2}/(2N+2)! is below 1e-30.
const TRIG_TERMS: usize = 13;

/// sin r and cos r for |r| ≤ 0.8 (an interval), with the remainders added.
fn sin_cos_reduced(r: Interval) -> (Interval, Interval) {
    let r2 = r.sqr();
    // Horner in r² over the coefficients (−1)ⁿ/(2n+1)! and (−1)ⁿ/(2n)!
    let (mut s, mut c) = (Interval::ZERO, Interval::ZERO);
    for n in (0..TRIG_TERMS).rev() {
        let sign = if n % 2 == 0 { 1.0 } else { -1.0 };
        s = s * r2 + Interval::point(sign) / factorial(2 * n + 1);
        c = c * r2 + Interval::point(sign) / factorial(2 * n);
    }
    let s = s * r;
    // alternating series with decreasing terms (|r| < 1): the first omitted term bounds the rest
    let rho = Interval::point(r.mag());
    let ts = (rho.powi(2 * TRIG_TERMS as u32 + 1) / factorial(2 * TRIG_TERMS + 1)).hi;
    let tc = (rho.powi(2 * TRIG_TERMS as u32) / factorial(2 * TRIG_TERMS)).hi;
    (s + Interval::new(-ts, ts), c + Interval::new(-tc, tc))
}

/// n! as an enclosure.
fn factorial(n: usize) -> Interval {
    (1..=n).fold(Interval::ONE, |a, k| a * Interval::point(k as f64))
}

const UNIT: Interval = Interval { lo: -1.0, hi: 1.0 };

/// Enclosures of sin a and cos a for one double a.
pub fn sin_cos_point(a: f64) -> (Interval, Interval) {
    if !a.is_finite() {
        return (Interval::ENTIRE, Interval::ENTIRE);
    }
    if a.abs() > REDUCE_LIMIT {
        return (UNIT, UNIT);
    }
    let k = (a / std::f64::consts::FRAC_PI_2).round();
    let r = Interval::point(a) - half_pi() * k;
    if r.mag() > 0.8 {
        return (UNIT, UNIT);
    }
    let (s, c) = sin_cos_reduced(r);
    let clip = |x: Interval| x.intersect(UNIT).unwrap_or(UNIT);
    let (s, c) = (clip(s), clip(c));
    match (k as i64).rem_euclid(4) {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// Whether x might contain a point shift + 2πj for an integer j (conservative: true when
/// it cannot be excluded).
fn may_contain(x: Interval, shift: f64) -> bool {
    // shift is a multiple of π/2 given as a multiple of half_pi()
    let two_pi = half_pi() * 4.0;
    let at = half_pi() * shift;
    let j_lo = ((x.lo - at.hi) / two_pi.lo).floor() - 1.0;
    let j_hi = ((x.hi - at.lo) / two_pi.lo).ceil() + 1.0;
    let mut j = j_lo;
    while j <= j_hi {
        let p = at + two_pi * j;
        if p.hi >= x.lo && p.lo <= x.hi {
            return true;
        }
        j += 1.0;
    }
    false
}

/// sin over an interval.
pub fn sin(x: Interval) -> Interval {
    trig(x, 0)
}

/// cos over an interval.
pub fn cos(x: Interval) -> Interval {
    trig(x, 1)
}

/// sin (which = 0) or cos (which = 1): the ends' enclosures, and ±1 where a maximum or a
/// minimum may lie inside (sin peaks at π/2 + 2πj, cos at 2πj; the troughs π later).
fn trig(x: Interval, which: usize) -> Interval {
    if !x.is_finite() || x.width() >= 6.0 || x.mag() > REDUCE_LIMIT {
        return if x.is_finite() { UNIT } else { Interval::ENTIRE.intersect(UNIT).unwrap_or(UNIT) };
    }
    let end = |a: f64| {
        let (s, c) = sin_cos_point(a);
        if which == 0 {
            s
        } else {
            c
        }
    };
    let mut y = end(x.lo).hull(end(x.hi));
    let peak = if which == 0 { 1.0 } else { 0.0 };
    if may_contain(x, peak) {
        y = Interval::new(y.lo, 1.0);
    }
    if may_contain(x, peak + 2.0) {
        y = Interval::new(-1.0, y.hi);
    }
    y
}

/// tanh a for one double, as an enclosure: 1 − 2/(e^{2a} + 1) for a ≥ 0, odd.
fn tanh_point(a: f64) -> Interval {
    if a.is_nan() {
        return Interval::ENTIRE;
    }
    if a < 0.0 {
        return -tanh_point(-a);
    }
    if a < 0.5 {
        // near 0, sinh/cosh keeps the relative accuracy that 1 − 2/(e^{2a} + 1) cancels away
        return (sinh_point(a) / cosh_point(a)).intersect(UNIT).unwrap_or(Interval::new(0.0, 1.0));
    }
    let e = exp_point(2.0 * a);
    let t = Interval::ONE - Interval::point(2.0) / (e + 1.0);
    t.intersect(UNIT).unwrap_or(Interval::new(0.0, 1.0))
}

/// tanh over an interval (increasing).
pub fn tanh(x: Interval) -> Interval {
    Interval::new(tanh_point(x.lo).lo, tanh_point(x.hi).hi)
}

/// sinh a for one double: for |a| < 0.5 the Taylor series Σ a^{2n+1}/(2n+1)! to n = 10
/// with its tail (each term below half the one before, so the tail is below twice the first
/// omitted term); beyond, (eᵃ − e⁻ᵃ)/2.
fn sinh_point(a: f64) -> Interval {
    if a.abs() < 0.5 {
        let x = Interval::point(a);
        let x2 = x.sqr();
        let mut s = Interval::ZERO;
        for n in (0..=10).rev() {
            s = s * x2 + Interval::ONE / factorial(2 * n + 1);
        }
        let tail = (Interval::point(a.abs()).powi(23) / factorial(23) * 2.0).hi;
        return s * x + Interval::new(-tail, tail);
    }
    let (e, f) = (exp_point(a), exp_point(-a));
    if !(e.is_finite() && f.is_finite()) {
        return if a > 0.0 {
            Interval::new(f64::MAX, f64::INFINITY)
        } else {
            Interval::new(f64::NEG_INFINITY, -f64::MAX)
        };
    }
    (e - f) * 0.5
}

/// sinh over an interval (increasing).
pub fn sinh(x: Interval) -> Interval {
    if x.lo.is_nan() || x.hi.is_nan() {
        return Interval::ENTIRE;
    }
    Interval::new(sinh_point(x.lo).lo, sinh_point(x.hi).hi)
}

/// cosh a = (eᵃ + e⁻ᵃ)/2 for one double.
fn cosh_point(a: f64) -> Interval {
    let s = exp_point(a) + exp_point(-a);
    if !s.is_finite() {
        return Interval::new(f64::MAX, f64::INFINITY);
    }
    s * 0.5
}

/// cosh over an interval (decreasing, then increasing; 1 at 0).
pub fn cosh(x: Interval) -> Interval {
    if x.lo.is_nan() || x.hi.is_nan() {
        return Interval::ENTIRE;
    }
    let hi = cosh_point(x.lo).hi.max(cosh_point(x.hi).hi);
    let lo = if x.lo <= 0.0 && 0.0 <= x.hi { 1.0 } else { cosh_point(x.lo).lo.min(cosh_point(x.hi).lo) };
    Interval::new(lo.max(1.0), hi)
}

/// atan a for one double: the platform's value widened until tan at its ends brackets a.
fn atan_point(a: f64) -> Interval {
    if a.is_nan() {
        return Interval::ENTIRE;
    }
    let pi2 = half_pi();
    if a.abs() > 1.0e15 {
        // π/2 − 1/|a| < atan |a| < π/2
        let inner = pi2 - Interval::ONE / Interval::point(a.abs());
        let y = Interval::new(inner.lo, pi2.hi);
        return if a > 0.0 { y } else { -y };
    }
    let y = a.atan();
    let tan_at = |v: f64| {
        let (s, c) = sin_cos_point(v);
        s / c
    };
    let mut steps = 2;
    for _ in 0..4 {
        let (mut lo, mut hi) = (y, y);
        for _ in 0..steps {
            lo = lo.next_down();
            hi = hi.next_up();
        }
        // atan is increasing on ℝ with values in (−π/2, π/2)
        let lo = lo.max(-pi2.hi);
        let hi = hi.min(pi2.hi);
        let (tl, th) = (tan_at(lo), tan_at(hi));
        let lo_ok = lo <= -pi2.lo || (tl.is_finite() && tl.hi <= a);
        let hi_ok = hi >= pi2.lo || (th.is_finite() && th.lo >= a);
        if lo_ok && hi_ok {
            return Interval::new(lo, hi);
        }
        steps *= 8;
    }
    Interval::new(-pi2.hi, pi2.hi)
}

/// atan over an interval (increasing).
pub fn atan(x: Interval) -> Interval {
    Interval::new(atan_point(x.lo).lo, atan_point(x.hi).hi)
}

/// xᶜ for a constant c: exp(c ln x) for x > 0; for c > 0 also at 0 (increasing from 0);
/// the whole line where x can be negative (no real power in general).
pub fn powf(x: Interval, c: f64) -> Interval {
    if c.is_nan() || x.lo.is_nan() {
        return Interval::ENTIRE;
    }
    if c == 0.0 {
        return Interval::ONE;
    }
    if x.lo > 0.0 {
        let end = |a: f64| (ln_point(a) * Interval::point(c)).exp();
        return end(x.lo).hull(end(x.hi));
    }
    if x.lo == 0.0 && c > 0.0 {
        let top = if x.hi == 0.0 { 0.0 } else { (ln_point(x.hi) * Interval::point(c)).exp().hi };
        return Interval::new(0.0, top);
    }
    Interval::ENTIRE
}
