//! Properties 1–3 of the potentials (both shapes), their hand-written gradients against
//! AD and finite differences, and the pair cancellation (20)–(21).

use crate::common;

use approx::assert_relative_eq;
use corral::field;
use corral::gains::{PairGains, PerAgent};
use corral::potential::{Potentials, Shape};
use corral::scalar::{Scalar, L1};
use proptest::prelude::*;

/// A potential evaluated over duals, the same over reals, and its hand-written gradient.
type Case<'a> = (Box<dyn Fn([L1; 2]) -> L1 + 'a>, Box<dyn Fn([f64; 2]) -> f64 + 'a>, [f64; 2]);

fn pot(shape: Shape) -> Potentials {
    Potentials {
        shape,
        c_target: PerAgent::shared(vec![0.05]),
        c_collision: PairGains::Shared(0.3),
        c_barrier: PairGains::Shared(0.01),
        r0: 2.5,
        r: 0.5,
        big_r: 1.0,
    }
}

fn shapes() -> impl Strategy<Value = Shape> {
    prop_oneof![Just(Shape::Paper), (1usize..=6).prop_map(|m| Shape::Smooth { m })]
}

/// ∂f/∂q_c by AD.
fn ad_grad(f: impl Fn([L1; 2]) -> L1, q: [f64; 2]) -> [f64; 2] {
    let d0 = f([L1::new(q[0], 1.0), L1::from_re(q[1])]).eps;
    let d1 = f([L1::from_re(q[0]), L1::new(q[1], 1.0)]).eps;
    [d0, d1]
}

/// Central finite differences of a real function.
fn fd_grad(f: impl Fn([f64; 2]) -> f64, q: [f64; 2], h: f64) -> [f64; 2] {
    [(f([q[0] + h, q[1]]) - f([q[0] - h, q[1]])) / (2.0 * h), (f([q[0], q[1] + h]) - f([q[0], q[1] - h])) / (2.0 * h)]
}

fn polar(rad: f64, ang: f64) -> [f64; 2] {
    [rad * ang.cos(), rad * ang.sin()]
}

proptest! {
    #![proptest_config(crate::common::cases(256))]

    /// Property 1 (i), (ii): zero inside Ω, positive outside, increasing with |q̃_{i,0}|.
    #[test]
    fn target_property_1(shape in shapes(), a in 0.0..6.3f64, rad in 0.0..10.0f64, more in 0.01..3.0f64) {
        let p = pot(shape);
        let v = p.target(0, polar(rad, a));
        if rad <= p.r0 { prop_assert_eq!(v, 0.0); } else { prop_assert!(v > 0.0); }
        if rad > p.r0 { prop_assert!(p.target(0, polar(rad + more, a)) > v); }
    }

    /// Property 2 (i), (ii): zero beyond r, positive inside (and 0 exactly at d = r, where
    /// ln(r²/d²) = 0: the paper's "≤ r ⇒ > 0" holds only for d < r), increasing as d falls.
    #[test]
    fn collision_property_2(shape in shapes(), a in 0.0..6.3f64, d in 1e-3..2.0f64, less in 0.01..0.99f64) {
        let p = pot(shape);
        let v = p.collision(0, 1, polar(d, a));
        if d >= p.r { prop_assert_eq!(v, 0.0); } else {
            prop_assert!(v > 0.0);
            prop_assert!(p.collision(0, 1, polar(d * less, a)) > v);
        }
    }

    /// Property 3 (i), (ii): Q = 0 at 0, increasing on [0, R).
    #[test]
    fn barrier_property_3(a in 0.0..6.3f64, d in 0.0..0.999f64, frac in 0.01..0.99f64) {
        let p = pot(Shape::Paper);
        prop_assert!(p.barrier(0, 1, polar(d, a)) >= 0.0);
        let d2 = d + frac * (1.0 - d);
        prop_assert!(p.barrier(0, 1, polar(d2, a)) > p.barrier(0, 1, polar(d, a)));
    }

    /// The hand-written gradients equal AD of the potentials (to rounding) and central
    /// finite differences (to O(h²) truncation: h = 1e-5 gives ≲ 1e-7 relative here).
    #[test]
    fn gradients_match_ad_and_fd(shape in shapes(), a in 0.0..6.3f64, rad in 0.05..6.0f64) {
        let p = pot(shape);
        let q = polar(rad, a);
        let cases: [Case; 3] = [
            (Box::new(|x| p.target(0, x)), Box::new(|x| p.target(0, x)), p.target_grad(0, q)),
            (Box::new(|x| p.collision(0, 1, x)), Box::new(|x| p.collision(0, 1, x)), p.collision_grad(0, 1, q)),
            (Box::new(|x| p.barrier(0, 1, x)), Box::new(|x| p.barrier(0, 1, x)), if rad < 0.99 { p.barrier_grad(0, 1, q) } else { [0.0; 2] }),
        ];
        for (k, (fd_f, f, g)) in cases.iter().enumerate() {
            if k == 2 && rad >= 0.99 { continue; }
            // keep the finite-difference stencil off the switching surfaces
            if (rad - p.r0).abs() < 1e-3 || (rad - p.r).abs() < 1e-3 { continue; }
            let ad = ad_grad(fd_f, q);
            let fd = fd_grad(f, q, 1e-5);
            let scale = 1.0 + g[0].abs() + g[1].abs();
            for c in 0..2 {
                prop_assert!((ad[c] - g[c]).abs() <= 1e-12 * scale, "AD {:?} vs hand {:?}", ad, g);
                prop_assert!((fd[c] - g[c]).abs() <= 1e-6 * scale, "FD {:?} vs hand {:?}", fd, g);
            }
        }
    }

    /// φ' against AD of φ, for both shapes.
    #[test]
    fn dphi_matches_ad(shape in shapes(), s in 0.0..20.0f64) {
        let ad = shape.phi(L1::new(s, 1.0)).eps;
        assert_relative_eq!(shape.dphi(s), ad, max_relative = 1e-12, epsilon = 1e-300);
        // φ⁻¹ inverts φ
        let x = shape.phi(s);
        assert_relative_eq!(shape.phi(shape.phi_inv(x)), x, max_relative = 1e-10, epsilon = 1e-14);
    }
}

