//! The reference problems of the harness run under every controller and both potentials,
//! with the integrator's statistics (accepted and rejected steps, right-hand-side
//! evaluations, the stop) pinned as committed snapshots (tests/it/snapshots/): a change in
//! how the closed loop integrates is seen in review, not only run against run.

use crate::common;

use corral::controller::Controller;
use corral::lyapunov;
use corral::scenario::{Overrides, Scenario};
use corral::sim;
use serde::Serialize;

/// What a snapshot pins.
#[derive(Serialize)]
struct Stats {
    horizon: f64,
    steps: usize,
    rejected: usize,
    rhs_evaluations: usize,
    stop: sim::Stop,
    samples: usize,
}

/// The reference problems with the horizon each is integrated over here (the vessel's
/// stiff transient makes its full run cost minutes: its first half second is pinned).
fn references() -> Vec<(&'static str, Scenario, f64)> {
    vec![
        ("paper", common::paper(), 20.0),
        ("ring", common::ring(), 5.0),
        ("vessel", common::vessel(), 0.5),
        ("single_agent", common::single_agent(3, "paper"), 20.0),
        ("pair", common::pair(), 40.0),
    ]
}

fn variant(s: &Scenario, controller: Controller, potentials: &str) -> Scenario {
    s.with_options(&Overrides {
        controller: Some(controller.name().into()),
        potentials: Some(potentials.into()),
        ..Overrides::default()
    })
    .unwrap()
}

#[test]
fn integrator_statistics_of_the_reference_problems() {
    for (name, base, horizon) in references() {
        for controller in [Controller::Exact, Controller::Paper] {
            for potentials in ["paper", "smooth"] {
                let mut s = variant(&base, controller, potentials);
                s.sim.t_end = horizon;
                let run = sim::simulate(&s.system, &s.initial, &s.sim, |_| {});
                let stats = Stats {
                    horizon,
                    steps: run.counts.steps,
                    rejected: run.counts.rejected,
                    rhs_evaluations: run.counts.rhs_evaluations,
                    stop: run.stop.clone(),
                    samples: run.samples.len(),
                };
                // where the design applies (exact controller, smooth potentials) every run
                // reaches its horizon; elsewhere the snapshot records how it ended (the
                // paper-literal controller on the vessel with the paper's potentials loses
                // its step size before t = 0.4 s)
                if controller == Controller::Exact && potentials == "smooth" {
                    assert_eq!(run.stop, sim::Stop::ReachedEnd, "{name}");
                }
                insta::assert_yaml_snapshot!(format!("{name}-{}-{potentials}", controller.name()), stats);
            }
        }
    }
}

/// At every reference problem's initial state the exact controller satisfies (17) with
/// smooth potentials, and the paper-literal one does where proofs/paper-controller.md
/// says it equals the exact one (matched uncertainty, H_i ⊂ G_i).
#[test]
fn identity_at_the_reference_initial_states() {
    for (name, base, _) in references() {
        let exact = variant(&base, Controller::Exact, "smooth");
        let ev = lyapunov::evaluate(&exact.system, &exact.initial);
        assert!(ev.identity_residual() < 1e-8, "{name}: residual {:.3e}", ev.identity_residual());
        if name != "vessel" {
            let paper = variant(&base, Controller::Paper, "smooth");
            let ev = lyapunov::evaluate(&paper.system, &paper.initial);
            assert!(
                ev.identity_residual() < 1e-8,
                "{name} (paper controller): residual {:.3e}",
                ev.identity_residual()
            );
        }
    }
}
