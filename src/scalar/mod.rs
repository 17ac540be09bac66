//! The number system every formula of corral is written over.
//!
//! [`Scalar`] is corral's own: `f64`, the outward-rounded [`Interval`] and forward-mode
//! [`Dual`] numbers over either (nested to the tower's depth) implement it, so the models,
//! the region, the potentials, the exact controller's tower and V_m are written once and
//! evaluated at a point (`f64`), with derivatives (duals over `f64`), or over a box of
//! states with derivatives enclosed (duals over [`Interval`]: proofs/interval-arithmetic.md).
//!
//! The exact controller of docs/maths.md §3 needs directional derivatives of the
//! stabilising functions α_{ρ−1} inside α_ρ, so a scalar knows the type one level up,
//! `Dual<Self>`, in which those derivatives are taken ([`Scalar::Lift`]). The tower of
//! levels is finite (Rust monomorphises every level a generic function can reach), so the
//! last level lifts to itself and [`Scalar::LEVEL`] lets the code refuse to go past it;
//! [`MAX_ORDER`] is the highest plant order this supports.
//!
//! **Branches.** A formula that switches on a value (a potential's switching surface,
//! `abs`, `min`, `max`, saturation) asks the scalar which side it is on
//! ([`Scalar::is_le`], [`Scalar::is_lt`]) and goes through [`select`]: a number at a point
//! is on one side; an interval that straddles the switch takes the hull of both sides, and
//! the derivatives of order above the function's smoothness across the switch, which do
//! not exist on the box, become unknown ([`Scalar::smooth_to`]) so that nothing downstream
//! concludes from them. A scalar has no comparison operators: a branch on a value cannot
//! be written any other way.

/// The compound assignments (`+=` … `/=`, by the type itself and by f64) of a number type
/// from its binary operators: `assign_ops!([generics] Type)`.
macro_rules! assign_ops {
    ([$($g:tt)*] $t:ty) => {
        assign_ops!(@one [$($g)*] $t, AddAssign add_assign +);
        assign_ops!(@one [$($g)*] $t, SubAssign sub_assign -);
        assign_ops!(@one [$($g)*] $t, MulAssign mul_assign *);
        assign_ops!(@one [$($g)*] $t, DivAssign div_assign /);
    };
    (@one [$($g:tt)*] $t:ty, $tr:ident $f:ident $op:tt) => {
        impl<$($g)*> std::ops::$tr<$t> for $t {
            #[inline]
            fn $f(&mut self, o: $t) {
                *self = *self $op o;
            }
        }
        impl<$($g)*> std::ops::$tr<f64> for $t {
            #[inline]
            fn $f(&mut self, o: f64) {
                *self = *self $op o;
            }
        }
    };
}

mod dual;
pub mod interval;
mod multi;
mod number;
pub mod transcendental;

pub use dual::Dual;
pub use interval::Interval;
pub use multi::{Multi, LANES};
pub use number::{abs, max, min, select, select2, Branch, Scalar, P2};

/// The highest plant order m the exact controller accepts (u = α_m needs m − 1 nested
/// directional derivatives, the Lyapunov derivative one more, and the certificate
/// checker's gradients one more again).
pub const MAX_ORDER: usize = 6;

/// Number of nesting levels available above the base (`f64` or [`Interval`]).
pub const MAX_LEVEL: usize = MAX_ORDER + 2;

/// `f64::sin_cos`, remembered per thread for recent arguments (a direct-mapped table of 64
/// entries keyed by the argument's bits, so the result is bit for bit `f64::sin_cos`'s).
///
/// Every sine or cosine of a dual number, at any nesting level, ends in one `sin_cos` of
/// its real part at the bottom, and the exact controller's tower evaluates the same
/// functions of the same state again in each of its directional derivatives: the vessel's
/// current field cos(q_y/2), sin(q_x/2) and a sinusoidal region about 500 times per
/// right-hand side for a dozen distinct arguments (docs/guide/performance.md).
fn sin_cos_remembered(x: f64) -> (f64, f64) {
    use std::cell::Cell;
    // every entry starts as sin 0 = 0, cos 0 = 1 of the argument +0.0: a hit is always right
    thread_local! {
        static TABLE: [Cell<(u64, f64, f64)>; 64] = const { [const { Cell::new((0, 0.0, 1.0)) }; 64] };
    }
    let bits = x.to_bits();
    let slot = (bits.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 58) as usize;
    TABLE.with(|t| {
        let (key, s, c) = t[slot].get();
        if key == bits {
            return (s, c);
        }
        let (s, c) = f64::sin_cos(x);
        t[slot].set((bits, s, c));
        (s, c)
    })
}

