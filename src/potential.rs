//! Target, collision and barrier potentials, eqs. (5), (7), (8), and their gradients
//! (docs/maths.md §2; step 1 of the teaching path, proofs/README.md §1).
//!
//! The region is (4) `$\Omega(t) = \{ q : f(q) \le 0 \}$` with `$f(q) = |q - q_0(t)|^2 - r_0^2$`.
//! For agent `$i$` and a pair at `$\tilde q_{ij} = q_{i,1} - q_{j,1}$`:
//!
//! ```math
//! P_{i,0} = \tfrac{C_i}{2}\,\varphi\big(\max(f(q_{i,1}), 0)\big) \quad (5), \qquad
//! P_{i,j} = \tfrac{C_{ij}}{2}\,\varphi\Big(\max\big(\ln\tfrac{r^2}{|\tilde q_{ij}|^2}, 0\big)\Big) \quad (7),
//! ```
//! ```math
//! Q_{i,j} = \tfrac{C'_{ij}}{2}\,\ln\frac{R^2}{R^2 - |\tilde q_{ij}|^2}, \quad j \in G_i \quad (8).
//! ```
//!
//! The paper's shape is `$\varphi(s) = s^2$` ([`Shape::Paper`]): the potentials are only
//! `$C^1$` where an agent crosses `$\partial\Omega$` or a distance crosses `$r$`. The smooth
//! variant `$\varphi_m(s) = s^{m+1}/(1+s)^{m-1}$` ([`Shape::Smooth`]) vanishes to order
//! `$m+1$` at `$s = 0$`, so that the controller of order `$m$` can differentiate them `$m$`
//! times. The gradients are written by hand (they sit in the controller's hot path) and are
//! tested against automatic differentiation of the potentials themselves
//! (tests/it/potentials.rs).

use crate::gains::{PairGains, PerAgent};
use crate::scalar::{select, select2, v2, Interval, Scalar, P2};

/// The shape φ of the target and collision potentials (docs/maths.md §2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// φ(s) = s²: the paper's potentials, only C¹ across the switching surfaces.
    Paper,
    /// φ_m(s) = s^{m+1} / (1 + s)^{m−1}: C^m, grows like s².
    Smooth {
        /// The plant order m the potentials must be smooth enough for.
        m: usize,
    },
}

impl Shape {
    /// φ(s) for s ≥ 0.
    #[inline]
    pub fn phi<D: Scalar>(&self, s: D) -> D {
        match *self {
            Shape::Paper => s * s,
            // s² (s/(1+s))^{m−1}: the same function, without overflow for large s
            Shape::Smooth { m } => s * s * (s / (D::one() + s)).powi(m as i32 - 1),
        }
    }
    /// φ'(s) for s ≥ 0.
    #[inline]
    pub fn dphi<D: Scalar>(&self, s: D) -> D {
        match *self {
            Shape::Paper => s * D::c(2.0),
            Shape::Smooth { m } => {
                let mf = m as f64;
                (s / (D::one() + s)).powi(m as i32) * (s * D::c(2.0) + D::c(mf + 1.0))
            }
        }
    }
    /// The order k to which the potentials built on φ are continuously differentiable
    /// across their switching surfaces (φ vanishes to order k + 1 at 0): 1 for the paper's
    /// s², m for φ_m.
    #[inline]
    pub fn smoothness(&self) -> i32 {
        match *self {
            Shape::Paper => 1,
            Shape::Smooth { m } => m as i32,
        }
    }
    /// A proved upper bound on φ⁻¹(x) for x ≥ 0: the smallest s found above the
    /// floating-point inverse at which φ(s) ≥ x is shown in interval arithmetic (φ is
    /// increasing on [0, ∞)); ∞ if none is found.
    pub fn phi_inv_above(&self, x: f64) -> f64 {
        if x <= 0.0 {
            return 0.0;
        }
        let mut s = self.phi_inv(x);
        for _ in 0..200 {
            if s.is_finite() && self.phi(Interval::point(s)).lo >= x {
                return s;
            }
            s = (s + (s * 1e-14).max(f64::MIN_POSITIVE)).next_up();
        }
        f64::INFINITY
    }
    /// φ⁻¹(x) for x ≥ 0 (φ is increasing on [0, ∞)); used by the bounds from V_m(0) (§5).
    pub fn phi_inv(&self, x: f64) -> f64 {
        if x <= 0.0 {
            return 0.0;
        }
        match *self {
            Shape::Paper => x.sqrt(),
            Shape::Smooth { .. } => {
                // φ_m(s) ≥ s²/ (1+s)^{...}: bracket then bisect; φ is increasing and
                // unbounded, so doubling finds an upper end.
                let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
                while self.phi(hi) < x {
                    lo = hi;
                    hi *= 2.0;
                }
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if self.phi(mid) < x {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                    if hi - lo <= 4.0 * f64::EPSILON * hi {
                        break;
                    }
                }
                0.5 * (lo + hi)
            }
        }
    }
}

