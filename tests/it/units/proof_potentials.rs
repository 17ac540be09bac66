//! `corral::proof::potentials`, tested from outside the library (moved from its source file: the
//! library is compiled once for the tests).

use corral::potential::Shape;
use corral::proof::potentials::*;
use corral::scalar::Interval;

#[test]
fn psi_is_phi_prime_over_s_to_the_k_by_automatic_differentiation() {
    use corral::scalar::L1;
    for shape in [Shape::Paper, Shape::Smooth { m: 2 }, Shape::Smooth { m: 3 }, Shape::Smooth { m: 5 }] {
        for k in 0..=400 {
            let s = 1e-3 * 1.05f64.powi(k);
            // φ' by AD of src/potential.rs's φ
            let d = shape.phi(L1::new(s, 1.0)).eps;
            let (p, order) = psi(shape, Interval::point(s));
            let want = Interval::point(s).powi(order) * p;
            let slack = 1e-13 * d.abs();
            assert!(
                want.lo - slack <= d && d <= want.hi + slack,
                "{shape:?} at s = {s}: AD {d} against s^k ψ {want:?}"
            );
            // and src/potential.rs's closed form φ' agrees
            assert!((shape.dphi(s) - d).abs() <= 1e-13 * d.abs(), "{shape:?} at s = {s}");
        }
    }
}
