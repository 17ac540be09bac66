//! Forward-mode dual numbers over any [`Scalar`]: `re + ε·eps` with ε² = 0.
//!
//! Every operation applies the chain rule to its arguments' parts, each part computed in
//! the scalar below, so a dual over [`Interval`](super::Interval) encloses, for every real
//! point of its parts' intervals, the dual number the real computation gives: a value and
//! a derivative at once. Nested (`Dual<Dual<T>>`) it carries higher and mixed derivatives;
//! the part with k factors ε is a derivative of order k ([`Scalar::smooth_to`]).

use super::number::{Branch, Scalar};
use std::iter::Sum;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// `re + ε·eps`, ε² = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dual<T> {
    /// the value
    pub re: T,
    /// the derivative along the seeded direction
    pub eps: T,
}

impl<T> Dual<T> {
    /// `re + ε·eps`.
    #[inline]
    pub const fn new(re: T, eps: T) -> Dual<T> {
        Dual { re, eps }
    }
}

impl<T: Scalar> Dual<T> {
    /// A constant (its derivative 0).
    #[inline]
    pub fn from_re(re: T) -> Dual<T> {
        Dual { re, eps: T::zero() }
    }
    /// The value at the bottom of the tower (`f64`), or a double of the interval there.
    #[inline]
    pub fn re(&self) -> f64 {
        self.re.val()
    }
    /// f(re) + ε f'(re) eps, from f(re) and f'(re).
    #[inline]
    fn chain(self, f0: T, f1: T) -> Dual<T> {
        Dual { re: f0, eps: self.eps * f1 }
    }
}

impl<T: Scalar> From<f64> for Dual<T> {
    #[inline]
    fn from(x: f64) -> Dual<T> {
        Dual::from_re(T::c(x))
    }
}

impl<T: Scalar> Add for Dual<T> {
    type Output = Dual<T>;
    #[inline]
    fn add(self, o: Dual<T>) -> Dual<T> {
        Dual { re: self.re + o.re, eps: self.eps + o.eps }
    }
}
impl<T: Scalar> Sub for Dual<T> {
    type Output = Dual<T>;
    #[inline]
    fn sub(self, o: Dual<T>) -> Dual<T> {
        Dual { re: self.re - o.re, eps: self.eps - o.eps }
    }
}
impl<T: Scalar> Mul for Dual<T> {
    type Output = Dual<T>;
    #[inline]
    fn mul(self, o: Dual<T>) -> Dual<T> {
        Dual { re: self.re * o.re, eps: self.eps * o.re + o.eps * self.re }
    }
}
impl<T: Scalar> Div for Dual<T> {
    type Output = Dual<T>;
    #[inline]
    fn div(self, o: Dual<T>) -> Dual<T> {
        let inv = o.re.recip();
        Dual { re: self.re * inv, eps: (self.eps * o.re - o.eps * self.re) * inv * inv }
    }
}
impl<T: Scalar> Neg for Dual<T> {
    type Output = Dual<T>;
    #[inline]
    fn neg(self) -> Dual<T> {
        Dual { re: -self.re, eps: -self.eps }
    }
}
impl<T: Scalar> Add<f64> for Dual<T> {
    type Output = Dual<T>;
    #[inline]
    fn add(self, o: f64) -> Dual<T> {
        Dual { re: self.re + o, eps: self.eps }
    }
}
impl<T: Scalar> Sub<f64> for Dual<T> {
    type Output = Dual<T>;
    #[inline]
    fn sub(self, o: f64) -> Dual<T> {
        Dual { re: self.re - o, eps: self.eps }
    }
}
impl<T: Scalar> Mul<f64> for Dual<T> {
    type Output = Dual<T>;
    #[inline]
    fn mul(self, o: f64) -> Dual<T> {
        Dual { re: self.re * o, eps: self.eps * o }
    }
}
impl<T: Scalar> Div<f64> for Dual<T> {
    type Output = Dual<T>;
    #[inline]
    fn div(self, o: f64) -> Dual<T> {
        Dual { re: self.re / o, eps: self.eps / o }
    }
}

assign_ops!([T: Scalar] Dual<T>);

