//! Plant models written as expressions (`model = "expr"`, src/models/expr/): the language
//! against a direct evaluation, its derivatives against finite differences, expression
//! copies of the compiled models against them, and the identity (17) on a model no
//! compiled one covers (scenarios/hovercraft.toml).

use crate::common::{as_expr, distance_to_switching, formation, generated, hovercraft, rel, shipped, state};
use corral::lyapunov::{self, Evaluation};
use corral::models::expr::parse;
use corral::scalar::{L1, L2};
use corral::scenario::{Overrides, Scenario};
use corral::{Dynamics, Scalar};
use proptest::prelude::*;

/// A random expression of x1, y1, x2, y2 as a tree the test evaluates itself (with std's
/// f64 functions), and writes out as text for corral's parser. Every function is applied
/// where it is defined, smooth and bounded: ln and sqrt of 1 + a², a division by
/// 2 + sin(b), exp, sinh and cosh of tanh(a), integer powers of cosh(tanh(a)) ∈ [1, 1.55].
#[derive(Debug, Clone)]
enum T {
    Var(usize),
    Num(f64),
    Add(Box<T>, Box<T>),
    Sub(Box<T>, Box<T>),
    Mul(Box<T>, Box<T>),
    Div(Box<T>, Box<T>),
    Neg(Box<T>),
    Pow(Box<T>, i32),
    F(&'static str, Box<T>),
}

const NAMES: [&str; 4] = ["x1", "y1", "x2", "y2"];

impl T {
    fn text(&self) -> String {
        match self {
            T::Var(v) => NAMES[*v].into(),
            T::Num(c) => format!("{c:?}"),
            T::Add(a, b) => format!("({} + {})", a.text(), b.text()),
            T::Sub(a, b) => format!("({} - {})", a.text(), b.text()),
            T::Mul(a, b) => format!("{} * {}", a.text(), b.text()),
            T::Div(a, b) => format!("{} / (2 + sin({}))", a.text(), b.text()),
            T::Neg(a) => format!("-{}", a.text()),
            T::Pow(a, n) => format!("cosh(tanh({}))^{n}", a.text()),
            T::F(f @ ("ln" | "sqrt"), a) => format!("{f}(1 + ({})^2)", a.text()),
            T::F(f @ ("exp" | "sinh" | "cosh"), a) => format!("{f}(tanh({}))", a.text()),
            T::F(f, a) => format!("{f}({})", a.text()),
        }
    }
    fn eval(&self, q: &[f64; 4]) -> f64 {
        match self {
            T::Var(v) => q[*v],
            T::Num(c) => *c,
            T::Add(a, b) => a.eval(q) + b.eval(q),
            T::Sub(a, b) => a.eval(q) - b.eval(q),
            T::Mul(a, b) => a.eval(q) * b.eval(q),
            T::Div(a, b) => a.eval(q) / (2.0 + b.eval(q).sin()),
            T::Neg(a) => -a.eval(q),
            T::Pow(a, n) => a.eval(q).tanh().cosh().powi(*n),
            T::F(f, a) => {
                let v = a.eval(q);
                match *f {
                    "sin" => v.sin(),
                    "cos" => v.cos(),
                    "tanh" => v.tanh(),
                    "atan" => v.atan(),
                    "exp" => v.tanh().exp(),
                    "sinh" => v.tanh().sinh(),
                    "cosh" => v.tanh().cosh(),
                    "ln" => (1.0 + v * v).ln(),
                    "sqrt" => (1.0 + v * v).sqrt(),
                    _ => unreachable!(),
                }
            }
        }
    }
}

fn tree() -> impl Strategy<Value = T> {
    let leaf = prop_oneof![(0usize..4).prop_map(T::Var), (-2.0f64..2.0).prop_map(|c| T::Num((c * 8.0).round() / 8.0))];
    leaf.prop_recursive(4, 24, 2, |inner| {
        prop_oneof![
            (inner.clone(), inner.clone()).prop_map(|(a, b)| T::Add(Box::new(a), Box::new(b))),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| T::Sub(Box::new(a), Box::new(b))),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| T::Mul(Box::new(a), Box::new(b))),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| T::Div(Box::new(a), Box::new(b))),
            inner.clone().prop_map(|a| T::Neg(Box::new(a))),
            (inner.clone(), -3i32..=4).prop_map(|(a, n)| T::Pow(Box::new(a), n)),
            (inner, prop::sample::select(vec!["sin", "cos", "tanh", "atan", "exp", "sinh", "cosh", "ln", "sqrt"]))
                .prop_map(|(a, f)| T::F(f, Box::new(a))),
        ]
    })
}

