//! Dual numbers with [`LANES`] directions at once: `re + Σ_k ε_k·eps[k]`, ε_k ε_l = 0.
//!
//! The exact controller's tower takes many directional derivatives of one stabilising
//! function at one point (one per colour and parameter: the compressed vector–Jacobian
//! products of proofs/exact-controller.md §4). Seeded one at a time, each is a whole
//! evaluation in [`Dual<f64>`](super::Dual); here the value and every transcendental are
//! computed once and the directions ride along as lanes. Each lane is computed by the
//! same operations, in the same order, as `Dual<f64>` computes its ε part, so lane k is
//! bit for bit the `Dual<f64>` evaluation seeded with direction k
//! (`tests/it/controller.rs` checks the tower's products both ways).

use super::dual::Dual;
use super::number::{Branch, Scalar};
use std::iter::Sum;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// The number of directions a [`Multi`] carries.
pub const LANES: usize = 8;

/// `re + Σ_k ε_k·eps[k]` over `f64`, first order in each ε_k.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Multi {
    /// the value
    pub re: f64,
    /// the derivative along each seeded direction
    pub eps: [f64; LANES],
}

impl Multi {
    /// `re + Σ_k ε_k·eps[k]`.
    #[inline]
    pub const fn new(re: f64, eps: [f64; LANES]) -> Multi {
        Multi { re, eps }
    }
    /// A constant (every derivative 0).
    #[inline]
    pub const fn from_re(re: f64) -> Multi {
        Multi { re, eps: [0.0; LANES] }
    }
    #[inline]
    fn map(self, f: impl Fn(f64) -> f64) -> [f64; LANES] {
        let mut out = self.eps;
        for o in &mut out {
            *o = f(*o);
        }
        out
    }
    #[inline]
    fn zip(self, o: Multi, f: impl Fn(f64, f64) -> f64) -> [f64; LANES] {
        let mut out = self.eps;
        for (a, b) in out.iter_mut().zip(o.eps) {
            *a = f(*a, b);
        }
        out
    }
    /// f(re) + Σ ε_k f'(re) eps[k], from f(re) and f'(re) (as `Dual::chain`).
    #[inline]
    fn chain(self, f0: f64, f1: f64) -> Multi {
        Multi { re: f0, eps: self.map(|e| e * f1) }
    }
}

impl From<f64> for Multi {
    #[inline]
    fn from(x: f64) -> Multi {
        Multi::from_re(x)
    }
}

impl Add for Multi {
    type Output = Multi;
    #[inline]
    fn add(self, o: Multi) -> Multi {
        Multi { re: self.re + o.re, eps: self.zip(o, |a, b| a + b) }
    }
}
impl Sub for Multi {
    type Output = Multi;
    #[inline]
    fn sub(self, o: Multi) -> Multi {
        Multi { re: self.re - o.re, eps: self.zip(o, |a, b| a - b) }
    }
}
impl Mul for Multi {
    type Output = Multi;
    #[inline]
    #[allow(clippy::suspicious_arithmetic_impl)] // the product rule: ε(a'b + b'a)
    fn mul(self, o: Multi) -> Multi {
        let (a, b) = (self.re, o.re);
        Multi { re: a * b, eps: self.zip(o, |ea, eb| ea * b + eb * a) }
    }
}
impl Div for Multi {
    type Output = Multi;
    #[inline]
    #[allow(clippy::suspicious_arithmetic_impl)] // the quotient rule
    fn div(self, o: Multi) -> Multi {
        let inv = 1.0 / o.re;
        let (a, b) = (self.re, o.re);
        Multi { re: a * inv, eps: self.zip(o, |ea, eb| (ea * b - eb * a) * inv * inv) }
    }
}
impl Neg for Multi {
    type Output = Multi;
    #[inline]
    fn neg(self) -> Multi {
        Multi { re: -self.re, eps: self.map(|e| -e) }
    }
}
impl Add<f64> for Multi {
    type Output = Multi;
    #[inline]
    fn add(self, o: f64) -> Multi {
        Multi { re: self.re + o, eps: self.eps }
    }
}
impl Sub<f64> for Multi {
    type Output = Multi;
    #[inline]
    fn sub(self, o: f64) -> Multi {
        Multi { re: self.re - o, eps: self.eps }
    }
}
impl Mul<f64> for Multi {
    type Output = Multi;
    #[inline]
    fn mul(self, o: f64) -> Multi {
        Multi { re: self.re * o, eps: self.map(|e| e * o) }
    }
}
impl Div<f64> for Multi {
    type Output = Multi;
    #[inline]
    fn div(self, o: f64) -> Multi {
        Multi { re: self.re / o, eps: self.map(|e| e / o) }
    }
}

