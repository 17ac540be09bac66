//! `corral::scalar`: corral's own dual numbers against num-dual's, the interval elementary
//! functions against 30-digit references and sampled points, and the sound selection of a
//! branch over an interval.

use corral::potential::{Potentials, Shape};
use corral::scalar::{self, transcendental, Branch, Interval, Scalar, I1, I2, L1, L2};
use num_dual::{Dual as NDual, Dual64, DualNum};
use proptest::prelude::*;

type N2 = NDual<Dual64>;

/// x seeded twice along 1: the parts are f, f', f', f''.
fn ours(x: f64) -> L2 {
    L2::new(L1::new(x, 1.0), L1::new(1.0, 0.0))
}
fn theirs(x: f64) -> N2 {
    N2::new(Dual64::new(x, 1.0), Dual64::new(1.0, 0.0))
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-13 * (1.0 + a.abs().max(b.abs())) || (a.is_nan() && b.is_nan())
}

macro_rules! agree {
    ($x:expr, $name:expr, |$v:ident| $body:expr) => {{
        let a = (|$v: L2| $body)(ours($x));
        let b = (|$v: N2| $body)(theirs($x));
        let (pa, pb) = ([a.re.re, a.re.eps, a.eps.re, a.eps.eps], [b.re.re, b.re.eps, b.eps.re, b.eps.eps]);
        for k in 0..4 {
            assert!(close(pa[k], pb[k]), "{} at {}: part {k}: corral {:?} num-dual {:?}", $name, $x, pa, pb);
        }
    }};
}

#[test]
fn corral_duals_agree_with_num_dual_to_second_order() {
    for k in 0..60 {
        let x = 0.05 + 0.137 * k as f64;
        agree!(x, "recip", |v| v.recip());
        agree!(x, "powi 3", |v| v.powi(3));
        agree!(x, "powi -2", |v| v.powi(-2));
        agree!(x, "powf 2.5", |v| v.powf(2.5));
        agree!(x, "sqrt", |v| v.sqrt());
        agree!(x, "exp", |v| v.exp());
        agree!(x, "ln", |v| v.ln());
        agree!(x, "sin", |v| v.sin());
        agree!(x, "cos", |v| v.cos());
        agree!(x, "tan", |v| v.tan());
        agree!(x, "tanh", |v| v.tanh());
        agree!(x, "sinh", |v| v.sinh());
        agree!(x, "cosh", |v| v.cosh());
        agree!(x, "atan", |v| v.atan());
        agree!(x, "quotient", |v| (v * v + 1.0).ln() / (v + 2.0) - v * 3.0);
    }
}

/// (function, argument, value to 30 digits) by mpmath at the double's exact value.
// 3.14159 is an argument near π on purpose (the reduction's hard case)
#[allow(clippy::approx_constant)]
const REFERENCES: [(&str, f64, &str); 31] = [
    ("sin", 1.0, "0.84147098480789650665250232163"),
    ("sin", -2.5, "-0.598472144103956494051854702186"),
    ("sin", 100.0, "-0.50636564110975879365655761046"),
    ("sin", 1e6, "-0.349993502171292952117652486781"),
    ("sin", 3.14159, "0.00000265358979335273007741978507937"),
    ("sin", 1e-8, "0.0000000100000000000000000425589416346"),
    ("sin", 40.0, "0.745113160479348786987709402636"),
    ("cos", 1.0, "0.540302305868139717400936607443"),
    ("cos", -2.5, "-0.801143615546933714833502790467"),
    ("cos", 100.0, "0.862318872287683934101938513951"),
    ("cos", 1e6, "0.936752127533144786938532535075"),
    ("cos", 3.14159, "-0.999999999996479230604300909734"),
    ("cos", 40.0, "-0.666938061652261844384092781934"),
    ("tan", 1.0, "1.55740772465490223050697480746"),
    ("tan", -2.5, "0.747022297238660279355352687825"),
    ("tan", 40.0, "-1.11721493092389596815924140809"),
    ("tanh", 1.0, "0.761594155955764888119458282605"),
    ("tanh", -2.5, "-0.986614298151430288881276039237"),
    ("tanh", 1e-8, "0.00000000999999999999999987589227496795"),
    ("sinh", 1.0, "1.1752011936438014568823818506"),
    ("sinh", -2.5, "-6.05020448103978732145032363835"),
    ("sinh", 40.0, "117692633418509992.703949955375"),
    ("cosh", 1.0, "1.54308063481524377847790562076"),
    ("cosh", -2.5, "6.13228947966368611661985231282"),
    ("cosh", 40.0, "117692633418509992.703949955375"),
    ("atan", 1.0, "0.78539816339744830961566084582"),
    ("atan", -2.5, "-1.19028994968253173292773377483"),
    ("atan", 100.0, "1.56079666010823138102498157543"),
    ("atan", 1e6, "1.57079532679489661956465502497"),
    ("atan", 3.14159, "1.26262701154934352036079676108"),
    ("atan", 1e-8, "0.00000000999999999999999987589227496795"),
];

