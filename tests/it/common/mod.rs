//! The test harness: the reference problems every test file draws from, scenario builders
//! for generated problems, and the library's own sampler as the source of random states
//! and formations (tests have no generator of their own).
//!
//! Reference problems (each with known behaviour, used by several test files):
//! - `paper`: scenarios/paper.toml, the paper's example (24);
//! - `ring`: scenarios/ring.toml, sixteen agents with a spurious equilibrium;
//! - `vessel`: scenarios/vessel.toml, uncertainty at every order;
//! - `hovercraft`: scenarios/hovercraft.toml, an expression model (`model = "expr"`)
//!   with uncertainty at both orders and a G_2 that depends on q_2;
//! - `single_agent(m, potentials)`: one agent outside a static region, nothing but the
//!   target potential acts, so g and (17) have closed forms;
//! - `pair()`: two first-order neighbours in a static region whose closest approach solves
//!   a scalar equation (tests/it/equilibrium.rs);
//! - built families for properties and benchmarks: `generated` (any model, order and
//!   formation), `lattice(n)`, `ring_of(n)`.
//!
//! Every built problem is the paper scenario's schema changed field by field, so no
//! scenario text is written twice. Benchmarks include this file too.
#![allow(dead_code)]

use corral::certify::sampling::{self, Domain, SplitMix};
use corral::certify::{self, spec::PropertySpec, Certification, Property, RunSettings};
use corral::models::RawLevel;
use corral::region::{Axis, Sinusoid};
use corral::scenario::{GammaSpec, Overrides, PairGain, ParamList, RawRegion, RawScenario, Scenario};
use corral::Point;
use proptest::prelude::*;
use std::path::{Path, PathBuf};

/// The shipped scenario `scenarios/{name}.toml` with overrides (None keeps the file's).
pub fn shipped(name: &str, controller: Option<&str>, potentials: Option<&str>, pairs: Option<&str>) -> Scenario {
    let ov = Overrides {
        controller: controller.map(String::from),
        potentials: potentials.map(String::from),
        collision_pairs: pairs.map(String::from),
    };
    Scenario::load(Path::new(&format!("scenarios/{name}.toml")), &ov).expect("shipped scenario")
}

/// scenarios/paper.toml as shipped.
pub fn paper() -> Scenario {
    shipped("paper", None, None, None)
}

/// scenarios/ring.toml as shipped.
pub fn ring() -> Scenario {
    shipped("ring", None, None, None)
}

/// scenarios/vessel.toml as shipped.
pub fn vessel() -> Scenario {
    shipped("vessel", None, None, None)
}

/// scenarios/hovercraft.toml as shipped.
pub fn hovercraft() -> Scenario {
    shipped("hovercraft", None, None, None)
}

/// The same scenario with another controller (potentials and pairs kept).
pub fn with_controller(s: &Scenario, controller: &str) -> Scenario {
    s.with_options(&Overrides { controller: Some(controller.into()), ..Overrides::default() }).unwrap()
}

/// The schema every built problem starts from: scenarios/paper.toml's (the paper's model,
/// gains, options and simulation settings), changed field by field below.
pub fn base() -> RawScenario {
    RawScenario::parse(include_str!("../../../scenarios/paper.toml")).unwrap()
}

/// A static region (q_0 ≡ 0) of radius r_0.
fn static_region(raw: &mut RawScenario, r0: f64) {
    raw.region = RawRegion { radius: r0, x: Axis::default(), y: Axis::default() };
}

fn points(p: &[[f64; 2]]) -> Vec<Vec<f64>> {
    p.iter().map(|q| q.to_vec()).collect()
}

fn build(raw: RawScenario) -> Scenario {
    Scenario::from_schema(raw, &Overrides::default()).expect("a valid built scenario")
}

/// One agent of order m at (2.5, 0), outside a static region of radius 2: only the target
/// potential acts, so g_1 = C φ'(f)·q has a closed form and the continuity claim sees ∂Ω
/// only.
pub fn single_agent(m: usize, potentials: &str) -> Scenario {
    let mut raw = base();
    raw.name = "one".into();
    raw.dynamics.order = m as i64;
    raw.dynamics.theta = ParamList::Shared(vec![0.2; m]);
    static_region(&mut raw, 2.0);
    raw.agents.positions = points(&[[2.5, 0.0]]);
    raw.gains.kappa = ParamList::Shared(vec![1.0; m]);
    raw.gains.gamma = GammaSpec::Scalar(1.0);
    raw.options.potentials = potentials.into();
    build(raw)
}

