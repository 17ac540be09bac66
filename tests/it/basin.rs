//! The pieces of the basin proof (proofs/interval-arithmetic.md §4): the one-variable
//! curvatures F″ and F‴ of every term of U against AD of the potentials of
//! src/potential.rs, and the floating-point enclosures of matrix products (midpoint–radius)
//! against the interval products they replace.

use crate::common;

use corral::certify::sampling::SplitMix;
use corral::proof::{self, midrad, IMatrix, Interval};
use corral::scalar::{Scalar, L1, L2, L3};
use nalgebra::DMatrix;

/// x + ε₁ + ε₂ + ε₃: the third-order dual that carries f, f′, f″ and f‴ of x.
fn seed3(x: f64) -> L3 {
    L3::new(L2::new(L1::new(x, 1.0), L1::new(1.0, 0.0)), L2::new(L1::new(1.0, 0.0), L1::new(0.0, 0.0)))
}

#[test]
fn term_curvatures_are_the_second_and_third_derivatives_of_the_potentials() {
    // F(x) = U_t(√x, 0) for each term, by AD of the shared potentials (a pair counted
    // twice, as in U), against the closed forms over a point interval
    let mut checked = 0;
    for pot in ["smooth", "paper"] {
        let s = common::shipped("ring", None, Some(pot), Some("sensed"));
        let land = proof::landscape(&s.system);
        let p = &s.system.pot;
        let (ct, cc, cb) = (p.c_target.of(0)[0], p.c_collision.of(0, 1), p.c_barrier.of(0, 1));
        let mut rng = SplitMix(5);
        for k in 0..300 {
            let kind = k % 3;
            let len = match kind {
                0 => p.r0 * rng.range(1.01, 1.3),
                1 => p.r * rng.range(0.5, 0.99),
                _ => p.big_r * rng.range(0.2, 0.9),
            };
            let x = len * len;
            let f = |v: L3| {
                let q = [v.sqrt(), L3::c(0.0)];
                match kind {
                    0 => p.target_with(ct, q),
                    1 => p.collision_with(cc, q) * 2.0,
                    _ => p.barrier_with(cb, q) * 2.0,
                }
            };
            let y = f(seed3(x));
            let (f2, f3) = (y.re.eps.eps, y.eps.eps.eps);
            let (j, barrier) = match kind {
                0 => (None, false),
                1 => (Some(1), false),
                _ => (Some(1), true),
            };
            let (c2, c3) = land.term_curvatures(0, j, barrier, Interval::point(x)).unwrap();
            let tol = |v: f64| 1e-9 * (1.0 + v.abs());
            assert!(c2.lo - tol(f2) <= f2 && f2 <= c2.hi + tol(f2), "{pot} kind {kind} x {x}: F″ {f2} ∉ {c2:?}");
            let c3 = c3.expect("no switching surface at a point inside its side");
            assert!(c3.lo - tol(f3) <= f3 && f3 <= c3.hi + tol(f3), "{pot} kind {kind} x {x}: F‴ {f3} ∉ {c3:?}");
            assert!(c2.width() <= tol(f2) && c3.width() <= tol(f3), "{c2:?} {c3:?}");
            checked += 1;
        }
    }
    assert_eq!(checked, 600);
}

#[test]
fn term_curvatures_are_refused_or_hulled_across_a_switching_surface() {
    let smooth = common::shipped("ring", None, Some("smooth"), Some("sensed"));
    let paper = common::shipped("ring", None, Some("paper"), Some("sensed"));
    for (s, lipschitz) in [(&smooth, true), (&paper, false)] {
        let land = proof::landscape(&s.system);
        let r0 = s.system.pot.r0;
        // x straddles r_0²: F″ holds 0, F‴ exists only where φ″ is continuous at 0
        let x = Interval::new(r0 * r0 * 0.99, r0 * r0 * 1.01);
        let (f2, f3) = land.term_curvatures(0, None, false, x).unwrap();
        assert!(f2.contains(0.0));
        assert_eq!(f3.is_some(), lipschitz);
        // inside Ω the target term vanishes
        let (f2, f3) = land.term_curvatures(0, None, false, Interval::point(0.5 * r0 * r0)).unwrap();
        assert_eq!((f2, f3), (Interval::ZERO, Some(Interval::ZERO)));
    }
}

#[test]
fn the_midpoint_radius_congruence_encloses_the_interval_one() {
    // random interval matrices M and orthogonal-ish Q: QᵀMQ by floating-point products with
    // their error bound holds every entry of the interval product of point matrices drawn
    // from M, and is no more than a few ulps of the scale wider than the interval product
    let mut rng = SplitMix(17);
    for n in [2, 7, 31, 96] {
        let mid = DMatrix::from_fn(n, n, |_, _| rng.range(-3.0, 3.0));
        let sym = (&mid + mid.transpose()) * 0.5;
        let rad = 1e-9;
        let m = IMatrix { n, a: sym.iter().map(|&v| Interval::around(v, rad)).collect() };
        // IMatrix is row-major, DMatrix column-major: sym is symmetric, so the same
        let q = nalgebra::SymmetricEigen::new(sym.clone()).eigenvectors;
        let fast = midrad::congruence(&m, &q);
        for _ in 0..3 {
            let pick = DMatrix::from_fn(n, n, |i, j| sym[(i, j)] + rng.range(-rad, rad));
            // an enclosure of QᵀPQ for the point matrix P, entry by entry (40 entries at n = 96)
            let entries: Vec<(usize, usize)> = if n <= 31 {
                (0..n).flat_map(|i| (0..n).map(move |j| (i, j))).collect()
            } else {
                (0..40).map(|_| ((rng.next_u64() % n as u64) as usize, (rng.next_u64() % n as u64) as usize)).collect()
            };
            for &(i, j) in &entries {
                {
                    let mut acc = Interval::ZERO;
                    for k in 0..n {
                        for l in 0..n {
                            acc +=
                                Interval::point(q[(k, i)]) * Interval::point(pick[(k, l)]) * Interval::point(q[(l, j)]);
                        }
                    }
                    let f = fast.at(i, j);
                    assert!(f.lo <= acc.lo && acc.hi <= f.hi, "n {n} ({i}, {j}): {acc:?} ⊄ {f:?}");
                }
            }
        }
        // and not wide: the radius is ~n²·rad·max|Q|² plus rounding
        let widest = fast.a.iter().map(Interval::width).fold(0.0, f64::max);
        assert!(widest < 4.0 * (n * n) as f64 * rad + 1e-10, "n {n}: {widest:e}");
        // ‖QᵀQ − I‖ is bounded above by the floating-point bound
        let e = midrad::orthonormality_defect(&q);
        let exact = (q.transpose() * &q - DMatrix::identity(n, n)).abs().row_sum().max();
        assert!(e >= exact && e < 1e-10, "n {n}: {e:e} against {exact:e}");
    }
    // not finite: refused, not silently small
    let nan = IMatrix { n: 2, a: vec![Interval::ENTIRE; 4] };
    assert!(midrad::congruence(&nan, &DMatrix::identity(2, 2)).a.iter().all(|v| !v.is_finite()));
    assert!(midrad::orthonormality_defect(&DMatrix::from_element(2, 2, f64::NAN)).is_nan());
}