impl Scalar for f64 {
    type Lift = L1;
    const LEVEL: usize = 0;
    #[inline]
    fn seed(re: f64, eps: f64) -> L1 {
        Dual::new(re, eps)
    }
    #[inline]
    fn split(x: L1) -> (f64, f64) {
        (x.re, x.eps)
    }
    #[inline]
    fn c(x: f64) -> f64 {
        x
    }
    #[inline]
    fn val(&self) -> f64 {
        *self
    }
    #[inline]
    fn recip(self) -> f64 {
        1.0 / self
    }
    #[inline]
    fn powi(self, n: i32) -> f64 {
        f64::powi(self, n)
    }
    #[inline]
    fn powf(self, c: f64) -> f64 {
        f64::powf(self, c)
    }
    #[inline]
    fn powd(self, y: f64) -> f64 {
        f64::powf(self, y)
    }
    #[inline]
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    #[inline]
    fn exp(self) -> f64 {
        f64::exp(self)
    }
    #[inline]
    fn ln(self) -> f64 {
        f64::ln(self)
    }
    #[inline]
    fn sin_cos(self) -> (f64, f64) {
        sin_cos_remembered(self)
    }
    #[inline]
    fn sin(self) -> f64 {
        f64::sin(self)
    }
    #[inline]
    fn cos(self) -> f64 {
        f64::cos(self)
    }
    #[inline]
    fn tan(self) -> f64 {
        f64::tan(self)
    }
    #[inline]
    fn tanh(self) -> f64 {
        f64::tanh(self)
    }
    #[inline]
    fn sinh(self) -> f64 {
        f64::sinh(self)
    }
    #[inline]
    fn cosh(self) -> f64 {
        f64::cosh(self)
    }
    #[inline]
    fn atan(self) -> f64 {
        f64::atan(self)
    }
    #[inline]
    fn abs(self) -> f64 {
        if self < 0.0 {
            -self
        } else {
            self
        }
    }
    #[inline]
    fn is_le(&self, t: f64) -> Branch {
        if *self <= t {
            Branch::Yes
        } else {
            Branch::No
        }
    }
    #[inline]
    fn is_lt(&self, t: f64) -> Branch {
        if *self < t {
            Branch::Yes
        } else {
            Branch::No
        }
    }
    #[inline]
    fn hull(self, o: f64) -> f64 {
        if self == o {
            self
        } else {
            f64::NAN
        }
    }
    #[inline]
    fn smooth_to(self, k: i32) -> f64 {
        if k < 0 {
            f64::NAN
        } else {
            self
        }
    }
    #[inline]
    fn is_exact_zero(&self) -> bool {
        *self == 0.0
    }
    #[inline]
    fn half_width(&self) -> f64 {
        0.0
    }
}

/// The base of the interval tower: every function encloses its exact range over the
/// interval ([`transcendental`]); a branch is [`Branch::Both`] when the interval
/// holds points on both sides.
impl Scalar for Interval {
    type Lift = I1;
    const LEVEL: usize = 0;
    #[inline]
    fn seed(re: Interval, eps: Interval) -> I1 {
        Dual::new(re, eps)
    }
    #[inline]
    fn split(x: I1) -> (Interval, Interval) {
        (x.re, x.eps)
    }
    #[inline]
    fn val(&self) -> f64 {
        self.mid()
    }
    #[inline]
    fn recip(self) -> Interval {
        Interval::ONE / self
    }
    fn powi(self, n: i32) -> Interval {
        if n >= 0 {
            Interval::powi(self, n as u32)
        } else {
            Interval::ONE / Interval::powi(self, n.unsigned_abs())
        }
    }
    fn powf(self, c: f64) -> Interval {
        transcendental::powf(self, c)
    }
    fn powd(self, y: Interval) -> Interval {
        if self.lo > 0.0 {
            (y * Interval::ln(self)).exp()
        } else {
            Interval::ENTIRE
        }
    }
    fn sqrt(self) -> Interval {
        Interval::sqrt(self)
    }
    fn exp(self) -> Interval {
        Interval::exp(self)
    }
    fn ln(self) -> Interval {
        Interval::ln(self)
    }
    fn sin_cos(self) -> (Interval, Interval) {
        (transcendental::sin(self), transcendental::cos(self))
    }
    fn tan(self) -> Interval {
        transcendental::sin(self) / transcendental::cos(self)
    }
    fn tanh(self) -> Interval {
        transcendental::tanh(self)
    }
    fn sinh(self) -> Interval {
        transcendental::sinh(self)
    }
    fn cosh(self) -> Interval {
        transcendental::cosh(self)
    }
    fn atan(self) -> Interval {
        transcendental::atan(self)
    }
    #[inline]
    fn abs(self) -> Interval {
        Interval::abs(self)
    }
    #[inline]
    fn is_le(&self, t: f64) -> Branch {
        if self.hi <= t {
            Branch::Yes
        } else if self.lo > t {
            Branch::No
        } else {
            Branch::Both
        }
    }
    #[inline]
    fn is_lt(&self, t: f64) -> Branch {
        if self.hi < t {
            Branch::Yes
        } else if self.lo >= t {
            Branch::No
        } else {
            Branch::Both
        }
    }
    #[inline]
    fn hull(self, o: Interval) -> Interval {
        Interval::hull(self, o)
    }
    #[inline]
    fn smooth_to(self, k: i32) -> Interval {
        if k < 0 {
            Interval::ENTIRE
        } else {
            self
        }
    }
    #[inline]
    fn is_exact_zero(&self) -> bool {
        *self == Interval::ZERO
    }
    fn half_width(&self) -> f64 {
        // the distance from mid() to the farther end, rounded up
        let m = self.mid();
        (self.hi - m).next_up().max((m - self.lo).next_up())
    }
}

