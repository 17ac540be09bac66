//! `corral::scalar::interval`, tested from outside the library (moved from its source file: the
//! library is compiled once for the tests).

use corral::scalar::interval::*;

/// The exact rounding error of a·b and a + b (error-free transformations): the
/// interval must contain fl(op) + err, checked as lo − fl ≤ err ≤ hi − fl, where both
/// differences are exact (Sterbenz) for neighbouring doubles.
fn contains_exact(i: Interval, fl: f64, err: f64) -> bool {
    (i.lo - fl) <= err && err <= (i.hi - fl)
}

#[test]
fn products_and_sums_contain_the_exact_result() {
    let xs: [f64; 9] = [0.1, 1.0 / 3.0, -2.7, 1e-300, 3.0e300, 7.0, -0.0, 1e-310, 123456.789];
    for &a in &xs {
        for &b in &xs {
            let p = a * b;
            let e = a.mul_add(b, -p);
            if p.is_finite() && e.is_finite() {
                assert!(contains_exact(Interval::point(a) * Interval::point(b), p, e), "{a} × {b}");
            }
            let s = a + b;
            let bb = s - a;
            let e = (a - (s - bb)) + (b - bb);
            if s.is_finite() {
                assert!(contains_exact(Interval::point(a) + Interval::point(b), s, e), "{a} + {b}");
            }
        }
    }
}

#[test]
fn exp_and_ln_contain_high_precision_references() {
    // (argument, the function's value to 30 significant digits), per function with the
    // width allowed
    let exps = [
        (1.0, "2.71828182845904523536028747135"),
        (-1.0, "0.367879441171442321595523770161"),
        (-10.0, "4.53999297624848515355915155605e-5"),
        (20.0, "485165195.409790277969106830542"),
        (0.5, "1.64872127070012814684865078831"),
        (100.0, "2.68811714181613544841262555158e43"),
    ];
    let lns = [
        (2.0, "0.693147180559945309417232121458"),
        (10.0, "2.30258509299404568401799145468"),
        (0.5, "-0.693147180559945309417232121458"),
        (1e-10, "-23.0258509299404568401799145468"),
        (3.0, "1.09861228866810969139524523692"),
        (1.5, "0.405465108108164381978013115464"),
    ];
    let exp_width = |r: f64| 1e-13 * r;
    let ln_width = |r: f64| 64.0 * f64::EPSILON * r.abs().max(1.0);
    type Case<'a> = (&'a str, fn(f64) -> Interval, &'a [(f64, &'a str)], &'a dyn Fn(f64) -> f64);
    let cases: [Case; 2] = [("exp", exp_point, &exps, &exp_width), ("ln", ln_point, &lns, &ln_width)];
    for (name, f, table, width) in cases {
        for &(a, v) in table {
            let e = f(a);
            let r: f64 = v.parse().unwrap();
            assert!(e.contains(r), "{name}({a}) = {v} not in {e:?}");
            assert!(e.hi - e.lo <= width(r), "{name}({a}) too wide: {e:?}");
        }
    }
    // ln 2 sits strictly inside [LN_2, next_up(LN_2)] (the decimal expansion of LN_2
    // is 0.69314718055994528622676…)
    assert!(ln2().lo < ln2().hi && ln2().lo == std::f64::consts::LN_2);
}

#[test]
fn exp_and_ln_agree_with_the_platform_within_an_ulp() {
    let mut x = -50.0_f64;
    while x < 50.0 {
        let e = exp_point(x);
        let s = x.exp();
        assert!(e.lo.next_down() <= s && s <= e.hi.next_up(), "exp({x}): {e:?} vs {s}");
        let l = ln_point(x.abs() + 1e-3);
        let s = (x.abs() + 1e-3).ln();
        assert!(l.lo.next_down() <= s && s <= l.hi.next_up(), "ln: {l:?} vs {s}");
        x += 0.0731;
    }
}

#[test]
fn operations_contain_sampled_results() {
    // every op of intervals contains the op of points inside them (spot check of the
    // four corner rule and of the special cases)
    let a = Interval::new(-1.5, 2.25);
    let b = Interval::new(0.5, 3.0);
    for i in 0..=20 {
        for j in 0..=20 {
            let x = a.lo + (a.hi - a.lo) * i as f64 / 20.0;
            let y = b.lo + (b.hi - b.lo) * j as f64 / 20.0;
            assert!((a + b).contains(x + y) && (a - b).contains(x - y));
            assert!((a * b).contains(x * y) && (a / b).contains(x / y));
            assert!(a.sqr().contains(x * x) && a.powi(3).contains(x * x * x));
            assert!(b.ln().contains(y.ln()) && a.exp().contains(x.exp()) && b.sqrt().contains(y.sqrt()));
        }
    }
    assert_eq!(a / a, Interval::ENTIRE);
    assert_eq!(a.ln(), Interval::ENTIRE);
    assert!(a.sqr().lo == 0.0);
}
