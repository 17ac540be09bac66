//! Adding a plant model: implement [`corral::Dynamics`] and build a [`corral::System`].
//!
//! The model here is a damped double integrator with an unknown drag and an unknown
//! input-side bias, uncertainty at both orders:
//!   q̇_1 = q_2 − θ_1 q_1 / (1 + |q_1|²)        (Φ_1 = [−q_1/(1+|q_1|²), 0])
//!   q̇_2 = −θ_2 q_2 + (1 + 0.5·|q_1|²)·I · u    (Φ_2 = [0, −q_2], G_2 = (1 + |q_1|²/2) I)
//! Run with `cargo run --release --example custom_model`. It builds the closed loop by
//! hand and prints V̇ (by differentiating V_m) beside V̇ claimed by eq. (17) at a few
//! states; then it reads a scenario text with this model in place of a named one
//! (`Scenario::with_model`) and runs `certify` on it, every claim, as the command line
//! does for a named model, and replays each counterexample it finds (`replay_with`).

use corral::certify::{self, spec::PropertySpec, RunSettings, Witness};
use corral::controller::Controller;
use corral::gains::{PairGains, PerAgent};
use corral::model::identity;
use corral::potential::{Potentials, Shape};
use corral::region::{Axis, Region, Sinusoid};
use corral::scalar::{v2, Scalar, P2};
use corral::scenario::{Overrides, RawScenario, Scenario};
use corral::system::{CollisionPairs, JacobianMode};
use corral::{lyapunov, Dynamics, Point, System};
use std::path::Path;

#[derive(Debug, Clone)]
struct DampedDrag;

impl Dynamics for DampedDrag {
    fn name(&self) -> &str {
        "damped-drag"
    }
    fn order(&self) -> usize {
        2
    }
    fn n_params(&self) -> usize {
        2
    }
    fn phi_vanishes(&self, _k: usize) -> bool {
        false
    }
    fn phi<D: Scalar>(&self, k: usize, qbar: &[P2<D>], cols: &mut [P2<D>]) {
        cols[0] = v2::zero();
        cols[1] = v2::zero();
        if k == 1 {
            let q = qbar[0];
            cols[0] = v2::scale(-(D::one() + v2::norm2(q)).recip(), q);
        } else {
            cols[1] = v2::scale(-D::one(), qbar[1]);
        }
    }
    fn gain<D: Scalar>(&self, k: usize, qbar: &[P2<D>]) -> [[D; 2]; 2] {
        if k == 1 {
            return identity();
        }
        let s = D::one() + v2::norm2(qbar[0]) * D::c(0.5);
        [[s, D::zero()], [D::zero(), s]]
    }
}

