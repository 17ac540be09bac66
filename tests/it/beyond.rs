//! Beyond the theorem's assumptions (`[implementation]`, `[adaptation]`): input saturation,
//! σ-modification and projection against hand formulas at the shipped states and on runs,
//! what the reports say of a modified loop, and every bad value refused naming its key.

use corral::controller;
use corral::io::StateFile;
use corral::scenario::{Overrides, Scenario};
use std::path::Path;

fn text(name: &str) -> String {
    std::fs::read_to_string(format!("scenarios/{name}.toml")).unwrap()
}

fn with(name: &str, extra: &str) -> corral::Result<Scenario> {
    Scenario::parse(&format!("{}\n{extra}\n", text(name)), &Overrides::default())
}

/// `certify` of `s` with the shipped spec at `budget` evaluations per claim and `runs`
/// sampled runs (seed 1), into `dir`.
fn certify_small(s: &Scenario, budget: usize, runs: usize, dir: &Path) -> corral::certify::Report {
    let mut spec = corral::certify::spec::PropertySpec::load(Path::new("properties/paper.toml")).unwrap();
    spec.budget = budget;
    spec.campaign.runs = Some(runs);
    let rs = corral::certify::RunSettings { seed: 1, budget, time_limit: 600.0, out: dir.to_path_buf() };
    corral::certify::certify(s, &spec, &rs, &|_, _, _| {}).unwrap().report
}

/// At every shipped state: saturation scales each u_i to at most s and leaves the others as
/// they are, u_i·min(1, s/|u_i|); σ-modification subtracts σΓΘ̂ from the tuning law's Θ̂̇;
/// g and z are the ideal loop's. Tolerances: a few ulps of the values compared.
#[test]
fn saturation_and_sigma_modification_are_their_formulas_at_the_shipped_states() {
    for name in ["paper", "ring", "vessel"] {
        let ideal = Scenario::load(Path::new(&format!("scenarios/{name}.toml")), &Overrides::default()).unwrap();
        for which in ["initial", "moving"] {
            let state = StateFile::load(Path::new(&format!("scenarios/states/{name}-{which}.json"))).unwrap();
            let pt = state.to_point(&ideal.system).unwrap();
            let c = controller::control(&ideal.system, &ideal.system.structure(&pt.x), &pt);
            let norms: Vec<f64> = c.u.iter().map(|u| u[0].hypot(u[1])).collect();
            // a limit between the smallest and the largest |u_i|: some agents saturate, some not
            let mut sorted = norms.clone();
            sorted.sort_by(f64::total_cmp);
            let s = 0.5 * (sorted[0] + sorted[sorted.len() - 1]);
            let sigma = 0.3;
            let sat = with(
                name,
                &format!("[implementation]\nsaturation = {s:e}\n[adaptation]\nlaw = \"sigma\"\nsigma = {sigma}"),
            )
            .unwrap_or_else(|e| panic!("{name}: {e}"));
            let cs = controller::control(&sat.system, &sat.system.structure(&pt.x), &pt);
            let (mut clipped, mut kept) = (0, 0);
            for (i, (u, us)) in c.u.iter().zip(&cs.u).enumerate() {
                let k = (s / norms[i]).min(1.0);
                for a in 0..2 {
                    assert!(
                        (us[a] - u[a] * k).abs() <= 4.0 * f64::EPSILON * u[a].abs(),
                        "{name} {which} u_{i}: {us:?} vs {u:?}·{k}"
                    );
                }
                assert!(us[0].hypot(us[1]) <= s * (1.0 + 4.0 * f64::EPSILON));
                if k < 1.0 {
                    clipped += 1
                } else {
                    kept += 1
                }
            }
            assert!(clipped > 0 && kept > 0, "{name} {which}: {clipped} clipped, {kept} kept");
            let g_th = ideal.system.gamma_mul(&pt.th);
            for (k, (d, ds)) in c.theta_hat_dot.iter().zip(&cs.theta_hat_dot).enumerate() {
                let want = d - sigma * g_th[k];
                assert!(
                    (ds - want).abs() <= 1e-13 * (d.abs() + (sigma * g_th[k]).abs() + 1e-300),
                    "{name} {which} [{k}]: {ds} vs {want}"
                );
            }
            assert_eq!(c.g, cs.g);
            assert_eq!(c.z, cs.z);
        }
    }
}