impl Shape {
    /// The name in scenario files (`options.potentials`).
    pub fn name(&self) -> &'static str {
        match self {
            Shape::Paper => "paper",
            Shape::Smooth { .. } => "smooth",
        }
    }
}

/// The parameters of all potentials of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Potentials {
    /// Shape of target and collision potentials.
    pub shape: Shape,
    /// C_i, target gains (one number per agent, or one shared).
    pub c_target: PerAgent,
    /// C_ij, collision gains (shared, or a symmetric table).
    pub c_collision: PairGains,
    /// C'_ij, barrier gains (shared, or a symmetric table).
    pub c_barrier: PairGains,
    /// r_0, radius of the target region.
    pub r0: f64,
    /// r, danger range.
    pub r: f64,
    /// R, communication range.
    pub big_r: f64,
}

impl Potentials {
    /// Target function f_{i,0} = |q − q_0|² − r_0², eq. (4); `d` = q − q_0.
    #[inline]
    pub fn target_function<D: Scalar>(&self, d: P2<D>) -> D {
        v2::norm2(d) - D::c(self.r0 * self.r0)
    }

    /// C_i.
    #[inline]
    pub fn target_gain(&self, i: usize) -> f64 {
        self.c_target.of(i)[0]
    }

    /// Agent i's target potential P_{i,0}, eq. (5); `d` = q_{i,1} − q_0.
    #[inline]
    pub fn target<D: Scalar>(&self, i: usize, d: P2<D>) -> D {
        self.target_with(self.target_gain(i), d)
    }

    /// ∂P_{i,0}/∂q_{i,1} for agent i.
    #[inline]
    pub fn target_grad<D: Scalar>(&self, i: usize, d: P2<D>) -> P2<D> {
        self.target_grad_with(self.target_gain(i), d)
    }

    /// The target potential (5) with gain C.
    #[inline]
    pub fn target_with<D: Scalar>(&self, c: f64, d: P2<D>) -> D {
        let f = self.target_function(d);
        select(f.is_le(0.0), self.shape.smoothness(), D::zero, || self.shape.phi(f) * D::c(0.5 * c))
    }

    /// Its gradient with gain C.
    #[inline]
    pub fn target_grad_with<D: Scalar>(&self, c: f64, d: P2<D>) -> P2<D> {
        let f = self.target_function(d);
        // (C/2) φ'(f) · 2 d; the gradient is one order less smooth than the potential
        select2(f.is_le(0.0), self.shape.smoothness() - 1, v2::zero, || v2::scale(self.shape.dphi(f) * D::c(c), d))
    }

    /// s = ln(r²/d²), the argument of φ in eq. (7), for a pair at squared distance d².
    #[inline]
    fn collision_s<D: Scalar>(&self, d2: D) -> D {
        (D::c(self.r * self.r) / d2).ln()
    }

    /// Pair (i, j)'s collision potential P_{i,j}, eq. (7); `qt` = q_{i,1} − q_{j,1}.
    pub fn collision<D: Scalar>(&self, i: usize, j: usize, qt: P2<D>) -> D {
        self.collision_with(self.c_collision.of(i, j), qt)
    }

    /// ∂P_{i,j}/∂q_{i,1}.
    pub fn collision_grad<D: Scalar>(&self, i: usize, j: usize, qt: P2<D>) -> P2<D> {
        self.collision_grad_with(self.c_collision.of(i, j), qt)
    }

    /// The collision potential (7) with gain C.
    #[inline]
    pub fn collision_with<D: Scalar>(&self, c: f64, qt: P2<D>) -> D {
        let d2 = v2::norm2(qt);
        // zero from d = r on (s ≤ 0)
        select(
            d2.is_lt(self.r * self.r),
            self.shape.smoothness(),
            || self.shape.phi(self.collision_s(d2)) * D::c(0.5 * c),
            D::zero,
        )
    }

