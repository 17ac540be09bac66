//! Control laws of the library's user (`ControlLaw`, `Scenario::with_law`): a law equal to
//! a shipped one reproduces its run, a law's own V is what `lyapunov_along_runs` checks, a
//! failing law stops the run and never yields a verdict, bad names and bad sizes are refused
//! in one line, and the example (dynamic surface control) certifies and replays.

use corral::certify::{self, spec::PropertySpec, Property, RunSettings, Status, Witness};
use corral::controller::{self, ControlLaw, LawOutput, UserLaw};
use corral::models::BuiltinModel;
use corral::scenario::{Overrides, Scenario};
use corral::{CorralError, Point, System};
use std::path::Path;

#[path = "../../examples/custom_controller.rs"]
mod custom_controller;

fn paper() -> Scenario {
    Scenario::load(Path::new("scenarios/paper.toml"), &Overrides::default()).expect("scenarios/paper.toml")
}

/// The exact controller, called as a user's law: `states_v` says whether it states V_m as
/// its own Lyapunov function.
struct Copy {
    states_v: bool,
}

impl ControlLaw<BuiltinModel> for Copy {
    fn name(&self) -> &str {
        "copy"
    }
    fn control(&self, sys: &System<BuiltinModel>, pt: &Point<f64>, _: &[f64]) -> Result<LawOutput, String> {
        let c = controller::control(sys, &sys.structure(&pt.x), pt);
        Ok(LawOutput { u: c.u, theta_hat_dot: c.theta_hat_dot, states_dot: vec![] })
    }
    fn lyapunov(&self, sys: &System<BuiltinModel>, pt: &Point<f64>, _: &[f64]) -> Option<f64> {
        self.states_v.then(|| corral::lyapunov::lyapunov(sys, &sys.structure(&pt.x), pt))
    }
}

/// A law that fails: from `after` seconds on it returns what `how` says.
struct Failing {
    after: f64,
    how: &'static str,
}

impl ControlLaw<BuiltinModel> for Failing {
    fn name(&self) -> &str {
        "failing"
    }
    fn control(&self, sys: &System<BuiltinModel>, pt: &Point<f64>, s: &[f64]) -> Result<LawOutput, String> {
        let mut o = Copy { states_v: false }.control(sys, pt, s)?;
        if pt.t >= self.after {
            match self.how {
                "error" => return Err("the solver of the law diverged".into()),
                "nan" => o.u[2][1] = f64::NAN,
                _ => o.u.pop().map(|_| ()).unwrap_or(()),
            }
        }
        Ok(o)
    }
}

/// A law equal to the exact controller reproduces the exact controller's run to rounding
/// (the same right-hand side, evaluated through the trait): positions agree to 1e-12 m at
/// every output time, and the summary names the law.
#[test]
fn a_user_law_equal_to_the_exact_one_reproduces_its_run() {
    let s = paper();
    let mine = s.with_law(UserLaw::new(Copy { states_v: false })).expect("the law closes the loop");
    assert_eq!(mine.system.law_name(), "copy");
    assert_eq!(mine.schema.options.controller, "copy");
    let mut set = s.sim.clone();
    set.t_end = 3.0;
    let a = corral::sim::simulate(&s.system, &s.initial, &set, |_| {});
    let b = corral::sim::simulate(&mine.system, &mine.initial, &set, |_| {});
    assert_eq!(a.samples.len(), b.samples.len());
    let worst = a
        .samples
        .iter()
        .zip(&b.samples)
        .flat_map(|(x, y)| x.point.x.iter().zip(&y.point.x).map(|(p, q)| (p[0] - q[0]).abs().max((p[1] - q[1]).abs())))
        .fold(0.0f64, f64::max);
    assert!(worst <= 1e-12, "positions differ by {worst:e} m");
    let (ua, ub) = (corral::sim::inputs(&s.system, &a), corral::sim::inputs(&mine.system, &b));
    assert!(ua
        .iter()
        .flatten()
        .zip(ub.iter().flatten())
        .all(|(p, q)| (p[0] - q[0]).abs() <= 1e-9 * p[0].abs().max(1.0)));
    assert_eq!(corral::sim::summarize(&mine.name, &mine.system, &b).controller, "copy");
    // the user's law never counts as the exact one
    assert!(s.system.runs(corral::laws::Controller::Exact) && !mine.system.runs(corral::laws::Controller::Exact));
    // --controller with a registered name replaces the user's law
    let back = mine.with_options(&Overrides { controller: Some("paper".into()), ..Overrides::default() }).unwrap();
    assert!(back.system.custom.is_none() && back.system.law_name() == "paper");
}