fn planar(q: &[f64; 4]) -> [[f64; 2]; 2] {
    [[q[0], q[1]], [q[2], q[3]]]
}

proptest! {
    #![proptest_config(crate::common::cases(256))]

    /// Parsing the text and evaluating it gives the value the tree gives, and the first
    /// and second directional derivatives by nested duals agree with central finite
    /// differences of the parsed expression.
    #[test]
    fn expressions_round_trip_and_differentiate(t in tree(), q in prop::array::uniform4(-2.0f64..2.0), d in prop::array::uniform4(-1.0f64..1.0)) {
        let src = t.text();
        let e = parse::parse(&src, 2).map_err(|e| TestCaseError::fail(format!("{src}: {e:?}")))?.expr;
        let direct = t.eval(&q);
        let parsed = e.eval(&planar(&q));
        // the parser folds constants and turns a/c into a·(1/c): a few roundings apart
        prop_assert!((parsed - direct).abs() <= 1e-12 * (1.0 + direct.abs()), "{src}: {parsed} vs {direct}");

        let at = |s: f64| -> [f64; 4] { std::array::from_fn(|i| q[i] + s * d[i]) };
        let f = |s: f64| e.eval(&planar(&at(s)));
        // first derivative: L1 seeded along d
        let seeded: [[L1; 2]; 2] = std::array::from_fn(|a| std::array::from_fn(|c| L1::new(q[2 * a + c], d[2 * a + c])));
        let d1 = e.eval(&seeded).eps;
        let h = 1e-4;
        let fd1 = (f(-2.0 * h) - 8.0 * f(-h) + 8.0 * f(h) - f(2.0 * h)) / (12.0 * h);
        prop_assert!((d1 - fd1).abs() <= 1e-6 * (1.0 + d1.abs()), "{src}: d/ds {d1} vs FD {fd1}");
        // second derivative: L2 seeded along d at both levels
        let seed2 = |v: f64, dv: f64| -> L2 { L2::new(L1::new(v, dv), L1::new(dv, 0.0)) };
        let seeded2: [[L2; 2]; 2] = std::array::from_fn(|a| std::array::from_fn(|c| seed2(q[2 * a + c], d[2 * a + c])));
        let d2 = e.eval(&seeded2).eps.eps;
        let fd2 = (f(h) - 2.0 * f(0.0) + f(-h)) / (h * h);
        prop_assert!((d2 - fd2).abs() <= 1e-4 * (1.0 + d2.abs()), "{src}: d²/ds² {d2} vs FD {fd2}");
    }

    /// Expression copies of the compiled models (integrator chains of order 1..4 and the
    /// vessel) give u, θ̂̇, V, V̇ and (17) of the compiled ones to 1e-12 relative at random
    /// admissible states, and keep their matched levels (hence their footprint).
    #[test]
    fn expression_copies_equal_the_compiled_models(seed in 0u64..1_000_000, m in 1usize..=4, n in 1usize..=5, vessel in any::<bool>(), sensed in any::<bool>()) {
        let (model, m) = if vessel { ("vessel", 3) } else { ("integrator-chain-lip", m) };
        let s = generated(model, m, &formation(seed, n, [0.0, 0.0], 0.02), "smooth", if sensed { "sensed" } else { "neighbors" });
        let e = as_expr(&s);
        for k in 1..=m {
            prop_assert_eq!(s.system.model.phi_vanishes(k), e.system.model.phi_vanishes(k));
        }
        // a draw the sampler refuses is rejected, not passed: proptest fails the test if
        // too many are, so every counted case evaluated a state
        let pt = state(&s, seed).ok_or_else(|| TestCaseError::reject("no admissible state"))?;
        agree(&lyapunov::evaluate(&s.system, &pt), &lyapunov::evaluate(&e.system, &pt))?;
    }

    /// The identity (17) on the hovercraft (uncertainty at both orders, G_2 depending on
    /// q_2) holds to 1e-10 of its scale at random admissible states, N = 1..6, both
    /// collision-pair options, both potentials (the paper's away from their switching
    /// surfaces).
    #[test]
    fn identity_holds_on_the_hovercraft(seed in 0u64..1_000_000, n in 1usize..=6, sensed in any::<bool>(), smooth in any::<bool>()) {
        let s = hovercraft_with(&formation(seed, n, [4.5, 2.0], 0.02), smooth, sensed);
        let pt = state(&s, seed).ok_or_else(|| TestCaseError::reject("no admissible state"))?;
        prop_assume!(smooth || distance_to_switching(&s, &pt) > 1e-3);
        let ev = lyapunov::evaluate(&s.system, &pt);
        prop_assert!(ev.v_dot.is_finite());
        prop_assert!(ev.identity_residual() <= 1e-10, "V̇ = {}, (17) = {}, residual {:.3e}", ev.v_dot, ev.v_dot_claimed, ev.identity_residual());
    }
}