/// Two first-order neighbours in a static region, a strong barrier gain (C' = 1) and a
/// weak collision gain (C_ij = 1e-4): inside Ω only the pair acts, and the closed loop
/// drives the pair to the distance d* where C' d²/(R² − d²) = 2 C_ij ln(r²/d²) (paper
/// shape), ≈ 0.033 m, inside the safety distance 0.1·r although no potential is infinite.
pub fn pair() -> Scenario {
    let mut raw = base();
    raw.name = "pair".into();
    raw.dynamics.order = 1;
    raw.dynamics.theta = ParamList::Shared(vec![0.1]);
    static_region(&mut raw, 2.5);
    raw.agents.positions = points(&[[-0.4, 0.0], [0.4, 0.0]]);
    raw.gains.collision = PairGain::Shared(1e-4);
    raw.gains.barrier = PairGain::Shared(1.0);
    raw.gains.kappa = ParamList::Shared(vec![1.0]);
    raw.gains.gamma = GammaSpec::Scalar(1.0);
    raw.simulation.t_end = 40.0;
    build(raw)
}

/// A generated problem: the given model, order, positions and options, θ_l = 0.1 + 0.2 l,
/// κ_k = 0.5 + k, a tridiagonal Γ (2 on the diagonal, 0.5 beside it), a region of radius
/// 2.5 on the curved path q_0 = (t + 0.1 t², sin(t + 0.3)).
pub fn generated(model: &str, m: usize, positions: &[[f64; 2]], potentials: &str, pairs: &str) -> Scenario {
    let p = if model == "vessel" { 3 } else { m };
    let mut raw = base();
    raw.name = "test".into();
    raw.dynamics.model = model.into();
    raw.dynamics.order = m as i64;
    raw.dynamics.theta = ParamList::Shared((0..p).map(|l| 0.1 + 0.2 * l as f64).collect());
    raw.region.x = Axis { poly: vec![0.0, 1.0, 0.1], sin: vec![] };
    raw.region.y = Axis { poly: vec![], sin: vec![Sinusoid { amp: 1.0, freq: 1.0, phase: 0.3 }] };
    raw.agents.positions = points(positions);
    raw.gains.kappa = ParamList::Shared((0..m).map(|k| 0.5 + k as f64).collect());
    let entry = |a: usize, b: usize| match a.abs_diff(b) {
        0 => 2.0,
        1 => 0.5,
        _ => 0.0,
    };
    raw.gains.gamma = GammaSpec::Matrix((0..p).map(|a| (0..p).map(|b| entry(a, b)).collect()).collect());
    raw.options.potentials = potentials.into();
    raw.options.collision_pairs = pairs.into();
    build(raw)
}

/// The tables of `model = "expr"` that write a compiled model out as expressions:
/// `integrator-chain-lip` of order m (Φ_m = [q_1 … q_m], matched) or the vessel.
pub fn expr_tables(model: &str, m: usize) -> Vec<RawLevel> {
    let id = || vec![vec!["1".to_string(), "0".to_string()], vec!["0".to_string(), "1".to_string()]];
    let row = |f: &dyn Fn(usize) -> String, p: usize| (0..p).map(f).collect::<Vec<String>>();
    match model {
        "vessel" => (1..=3)
            .map(|k| {
                let (x, y) = match k {
                    1 => ("cos(y1/2)".to_string(), "sin(x1/2)".to_string()),
                    _ => (format!("-x{k}"), format!("-y{k}")),
                };
                let pick = |s: &str| row(&|l| if l + 1 == k { s.to_string() } else { "0".into() }, 3);
                RawLevel { gain: id(), phi: vec![pick(&x), pick(&y)] }
            })
            .collect(),
        _ => (1..=m)
            .map(|k| {
                let phi = if k < m {
                    vec![row(&|_| "0".into(), m), row(&|_| "0".into(), m)]
                } else {
                    vec![row(&|l| format!("x{}", l + 1), m), row(&|l| format!("y{}", l + 1), m)]
                };
                RawLevel { gain: id(), phi }
            })
            .collect(),
    }
}