/// Projection keeps every estimate in its box on a run whose estimates leave it under the
/// tuning law: the paper scenario for 4 s, box [−0.05, 0.05] around Θ̂(0) = 0 — without
/// projection some |θ̂| passes 0.05, with it none exceeds it by more than the integrator's
/// tolerance (a step may end a hair past a face before the face stops it), and the
/// components at a face stay there while the tuning law pushes outwards.
#[test]
fn projection_keeps_the_estimates_in_their_box() {
    let bound = 0.05;
    let set = "[simulation]\nt_end = 4.0\nrtol = 1e-9\natol = 1e-9\noutput_dt = 0.01";
    let src = text("paper");
    let cut = src.find("[simulation]").unwrap();
    let base = &src[..cut];
    let free = Scenario::parse(&format!("{base}\n{set}\n"), &Overrides::default()).unwrap();
    let boxed = Scenario::parse(
        &format!("{base}\n{set}\n[adaptation]\nlaw = \"projection\"\nlower = [-{bound}, -{bound}, -{bound}]\nupper = [{bound}, {bound}, {bound}]\n"),
        &Overrides::default(),
    )
    .unwrap();
    let largest = |s: &Scenario| {
        let run = corral::sim::simulate(&s.system, &s.initial, &s.sim, |_| {});
        assert_eq!(run.stop, corral::sim::Stop::ReachedEnd);
        run.samples.iter().flat_map(|x| x.point.th.iter()).fold(0.0f64, |a, b| a.max(b.abs()))
    };
    let (a, b) = (largest(&free), largest(&boxed));
    assert!(a > 2.0 * bound, "the tuning law's estimates stay within {a}: the test needs a run that leaves the box");
    assert!(b <= bound + 1e-6, "projection let an estimate reach {b}");
    assert!(b >= bound - 1e-6, "no estimate reached the box's face ({b}): the projection was not exercised");
}

/// A modified loop says so: summary.json and report.json list the departures, the bounds
/// from V_m(0) are only observed, every claim but the potentials' starts its note with
/// "measured on the modified loop", and the ideal loop's files do not change (no key
/// written for a default).
#[test]
fn a_modified_loop_is_named_in_every_output() {
    let s = with("paper", "[implementation]\nsaturation = 400.0").unwrap();
    assert!(!s.to_toml().unwrap().contains("[adaptation]"));
    assert!(s.to_toml().unwrap().contains("saturation = 400.0"));
    let ideal = Scenario::load(Path::new("scenarios/paper.toml"), &Overrides::default()).unwrap();
    let t = ideal.to_toml().unwrap();
    assert!(!t.contains("[implementation]") && !t.contains("[adaptation]"), "{t}");
    let mut set = s.sim.clone();
    set.t_end = 1.0;
    let run = corral::sim::simulate(&s.system, &s.initial, &set, |_| {});
    let sum = corral::sim::summarize(&s.name, &s.system, &run);
    assert_eq!(sum.implementation, vec!["inputs saturated at |u_i| ≤ 400".to_string()]);
    assert!(sum.bounds_premise_failed.as_deref().is_some_and(|p| p.starts_with("the loop departs from the theorem's")));
    let ideal_sum = corral::sim::summarize(
        &ideal.name,
        &ideal.system,
        &corral::sim::simulate(&ideal.system, &ideal.initial, &set, |_| {}),
    );
    assert!(!serde_json::to_string(&ideal_sum).unwrap().contains("implementation"));
    let u_max = corral::sim::inputs(&s.system, &run).iter().flatten().map(|u| u[0].hypot(u[1])).fold(0.0, f64::max);
    assert!(u_max <= 400.0 * (1.0 + 1e-15) && u_max > 399.0, "{u_max}");

    let dir = tempfile::tempdir().unwrap();
    let r = certify_small(&s, 30, 2, dir.path());
    assert_eq!(r.implementation, vec!["inputs saturated at |u_i| ≤ 400".to_string()]);
    assert_eq!(
        r.bounds.premise_failed.as_deref(),
        Some("the loop departs from the theorem's (inputs saturated at |u_i| ≤ 400): (17) is not its identity")
    );
    for c in &r.properties {
        let said = c
            .note
            .as_deref()
            .unwrap_or("")
            .starts_with("measured on the modified loop (inputs saturated at |u_i| ≤ 400)");
        assert_eq!(said, c.name != corral::certify::Property::PotentialProperties, "{}: {:?}", c.name, c.note);
    }
    let md = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    assert!(md.contains("**Beyond the theorem's assumptions**") && md.contains("- inputs saturated at |u_i| ≤ 400"));
}