impl<T: Scalar> Sum for Dual<T> {
    #[inline]
    fn sum<I: Iterator<Item = Dual<T>>>(iter: I) -> Dual<T> {
        iter.fold(Dual::from_re(T::zero()), |a, b| a + b)
    }
}

/// The elementary functions of a dual, by the chain rule over the scalar below; the
/// [`Scalar`] implementations of the tower's levels (`super::levels!`) call these.
impl<T: Scalar> Dual<T> {
    /// 1/x
    #[inline]
    pub fn recip_(self) -> Dual<T> {
        let f0 = self.re.recip();
        self.chain(f0, -f0 * f0)
    }
    /// xⁿ
    #[inline]
    pub fn powi_(self, n: i32) -> Dual<T> {
        match n {
            0 => Dual::from_re(T::one()),
            1 => self,
            2 => self * self,
            _ => {
                let p = self.re.powi(n - 1);
                self.chain(p * self.re, p * n as f64)
            }
        }
    }
    /// xᶜ (c a constant; x > 0 where c is not an integer)
    #[inline]
    pub fn powf_(self, c: f64) -> Dual<T> {
        if c == 0.0 {
            Dual::from_re(T::one())
        } else if c == 1.0 {
            self
        } else if c == 2.0 {
            self * self
        } else {
            let p = self.re.powf(c - 1.0);
            self.chain(p * self.re, p * c)
        }
    }
    /// √x
    #[inline]
    pub fn sqrt_(self) -> Dual<T> {
        let f0 = self.re.sqrt();
        self.chain(f0, f0.recip() * 0.5)
    }
    /// eˣ
    #[inline]
    pub fn exp_(self) -> Dual<T> {
        let f = self.re.exp();
        self.chain(f, f)
    }
    /// ln x
    #[inline]
    pub fn ln_(self) -> Dual<T> {
        self.chain(self.re.ln(), self.re.recip())
    }
    /// (sin x, cos x)
    #[inline]
    pub fn sin_cos_(self) -> (Dual<T>, Dual<T>) {
        let (s, c) = self.re.sin_cos();
        (self.chain(s, c), self.chain(c, -s))
    }
    /// tan x
    #[inline]
    pub fn tan_(self) -> Dual<T> {
        let (s, c) = self.sin_cos_();
        s / c
    }
    /// tanh x
    #[inline]
    pub fn tanh_(self) -> Dual<T> {
        let t = self.re.tanh();
        self.chain(t, T::one() - t * t)
    }
    /// sinh x
    #[inline]
    pub fn sinh_(self) -> Dual<T> {
        self.chain(self.re.sinh(), self.re.cosh())
    }
    /// cosh x
    #[inline]
    pub fn cosh_(self) -> Dual<T> {
        self.chain(self.re.cosh(), self.re.sinh())
    }
    /// atan x
    #[inline]
    pub fn atan_(self) -> Dual<T> {
        self.chain(self.re.atan(), (T::one() + self.re * self.re).recip())
    }
    /// |x|: −x below 0, x from 0 on; across 0 (an interval) the value's |·| and no
    /// derivative.
    #[inline]
    pub fn abs_(self) -> Dual<T> {
        match self.re.is_lt(0.0) {
            Branch::Yes => -self,
            Branch::No => self,
            Branch::Both => Dual { re: self.re.abs(), eps: self.eps.smooth_to(-1) },
        }
    }
    /// The side of `t` the value at the bottom lies on (the derivatives do not decide).
    #[inline]
    pub fn is_le_(&self, t: f64) -> Branch {
        self.re.is_le(t)
    }
    /// As [`Dual::is_le_`], strictly.
    #[inline]
    pub fn is_lt_(&self, t: f64) -> Branch {
        self.re.is_lt(t)
    }
    /// Part by part.
    #[inline]
    pub fn hull_(self, o: Dual<T>) -> Dual<T> {
        Dual { re: self.re.hull(o.re), eps: self.eps.hull(o.eps) }
    }
    /// The ε part is one order higher than the value.
    #[inline]
    pub fn smooth_to_(self, k: i32) -> Dual<T> {
        Dual { re: self.re.smooth_to(k), eps: self.eps.smooth_to(k - 1) }
    }
}
