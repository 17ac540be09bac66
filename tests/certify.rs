//! The certificate checker: a planted bug is found and replays; the exact controller with
//! smooth potentials survives; SCP finds a known maximum; the continuity search finds the
//! jump of the paper's potentials and none with the smooth ones; reports do not depend
//! on the thread count.

use corral::certify::{self, scp, spec::PropertySpec, RunSettings, Status, Witness};
use corral::scenario::{Overrides, Scenario};
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("corral-cert-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn spec() -> PropertySpec {
    PropertySpec::parse(certify::spec::DEFAULT_SPEC).unwrap()
}

/// Certify with the default spec; the vessel's simulations take a minute each, so the
/// trajectory claims are skipped for it here.
fn run(s: &Scenario, budget: usize, out: &std::path::Path) -> certify::Report {
    let rs = RunSettings { seed: 3, budget, time_limit: 120.0, out: out.to_path_buf() };
    let mut sp = spec();
    if s.name == "vessel" {
        sp.skip = ["collision_avoidance", "connectivity", "region_convergence", "bounded_estimates"]
            .map(String::from)
            .to_vec();
    }
    certify::certify(s, &sp, &rs, &|_, _, _| {}).unwrap()
}

fn status(r: &certify::Report, name: &str) -> Status {
    r.properties.iter().find(|p| p.name == name).unwrap().status
}

fn load(path: &str, controller: &str, potentials: &str) -> Scenario {
    Scenario::load(
        path.as_ref(),
        &Overrides { controller: Some(controller.into()), potentials: Some(potentials.into()), collision_pairs: None },
    )
    .unwrap()
}

#[test]
fn planted_bug_is_falsified_and_replays() {
    let s = load("scenarios/paper.toml", "mutant-alpha2", "smooth");
    let out = tmp("mutant");
    let r = run(&s, 300, &out);
    assert_eq!(status(&r, "lyapunov_identity"), Status::Falsified);
    let p = r.properties.iter().find(|p| p.name == "lyapunov_identity").unwrap();
    let w: Witness =
        serde_json::from_str(&std::fs::read_to_string(out.join(p.witness.as_ref().unwrap())).unwrap()).unwrap();
    let (ok, v, err) = certify::replay(&w).unwrap();
    assert!(ok && v - err > w.threshold, "replay: {v} ± {err}");
    // the same state under the exact controller does not violate the identity
    let mut fixed = w.clone();
    fixed.options.insert("controller".into(), "exact".into());
    let (ok, v, _) = certify::replay(&fixed).unwrap();
    assert!(!ok && v < 1e-8, "exact at the witness: {v}");
    // from the command line too: exit 0 confirmed
    let out_cli = std::process::Command::new(env!("CARGO_BIN_EXE_corral"))
        .arg("replay")
        .arg(out.join(p.witness.as_ref().unwrap()))
        .output()
        .unwrap();
    assert_eq!(out_cli.status.code(), Some(0));
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn exact_smooth_holds_on_pointwise_claims() {
    for path in ["scenarios/paper.toml", "scenarios/vessel.toml"] {
        let s = load(path, "exact", "smooth");
        let out = tmp("exact-smooth");
        let r = run(&s, 200, &out);
        for name in
            ["potential_properties", "pair_cancellation", "lyapunov_identity", "lyapunov_decrease", "continuity"]
        {
            assert_eq!(status(&r, name), Status::Holds, "{path}: {name}");
            assert!(r.properties.iter().find(|p| p.name == name).unwrap().checked > 0);
        }
        // every property of contract.md is in the report, none silently skipped
        assert_eq!(r.properties.len(), 9);
        for p in &r.properties {
            if p.status == Status::NotApplicable {
                assert!(p.note.as_ref().is_some_and(|n| !n.is_empty()), "{}", p.name);
            }
        }
        let _ = std::fs::remove_dir_all(&out);
    }
}

/// max −(x−2)² − (y−1)² on the unit disc: at (2, 1)/√5, value −(√5 − 1)².
#[test]
fn scp_finds_a_known_maximum() {
    let f = |x: &[f64]| -(x[0] - 2.0).powi(2) - (x[1] - 1.0).powi(2);
    let grad = |x: &[f64]| (f(x), vec![-2.0 * (x[0] - 2.0), -2.0 * (x[1] - 1.0)]);
    let cons = |x: &[f64]| {
        let mut c = scp::Convex::default();
        // ‖x + δ‖ ≤ 1
        c.soc.push((1.0, vec![vec![(0, 1.0)], vec![(1, 1.0)]], x.to_vec()));
        c
    };
    let feas = |x: &[f64]| x[0] * x[0] + x[1] * x[1] <= 1.0 + 1e-9;
    let s = scp::ScpSettings { steps: 60, radius: 0.2, min_radius: 1e-9 };
    let r = scp::maximise(vec![0.0, 0.0], &f, &grad, &cons, &feas, &s, 10_000, f64::INFINITY);
    let best = -(5f64.sqrt() - 1.0).powi(2);
    assert!((r.value - best).abs() < 1e-6, "{} vs {best}", r.value);
    assert!((r.x[0] - 2.0 / 5f64.sqrt()).abs() < 1e-3 && (r.x[1] - 1.0 / 5f64.sqrt()).abs() < 1e-3, "{:?}", r.x);
    assert!(r.statuses.get("Solved").copied().unwrap_or(0) > 0);
}

fn single_agent(m: usize, potentials: &str) -> Scenario {
    let kappa: Vec<String> = (0..m).map(|_| "1.0".to_string()).collect();
    let theta: Vec<String> = (0..m).map(|_| "0.2".to_string()).collect();
    let text = format!(
        r#"name = "one"
[dynamics]
model = "integrator-chain-lip"
order = {m}
theta = [{}]
[region]
radius = 2.0
[agents]
positions = [[2.5, 0.0]]
[ranges]
danger = 0.5
communication = 1.0
[gains]
target = 0.05
collision = 0.3
barrier = 0.01
kappa = [{}]
gamma = 1.0
[options]
potentials = "{potentials}"
"#,
        theta.join(", "),
        kappa.join(", ")
    );
    Scenario::parse(&text, &Overrides::default()).unwrap()
}

#[test]
fn continuity_finds_the_jump_of_the_paper_potentials() {
    for m in [2, 3] {
        let out = tmp("cont");
        let r = run(&single_agent(m, "paper"), 400, &out);
        assert_eq!(status(&r, "continuity"), Status::Falsified, "m = {m}");
        let _ = std::fs::remove_dir_all(&out);
        let out = tmp("cont-smooth");
        let r = run(&single_agent(m, "smooth"), 400, &out);
        assert_eq!(status(&r, "continuity"), Status::Holds, "m = {m}");
        assert!(r.properties.iter().find(|p| p.name == "continuity").unwrap().checked >= 10);
        let _ = std::fs::remove_dir_all(&out);
    }
}

#[test]
fn report_is_the_same_for_any_thread_count() {
    let s = load("scenarios/vessel.toml", "paper", "smooth");
    let mut reports = Vec::new();
    for threads in [1, 2] {
        let out = tmp(&format!("threads{threads}"));
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| run(&s, 150, &out));
        reports.push(std::fs::read_to_string(out.join("report.json")).unwrap());
        let _ = std::fs::remove_dir_all(&out);
    }
    assert_eq!(reports[0], reports[1]);
    assert!(reports[0].contains("\"falsified\""));
}

