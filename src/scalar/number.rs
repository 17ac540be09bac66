//! The [`Scalar`] trait, the three-valued [`Branch`] and the one sound selection every
//! branch on a value goes through ([`select`]).

use std::fmt::Debug;
use std::iter::Sum;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// A point of the plane over a scalar.
pub type P2<D> = [D; 2];

/// Which side of a switch a value lies on, for every real it stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Branch {
    /// the condition holds
    Yes,
    /// it fails
    No,
    /// it holds for some and fails for others (an interval across the switch)
    Both,
}

impl Branch {
    /// Both conditions (three-valued).
    #[inline]
    pub fn and(self, o: Branch) -> Branch {
        match (self, o) {
            (Branch::No, _) | (_, Branch::No) => Branch::No,
            (Branch::Yes, Branch::Yes) => Branch::Yes,
            _ => Branch::Both,
        }
    }
    /// Either condition (three-valued).
    #[inline]
    pub fn or(self, o: Branch) -> Branch {
        self.not().and(o.not()).not()
    }
    /// The negation.
    #[inline]
    #[allow(clippy::should_implement_trait)]
    pub fn not(self) -> Branch {
        match self {
            Branch::Yes => Branch::No,
            Branch::No => Branch::Yes,
            Branch::Both => Branch::Both,
        }
    }
}

/// A real, an interval, or a (nested) dual over either: what every formula of corral is
/// written over.
pub trait Scalar:
    Copy
    + Send
    + Sync
    + Debug
    + 'static
    + From<f64>
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
    + AddAssign<f64>
    + SubAssign<f64>
    + MulAssign<f64>
    + DivAssign<f64>
    + Sum
{
    /// The dual number over `Self`, used to take one more directional derivative.
    type Lift: Scalar;
    /// Nesting depth: 0 for `f64` and [`Interval`](super::Interval).
    const LEVEL: usize;
    /// `re + ε·eps` one level up.
    fn seed(re: Self, eps: Self) -> Self::Lift;
    /// The real part (at this level) and the ε part of a lifted number.
    fn split(x: Self::Lift) -> (Self, Self);
    /// A constant.
    #[inline]
    fn c(x: f64) -> Self {
        Self::from(x)
    }
    /// 0.
    #[inline]
    fn zero() -> Self {
        Self::from(0.0)
    }
    /// 1.
    #[inline]
    fn one() -> Self {
        Self::from(1.0)
    }
    /// The value at the bottom of the tower: the `f64`, or a double of the interval near its
    /// midpoint. For output and diagnostics; a branch goes through [`Scalar::is_le`].
    fn val(&self) -> f64;
    /// 1/x
    fn recip(self) -> Self;
    /// xⁿ
    fn powi(self, n: i32) -> Self;
    /// xᶜ, c a constant
    fn powf(self, c: f64) -> Self;
    /// xʸ = exp(y ln x)
    #[inline]
    fn powd(self, y: Self) -> Self {
        (y * self.ln()).exp()
    }
    /// √x
    fn sqrt(self) -> Self;
    /// eˣ
    fn exp(self) -> Self;
    /// ln x
    fn ln(self) -> Self;
    /// (sin x, cos x)
    fn sin_cos(self) -> (Self, Self);
    /// sin x
    #[inline]
    fn sin(self) -> Self {
        self.sin_cos().0
    }
    /// cos x
    #[inline]
    fn cos(self) -> Self {
        self.sin_cos().1
    }
    /// tan x
    fn tan(self) -> Self;
    /// tanh x
    fn tanh(self) -> Self;
    /// sinh x
    fn sinh(self) -> Self;
    /// cosh x
    fn cosh(self) -> Self;
    /// atan x
    fn atan(self) -> Self;
    /// |x|, its derivative at 0 taken as +1 (one-sided); over an interval across 0 the value
    /// is [min |x|, max |x|] and the derivatives are unknown.
    fn abs(self) -> Self;
    /// Whether the value is ≤ t ([`Branch::Both`] only for an interval across t).
    fn is_le(&self, t: f64) -> Branch;
    /// Whether the value is < t.
    fn is_lt(&self, t: f64) -> Branch;
    /// A number standing for both: the hull of two intervals (part by part for duals).
    /// Two different `f64` have no hull: NaN (a point is never on both sides of a switch,
    /// so [`select`] never asks).
    fn hull(self, o: Self) -> Self;
    /// Keep the derivatives of order ≤ k and make the higher ones unknown (the whole real
    /// line; NaN at a point, which is never asked); k < 0 makes the value unknown too.
    fn smooth_to(self, k: i32) -> Self;
    /// Whether the number is exactly 0 in every part (for an interval: the point 0), so that
    /// a product with it may be skipped.
    fn is_exact_zero(&self) -> bool;
    /// Half the width of the value's enclosure at the bottom of the tower (an upper bound;
    /// 0 for a number at a point): how far the reals it stands for reach from [`Scalar::val`].
    fn half_width(&self) -> f64;
}

/// `yes()` where `branch` is [`Branch::Yes`], `no()` where [`Branch::No`], and where it is
/// [`Branch::Both`] the hull of the two with the derivatives above order `smooth` unknown:
/// `smooth` is the order to which the function is continuously differentiable across the
/// switch (0 for a kink or a jump: the value is enclosed, no derivative).
#[inline]
pub fn select<D: Scalar>(branch: Branch, smooth: i32, yes: impl FnOnce() -> D, no: impl FnOnce() -> D) -> D {
    match branch {
        Branch::Yes => yes(),
        Branch::No => no(),
        Branch::Both => yes().hull(no()).smooth_to(smooth),
    }
}

/// [`select`] for a plane vector.
#[inline]
pub fn select2<D: Scalar>(
    branch: Branch,
    smooth: i32,
    yes: impl FnOnce() -> P2<D>,
    no: impl FnOnce() -> P2<D>,
) -> P2<D> {
    match branch {
        Branch::Yes => yes(),
        Branch::No => no(),
        Branch::Both => {
            let (a, b) = (yes(), no());
            [a[0].hull(b[0]).smooth_to(smooth), a[1].hull(b[1]).smooth_to(smooth)]
        }
    }
}

/// min(x, y), through [`select`] (a kink where x = y).
#[inline]
pub fn min<D: Scalar>(x: D, y: D) -> D {
    select((x - y).is_le(0.0), 0, || x, || y)
}

/// max(x, y), through [`select`].
#[inline]
pub fn max<D: Scalar>(x: D, y: D) -> D {
    select((y - x).is_le(0.0), 0, || x, || y)
}

/// |x| ([`Scalar::abs`]): its derivative at 0 is taken as +1 (one-sided).
#[inline]
pub fn abs<D: Scalar>(x: D) -> D {
    x.abs()
}