fn apply(name: &str, x: Interval) -> Interval {
    match name {
        "sin" => x.sin(),
        "cos" => x.cos(),
        "tan" => Scalar::tan(x),
        "tanh" => x.tanh(),
        "sinh" => x.sinh(),
        "cosh" => x.cosh(),
        "atan" => x.atan(),
        _ => unreachable!(),
    }
}

#[test]
fn elementary_enclosures_contain_30_digit_references_and_are_narrow() {
    for (name, x, v) in REFERENCES {
        let e = apply(name, Interval::point(x));
        let r: f64 = v.parse().unwrap();
        // the parsed reference is within half an ulp of the exact value: allow that ulp
        assert!(e.lo <= r.next_up() && r.next_down() <= e.hi, "{name}({x}) = {v} not in {e:?}");
        // narrow: the reduction modulo π/2 costs about an ulp of π per multiple of π/2, which
        // tan = sin/cos amplifies by its derivative 1 + tan² (and the quotient's two widths)
        let amplify = if name == "tan" { 4.0 * (1.0 + r * r) } else { 1.0 };
        // the hyperbolic functions inherit exp's 1e-13 relative (units/interval.rs)
        let rel = if name.ends_with('h') { 1e-13 } else { 1e-14 };
        let allowed = 1e-15 * x.abs().max(1.0) * amplify + rel * r.abs();
        assert!(e.width() <= allowed, "{name}({x}) too wide: {e:?} ({} > {allowed})", e.width());
    }
    // π/2 sits strictly inside its enclosure (FRAC_PI_2 = 1.57079632679489655799…)
    let h = transcendental::half_pi();
    assert!(h.lo == std::f64::consts::FRAC_PI_2 && h.lo < h.hi);
}

fn platform(name: &str, x: f64) -> f64 {
    match name {
        "sin" => x.sin(),
        "cos" => x.cos(),
        "tan" => x.tan(),
        "tanh" => x.tanh(),
        "sinh" => x.sinh(),
        "cosh" => x.cosh(),
        _ => x.atan(),
    }
}

