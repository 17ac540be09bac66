//! Properties 1–3 of the potentials checked at a point: which check and where
//! ([`FunctionPoint`]), its margin, and the random draws of the search.

use super::sampling::SplitMix;
use crate::potential::Potentials;
use serde::{Deserialize, Serialize};

/// The largest gradient a relative 1e-9 outside a switching surface that still counts as
/// vanishing there (Properties 1–2 (iii)), relative to the gradient's own scale: its size
/// at twice the region's radius (target) or at half the danger range (collision), where
/// it does not vanish. So the test means the same at every scale of lengths and gains.
pub const GRADIENT_TOLERANCE: f64 = 1e-6;

/// One check of Properties 1–3, at distances `d` (and `d2`, the second distance of an
/// increase check) along the unit direction `dir`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Check {
    /// Property 1 (i): P_0 = 0 inside Ω (d ≤ r_0)
    TargetZeroInside,
    /// Property 1 (i)–(ii): P_0 > 0 outside Ω and increasing with d (d2 > d > r_0)
    TargetIncreasing,
    /// Property 2: P = 0 beyond r (d ≥ r)
    CollisionZeroBeyond,
    /// Property 2 (i)–(ii): P > 0 below r and increasing as the distance falls (d2 < d < r)
    CollisionIncreasing,
    /// Property 3: Q(0) = 0, Q ≥ 0 and increasing on [0, R) (d < d2 < R)
    BarrierIncreasing,
    /// Properties 1 (iii): ∇P_0 vanishes at ∂Ω from outside (d = r_0 (1 + 1e-9))
    TargetGradient,
    /// Property 2 (iii): ∇P vanishes at r from inside (d = r (1 − 1e-9))
    CollisionGradient,
}

impl Check {
    /// The name in witness files (`function_point.check`).
    pub fn name(self) -> &'static str {
        match self {
            Check::TargetZeroInside => "target_zero_inside",
            Check::TargetIncreasing => "target_increasing",
            Check::CollisionZeroBeyond => "collision_zero_beyond",
            Check::CollisionIncreasing => "collision_increasing",
            Check::BarrierIncreasing => "barrier_increasing",
            Check::TargetGradient => "target_gradient",
            Check::CollisionGradient => "collision_gradient",
        }
    }
    /// Where its arguments must lie, in words.
    pub fn domain(self) -> &'static str {
        match self {
            Check::TargetZeroInside => "d ≤ r_0",
            Check::TargetIncreasing => "r_0 < d < d2",
            Check::CollisionZeroBeyond => "d ≥ r",
            Check::CollisionIncreasing => "0 < d2 < d < r",
            Check::BarrierIncreasing => "d < d2 < R",
            Check::TargetGradient => "d = r_0 (1 + 1e-9)",
            Check::CollisionGradient => "d = r (1 − 1e-9)",
        }
    }
}

/// Where a property of the potentials was checked: the check and its arguments.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FunctionPoint {
    /// which check
    pub check: Check,
    /// the unit direction of the argument
    pub dir: [f64; 2],
    /// the distance
    pub d: f64,
    /// the second distance (increase checks; equal to `d` otherwise)
    pub d2: f64,
}