/// What certify searches for a user's law: the pointwise claims and continuity are
/// `not_applicable` with the reason; `lyapunov_along_runs` checks the law's own V when it
/// states one (here V_m: the same verdict as the exact controller's on the same runs), and is
/// `not_applicable` when it does not. A witness of the law does not rebuild from its text
/// (`replay` says how), and replays with the law (`replay_like`).
#[test]
fn certify_checks_what_applies_to_a_user_law_and_its_witnesses_replay_with_it() {
    let s = paper();
    let mut spec = PropertySpec::load(Path::new("properties/paper.toml")).unwrap();
    spec.budget = 50;
    spec.campaign.runs = Some(2);
    spec.skip = ["collision_avoidance", "collision_pair_avoidance", "connectivity", "region_convergence"]
        .iter()
        .chain(&["bounded_estimates", "potential_properties"])
        .map(|x| x.to_string())
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let certify_in = |sc: &Scenario, name: &str| {
        let run = RunSettings { seed: 1, budget: spec.budget, time_limit: 600.0, out: dir.path().join(name) };
        certify::certify(sc, &spec, &run, &|_, _, _| {}).expect("certify runs").report
    };
    let exact = certify_in(&s, "exact");
    let with_v = s.with_law(UserLaw::new(Copy { states_v: true })).unwrap();
    let mine = certify_in(&with_v, "copy");
    let status = |r: &certify::Report, p: Property| r.properties.iter().find(|c| c.name == p).unwrap().clone();
    for p in [Property::PairCancellation, Property::LyapunovIdentity, Property::LyapunovDecrease, Property::Continuity]
    {
        let c = status(&mine, p);
        assert_eq!(c.status, Status::NotApplicable, "{p}");
        assert!(c.note.as_deref().is_some_and(|n| n.contains("library's user")), "{p}: {:?}", c.note);
    }
    let (a, b) = (status(&exact, Property::LyapunovAlongRuns), status(&mine, Property::LyapunovAlongRuns));
    assert_eq!((a.status, a.checked, a.worst), (b.status, b.checked, b.worst));
    assert!(b.checked > 0);
    assert_eq!(mine.controller, "copy");
    assert_eq!(
        mine.bounds.premise_failed.as_deref(),
        Some("the controller is copy, not the exact one: (17) is not its identity")
    );
    // its witness: refused by the text-only replay, confirmed with the law
    if let Some(file) = &b.witness {
        let text = corral::io::read_text(&dir.path().join("copy").join(file)).unwrap();
        let w: Witness = corral::io::from_json(&text, file).unwrap();
        let e = certify::replay(&w).unwrap_err().to_string();
        assert!(e.starts_with("witness.options.controller = \"copy\": is not a registered law"), "{e}");
        assert!(certify::replay_like(&w, &with_v).unwrap().confirmed);
        // and not with another law of another name
        let other = s.with_law(UserLaw::new(Failing { after: 1e9, how: "error" })).unwrap();
        assert!(certify::replay_like(&w, &other)
            .unwrap_err()
            .to_string()
            .contains("the witness is of the law \"copy\""));
    }
    // a V that is not a number along a run is the law's failure, never a V that did not rise
    struct NanV;
    impl ControlLaw<BuiltinModel> for NanV {
        fn name(&self) -> &str {
            "nan-v"
        }
        fn control(&self, sys: &System<BuiltinModel>, pt: &Point<f64>, s: &[f64]) -> Result<LawOutput, String> {
            Copy { states_v: false }.control(sys, pt, s)
        }
        fn lyapunov(&self, _: &System<BuiltinModel>, pt: &Point<f64>, _: &[f64]) -> Option<f64> {
            Some(if pt.t > 0.3 { f64::NAN } else { 1.0 })
        }
    }
    let nan_v = s.with_law(UserLaw::new(NanV)).unwrap();
    let run = corral::sim::simulate_monitored(&nan_v.system, &nan_v.initial, &nan_v.sim, None);
    let f = run.failure.expect("an undefined V stops the run");
    assert!(f.law == "nan-v" && f.t > 0.3 && f.message.contains("its Lyapunov function is NaN"), "{f:?}");
    let rs = RunSettings { seed: 1, budget: spec.budget, time_limit: 600.0, out: dir.path().join("nan-v") };
    assert!(matches!(certify::certify(&nan_v, &spec, &rs, &|_, _, _| {}), Err(CorralError::Law { .. })));
    let without_v = s.with_law(UserLaw::new(Copy { states_v: false })).unwrap();
    let r = certify_in(&without_v, "copy-no-v");
    let c = status(&r, Property::LyapunovAlongRuns);
    assert_eq!(c.status, Status::NotApplicable);
    assert!(c.note.unwrap().contains("states no Lyapunov function"));
}