/// The [`Scalar`] implementation of one level of a tower: `$t` = `Dual<$below>` lifts to
/// `$up`.
macro_rules! levels {
    ($lvl:expr, $t:ty => $up:ty) => {
        impl Scalar for $t {
            type Lift = $up;
            const LEVEL: usize = $lvl;
            levels!(@body);
            #[inline]
            fn seed(re: Self, eps: Self) -> Self::Lift {
                Dual::new(re, eps)
            }
            #[inline]
            fn split(x: Self::Lift) -> (Self, Self) {
                (x.re, x.eps)
            }
        }
    };
    (top $lvl:expr, $t:ty) => {
        impl Scalar for $t {
            type Lift = $t;
            const LEVEL: usize = $lvl;
            levels!(@body);
            fn seed(_re: Self, _eps: Self) -> Self::Lift {
                unreachable!(
                    "nesting level {} cannot be lifted; orders are capped at {MAX_ORDER} when a scenario is read",
                    $lvl
                )
            }
            fn split(_x: Self::Lift) -> (Self, Self) {
                unreachable!("nesting level {} cannot be lifted", $lvl)
            }
        }
    };
    (@body) => {
        #[inline]
        fn val(&self) -> f64 {
            self.re.val()
        }
        #[inline]
        fn recip(self) -> Self {
            self.recip_()
        }
        #[inline]
        fn powi(self, n: i32) -> Self {
            self.powi_(n)
        }
        #[inline]
        fn powf(self, c: f64) -> Self {
            self.powf_(c)
        }
        #[inline]
        fn sqrt(self) -> Self {
            self.sqrt_()
        }
        #[inline]
        fn exp(self) -> Self {
            self.exp_()
        }
        #[inline]
        fn ln(self) -> Self {
            self.ln_()
        }
        #[inline]
        fn sin_cos(self) -> (Self, Self) {
            self.sin_cos_()
        }
        #[inline]
        fn tan(self) -> Self {
            self.tan_()
        }
        #[inline]
        fn tanh(self) -> Self {
            self.tanh_()
        }
        #[inline]
        fn sinh(self) -> Self {
            self.sinh_()
        }
        #[inline]
        fn cosh(self) -> Self {
            self.cosh_()
        }
        #[inline]
        fn atan(self) -> Self {
            self.atan_()
        }
        #[inline]
        fn abs(self) -> Self {
            self.abs_()
        }
        #[inline]
        fn is_le(&self, t: f64) -> Branch {
            self.is_le_(t)
        }
        #[inline]
        fn is_lt(&self, t: f64) -> Branch {
            self.is_lt_(t)
        }
        #[inline]
        fn hull(self, o: Self) -> Self {
            self.hull_(o)
        }
        #[inline]
        fn smooth_to(self, k: i32) -> Self {
            self.smooth_to_(k)
        }
        #[inline]
        fn is_exact_zero(&self) -> bool {
            self.re.is_exact_zero() && self.eps.is_exact_zero()
        }
        #[inline]
        fn half_width(&self) -> f64 {
            self.re.half_width()
        }
    };
}

/// Nesting level 1 over `f64`.
pub type L1 = Dual<f64>;
/// Nesting level 2.
pub type L2 = Dual<L1>;
/// Nesting level 3.
pub type L3 = Dual<L2>;
/// Nesting level 4.
pub type L4 = Dual<L3>;
/// Nesting level 5.
pub type L5 = Dual<L4>;
/// Nesting level 6.
pub type L6 = Dual<L5>;
/// Nesting level 7.
pub type L7 = Dual<L6>;
/// Nesting level 8, the top: it lifts to itself and must never be seeded.
pub type L8 = Dual<L7>;

