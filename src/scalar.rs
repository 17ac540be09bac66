//! The scalar types the mathematics is written over.
//!
//! Every formula in corral is generic over [`Scalar`], a num-dual [`DualNum`] with `f64`
//! as its primitive. The exact controller of docs/maths.md §3 needs directional derivatives of
//! the stabilising functions α_{ρ−1} inside α_ρ, so a scalar must know the type one level
//! up, `Dual<Self>`, in which those derivatives are taken ([`Scalar::Lift`]). The tower of
//! levels is finite (Rust monomorphises every level a generic function can reach), so the
//! last level lifts to itself and [`Scalar::LEVEL`] lets the code refuse to go past it;
//! [`MAX_ORDER`] is the highest plant order this supports.

use num_dual::{Dual, DualNum};

/// The highest plant order m the exact controller accepts (u = α_m needs m − 1 nested
/// directional derivatives, the Lyapunov derivative one more, and the certificate
/// checker's gradients one more again).
pub const MAX_ORDER: usize = 6;

/// Number of nesting levels available above `f64`.
pub const MAX_LEVEL: usize = MAX_ORDER + 2;

/// A real or (nested) dual number usable in every formula of corral.
pub trait Scalar: DualNum<Primitive = f64> + Copy + Send + Sync {
    /// The dual number over `Self`, used to take one more directional derivative.
    type Lift: Scalar;
    /// Nesting depth: 0 for `f64`.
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
    /// Real part (the `f64` at the bottom of the tower).
    #[inline]
    fn val(&self) -> f64 {
        self.re()
    }
}

macro_rules! levels {
    ($lvl:expr, $t:ty => $up:ty) => {
        impl Scalar for $t {
            type Lift = $up;
            const LEVEL: usize = $lvl;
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
}

/// Nesting level 1 (`Dual<f64>`).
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

levels!(0, f64 => L1);
levels!(1, L1 => L2);
levels!(2, L2 => L3);
levels!(3, L3 => L4);
levels!(4, L4 => L5);
levels!(5, L5 => L6);
levels!(6, L6 => L7);
levels!(7, L7 => L8);

impl Scalar for L8 {
    type Lift = L8;
    const LEVEL: usize = MAX_LEVEL;
    fn seed(_re: Self, _eps: Self) -> Self::Lift {
        unreachable!(
            "nesting level {MAX_LEVEL} cannot be lifted; orders are capped at {MAX_ORDER} when a scenario is read"
        )
    }
    fn split(_x: Self::Lift) -> (Self, Self) {
        unreachable!("nesting level {MAX_LEVEL} cannot be lifted")
    }
}

/// A point of the plane over a scalar.
pub type P2<D> = [D; 2];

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