impl FunctionPoint {
    /// The point in words: `check target_increasing at d = …, d2 = … along (…, …)`.
    pub fn describe(&self) -> String {
        format!(
            "check {} at d = {}, d2 = {} along ({}, {})",
            self.check.name(),
            self.d,
            self.d2,
            self.dir[0],
            self.dir[1]
        )
    }
    /// The margin of the check (negative = the property fails there): potential units for
    /// the value checks, [`GRADIENT_TOLERANCE`] − the gradient relative to its own scale for
    /// the gradients.
    /// With gains per agent or per pair, the smallest of each kind is used: Properties 1–3
    /// hold for one positive gain exactly when they hold for every one, and the smallest
    /// gives the smallest margins.
    pub fn margin(&self, pot: &Potentials) -> f64 {
        let at = |d: f64| [d * self.dir[0], d * self.dir[1]];
        let (d, d2) = (self.d, self.d2);
        let (ct, cc, cb) = (pot.c_target.min(), pot.c_collision.min(), pot.c_barrier.min());
        match self.check {
            Check::TargetZeroInside => 0.0 - pot.target_with(ct, at(d)).abs(),
            Check::TargetIncreasing => {
                let p = pot.target_with(ct, at(d));
                p.min(pot.target_with(ct, at(d2)) - p)
            }
            Check::CollisionZeroBeyond => 0.0 - pot.collision_with(cc, at(d)).abs(),
            Check::CollisionIncreasing => {
                let p = pot.collision_with(cc, at(d));
                p.min(pot.collision_with(cc, at(d2)) - p)
            }
            Check::BarrierIncreasing => {
                let q = pot.barrier_with(cb, at(d));
                let zero = 0.0 - pot.barrier_with(cb, [0.0, 0.0]).abs();
                zero.min(q).min(pot.barrier_with(cb, at(d2)) - q)
            }
            Check::TargetGradient => {
                let (g, scale) = (pot.target_grad_with(ct, at(d)), pot.target_grad_with(ct, at(2.0 * pot.r0)));
                GRADIENT_TOLERANCE - (g[0].abs() + g[1].abs()) / (scale[0].abs() + scale[1].abs())
            }
            Check::CollisionGradient => {
                let (g, scale) = (pot.collision_grad_with(cc, at(d)), pot.collision_grad_with(cc, at(0.5 * pot.r)));
                GRADIENT_TOLERANCE - (g[0].abs() + g[1].abs()) / (scale[0].abs() + scale[1].abs())
            }
        }
    }

    /// Whether the arguments are where the check applies: a unit direction, finite
    /// distances on the check's side of its surface, in the order the check needs.
    pub fn applies(&self, pot: &Potentials) -> std::result::Result<(), String> {
        let len = crate::geometry::norm(self.dir);
        if !(len.is_finite() && (len - 1.0).abs() <= 1e-9) {
            return Err("dir must be a unit vector".into());
        }
        let (d, d2) = (self.d, self.d2);
        if !(d.is_finite() && d2.is_finite() && d >= 0.0 && d2 >= 0.0) {
            return Err("d and d2 must be finite and non-negative".into());
        }
        let ok = match self.check {
            Check::TargetZeroInside => d <= pot.r0,
            Check::TargetIncreasing => pot.r0 < d && d < d2,
            Check::CollisionZeroBeyond => d >= pot.r,
            Check::CollisionIncreasing => 0.0 < d2 && d2 < d && d < pot.r,
            Check::BarrierIncreasing => d < d2 && d2 < pot.big_r,
            Check::TargetGradient => d == pot.r0 * (1.0 + 1e-9),
            Check::CollisionGradient => d == pot.r * (1.0 - 1e-9),
        };
        if ok {
            Ok(())
        } else {
            Err(format!("d and d2 are not where the check {} applies ({})", self.check.name(), self.check.domain()))
        }
    }
}

/// The draws of one sample: one check of each of Properties 1–3 at random arguments, every
/// distance a fraction of its potential's own length (r_0, r or R), so that the draws mean
/// the same at every scale.
pub fn draws(pot: &Potentials, rng: &mut SplitMix) -> [FunctionPoint; 3] {
    let a = rng.range(0.0, std::f64::consts::TAU);
    let dir = [a.cos(), a.sin()];
    let d = rng.range(0.0, 3.0 * pot.r0);
    let target = if d <= pot.r0 {
        FunctionPoint { check: Check::TargetZeroInside, dir, d, d2: d }
    } else {
        FunctionPoint { check: Check::TargetIncreasing, dir, d, d2: d + pot.r0 * rng.range(4e-4, 0.4) }
    };
    let d = rng.range(1e-6, 2.0 * pot.r);
    let collision = if d >= pot.r {
        FunctionPoint { check: Check::CollisionZeroBeyond, dir, d, d2: d }
    } else {
        FunctionPoint { check: Check::CollisionIncreasing, dir, d, d2: d * rng.range(0.01, 0.999) }
    };
    let d = rng.range(0.0, pot.big_r * 0.999);
    let barrier =
        FunctionPoint { check: Check::BarrierIncreasing, dir, d, d2: d + (pot.big_r - d) * rng.range(0.001, 0.999) };
    [target, collision, barrier]
}