/// The same scenario with its compiled model written out as `model = "expr"`.
pub fn as_expr(s: &Scenario) -> Scenario {
    let mut raw = s.schema.clone();
    let m = raw.dynamics.order as usize;
    raw.dynamics.level = Some(expr_tables(&raw.dynamics.model, m));
    raw.dynamics.model = "expr".into();
    build(raw)
}

/// N triple integrators of the paper's model on a square lattice of spacing 0.8 m (R = 1:
/// four neighbours inside), in a region big enough for them moving along (t − 20, sin t).
pub fn lattice(n: usize) -> Scenario {
    let side = (n as f64).sqrt().ceil() as usize;
    let mut raw = base();
    raw.name = "lattice".into();
    raw.region.radius = 0.8 * side as f64 + 2.0;
    raw.region.x = Axis { poly: vec![-20.0, 1.0], sin: vec![] };
    raw.agents.positions = (0..n).map(|k| vec![0.8 * (k % side) as f64, 0.8 * (k / side) as f64]).collect();
    build(raw)
}

/// N triple integrators on a ring of radius ρ = N·0.48 m / 2π (adjacent agents 0.48 m
/// apart, inside r = 0.5 and R = 0.9; the next ones beyond R + ε) around a static region
/// of radius ρ − 0.2: the setting of scenarios/ring.toml. Returns the positions too.
pub fn ring_of(n: usize) -> (Scenario, Vec<[f64; 2]>) {
    let rho = n as f64 * 0.48 / std::f64::consts::TAU;
    let p: Vec<[f64; 2]> = (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            [rho * a.cos(), rho * a.sin()]
        })
        .collect();
    let mut raw = base();
    raw.name = format!("ring{n}");
    static_region(&mut raw, rho - 0.2);
    raw.agents.positions = points(&p);
    raw.ranges.communication = 0.9;
    (build(raw), p)
}

/// A random connected formation of N agents (R = 1) around `centre`, from the library's
/// generator: spacing 0.35–0.85 R, no pair closer than 0.3 m or within `eps` of R.
pub fn formation(seed: u64, n: usize, centre: [f64; 2], eps: f64) -> Vec<[f64; 2]> {
    sampling::connected_formation(n, centre, 1.0, (0.35, 0.85), 0.3, eps, &mut SplitMix::stream(seed, 0xF0))
}

/// A line of agents 0.8 m apart: agent i neighbours i ± 1 only.
pub fn line(n: usize) -> Vec<[f64; 2]> {
    (0..n).map(|i| [0.8 * i as f64, 0.05 * (i % 2) as f64]).collect()
}

/// The domain the identity properties sample: near the initial formation (0.05 m per
/// coordinate), moved up to 4.5 m around the region at t ∈ [0, 5], higher states in
/// [−1, 1]², estimates θ ± 1, every pair farther than 0.02 m and neighbours closer than
/// R − 0.02 m.
pub fn test_domain() -> Domain {
    certify::measure::residuals::domain(0.05)
}

/// An admissible state of `s` drawn by the library's sampler with `seed` on `dom`.
pub fn state_in(s: &Scenario, dom: &Domain, seed: u64) -> Option<Point<f64>> {
    sampling::draw(&s.system, &s.initial, dom, &mut SplitMix::stream(seed, 0x5A))
}

/// An admissible state of `s` on [`test_domain`].
pub fn state(s: &Scenario, seed: u64) -> Option<Point<f64>> {
    state_in(s, &test_domain(), seed)
}

/// The library's sampler as a proptest strategy: admissible states of `s` on `dom`
/// (draws the sampler refuses are filtered out, so proptest counts only real states).
pub fn states(s: Scenario, dom: Domain) -> impl Strategy<Value = Point<f64>> {
    any::<u64>().prop_filter_map("inadmissible draw", move |seed| state_in(&s, &dom, seed))
}

/// Distance of a state from the switching surfaces.
pub fn distance_to_switching(s: &Scenario, pt: &Point<f64>) -> f64 {
    sampling::distance_to_switching(&s.system, pt)
}

