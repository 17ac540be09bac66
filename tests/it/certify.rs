//! The certificate checker: a planted bug is found and replays; the exact controller with
//! smooth potentials survives; SCP finds a known maximum; the continuity search finds the
//! jump of the paper's potentials and none with the smooth ones; reports do not depend
//! on the thread count.

use crate::common;

use crate::common::{claim, shipped, single_agent, spec, tmp, witness};
use corral::certify::search::scp;
use corral::certify::{self, spec::PropertySpec, Kind, Property, Report, Status};
use corral::scenario::Scenario;

/// Certify with the default spec; the vessel's simulations take a minute each, so the
/// claims checked on simulated runs are skipped for it here.
fn run(s: &Scenario, budget: usize, out: &std::path::Path) -> Report {
    let mut sp = spec();
    if s.name == "vessel" {
        sp.skip = Property::ALL
            .iter()
            .filter(|p| matches!(p.kind(), Kind::Trajectory | Kind::Asymptotic))
            .map(|p| p.name().to_string())
            .collect();
    }
    common::certify(s, &sp, 3, budget, out).report
}

fn status(r: &Report, p: Property) -> Status {
    claim(r, p).status
}

#[test]
fn planted_bug_is_falsified_and_replays() {
    let s = shipped("paper", Some("mutant-alpha2"), Some("smooth"), None);
    let out = tmp("mutant");
    let r = run(&s, 300, &out);
    assert_eq!(status(&r, Property::LyapunovIdentity), Status::Falsified);
    let w = witness(&out, claim(&r, Property::LyapunovIdentity));
    let again = certify::replay(&w).unwrap();
    // the replayed margin is negative beyond its error bound, the same sign as the report's
    assert!(again.confirmed && again.margin + again.error < 0.0, "replay: {again:?}");
    let reported = claim(&r, Property::LyapunovIdentity).worst.unwrap();
    assert!(reported < 0.0 && (w.margin - reported).abs() <= 1e-12 * reported.abs(), "{} vs {reported}", w.margin);
    // the same state under the exact controller does not violate the identity
    let mut fixed = w.clone();
    fixed.options.insert("controller".into(), "exact".into());
    let again = certify::replay(&fixed).unwrap();
    assert!(!again.confirmed && again.margin > 0.0, "exact at the witness: {again:?}");
    // from the command line too: exit 0 confirmed
    let out_cli = std::process::Command::new(env!("CARGO_BIN_EXE_corral"))
        .arg("replay")
        .arg(out.join(claim(&r, Property::LyapunovIdentity).witness.as_ref().unwrap()))
        .output()
        .unwrap();
    assert_eq!(out_cli.status.code(), Some(0));
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn exact_smooth_holds_on_pointwise_claims() {
    for path in ["paper", "vessel"] {
        let s = shipped(path, Some("exact"), Some("smooth"), None);
        let out = tmp("exact-smooth");
        let r = run(&s, 200, &out);
        for name in [
            Property::PotentialProperties,
            Property::PairCancellation,
            Property::LyapunovIdentity,
            Property::LyapunovDecrease,
            Property::Continuity,
        ] {
            // Properties 1–3 are proved; the others hold on what was searched
            let expected = if name == Property::PotentialProperties { Status::Proved } else { Status::Holds };
            assert_eq!(status(&r, name), expected, "{path}: {name}");
            assert!(claim(&r, name).checked > 0);
            assert!(claim(&r, name).worst.unwrap() >= 0.0, "{path}: {name}: a margin, non-negative when it holds");
        }
        // every registered property is in the report, none silently skipped
        assert_eq!(r.properties.len(), Property::ALL.len());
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
    let s = scp::ScpSettings { steps: 60, radius: 0.2, min_radius: 1e-9, deadline: None };
    let r = scp::maximise(vec![0.0, 0.0], &f, &grad, &cons, &feas, &s, 10_000, f64::INFINITY);
    let best = -(5f64.sqrt() - 1.0).powi(2);
    assert!((r.value - best).abs() < 1e-6, "{} vs {best}", r.value);
    assert!((r.x[0] - 2.0 / 5f64.sqrt()).abs() < 1e-3 && (r.x[1] - 1.0 / 5f64.sqrt()).abs() < 1e-3, "{:?}", r.x);
    assert!(r.statuses.get("Solved").copied().unwrap_or(0) > 0);
}

#[test]
fn continuity_finds_the_jump_of_the_paper_potentials() {
    for m in [2, 3] {
        let out = tmp("cont");
        let r = run(&single_agent(m, "paper"), 400, &out);
        assert_eq!(status(&r, Property::Continuity), Status::Falsified, "m = {m}");
        let _ = std::fs::remove_dir_all(&out);
        let out = tmp("cont-smooth");
        let r = run(&single_agent(m, "smooth"), 400, &out);
        assert_eq!(status(&r, Property::Continuity), Status::Holds, "m = {m}");
        assert!(claim(&r, Property::Continuity).checked >= 10);
        let _ = std::fs::remove_dir_all(&out);
    }
}

#[test]
fn report_is_the_same_for_any_thread_count() {
    let s = shipped("vessel", Some("paper"), Some("smooth"), None);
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
    // the promise holds because no limit cut the search, and the report says so
    let r: Report = serde_json::from_str(&reports[0]).unwrap();
    assert!(!r.time_limit_cut && r.properties.iter().all(|p| !p.time_limit_cut));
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
    let s = shipped("paper", Some("exact"), Some("smooth"), None);
    let out = tmp("traj");
    let r = run(&s, 100, &out);
    let p = claim(&r, Property::CollisionAvoidance);
    assert_eq!(p.status, Status::Falsified);
    assert!(p.note.as_ref().unwrap().contains("not neighbours"));
    let w = witness(&out, p);
    assert!(certify::replay(&w).unwrap().confirmed);
    // one sign convention: the witness is the worst run, its margin the report's, negative
    assert!(w.margin < 0.0 && w.margin == p.worst.unwrap(), "{} vs {:?}", w.margin, p.worst);
    assert!(w.encounter.is_some(), "a collision witness says how the pair meets");
    assert_eq!(status(&r, Property::Connectivity), Status::Holds);
    // the proof covers collision pairs only: those stay apart
    assert_eq!(status(&r, Property::CollisionPairAvoidance), Status::Holds);
    // bounded for all time is not decided by finite runs
    assert_eq!(status(&r, Property::BoundedEstimates), Status::Inconclusive);
    let _ = std::fs::remove_dir_all(&out);
}

/// The second planted bug (the B_{ρ−1}Γτ_ρ term dropped) changes nothing where α does not
/// depend on Θ̂ (the paper's matched example: the identity holds) and is found on the
/// vessel, whose uncertainty enters at every order; its witness replays.
#[test]
fn planted_b_gamma_tau_is_found_where_alpha_depends_on_the_estimates() {
    let only = common::spec_only(&[Property::LyapunovIdentity]);
    let out = tmp("mutant-bgt-paper");
    let s = shipped("paper", Some("mutant-b-gamma-tau"), Some("smooth"), None);
    let r = common::certify(&s, &only, 3, 200, &out).report;
    assert_eq!(status(&r, Property::LyapunovIdentity), Status::Holds);
    let _ = std::fs::remove_dir_all(&out);
    let out = tmp("mutant-bgt-vessel");
    let s = shipped("vessel", Some("mutant-b-gamma-tau"), Some("smooth"), None);
    let r = common::certify(&s, &only, 3, 200, &out).report;
    assert_eq!(status(&r, Property::LyapunovIdentity), Status::Falsified);
    assert!(certify::replay(&witness(&out, claim(&r, Property::LyapunovIdentity))).unwrap().confirmed);
    let _ = std::fs::remove_dir_all(&out);
}

/// The two planted tuning-function bugs of the teaching path's exercises (proofs/README.md):
/// a sign error in τ_ρ and the update law Γ⁻¹τ_m. Both break (17) on the paper's scenario
/// (Θ̂ ≠ Θ; Γ = 5 I ≠ I), and the exact controller at the witness state does not.
#[test]
fn planted_tuning_bugs_are_found() {
    for bug in ["mutant-tau-sign", "mutant-gamma-inverse"] {
        identity_broken_by(&shipped("paper", Some(bug), Some("smooth"), None), bug);
    }
}

/// certify (seed 3, budget 200) falsifies (17) for the planted bug of `s`, the witness
/// replays, and the exact controller at the witness state does not violate (17).
fn identity_broken_by(s: &corral::scenario::Scenario, bug: &str) {
    let only = common::spec_only(&[Property::LyapunovIdentity]);
    let out = tmp(bug);
    let r = common::certify(s, &only, 3, 200, &out).report;
    assert_eq!(status(&r, Property::LyapunovIdentity), Status::Falsified, "{bug}");
    let w = witness(&out, claim(&r, Property::LyapunovIdentity));
    assert!(certify::replay(&w).unwrap().confirmed, "{bug}");
    let mut fixed = w.clone();
    fixed.options.insert("controller".into(), "exact".into());
    assert!(!certify::replay(&fixed).unwrap().confirmed, "{bug}: the exact controller at its witness");
    let _ = std::fs::remove_dir_all(&out);
}

/// The third planted tuning-function bug, `mutant-own-agent` (each agent's tuning function
/// from its own errors only): on the paper's matched example the sums it drops do not
/// occur, so it is the exact law bit for bit; on the vessel certify falsifies (17), the
/// witness replays, and the exact controller at the witness state does not break it.
#[test]
fn own_agent_tuning_functions_break_the_identity_only_with_unmatched_uncertainty() {
    let paper = shipped("paper", Some("exact"), Some("smooth"), None);
    let own = shipped("paper", Some("mutant-own-agent"), Some("smooth"), None);
    for seed in 0..5 {
        let pt = common::state(&paper, seed).expect("an admissible state");
        let (a, b) = (corral::lyapunov::evaluate(&paper.system, &pt), corral::lyapunov::evaluate(&own.system, &pt));
        assert_eq!(a.control.u, b.control.u, "seed {seed}");
        assert_eq!(a.control.theta_hat_dot, b.control.theta_hat_dot, "seed {seed}");
    }
    identity_broken_by(&shipped("vessel", Some("mutant-own-agent"), Some("smooth"), None), "mutant-own-agent");
}

/// The default spec with `n` trajectory runs.
fn spec_with_runs(n: usize) -> corral::certify::spec::PropertySpec {
    let mut sp = spec();
    sp.trajectories = n;
    sp
}

/// A trajectory claim reports its campaign statistic: violations k of the n sampled runs
/// that decide it (the scenario's own run left out) and the 95 % Clopper–Pearson interval,
/// which holds k/n; a witness exists exactly when a violation was confirmed.
#[test]
fn trajectory_claims_report_violations_with_an_interval() {
    let (s, out, sp) = (common::paper(), tmp("campaign"), spec_with_runs(24));
    let r = common::certify(&s, &sp, 1, 100, &out).report;
    for p in [
        Property::CollisionAvoidance,
        Property::CollisionPairAvoidance,
        Property::Connectivity,
        Property::LyapunovAlongRuns,
    ] {
        let c = claim(&r, p);
        let (k, n) = (c.violations.unwrap(), c.runs.unwrap());
        assert!(k <= n && n <= 23, "{p}: {k}/{n}");
        let [lo, hi] = c.interval.unwrap();
        assert_eq!(c.interval, certify::campaign::stats::clopper_pearson(k, n, 0.95), "{p}");
        let f = k as f64 / n as f64;
        assert!(lo <= f && f <= hi && (k > 0 || lo == 0.0), "{p}: {f} in [{lo}, {hi}]");
        assert!(c.note.as_deref().unwrap().contains(&format!("{k} of {n} sampled runs")), "{p}");
    }
    // the paper's exact controller lets non-neighbours meet from most starts; collision
    // pairs never do on these runs
    assert!(claim(&r, Property::CollisionAvoidance).violations.unwrap() > 0);
    assert_eq!(claim(&r, Property::CollisionPairAvoidance).violations, Some(0));
    assert!(claim(&r, Property::PairCancellation).interval.is_none());
    let _ = std::fs::remove_dir_all(&out);
}

/// A search the wall clock cuts short says so, claim by claim and in the report: the
/// determinism promise is for reports with `time_limit_cut = false`.
#[test]
fn a_search_cut_by_the_time_limit_says_so() {
    let (s, out, sp) = (common::paper(), tmp("cut"), spec_with_runs(50));
    let rs = certify::RunSettings { seed: 1, budget: 3000, time_limit: 1e-3, out: out.clone() };
    let r = certify::certify(&s, &sp, &rs, &|_, _, _| {}).unwrap().report;
    assert!(r.time_limit_cut);
    assert!(claim(&r, Property::LyapunovIdentity).time_limit_cut);
    assert!(claim(&r, Property::CollisionAvoidance).time_limit_cut);
    assert!(!claim(&r, Property::PotentialProperties).time_limit_cut, "sampled without a limit");
    let _ = std::fs::remove_dir_all(&out);
}

/// A search that makes no check says so (`not_checked`, exit 3), never `holds`; a claim that
/// holds on random draws states the bound they give.
#[test]
fn no_claim_holds_on_zero_checks() {
    let s = common::paper();
    let out = tmp("zero");
    let mut sp = common::spec_only(&[Property::LyapunovIdentity, Property::PotentialProperties]);
    sp.domain.eps = 100.0; // no state keeps every pair 100 m apart and neighbours within R
    let r = common::certify(&s, &sp, 1, 200, &out).report;
    let c = claim(&r, Property::LyapunovIdentity);
    assert_eq!((c.status, c.checked), (Status::NotChecked, 0), "{:?}", c.note);
    let p = claim(&r, Property::PotentialProperties);
    // proved, and its sampled checks still state what they bound
    assert_eq!(p.status, Status::Proved);
    let b = p.draw_bound.expect("a bound for random draws");
    assert!((b.p95 - (1.0 - 0.05f64.powf(1.0 / b.draws as f64))).abs() < 1e-15 && b.p95 < 0.05);
    let spec_file = out.join("spec.toml");
    std::fs::write(&spec_file, toml::to_string(&sp).unwrap()).unwrap();
    let code = std::process::Command::new(env!("CARGO_BIN_EXE_corral"))
        .args(["certify", "--scenario", "scenarios/paper.toml", "--budget", "200", "--properties"])
        .arg(&spec_file)
        .arg("--out")
        .arg(out.join("cli"))
        .output()
        .unwrap()
        .status
        .code();
    assert_eq!(code, Some(3));
    let _ = std::fs::remove_dir_all(&out);
}