levels!(1, L1 => L2);
levels!(2, L2 => L3);
levels!(3, L3 => L4);
levels!(4, L4 => L5);
levels!(5, L5 => L6);
levels!(6, L6 => L7);
levels!(7, L7 => L8);
levels!(top MAX_LEVEL, L8);

/// Level 2 over [`Multi`] (level 1: a value and [`LANES`] directional derivatives), the top
/// of that tower: [`MULTI_LEVEL`].
pub type V2 = Dual<Multi>;

/// The top nesting level over [`Multi`]. Lanes serve one product through α_{ρ−1} at a point,
/// which needs levels up to ρ − 1; every level compiled in costs build time (each is a
/// copy of the tower), so the controller takes the products in lanes for ρ ≤ 3 and one at a
/// time above.
pub const MULTI_LEVEL: usize = 2;

levels!(top MULTI_LEVEL, V2);

/// Nesting level 1 over [`Interval`]: a value and a derivative, both enclosed.
pub type I1 = Dual<Interval>;
/// Level 2 over intervals.
pub type I2 = Dual<I1>;
/// Level 3 over intervals.
pub type I3 = Dual<I2>;
/// Level 4 over intervals.
pub type I4 = Dual<I3>;
/// Level 5 over intervals.
pub type I5 = Dual<I4>;
/// Level 6 over intervals.
pub type I6 = Dual<I5>;
/// Level 7 over intervals.
pub type I7 = Dual<I6>;
/// Level 8 over intervals, the top.
pub type I8 = Dual<I7>;

levels!(1, I1 => I2);
levels!(2, I2 => I3);
levels!(3, I3 => I4);
levels!(4, I4 => I5);
levels!(5, I5 => I6);
levels!(6, I6 => I7);
levels!(7, I7 => I8);
levels!(top MAX_LEVEL, I8);

/// Small helpers on plane vectors, generic over the scalar.
pub mod v2 {
    use super::{Scalar, P2};
    /// a + b
    #[inline]
    pub fn add<D: Scalar>(a: P2<D>, b: P2<D>) -> P2<D> {
        [a[0] + b[0], a[1] + b[1]]
    }
    /// a − b
    #[inline]
    pub fn sub<D: Scalar>(a: P2<D>, b: P2<D>) -> P2<D> {
        [a[0] - b[0], a[1] - b[1]]
    }
    /// s·a
    #[inline]
    pub fn scale<D: Scalar>(s: D, a: P2<D>) -> P2<D> {
        [s * a[0], s * a[1]]
    }
    /// a · b
    #[inline]
    pub fn dot<D: Scalar>(a: P2<D>, b: P2<D>) -> D {
        a[0] * b[0] + a[1] * b[1]
    }
    /// |a|²
    #[inline]
    pub fn norm2<D: Scalar>(a: P2<D>) -> D {
        dot(a, a)
    }
    /// The zero vector.
    #[inline]
    pub fn zero<D: Scalar>() -> P2<D> {
        [D::zero(), D::zero()]
    }
    /// M a for a 2×2 matrix stored by rows.
    #[inline]
    pub fn mat<D: Scalar>(m: &[[D; 2]; 2], a: P2<D>) -> P2<D> {
        [m[0][0] * a[0] + m[0][1] * a[1], m[1][0] * a[0] + m[1][1] * a[1]]
    }
    /// Mᵀ a for a 2×2 matrix stored by rows.
    #[inline]
    pub fn mat_t<D: Scalar>(m: &[[D; 2]; 2], a: P2<D>) -> P2<D> {
        [m[0][0] * a[0] + m[1][0] * a[1], m[0][1] * a[0] + m[1][1] * a[1]]
    }
    /// M⁻¹ a for an invertible 2×2 matrix stored by rows.
    #[inline]
    pub fn solve<D: Scalar>(m: &[[D; 2]; 2], a: P2<D>) -> P2<D> {
        let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        [(m[1][1] * a[0] - m[0][1] * a[1]) / det, (m[0][0] * a[1] - m[1][0] * a[0]) / det]
    }
    /// Lift a plane vector of constants.
    #[inline]
    pub fn c<D: Scalar>(a: [f64; 2]) -> P2<D> {
        [D::c(a[0]), D::c(a[1])]
    }
    /// Real parts.
    #[inline]
    pub fn val<D: Scalar>(a: P2<D>) -> [f64; 2] {
        [a[0].val(), a[1].val()]
    }
}