/// Bad values of `[implementation]` and `[adaptation]` are refused in one line naming the key.
#[test]
fn bad_implementation_and_adaptation_values_are_refused_naming_the_key() {
    let cases = [
        ("[implementation]\nsaturation = -1.0", "implementation.saturation = -1: must be positive"),
        ("[implementation]\nsaturation = nan", "implementation.saturation = NaN: must be a finite number"),
        ("[implementation]\nsaturation = 0.0", "implementation.saturation = 0: must be positive"),
        ("[implementation]\nlag = 0.05", "unknown field `lag`"),
        ("[implementation]\nsample_period = -0.01", "implementation.sample_period = -0.01: must be positive"),
        (
            "[implementation]\nsample_period = 1e-9",
            "implementation.sample_period = 0.000000001: gives more than 10⁷ samples",
        ),
        ("[adaptation]\nlaw = \"fast\"", "adaptation.law = \"fast\": must be one of"),
        ("[adaptation]\nlaw = \"sigma\"", "adaptation.sigma = missing: law = \"sigma\" needs sigma"),
        ("[adaptation]\nlaw = \"sigma\"\nsigma = -0.1", "adaptation.sigma = -0.1: must be positive"),
        ("[adaptation]\nsigma = 0.1", "adaptation.sigma = given: is read only with adaptation.law = \"sigma\""),
        ("[adaptation]\nlaw = \"projection\"\nlower = [0, 0, 0]", "adaptation.upper = missing"),
        (
            "[adaptation]\nlaw = \"projection\"\nlower = [0.1, -1, -1]\nupper = [0.1, 1, 1]",
            "adaptation.lower (agent 1, parameter 0) = 0.1: must be below adaptation.upper's 0.1",
        ),
        (
            "[adaptation]\nlaw = \"projection\"\nlower = [0.1, -1, -1]\nupper = [1, 1, 1]",
            "agents.theta_hat (agent 1, parameter 0) = 0: must lie in the projection's box [0.1, 1]",
        ),
        (
            "[adaptation]\nlaw = \"projection\"\nlower = [-1, -1]\nupper = [1, 1, 1]",
            "adaptation.lower = [-1.0, -1.0]: must have p = 3 entries",
        ),
        (
            "[adaptation]\nlower = [-1, -1, -1]",
            "adaptation.lower = given: is read only with adaptation.law = \"projection\"",
        ),
    ];
    for (extra, want) in cases {
        let e = with("paper", extra).unwrap_err().to_string();
        assert!(e.contains(want), "{extra}: {e}");
        assert!(!e.contains('\n'), "{e}");
    }
    // a non-diagonal Γ with projection
    let src = text("paper").replace("gamma = 5.0", "gamma = [[5.0, 0.1, 0.0], [0.1, 5.0, 0.0], [0.0, 0.0, 5.0]]");
    let e = Scenario::parse(
        &format!("{src}\n[adaptation]\nlaw = \"projection\"\nlower = [-1, -1, -1]\nupper = [1, 1, 1]\n"),
        &Overrides::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.starts_with("gains.gamma = agent 1's") && e.contains("must be diagonal"), "{e}");
}