/// scenarios/hovercraft.toml with other positions and options.
fn hovercraft_with(positions: &[[f64; 2]], smooth: bool, sensed: bool) -> Scenario {
    let mut raw = hovercraft().schema;
    raw.agents.positions = positions.iter().map(|p| p.to_vec()).collect();
    raw.agents.higher_states = None;
    raw.agents.theta_hat = None;
    raw.options.potentials = if smooth { "smooth" } else { "paper" }.into();
    raw.options.collision_pairs = if sensed { "sensed" } else { "neighbors" }.into();
    Scenario::from_schema(raw, &Overrides::default()).unwrap()
}

fn agree(a: &Evaluation, b: &Evaluation) -> Result<(), TestCaseError> {
    let mut worst = 0.0_f64;
    let mut vals = |x: f64, y: f64| worst = worst.max(rel(x, y));
    for (u, w) in a.control.u.iter().zip(&b.control.u) {
        vals(u[0], w[0]);
        vals(u[1], w[1]);
    }
    for (x, y) in a.control.theta_hat_dot.iter().zip(&b.control.theta_hat_dot) {
        vals(*x, *y);
    }
    vals(a.v, b.v);
    vals(a.v_dot, b.v_dot);
    vals(a.v_dot_claimed, b.v_dot_claimed);
    prop_assert!(worst <= 1e-12, "expression copy differs by {worst:.3e} relative");
    Ok(())
}

/// The shipped states of scenarios/states/ give the same evaluation for the shipped
/// scenarios and their expression copies (bit for bit here: the same operations).
#[test]
fn shipped_states_evaluate_alike() {
    for (name, state) in [
        ("paper", "paper-initial"),
        ("paper", "paper-moving"),
        ("vessel", "vessel-initial"),
        ("vessel", "vessel-moving"),
    ] {
        let s = shipped(name, None, None, None);
        let e = as_expr(&s);
        let file = corral::io::state::StateFile::load(std::path::Path::new(&format!("scenarios/states/{state}.json")))
            .unwrap();
        let pt = file.to_point(&s.system).unwrap();
        agree(&lyapunov::evaluate(&s.system, &pt), &lyapunov::evaluate(&e.system, &pt)).unwrap();
    }
}

/// The hovercraft's G_2 and Φ_2 are those its file states, evaluated over duals too.
#[test]
fn hovercraft_tables_are_the_stated_plant() {
    let s = hovercraft();
    let model = &s.system.model;
    assert_eq!((model.order(), model.n_params()), (2, 2));
    assert!(!model.phi_vanishes(1) && !model.phi_vanishes(2));
    let q = [[0.7, -1.1], [0.4, -0.9]];
    let g = model.gain(2, &q);
    let want = [[1.0, -0.4 * (-0.9f64).tanh()], [0.4 * 0.4f64.tanh(), 1.0]];
    for r in 0..2 {
        for c in 0..2 {
            assert!((g[r][c] - want[r][c]).abs() <= 1e-15, "G_2[{r}][{c}]");
        }
    }
    let mut cols = [[0.0; 2]; 2];
    model.phi(2, &q, &mut cols);
    let speed = (1.0f64 + 0.16 + 0.81).sqrt();
    assert!((cols[1][0] + speed * 0.4).abs() <= 1e-15 && (cols[1][1] - speed * 0.9).abs() <= 1e-15);
    assert_eq!(cols[0], [0.0, 0.0]);
    // ∂G_2[0][1]/∂y2 by a dual: −0.4 (1 − tanh²)
    let qd: [[L1; 2]; 2] = [[L1::from(0.7), L1::from(-1.1)], [L1::from(0.4), L1::new(-0.9, 1.0)]];
    let dg = model.gain(2, &qd)[0][1].eps;
    assert!((dg + 0.4 * (1.0 - (-0.9f64).tanh().powi(2))).abs() <= 1e-15);
    assert_eq!(L1::LEVEL, 1);
}

#[path = "../../examples/custom_model.rs"]
mod custom_model;

/// A model written in Rust (examples/custom_model.rs) reaches the checker: `certify` on
/// every claim through `Scenario::with_model`, a planted bug found on it, and its witness
/// replayed with the model (`replay_with`).
#[test]
fn a_model_written_in_rust_reaches_certify_and_replay() {
    custom_model::main();
}
