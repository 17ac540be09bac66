//! Outward-rounded interval arithmetic over `f64` (proofs/interval-arithmetic.md).
//!
//! Every operation returns an interval that contains the exact result of the operation
//! applied to every pair of reals in its arguments. The rounding argument: IEEE 754
//! round-to-nearest `+ − × ÷ √` return the exact result rounded to a neighbouring double
//! (Rust on every supported target computes them in IEEE double precision and never
//! contracts them into fused operations), so moving the rounded endpoint one double
//! outwards ([`f64::next_down`], [`f64::next_up`]) contains the exact value, also across a
//! power of two, into the subnormals, and at overflow (MAX ≤ the exact value when it rounds
//! to ∞). `exp` is a Taylor polynomial evaluated in this arithmetic with a rigorous remainder
//! bound after an exact reduction by powers of two; `ln` is the platform's logarithm,
//! widened and then verified through `exp`. Nothing here changes the rounding mode.
//!
//! An operation whose exact result is not a real interval (division by an interval that
//! contains 0, the logarithm of a non-positive number) returns [`Interval::ENTIRE`]: a
//! proof that meets it fails rather than concludes.

use serde::{Deserialize, Serialize};
use std::iter::Sum;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// A closed interval [lo, hi] of reals (lo ≤ hi; both may be infinite).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Interval {
    /// lower end
    pub lo: f64,
    /// upper end
    pub hi: f64,
}

#[inline]
fn down(x: f64) -> f64 {
    x.next_down()
}
#[inline]
fn up(x: f64) -> f64 {
    x.next_up()
}

impl Interval {
    /// (−∞, ∞): what an operation returns when its exact result is not a real interval.
    pub const ENTIRE: Interval = Interval { lo: f64::NEG_INFINITY, hi: f64::INFINITY };
    /// [0, 0].
    pub const ZERO: Interval = Interval { lo: 0.0, hi: 0.0 };
    /// [1, 1].
    pub const ONE: Interval = Interval { lo: 1.0, hi: 1.0 };

    /// [lo, hi]; (−∞, ∞) when either end is NaN or lo > hi.
    #[inline]
    pub fn new(lo: f64, hi: f64) -> Interval {
        if lo <= hi {
            Interval { lo, hi }
        } else {
            Interval::ENTIRE
        }
    }
    /// The point interval [x, x] (a double is an exact real).
    #[inline]
    pub fn point(x: f64) -> Interval {
        Interval::new(x, x)
    }
    /// [c − r, c + r], rounded outwards.
    pub fn around(c: f64, r: f64) -> Interval {
        Interval::new(down(c - r), up(c + r))
    }
    /// The smallest interval containing both.
    #[inline]
    pub fn hull(self, o: Interval) -> Interval {
        Interval::new(self.lo.min(o.lo), self.hi.max(o.hi))
    }
    /// Whether x lies in the interval.
    #[inline]
    pub fn contains(&self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }
    /// Whether the interval lies in the interior of `o`.
    #[inline]
    pub fn interior_of(&self, o: &Interval) -> bool {
        o.lo < self.lo && self.hi < o.hi
    }
    /// Whether both ends are finite.
    #[inline]
    pub fn is_finite(&self) -> bool {
        self.lo.is_finite() && self.hi.is_finite()
    }
    /// max |x| over the interval.
    #[inline]
    pub fn mag(&self) -> f64 {
        self.lo.abs().max(self.hi.abs())
    }
    /// min |x| over the interval.
    #[inline]
    pub fn mig(&self) -> f64 {
        if self.lo <= 0.0 && 0.0 <= self.hi {
            0.0
        } else {
            self.lo.abs().min(self.hi.abs())
        }
    }
    /// A double in the interval, near its midpoint.
    #[inline]
    pub fn mid(&self) -> f64 {
        if self.is_finite() {
            0.5 * self.lo + 0.5 * self.hi
        } else if self.lo.is_finite() {
            self.lo
        } else if self.hi.is_finite() {
            self.hi
        } else {
            0.0
        }
    }
    /// An upper bound on hi − lo.
    #[inline]
    pub fn width(&self) -> f64 {
        up(self.hi - self.lo)
    }
    /// |x| over the interval.
    pub fn abs(self) -> Interval {
        Interval::new(self.mig(), self.mag())
    }
    /// x² (tighter than x·x when the interval contains 0).
    pub fn sqr(self) -> Interval {
        if self == Interval::ZERO {
            return Interval::ZERO;
        }
        let (a, b) = (self.lo.abs(), self.hi.abs());
        let big = up(a.max(b) * a.max(b));
        if self.lo <= 0.0 && 0.0 <= self.hi {
            Interval::new(0.0, big)
        } else {
            Interval::new(down(a.min(b) * a.min(b)).max(0.0), big)
        }
    }
    /// xⁿ for n ≥ 0 (n = 0 gives [1, 1]).
    pub fn powi(self, n: u32) -> Interval {
        match n {
            0 => Interval::ONE,
            1 => self,
            _ if n.is_multiple_of(2) => self.powi(n / 2).sqr(),
            _ => self.powi(n - 1) * self,
        }
    }
    /// √x (the part of the interval below 0 is not in the domain: [−∞, ∞] if it all is).
    pub fn sqrt(self) -> Interval {
        if self.hi < 0.0 || self.lo.is_nan() {
            return Interval::ENTIRE;
        }
        Interval::new(down(self.lo.max(0.0).sqrt()).max(0.0), up(self.hi.sqrt()))
    }
    /// eˣ.
    pub fn exp(self) -> Interval {
        Interval::new(exp_point(self.lo).lo, exp_point(self.hi).hi)
    }
    /// ln x; (−∞, ∞) unless x > 0 on the whole interval.
    pub fn ln(self) -> Interval {
        if self.lo.is_nan() || self.lo <= 0.0 {
            return Interval::ENTIRE;
        }
        Interval::new(ln_point(self.lo).lo, ln_point(self.hi).hi)
    }
    /// The intersection, if not empty.
    pub fn intersect(self, o: Interval) -> Option<Interval> {
        let (lo, hi) = (self.lo.max(o.lo), self.hi.min(o.hi));
        (lo <= hi).then_some(Interval { lo, hi })
    }
}