/// Property 1 (ii), 2 (ii), 3 (ii): the potentials blow up where the paper says.
#[test]
fn potentials_unbounded() {
    for shape in [Shape::Paper, Shape::Smooth { m: 3 }] {
        let p = pot(shape);
        assert!(p.target(0, [1e4, 0.0]) > 1e12);
        assert!(p.collision(0, 1, [1e-100, 0.0]) > 1e4);
        assert!(p.barrier(0, 1, [1.0 - 1e-15, 0.0]) > 0.15);
        assert!(p.barrier(0, 1, [1.0 - 1e-15, 0.0]).is_finite());
    }
}

/// d^k/ds^k of P along a ray, by nested duals (k ≤ 3).
fn ray_derivatives<F: Fn([corral::scalar::L3; 2]) -> corral::scalar::L3>(f: F, dir: [f64; 2], rad: f64) -> [f64; 4] {
    use corral::scalar::{L2, L3};
    let s = L3::new(L2::new(L1::new(rad, 1.0), L1::new(1.0, 0.0)), L2::new(L1::new(1.0, 0.0), L1::new(0.0, 0.0)));
    let v = f([s * dir[0], s * dir[1]]);
    [v.re.re.re, v.re.re.eps, v.re.eps.eps, v.eps.eps.eps]
}

/// Smooth potentials are C^m across the switching surfaces (derivatives up to order m → 0
/// at the surface from outside); the paper's are C¹ only (the second derivative jumps).
#[test]
fn smoothness_at_switching_surfaces() {
    let dir = [0.6, 0.8];
    let eps = 1e-8;
    let smooth = pot(Shape::Smooth { m: 3 });
    let paper = pot(Shape::Paper);
    // target: outside means rad > r0
    let ds = ray_derivatives(|q| smooth.target(0, q), dir, smooth.r0 + eps);
    for (k, d) in ds.iter().enumerate() {
        assert!(d.abs() < 1e-4, "smooth target derivative {k} = {d}");
    }
    let dp = ray_derivatives(|q| paper.target(0, q), dir, paper.r0 + eps);
    assert!(dp[1].abs() < 1e-4, "paper target is C¹");
    assert!(dp[2] > 1.0, "paper target's 2nd derivative jumps: {}", dp[2]);
    // collision: inside means rad < r
    let ds = ray_derivatives(|q| smooth.collision(0, 1, q), dir, smooth.r - eps);
    for (k, d) in ds.iter().enumerate() {
        assert!(d.abs() < 1e-4, "smooth collision derivative {k} = {d}");
    }
    let dp = ray_derivatives(|q| paper.collision(0, 1, q), dir, paper.r - eps);
    assert!(dp[2] > 1.0, "paper collision's 2nd derivative jumps: {}", dp[2]);
    let _ = f64::c(0.0);
}