#[test]
fn bad_specs_are_refused() {
    let bad = certify::spec::DEFAULT_SPEC.replace("identity = 1e-8", "identity = -1.0");
    let e = PropertySpec::parse(&bad).unwrap_err().to_string();
    assert!(e.contains("tolerances.identity") && e.contains("positive"), "{e}");
    let bad = certify::spec::DEFAULT_SPEC.replace("gaps = [1e-2, 1e-4, 1e-6]", "gaps = [1e-6, 1e-2]");
    assert!(PropertySpec::parse(&bad).unwrap_err().to_string().contains("continuity.gaps"));
    let bad = certify::spec::DEFAULT_SPEC.replace("[scp]", "[scp]\nlearning_rate = 2");
    assert!(PropertySpec::parse(&bad).unwrap_err().to_string().contains("unknown field"));
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_corral"))
        .args(["certify", "--scenario", "scenarios/paper.toml", "--budget", "0", "--out", "/tmp/corral-never"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

/// Theorem 1 says no two agents collide; with H_i ⊂ G_i (the paper's choice) two agents
/// that are not neighbours have no potential between them. The trajectory search finds
/// such a pair closer than the safety distance, and the witness replays by re-simulation.
#[test]
fn trajectory_search_finds_the_unprotected_pair() {
    let s = load("scenarios/paper.toml", "exact", "smooth");
    let out = tmp("traj");
    let r = run(&s, 100, &out);
    let p = r.properties.iter().find(|p| p.name == "collision_avoidance").unwrap();
    assert_eq!(p.status, Status::Falsified);
    assert!(p.note.as_ref().unwrap().contains("not neighbours"));
    let w: Witness =
        serde_json::from_str(&std::fs::read_to_string(out.join(p.witness.as_ref().unwrap())).unwrap()).unwrap();
    assert!(certify::replay(&w).unwrap().0);
    assert_eq!(status(&r, "connectivity"), Status::Holds);
    assert_eq!(status(&r, "bounded_estimates"), Status::Holds);
    let _ = std::fs::remove_dir_all(&out);
}