impl From<f64> for Interval {
    fn from(x: f64) -> Interval {
        Interval::point(x)
    }
}

/// The four rounded endpoint products (or quotients) widened outwards; (−∞, ∞) if one is
/// NaN. A corner whose first factor (the numerator) is 0 and whose result is 0 is exact
/// (a finite product or quotient with the factor 0 is 0: no rounding), and is not widened.
#[inline]
fn corners(p: [(f64, f64); 4]) -> Interval {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (v, first) in p {
        if v.is_nan() {
            return Interval::ENTIRE;
        }
        if first == 0.0 && v == 0.0 {
            lo = lo.min(0.0);
            hi = hi.max(0.0);
        } else {
            lo = lo.min(down(v));
            hi = hi.max(up(v));
        }
    }
    Interval::new(lo, hi)
}

impl Add for Interval {
    type Output = Interval;
    #[inline]
    fn add(self, o: Interval) -> Interval {
        // exact: adding the point 0
        if o == Interval::ZERO {
            return self;
        }
        if self == Interval::ZERO {
            return o;
        }
        Interval::new(down(self.lo + o.lo), up(self.hi + o.hi))
    }
}
impl Sub for Interval {
    type Output = Interval;
    #[inline]
    fn sub(self, o: Interval) -> Interval {
        Interval::new(down(self.lo - o.hi), up(self.hi - o.lo))
    }
}
impl Neg for Interval {
    type Output = Interval;
    #[inline]
    fn neg(self) -> Interval {
        Interval { lo: -self.hi, hi: -self.lo }
    }
}
impl Mul for Interval {
    type Output = Interval;
    #[inline]
    fn mul(self, o: Interval) -> Interval {
        // exact: a product with the point 0 (of finite numbers) is 0
        if (self == Interval::ZERO && o.is_finite()) || (o == Interval::ZERO && self.is_finite()) {
            return Interval::ZERO;
        }
        // 0 × ∞ is NaN: the ends are then not a real interval
        // the factor 0 on either side: order each product so that a zero factor comes first
        let c = |a: f64, b: f64| if b == 0.0 { (a * b, b) } else { (a * b, a) };
        corners([c(self.lo, o.lo), c(self.lo, o.hi), c(self.hi, o.lo), c(self.hi, o.hi)])
    }
}
impl Div for Interval {
    type Output = Interval;
    #[inline]
    fn div(self, o: Interval) -> Interval {
        if o.lo <= 0.0 && 0.0 <= o.hi || o.lo.is_nan() {
            return Interval::ENTIRE;
        }
        if self == Interval::ZERO {
            return Interval::ZERO;
        }
        corners([
            (self.lo / o.lo, self.lo),
            (self.lo / o.hi, self.lo),
            (self.hi / o.lo, self.hi),
            (self.hi / o.hi, self.hi),
        ])
    }
}
impl Mul<f64> for Interval {
    type Output = Interval;
    #[inline]
    fn mul(self, o: f64) -> Interval {
        self * Interval::point(o)
    }
}
impl Add<f64> for Interval {
    type Output = Interval;
    #[inline]
    fn add(self, o: f64) -> Interval {
        self + Interval::point(o)
    }
}