assign_ops!([] Multi);

impl Sum for Multi {
    #[inline]
    fn sum<I: Iterator<Item = Multi>>(iter: I) -> Multi {
        iter.fold(Multi::from_re(0.0), |a, b| a + b)
    }
}

/// Every function as `Dual<f64>` computes it (src/scalar/dual.rs), lane by lane.
impl Scalar for Multi {
    type Lift = Dual<Multi>;
    const LEVEL: usize = 1;
    #[inline]
    fn seed(re: Multi, eps: Multi) -> Dual<Multi> {
        Dual::new(re, eps)
    }
    #[inline]
    fn split(x: Dual<Multi>) -> (Multi, Multi) {
        (x.re, x.eps)
    }
    #[inline]
    fn val(&self) -> f64 {
        self.re
    }
    #[inline]
    fn recip(self) -> Multi {
        let f0 = self.re.recip();
        self.chain(f0, -f0 * f0)
    }
    #[inline]
    fn powi(self, n: i32) -> Multi {
        match n {
            0 => Multi::from_re(1.0),
            1 => self,
            2 => self * self,
            _ => {
                let p = self.re.powi(n - 1);
                self.chain(p * self.re, p * n as f64)
            }
        }
    }
    #[inline]
    fn powf(self, c: f64) -> Multi {
        if c == 0.0 {
            Multi::from_re(1.0)
        } else if c == 1.0 {
            self
        } else if c == 2.0 {
            self * self
        } else {
            let p = Scalar::powf(self.re, c - 1.0);
            self.chain(p * self.re, p * c)
        }
    }
    #[inline]
    fn sqrt(self) -> Multi {
        let f0 = Scalar::sqrt(self.re);
        self.chain(f0, f0.recip() * 0.5)
    }
    #[inline]
    fn exp(self) -> Multi {
        let f = Scalar::exp(self.re);
        self.chain(f, f)
    }
    #[inline]
    fn ln(self) -> Multi {
        self.chain(Scalar::ln(self.re), self.re.recip())
    }
    #[inline]
    fn sin_cos(self) -> (Multi, Multi) {
        let (s, c) = Scalar::sin_cos(self.re);
        (self.chain(s, c), self.chain(c, -s))
    }
    #[inline]
    fn tan(self) -> Multi {
        let (s, c) = self.sin_cos();
        s / c
    }
    #[inline]
    fn tanh(self) -> Multi {
        let t = Scalar::tanh(self.re);
        self.chain(t, 1.0 - t * t)
    }
    #[inline]
    fn sinh(self) -> Multi {
        self.chain(Scalar::sinh(self.re), Scalar::cosh(self.re))
    }
    #[inline]
    fn cosh(self) -> Multi {
        self.chain(Scalar::cosh(self.re), Scalar::sinh(self.re))
    }
    #[inline]
    fn atan(self) -> Multi {
        self.chain(Scalar::atan(self.re), (1.0 + self.re * self.re).recip())
    }
    #[inline]
    fn abs(self) -> Multi {
        // a point is on one side of 0 (never Both)
        match self.re.is_lt(0.0) {
            Branch::Yes => -self,
            _ => self,
        }
    }
    #[inline]
    fn is_le(&self, t: f64) -> Branch {
        self.re.is_le(t)
    }
    #[inline]
    fn is_lt(&self, t: f64) -> Branch {
        self.re.is_lt(t)
    }
    #[inline]
    fn hull(self, o: Multi) -> Multi {
        Multi { re: self.re.hull(o.re), eps: self.zip(o, |a, b| a.hull(b)) }
    }
    #[inline]
    fn smooth_to(self, k: i32) -> Multi {
        Multi { re: self.re.smooth_to(k), eps: self.map(|e| e.smooth_to(k - 1)) }
    }
    #[inline]
    fn is_exact_zero(&self) -> bool {
        self.re == 0.0 && self.eps.iter().all(|&e| e == 0.0)
    }
    #[inline]
    fn half_width(&self) -> f64 {
        0.0
    }
}