proptest! {
    /// Every function over an interval contains the platform's value at 11 points of it
    /// (ends included), within the platform's own ulp; extrema inside are covered.
    #[test]
    fn interval_functions_contain_their_values_at_sampled_points(lo in -12.0f64..12.0, w in 0.0f64..4.0) {
        let x = Interval::new(lo, lo + w);
        for name in ["sin", "cos", "tan", "tanh", "sinh", "cosh", "atan"] {
            let e = apply(name, x);
            for k in 0..=10 {
                let p = (lo + w * k as f64 / 10.0).min(x.hi);
                let v = platform(name, p);
                let slack = 2.0 * f64::EPSILON * v.abs();
                prop_assert!(e.lo - slack <= v && v <= e.hi + slack, "{name} over {x:?} at {p}: {v} not in {e:?}");
            }
        }
        // powers: x^2.5 and x^-3 over a positive interval
        let y = Interval::new(lo.abs() + 0.1, lo.abs() + 0.1 + w);
        for k in 0..=10 {
            let p = (y.lo + w * k as f64 / 10.0).min(y.hi);
            let v = p.powf(2.5);
            prop_assert!(y.powf(2.5).lo - 4.0 * f64::EPSILON * v <= v && v <= y.powf(2.5).hi + 4.0 * f64::EPSILON * v);
            let v = p.powi(-3);
            let e = Scalar::powi(y, -3);
            prop_assert!(e.lo - 4.0 * f64::EPSILON * v <= v && v <= e.hi + 4.0 * f64::EPSILON * v);
        }
    }

    /// A dual over an interval encloses the dual over f64 at every sampled point: value,
    /// first and second derivatives of a composite of every operation.
    #[test]
    fn interval_duals_contain_the_derivatives_at_every_point(lo in 0.2f64..3.0, w in 0.0f64..0.5) {
        fn f<D: Scalar>(v: D) -> D {
            (v * v + 1.0).ln() * v.sin() / (v.cosh() + v.sqrt()) + v.atan().powi(3) - v.tanh() * v.exp().recip()
        }
        let x = Interval::new(lo, lo + w);
        let e: I2 = f(I2::new(I1::new(x, Interval::ONE), I1::new(Interval::ONE, Interval::ZERO)));
        for k in 0..=10 {
            let p = (lo + w * k as f64 / 10.0).min(x.hi);
            let a: L2 = f(ours(p));
            for (part, (enc, val)) in [(e.re.re, a.re.re), (e.re.eps, a.re.eps), (e.eps.eps, a.eps.eps)].into_iter().enumerate() {
                let slack = 1e-13 * (1.0 + val.abs());
                prop_assert!(enc.lo - slack <= val && val <= enc.hi + slack, "part {part} at {p}: {val} not in {enc:?}");
            }
        }
    }
}

fn potentials(shape: Shape) -> Potentials {
    Potentials {
        shape,
        c_target: corral::gains::PerAgent::shared(vec![0.7]),
        c_collision: corral::gains::PairGains::Shared(0.3),
        c_barrier: corral::gains::PairGains::Shared(0.05),
        r0: 1.0,
        r: 0.4,
        big_r: 2.0,
    }
}

#[test]
fn a_potential_across_its_switching_surface_is_the_hull_of_both_sides() {
    // agent positions q − q_0 with |q − q_0| from 0.9 to 1.1: the box straddles ∂Ω (r_0 = 1)
    let d = [Interval::new(0.9, 1.1), Interval::ZERO];
    for shape in [Shape::Paper, Shape::Smooth { m: 3 }] {
        let pot = potentials(shape);
        assert_eq!(d[0].is_le(1.0), Branch::Both);
        let v = pot.target_with(0.7, d);
        // 0 inside, and the value at the outer end
        let outer = pot.target_with(0.7, [1.1, 0.0]);
        assert!(v.contains(0.0) && v.contains(outer), "{shape:?}: {v:?} against 0 and {outer}");
        // second derivatives along x: the paper's shape is C¹ across ∂Ω, so they are unknown;
        // φ_3 is C³, so they are enclosed and contain both sides' values
        let seeded = [I2::new(I1::new(d[0], Interval::ONE), I1::new(Interval::ONE, Interval::ZERO)), I2::from(0.0)];
        let h = pot.target_with(0.7, seeded).eps.eps;
        let at = |x: f64| pot.target_with(0.7, [L2::new(L1::new(x, 1.0), L1::new(1.0, 0.0)), L2::from(0.0)]).eps.eps;
        match shape {
            Shape::Paper => assert_eq!(h, Interval::ENTIRE, "C¹ only: no second derivative on the box"),
            _ => assert!(h.is_finite() && h.contains(at(0.95)) && h.contains(at(1.05)), "{h:?}"),
        }
        // a point is on one side: the f64 evaluation never takes a hull
        assert_eq!(1.05f64.is_le(1.0), Branch::No);
    }
}