/// ln 2 ∈ [LN_2, next_up(LN_2)]: the double `std::f64::consts::LN_2` is
/// 0.693147180559945286226763982995…, below ln 2 = 0.693147180559945309417232121458…, and
/// the next double up is above it (checked against the decimal expansion in the tests).
pub fn ln2() -> Interval {
    Interval { lo: std::f64::consts::LN_2, hi: up(std::f64::consts::LN_2) }
}

/// Degree of the Taylor polynomial of eʳ, |r| ≤ 0.35: the remainder is below 1e-32.
const EXP_DEGREE: u32 = 22;

/// An enclosure of eᵃ for one double a.
pub fn exp_point(a: f64) -> Interval {
    if a.is_nan() {
        return Interval::ENTIRE;
    }
    if a == f64::NEG_INFINITY {
        return Interval::ZERO;
    }
    // monotone: beyond ±700 the enclosure of e^{±700} bounds one side
    if a > 700.0 {
        return Interval::new(exp_point(700.0).lo, f64::INFINITY);
    }
    if a < -700.0 {
        return Interval::new(0.0, exp_point(-700.0).hi);
    }
    // a = k ln 2 + r, |k| ≤ 1010, |r| ≤ ½ ln 2 + rounding
    let k = (a / std::f64::consts::LN_2).round();
    let r = Interval::point(a) - ln2() * k;
    let rho = r.mag();
    // Horner with enclosed coefficients 1/n!
    let mut coef = vec![Interval::ONE; EXP_DEGREE as usize + 1];
    for n in 1..=EXP_DEGREE as usize {
        coef[n] = coef[n - 1] / Interval::point(n as f64);
    }
    let mut p = coef[EXP_DEGREE as usize];
    for n in (0..EXP_DEGREE as usize).rev() {
        p = p * r + coef[n];
    }
    // |Σ_{n>N} rⁿ/n!| ≤ ρ^{N+1}/(N+1)! · Σ_k (ρ/(N+2))^k ≤ 2 ρ^{N+1}/(N+1)! for ρ ≤ 1
    let tail = (Interval::point(rho).powi(EXP_DEGREE + 1) * coef[EXP_DEGREE as usize]
        / Interval::point((EXP_DEGREE + 1) as f64)
        * 2.0)
        .hi;
    let p = p + Interval::new(-tail, tail);
    // 2^k exactly (a normal double for |k| ≤ 1010)
    let scale = f64::from_bits(((k as i64 + 1023) as u64) << 52);
    p * scale
}

/// An enclosure of ln a for one double a > 0: the platform's logarithm, widened, with
/// both ends verified by [`exp_point`] (e^lo ≤ a ≤ e^hi); (−∞, ∞) if that fails.
pub fn ln_point(a: f64) -> Interval {
    if a.is_nan() || a <= 0.0 {
        return if a == 0.0 { Interval::new(f64::NEG_INFINITY, f64::NEG_INFINITY.next_up()) } else { Interval::ENTIRE };
    }
    if a == f64::INFINITY {
        return Interval::new(f64::MAX, f64::INFINITY);
    }
    let y = a.ln();
    let mut steps = 2;
    for _ in 0..4 {
        let (mut lo, mut hi) = (y, y);
        for _ in 0..steps {
            lo = down(lo);
            hi = up(hi);
        }
        if exp_point(lo).hi <= a && exp_point(hi).lo >= a {
            return Interval::new(lo, hi);
        }
        steps *= 8;
    }
    Interval::ENTIRE
}

impl Sub<f64> for Interval {
    type Output = Interval;
    #[inline]
    fn sub(self, o: f64) -> Interval {
        self - Interval::point(o)
    }
}
impl Div<f64> for Interval {
    type Output = Interval;
    #[inline]
    fn div(self, o: f64) -> Interval {
        self / Interval::point(o)
    }
}

assign_ops!([] Interval);

impl Sum for Interval {
    fn sum<I: Iterator<Item = Interval>>(iter: I) -> Interval {
        iter.fold(Interval::ZERO, |a, b| a + b)
    }
}