/// A fresh temporary directory for one test.
pub fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("corral-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// proptest's configuration for every property test: `n` cases drawn from a fixed seed, so
/// that one commit's tests pass or fail the same way on every run and every machine. The
/// environment's `PROPTEST_RNG_SEED=k` draws from seed k instead (exploring beyond the
/// committed cases); a failure is kept in the test file's `.proptest-regressions`.
pub fn cases(n: u32) -> ProptestConfig {
    let base = ProptestConfig::default();
    let rng_seed = match base.rng_seed {
        proptest::test_runner::RngSeed::Random => proptest::test_runner::RngSeed::Fixed(0x00C0_22A1),
        fixed => fixed,
    };
    ProptestConfig { cases: n, rng_seed, ..base }
}

/// Run `body` in a process of its own: the test binary runs itself with only the test
/// `name` (its full path, e.g. `resume::a_test`), so that process-wide state the body
/// changes — the stop flag of `corral::interrupt` — cannot reach the tests running beside
/// it in this process. In the child (the environment names the test) `body` runs here.
pub fn in_own_process(name: &str, body: impl FnOnce()) {
    const KEY: &str = "CORRAL_TEST_OWN_PROCESS";
    if std::env::var(KEY).as_deref() == Ok(name) {
        body();
        return;
    }
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args([name, "--exact", "--include-ignored", "--test-threads", "1", "--nocapture"])
        .env(KEY, name)
        .output()
        .unwrap();
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "{name} in its own process:\n{text}");
    // the child ran the test, not nothing
    assert!(text.contains("test result: ok. 1 passed"), "{name} did not run in its own process:\n{text}");
}

/// Wait until `ready()` or the child exits, polling every 20 ms; panics if the child
/// exits first (what the test waits for never came). No wall-clock limit decides it.
pub fn wait_for(child: &mut std::process::Child, what: &str, ready: impl Fn() -> bool) {
    while !ready() {
        if let Some(st) = child.try_wait().unwrap() {
            panic!("the child exited ({st}) before {what}");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

/// The default property spec.
pub fn spec() -> PropertySpec {
    PropertySpec::parse(certify::spec::DEFAULT_SPEC).unwrap()
}

/// The default spec searching only the claims in `keep`.
pub fn spec_only(keep: &[Property]) -> PropertySpec {
    let mut sp = spec();
    sp.skip = Property::ALL.iter().filter(|p| !keep.contains(p)).map(|p| p.name().to_string()).collect();
    sp
}

/// Certify as the command line does: the report and witnesses, then the witness figures.
pub fn certify(s: &Scenario, sp: &PropertySpec, seed: u64, budget: usize, out: &Path) -> Certification {
    let rs = RunSettings { seed, budget, time_limit: 600.0, out: out.to_path_buf() };
    let c = certify::certify(s, sp, &rs, &|_, _, _| {}).unwrap();
    corral::figures::witness::draw_all(out, &c.plots).unwrap();
    c
}

/// The report on one claim.
pub fn claim(r: &certify::Report, p: Property) -> &certify::ClaimReport {
    r.properties.iter().find(|c| c.name == p).unwrap()
}

/// The witness file a claim report points to.
pub fn witness(out: &Path, c: &certify::ClaimReport) -> certify::Witness {
    let path = out.join(c.witness.as_ref().expect("a witness"));
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Relative difference |a − b| / (1 + max(|a|, |b|)).
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / (1.0 + a.abs().max(b.abs()))
}

/// Assert a refusal: exit 2, exactly one line on stderr, no panic, every fragment named.
pub fn assert_refusal(code: i32, err: &str, expect: &[&str]) {
    assert_eq!(code, 2, "stderr: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    assert!(!err.contains("panicked"), "{err}");
    for e in expect {
        assert!(err.contains(e), "expected {e:?} in {err:?}");
    }
}

/// A coordinate of the box of radius `rho` around `c`: at one of its two ends (a corner's
/// coordinate, the end drawn at random) or uniformly inside.
pub fn in_box(c: f64, rho: f64, rng: &mut corral::certify::sampling::SplitMix, corner: bool) -> f64 {
    let u = rng.uniform();
    let s = if corner {
        if u < 0.5 {
            -1.0
        } else {
            1.0
        }
    } else {
        2.0 * u - 1.0
    };
    c + s * rho
}