/// A law that returns an error, a NaN or the wrong number of inputs stops the run at the
/// step where it did, naming the law and the time; certify returns the failure as an error
/// (no report); the same law failing at t = 0 is refused when it is attached.
#[test]
fn a_failing_law_stops_the_run_and_never_yields_a_verdict() {
    let s = paper();
    for how in ["error", "nan", "size"] {
        let bad = s.with_law(UserLaw::new(Failing { after: 0.5, how })).expect("fine at t = 0");
        let run = corral::sim::simulate(&bad.system, &bad.initial, &bad.sim, |_| {});
        let f = run.failure.clone().unwrap_or_else(|| panic!("{how}: the run did not fail: {:?}", run.stop));
        assert_eq!(f.law, "failing");
        assert!(f.t >= 0.5 && f.t < 0.6, "{how}: failed at {}", f.t);
        let said = match how {
            "error" => "the solver of the law diverged",
            "nan" => "returned u_3 = [",
            _ => "returned 3 entries of u, not N = 4",
        };
        assert!(f.message.contains(said), "{how}: {}", f.message);
        assert!(matches!(run.stop, corral::sim::Stop::Failed { t, .. } if t <= f.t), "{:?}", run.stop);
        // the samples stop before the failure: nothing after it is reported as the run's
        assert!(run.samples.last().unwrap().point.t < 0.6);

        let mut spec = PropertySpec::load(Path::new("properties/paper.toml")).unwrap();
        spec.budget = 20;
        spec.campaign.runs = Some(2);
        let dir = tempfile::tempdir().unwrap();
        let rs = RunSettings { seed: 1, budget: 20, time_limit: 600.0, out: dir.path().join("out") };
        match certify::certify(&bad, &spec, &rs, &|_, _, _| {}) {
            Err(CorralError::Law { law, t, .. }) => assert!(law == "failing" && t >= 0.5),
            Err(e) => panic!("{how}: another error: {e}"),
            Ok(_) => panic!("{how}: certify gave a report"),
        }
        assert!(!dir.path().join("out").join("report.json").exists());

        let at_start = s.with_law(UserLaw::new(Failing { after: 0.0, how })).unwrap_err().to_string();
        assert!(at_start.starts_with("the control law failing failed at t = 0 s: "), "{at_start}");
    }
    // an absurd number of states is refused before the law is asked for them
    struct Huge;
    impl ControlLaw<BuiltinModel> for Huge {
        fn name(&self) -> &str {
            "huge"
        }
        fn states_per_agent(&self, _: &System<BuiltinModel>) -> usize {
            usize::MAX
        }
        fn control(&self, sys: &System<BuiltinModel>, pt: &Point<f64>, s: &[f64]) -> Result<LawOutput, String> {
            Copy { states_v: false }.control(sys, pt, s)
        }
    }
    let e = s.with_law(UserLaw::new(Huge)).unwrap_err().to_string();
    assert!(e.contains("states_per_agent = 18446744073709551615 for N = 4: at most 10000000 states in all"), "{e}");
}

/// A law's name is what witnesses, reports and `versus` name it by: a registered name, an
/// empty one or one with a comma is refused in one line.
#[test]
fn a_user_law_needs_a_name_of_its_own() {
    struct Named(&'static str);
    impl ControlLaw<BuiltinModel> for Named {
        fn name(&self) -> &str {
            self.0
        }
        fn control(&self, sys: &System<BuiltinModel>, pt: &Point<f64>, s: &[f64]) -> Result<LawOutput, String> {
            Copy { states_v: false }.control(sys, pt, s)
        }
    }
    let s = paper();
    // a user's law computes its own Θ̂̇: another adaptation law is refused with it
    let sigma = Scenario::parse(
        &format!(
            "{}\n[adaptation]\nlaw = \"sigma\"\nsigma = 0.1\n",
            std::fs::read_to_string("scenarios/paper.toml").unwrap()
        ),
        &Overrides::default(),
    )
    .unwrap();
    let e = sigma.with_law(UserLaw::new(Named("mine"))).unwrap_err().to_string();
    assert!(e.starts_with("adaptation.law = \"sigma\": a control law of the library's user computes its own"), "{e}");
    for (name, rule) in [
        ("exact", "is a registered controller's name"),
        ("", "must be 1 to 64 letters"),
        ("a,b", "must be 1 to 64 letters"),
        ("two words", "must be 1 to 64 letters"),
    ] {
        let e = s.with_law(UserLaw::new(Named(name))).unwrap_err().to_string();
        assert!(e.starts_with(&format!("law name = {name:?}: {rule}")), "{e}");
        assert!(!e.contains('\n'));
    }
}

/// examples/custom_controller.rs: adaptive dynamic surface control on the paper's scenario,
/// simulated, certified (the trajectory claims on its runs, the proof steps
/// `not_applicable`), every witness replayed with the law, and side by side with the exact
/// controller.
#[test]
fn the_custom_controller_example_certifies_and_replays() {
    custom_controller::main();
}