/// Run the example (tests/it/models.rs runs it too).
pub fn main() {
    let positions = [[3.0, 0.5], [3.6, 0.9], [3.4, 0.0]];
    let n = positions.len();
    let m = 2;
    let neighbors = corral::graph::neighbors(&positions, 1.0);
    let sys = System {
        model: DampedDrag,
        n,
        theta: [0.4, 1.5].repeat(n),
        region: Region {
            radius: 2.0,
            x: Axis { poly: vec![0.0, 0.3], sin: vec![] },
            y: Axis { poly: vec![], sin: vec![Sinusoid { amp: 0.5, freq: 0.7, phase: 0.0 }] },
        },
        pot: Potentials {
            shape: Shape::Smooth { m },
            c_target: PerAgent::shared(vec![0.05]),
            c_collision: PairGains::Shared(0.3),
            c_barrier: PairGains::Shared(0.01),
            r0: 2.0,
            r: 0.5,
            big_r: 1.0,
        },
        kappa: PerAgent::shared(vec![0.5, 3.0]),
        gamma: PerAgent::shared(vec![0.5, 0.0, 0.0, 0.5]),
        gamma_inv: PerAgent::shared(vec![2.0, 0.0, 0.0, 2.0]),
        neighbors,
        collision_pairs: CollisionPairs::Neighbors,
        controller: Controller::Exact,
        custom: None,
        implementation: Default::default(),
        jacobian: JacobianMode::Colored,
    };
    for k in 0..4 {
        let s = k as f64;
        let mut x = Vec::new();
        for q in &positions {
            x.push([q[0] + 0.02 * s, q[1] - 0.01 * s]);
            x.push([0.3 * s.sin(), -0.2 * s.cos()]);
        }
        let pt = Point { t: 0.5 * s, x, th: vec![0.1 * s; n * 2] };
        let ev = lyapunov::evaluate(&sys, &pt);
        println!(
            "t = {:.1}: V = {:.6}, V_dot = {:.10e}, V_dot_claimed = {:.10e}, residual = {:.1e}",
            pt.t,
            ev.v,
            ev.v_dot,
            ev.v_dot_claimed,
            ev.identity_residual()
        );
        assert!(ev.identity_residual() < 1e-8);
    }

    // the same plant through a scenario text, every rule of the format checked, and the
    // certificate checker on it
    let raw = RawScenario::parse(SCENARIO).expect("the scenario text parses");
    let s = Scenario::with_model(raw, DampedDrag, &Overrides::default()).expect("a valid scenario");
    let mut spec = PropertySpec::load(Path::new("properties/paper.toml")).expect("properties/paper.toml");
    spec.budget = 300;
    let out = std::env::temp_dir().join(format!("corral-custom-model-{}", std::process::id()));
    let run = RunSettings { seed: 1, budget: spec.budget, time_limit: 60.0, out: out.clone() };
    let c = certify::certify(&s, &spec, &run, &|_, _, _| {}).expect("certify runs");
    println!("\ncertify on damped-drag (seed 1, budget {}):", spec.budget);
    for p in &c.report.properties {
        println!("  {:<26} {:<13} {:>6} checked", p.name.name(), p.status.name(), p.checked);
        if let Some(file) = &p.witness {
            let text = corral::io::read_text(&out.join(file)).expect("the witness reads back");
            let w: Witness = corral::io::from_json(&text, file).expect("a witness");
            let r = certify::replay_with(&w, DampedDrag).expect("the witness replays");
            println!("  {:<26} replayed: {}", "", if r.confirmed { "confirmed" } else { "NOT confirmed" });
            assert!(r.confirmed);
        }
    }
    assert!(c.report.properties.iter().all(|p| p.checked > 0));

    // a planted bug (α_2 without its −G_1ᵀe_1 term) on the same model: the checker finds
    // it, and the witness replays against the model
    let bug = s.with_options(&Overrides { controller: Some("mutant-alpha2".into()), ..Overrides::default() }).unwrap();
    spec.skip = vec!["continuity".into(), "region_convergence".into()];
    let c = certify::certify(&bug, &spec, &run, &|_, _, _| {}).expect("certify runs");
    let found = c.report.properties.iter().find(|p| p.name.name() == "lyapunov_identity").expect("the identity claim");
    println!("\nmutant-alpha2 on damped-drag: lyapunov_identity {}", found.status.name());
    let file = found.witness.as_ref().expect("the planted bug is found");
    let text = corral::io::read_text(&out.join(file)).expect("the witness reads back");
    let w: Witness = corral::io::from_json(&text, file).expect("a witness");
    let r = certify::replay_with(&w, DampedDrag).expect("the witness replays");
    println!("  its witness replayed with the model: margin {:.3e}, confirmed {}", r.margin, r.confirmed);
    assert!(r.confirmed);
    let _ = std::fs::remove_dir_all(&out);
}

/// The scenario of the model: `dynamics.model` names it (for reports), the rest is read
/// and checked as for any file.
const SCENARIO: &str = r#"
name = "damped-drag"

[dynamics]
model = "damped-drag"
order = 2
theta = [0.4, 1.5]

[region]
radius = 2.0
x = { poly = [0.0, 0.3] }
y = { sin = [{ amp = 0.5, freq = 0.7, phase = 0.0 }] }

[agents]
positions = [[3.0, 0.5], [3.6, 0.9], [3.4, 0.0]]

[ranges]
danger = 0.5
communication = 1.0

[gains]
target = 0.05
collision = 0.3
barrier = 0.01
kappa = [0.5, 3.0]
gamma = 0.5

[options]
potentials = "smooth"

[simulation]
t_end = 10.0
"#;