/// Zero-order hold against an independent loop written here: at every t_k = k·h the
/// controller's outputs at the state, then the plant with those outputs held, integrated by
/// classical RK4 with a fixed step h/50 (not the production integrator), for 0.5 s of the
/// paper scenario at h = 0.01 s (0.2 s: at this h the sampled loop loses a neighbour pair
/// at 0.23 s); positions and estimates agree to 1e-6 at every sample.
/// trajectory.csv's u is the held input: equal at an output time between samples to the
/// one at the sample before; and the proof steps taken at a state are not_applicable.
#[test]
fn zero_order_hold_matches_a_loop_of_fixed_control_integrations() {
    let h = 0.01;
    let s = with("paper", &format!("[implementation]\nsample_period = {h}")).unwrap();
    let sys = &s.system;
    let l = sys.layout();
    let mut set = s.sim.clone();
    set.t_end = 0.2;
    set.output_dt = 0.005;
    let run = corral::sim::simulate(sys, &s.initial, &set, |_| {});
    assert_eq!(run.stop, corral::sim::Stop::ReachedEnd, "{:?}", run.stop);
    // the independent loop
    let mut y = s.initial.to_state();
    let mut t = 0.0;
    let field = |u: &[[f64; 2]], th_dot: &[f64], y: &[f64]| -> Vec<f64> {
        let pt = corral::Point::from_state(l, 0.0, y);
        let xd = sys.plant_field(&pt.x, u);
        let mut d: Vec<f64> = xd.iter().flat_map(|v| [v[0], v[1]]).collect();
        d.extend_from_slice(th_dot);
        d
    };
    let mut worst = 0.0f64;
    for k in 0..20 {
        let pt = corral::Point::from_state(l, t, &y);
        let c = controller::control(sys, &sys.structure(&pt.x), &pt);
        let dt = h / 50.0;
        for _ in 0..50 {
            let axpy = |a: &[f64], b: &[f64], s: f64| a.iter().zip(b).map(|(x, d)| x + s * d).collect::<Vec<f64>>();
            let k1 = field(&c.u, &c.theta_hat_dot, &y);
            let k2 = field(&c.u, &c.theta_hat_dot, &axpy(&y, &k1, dt / 2.0));
            let k3 = field(&c.u, &c.theta_hat_dot, &axpy(&y, &k2, dt / 2.0));
            let k4 = field(&c.u, &c.theta_hat_dot, &axpy(&y, &k3, dt));
            for i in 0..y.len() {
                y[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        t = (k + 1) as f64 * h;
        let sample = &run.samples[2 * (k + 1)];
        assert!((sample.point.t - t).abs() < 1e-12);
        let mine = sample.point.to_state();
        worst = worst.max(mine.iter().zip(&y).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max));
    }
    assert!(worst <= 1e-6, "the sampled run and the fixed-control loop differ by {worst:e}");
    // u held between samples: the output at t_k + h/2 carries the input of t_k
    let u = corral::sim::inputs(sys, &run);
    for k in 0..20 {
        assert_eq!(u[2 * k], u[2 * k + 1], "sample {k}");
    }
    assert_ne!(u[0], u[2]);
    // what certify searches on a sampled loop
    let dir = tempfile::tempdir().unwrap();
    let r = certify_small(&s, 20, 1, dir.path());
    for c in &r.properties {
        let at_state =
            matches!(c.name.name(), "pair_cancellation" | "lyapunov_identity" | "lyapunov_decrease" | "continuity");
        assert_eq!(c.status == corral::certify::Status::NotApplicable, at_state, "{}: {:?}", c.name, c.note);
        if at_state {
            assert!(c.note.as_deref().unwrap().starts_with("the loop is sampled"), "{:?}", c.note);
        }
    }
}