#[test]
fn min_max_abs_over_intervals_are_sound_and_at_points_pick_a_side() {
    let (x, y) = (Interval::new(-1.0, 2.0), Interval::new(0.5, 1.0));
    assert_eq!(scalar::min(x, y), Interval::new(-1.0, 2.0).hull(y));
    assert_eq!(scalar::abs(x), Interval::new(0.0, 2.0));
    assert_eq!(scalar::max(3.0, 2.0), 3.0);
    assert_eq!(scalar::min(3.0, 2.0), 2.0);
    // |x| across 0 has no derivative on the box: a seeded dual's ε part is unknown
    let d = scalar::abs(I1::new(x, Interval::ONE));
    assert_eq!(d.re, Interval::new(0.0, 2.0));
    assert_eq!(d.eps, Interval::ENTIRE);
    // a derivative the function has is kept: on [0.5, 1], |x|' = 1
    assert_eq!(scalar::abs(I1::new(y, Interval::ONE)).eps, Interval::ONE);
}

fn total<D: Scalar>(a: [D; 3]) -> D {
    a.into_iter().sum()
}

/// Lane k of a `Multi` is the ε part of the `Dual<f64>` seeded with direction k, bit for
/// bit, through every elementary function and operation (what makes the controller's
/// products in lanes equal to the products one at a time).
#[test]
fn multi_lanes_are_bit_for_bit_duals_seeded_one_direction_each() {
    use corral::scalar::{Multi, LANES};
    let dirs: [f64; LANES] = std::array::from_fn(|k| (k as f64 * 0.77 - 2.1) * if k == 3 { 0.0 } else { 1.0 });
    let (mut checked, mut finite) = (0, 0);
    macro_rules! same {
        ($x:expr, $name:expr, |$v:ident| $body:expr) => {{
            let m = (|$v: Multi| $body)(Multi::new($x, dirs));
            for (k, &d) in dirs.iter().enumerate() {
                let a = (|$v: L1| $body)(L1::new($x, d));
                let bits = |v: f64| if v.is_nan() { u64::MAX } else { v.to_bits() };
                assert_eq!(bits(m.re), bits(a.re), "{} at {}: value", $name, $x);
                assert_eq!(bits(m.eps[k]), bits(a.eps), "{} at {}: lane {k}", $name, $x);
                checked += 1;
                finite += usize::from(a.eps.is_finite());
            }
        }};
    }
    for j in 0..80 {
        let x = -4.0 + 0.1037 * j as f64;
        same!(x, "recip", |v| v.recip());
        same!(x, "powi 3", |v| v.powi(3));
        same!(x, "powi -2", |v| v.powi(-2));
        same!(x, "powf 2.5", |v| v.abs().powf(2.5));
        same!(x, "powd", |v| (v * v + 1.0).powd(v * 0.3));
        same!(x, "sqrt", |v| (v * v + 0.5).sqrt());
        same!(x, "exp", |v| v.exp());
        same!(x, "ln", |v| (v * v + 0.1).ln());
        same!(x, "sin cos", |v| v.sin() * v.cos() + v.sin_cos().0);
        same!(x, "tan", |v| v.tan());
        same!(x, "tanh sinh cosh", |v| v.tanh() + v.sinh() * v.cosh());
        same!(x, "atan", |v| v.atan());
        same!(x, "abs", |v| v.abs());
        same!(x, "arithmetic", |v| {
            let mut w = (v * 3.0 - 1.0) / (v * v + 2.0) + v / 7.0 - (-v);
            w += v;
            w *= 0.5;
            w -= 1.25;
            w /= v + 9.0;
            total([w, v, w * v])
        });
        same!(x, "select", |v| scalar::max(v, v * v - 1.0) + scalar::min(v, -v + 0.3));
    }
    assert!(finite > checked * 9 / 10, "{finite} of {checked} finite");
    // the parts beyond a function's smoothness are unknown, lane by lane
    let s = Multi::new(0.4, dirs).smooth_to(0);
    assert!(s.re == 0.4 && s.eps.iter().all(|e| e.is_nan()));
    assert!(Multi::from_re(0.0).is_exact_zero() && !Multi::new(0.0, dirs).is_exact_zero());
}