proptest! {
    #![proptest_config(crate::common::cases(256))]

    /// g = ∂U/∂q by AD of U, and the pair terms of Σ_i g_i cancel, eqs. (20)–(21).
    #[test]
    fn gradient_of_u_and_pair_cancellation(seed in 0u64..10_000, n in 1usize..7, sensed in any::<bool>(), smooth in any::<bool>()) {
        let pos = common::formation(seed, n, [0.0, 3.0], 1e-3);
        let s = common::generated("integrator-chain-lip", 2, &pos, if smooth { "smooth" } else { "paper" }, if sensed { "sensed" } else { "neighbors" });
        let sys = &s.system;
        let mut rng = corral::certify::sampling::SplitMix::stream(seed, 0x90);
        let mut x = s.initial.x.clone();
        for q in x.iter_mut().step_by(2) {
            q[0] += rng.range(-0.05, 0.05);
            q[1] += rng.range(-0.05, 0.05);
        }
        if corral::io::state::check_domain(sys, &corral::Point { t: 0.0, x: x.clone(), th: s.initial.th.clone() }).is_err() {
            return Ok(());
        }
        let inter = sys.interactions(&x);
        let y0 = [0.3, 0.4];
        let g = field::gradient(sys, &inter, &x, y0);
        let u_scale = 1.0 + g.iter().map(|v| v[0].abs() + v[1].abs()).sum::<f64>();
        for i in 0..n {
            for c in 0..2 {
                let mut xd: Vec<[L1; 2]> = x.iter().map(|q| [L1::from_re(q[0]), L1::from_re(q[1])]).collect();
                xd[i * 2][c].eps = 1.0;
                let u = field::potential(sys, &inter, &xd, [L1::from_re(y0[0]), L1::from_re(y0[1])]).total();
                prop_assert!((u.eps - g[i][c]).abs() <= 1e-11 * u_scale);
            }
        }
        // (20)–(21): Σ_i g_i = Σ_i ∇P_{i,0}
        let mut sum = [0.0; 2];
        let mut sum_t = [0.0; 2];
        for i in 0..n {
            let t = sys.pot.target_grad(0, [x[2 * i][0] - y0[0], x[2 * i][1] - y0[1]]);
            for c in 0..2 { sum[c] += g[i][c]; sum_t[c] += t[c]; }
        }
        for c in 0..2 {
            prop_assert!((sum[c] - sum_t[c]).abs() <= 1e-12 * u_scale);
        }
    }
}

proptest! {
    #![proptest_config(common::cases(256))]
    /// The proved bounds of docs/maths.md §5 lie on the safe side of the floating-point ones
    /// (below for the separation, above for the neighbour distance) and within 1e-10 relative of
    /// them; the upper bound on φ⁻¹ is one: φ of it is at least x in interval arithmetic.
    #[test]
    fn the_proved_bounds_from_v0_are_on_the_safe_side(shape in shapes(), c in 1e-6f64..1e4) {
        let p = pot(shape);
        let (sep, sep_f) = (p.proved_min_separation_bound(c), p.min_separation_bound(c));
        prop_assert!(sep <= sep_f && sep >= sep_f * (1.0 - 1e-10), "{sep:e} against {sep_f:e}");
        let (nb, nb_f) = (p.proved_max_neighbor_distance_bound(c), p.max_neighbor_distance_bound(c));
        prop_assert!(nb >= nb_f.min(p.big_r) && nb <= nb_f * (1.0 + 1e-10) && nb <= p.big_r, "{nb:e} against {nb_f:e}");
        let x = c / 3.0;
        let s = shape.phi_inv_above(x);
        prop_assert!(shape.phi(corral::scalar::Interval::point(s)).lo >= x);
        prop_assert!(s <= shape.phi_inv(x) * (1.0 + 1e-10) + 1e-300);
    }
}

#[test]
fn an_undefined_v0_bounds_nothing() {
    for shape in [Shape::Paper, Shape::Smooth { m: 3 }] {
        let p = pot(shape);
        assert_eq!(p.proved_min_separation_bound(f64::NAN), 0.0);
        assert_eq!(p.proved_max_neighbor_distance_bound(f64::NAN), p.big_r);
        assert_eq!(p.proved_min_separation_bound(f64::INFINITY), 0.0);
        // below 0, as at 0: the separation r, the neighbour distance near 0 (e⁰'s
        // enclosure is a few ulps wide, so its square root is about 1e-8)
        assert_eq!(p.proved_max_neighbor_distance_bound(-1.0), p.proved_max_neighbor_distance_bound(0.0));
        assert!(p.proved_max_neighbor_distance_bound(0.0) < 1e-7);
        assert_eq!(p.proved_min_separation_bound(-1.0), p.proved_min_separation_bound(0.0));
        assert!(p.proved_min_separation_bound(0.0) <= p.r && p.proved_min_separation_bound(0.0) > 0.999 * p.r);
    }
}