    /// Its gradient in q_{i,1} with gain C.
    #[inline]
    pub fn collision_grad_with<D: Scalar>(&self, c: f64, qt: P2<D>) -> P2<D> {
        let d2 = v2::norm2(qt);
        // (C/2) φ'(s) · ∂s/∂q, ∂s/∂q = −2 q̃ / d²
        select2(
            d2.is_lt(self.r * self.r),
            self.shape.smoothness() - 1,
            || v2::scale(-(self.shape.dphi(self.collision_s(d2)) * D::c(c)) / d2, qt),
            v2::zero,
        )
    }

    /// The barrier potential (8) with gain C'.
    #[inline]
    pub fn barrier_with<D: Scalar>(&self, c: f64, qt: P2<D>) -> D {
        let r2 = D::c(self.big_r * self.big_r);
        (r2 / (r2 - v2::norm2(qt))).ln() * D::c(0.5 * c)
    }

    /// Its gradient with gain C'.
    #[inline]
    pub fn barrier_grad_with<D: Scalar>(&self, c: f64, qt: P2<D>) -> P2<D> {
        let r2 = D::c(self.big_r * self.big_r);
        v2::scale(D::c(c) / (r2 - v2::norm2(qt)), qt)
    }

    /// Pair (i, j)'s barrier potential Q_{i,j}, eq. (8); `qt` = q_{i,1} − q_{j,1}, |q̃| < R.
    pub fn barrier<D: Scalar>(&self, i: usize, j: usize, qt: P2<D>) -> D {
        self.barrier_with(self.c_barrier.of(i, j), qt)
    }

    /// ∂Q_{i,j}/∂q_{i,1} = C'_ij q̃ / (R² − |q̃|²).
    pub fn barrier_grad<D: Scalar>(&self, i: usize, j: usize, qt: P2<D>) -> P2<D> {
        self.barrier_grad_with(self.c_barrier.of(i, j), qt)
    }

    /// The lower bound on a collision pair's distance while V_m ≤ c (docs/maths.md §5):
    /// r · exp(−½ φ⁻¹(c / C_ij)), with the smallest C_ij (the bound falls as C_ij does, so
    /// it holds for every pair).
    pub fn min_separation_bound(&self, c: f64) -> f64 {
        self.r * (-0.5 * self.shape.phi_inv(c / self.c_collision.min())).exp()
    }

    /// The upper bound on a neighbour pair's distance while V_m ≤ c (docs/maths.md §5):
    /// R · √(1 − exp(−c / C'_ij)), with the smallest C'_ij (the bound rises as C'_ij falls).
    pub fn max_neighbor_distance_bound(&self, c: f64) -> f64 {
        self.big_r * (1.0 - (-c / self.c_barrier.min()).exp()).sqrt()
    }

    /// [`Potentials::min_separation_bound`] for every V_m ≤ c, proved: evaluated in
    /// outward-rounded interval arithmetic with a proved upper bound on φ⁻¹
    /// ([`Shape::phi_inv_above`]), and rounded down.
    pub fn proved_min_separation_bound(&self, c: f64) -> f64 {
        let x = (Interval::point(at_least_zero(c)) / self.c_collision.min()).hi;
        let s = self.shape.phi_inv_above(x);
        (Interval::point(self.r) * Interval::point(-0.5 * s).exp()).lo.max(0.0)
    }

    /// [`Potentials::max_neighbor_distance_bound`] for every V_m ≤ c, proved: evaluated in
    /// outward-rounded interval arithmetic and rounded up (and capped at R).
    pub fn proved_max_neighbor_distance_bound(&self, c: f64) -> f64 {
        let e = -(Interval::point(at_least_zero(c)) / self.c_barrier.min());
        // at most R, which the exact bound never exceeds (√(1 − e^{−x}) < 1)
        (Interval::point(self.big_r) * (Interval::ONE - e.exp()).sqrt()).hi.min(self.big_r)
    }
}

/// c for a bound that holds while V_m ≤ c: 0 below 0, and ∞ for NaN (an undefined V_m(0)
/// bounds nothing; `f64::max` would make it 0).
fn at_least_zero(c: f64) -> f64 {
    if c.is_nan() {
        f64::INFINITY
    } else {
        c.max(0.0)
    }
}
