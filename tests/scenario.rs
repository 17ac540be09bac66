//! Scenario validation: each rule of the scenario format (src/scenario/check.rs) refuses bad input with one line that
//! names the field, the value and the rule, and exit status 2.

mod common;

use std::process::Command;

const PAPER: &str = include_str!("../scenarios/paper.toml");

fn run_eval(scenario: &str) -> (i32, String) {
    let dir = std::env::temp_dir().join(format!("corral-scn-{}-{}", std::process::id(), rand_tag(scenario)));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("s.toml");
    std::fs::write(&f, scenario).unwrap();
    let state = dir.join("state.json");
    std::fs::write(&state, r#"{"t":0,"q":[[[-3.0,2.8],[0,0],[0,0]],[[-2.3,3.3],[0,0],[0,0]],[[-3.6,3.4],[0,0],[0,0]],[[-2.9,4.0],[0,0],[0,0]]],"theta_hat":[[0,0,0],[0,0,0],[0,0,0],[0,0,0]]}"#).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_corral"))
        .args(["eval", "--scenario"])
        .arg(&f)
        .arg("--state")
        .arg(&state)
        .output()
        .unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stderr).into_owned())
}

fn rand_tag(s: &str) -> u64 {
    s.bytes().fold(1469598103934665603u64, |h, b| (h ^ b as u64).wrapping_mul(1099511628211))
}

/// The refusal: exit 2, exactly one line on stderr, containing every expected fragment.
fn refused(scenario: &str, expect: &[&str]) {
    let (code, err) = run_eval(scenario);
    common::assert_refusal(code, &err, expect);
}

fn with(from: &str, to: &str) -> String {
    assert!(PAPER.contains(from), "{from}");
    PAPER.replace(from, to)
}

#[test]
fn paper_scenario_is_accepted() {
    let (code, err) = run_eval(PAPER);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn danger_not_below_communication() {
    refused(&with("danger = 0.5", "danger = 1.0"), &["ranges.danger", "1", "smaller than ranges.communication"]);
}

#[test]
fn region_not_bigger_than_communication() {
    refused(&with("radius = 2.5", "radius = 0.9"), &["region.radius", "0.9", "Assumption 2.2"]);
}

#[test]
fn pair_exactly_at_r() {
    refused(&with("[-2.3, 3.3]", "[-2.0, 2.8]"), &["agents.positions[1]", "distance R", "infinite"]);
}

#[test]
fn coincident_agents() {
    refused(&with("[-2.3, 3.3]", "[-3.0, 2.8]"), &["agents.positions[1]", "distance 0"]);
}

#[test]
fn disconnected_graph() {
    refused(&with("[-2.9, 4.0]", "[2.9, 4.0]"), &["agents.positions", "not connected", "agent 4"]);
}

#[test]
fn non_positive_gain() {
    refused(&with("target = 0.05", "target = -0.05"), &["gains.target", "-0.05", "must be positive"]);
    refused(&with("kappa = [0.5, 4.0, 4.0]", "kappa = [0.5, 0.0, 4.0]"), &["gains.kappa[1]", "must be positive"]);
}

#[test]
fn non_positive_tolerance() {
    refused(&with("rtol = 1e-9", "rtol = 0.0"), &["simulation.rtol", "must be positive"]);
}

#[test]
fn gamma_not_spd() {
    refused(
        &with("gamma = 5.0", "gamma = [[1.0, 2.0, 0.0], [2.0, 1.0, 0.0], [0.0, 0.0, 1.0]]"),
        &["gains.gamma", "positive definite"],
    );
    refused(
        &with("gamma = 5.0", "gamma = [[1.0, 0.5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]"),
        &["gains.gamma", "symmetric"],
    );
}

#[test]
fn wrong_lengths_and_shapes() {
    refused(&with("theta = [0.1, 0.5, 0.5]", "theta = [0.1, 0.5]"), &["dynamics.theta", "p = 3"]);
    refused(&with("kappa = [0.5, 4.0, 4.0]", "kappa = [0.5, 4.0]"), &["gains.kappa", "m = 3"]);
    refused(&with("[-2.3, 3.3]", "[-2.3, 3.3, 1.0]"), &["agents.positions[1]", "exactly 2"]);
}

#[test]
fn nan_and_infinity() {
    refused(&with("barrier = 0.01", "barrier = nan"), &["gains.barrier", "NaN", "finite"]);
    refused(&with("theta = [0.1, 0.5, 0.5]", "theta = [0.1, inf, 0.5]"), &["dynamics.theta[1]", "inf", "finite"]);
}

#[test]
fn unknown_and_missing_keys() {
    refused(&with("danger = 0.5", "danger = 0.5\nsafety = 2.0"), &["unknown field `safety`", "line"]);
    refused(&with("radius = 2.5\n", ""), &["missing field `radius`"]);
}

#[test]
fn unknown_model_and_options() {
    refused(&with("\"integrator-chain-lip\"", "\"quadrotor\""), &["dynamics.model", "quadrotor", "must be one of"]);
    refused(&with("potentials = \"paper\"", "potentials = \"soft\""), &["options.potentials", "soft", "paper, smooth"]);
    refused(
        &with("collision_pairs = \"neighbors\"", "collision_pairs = \"all\""),
        &["options.collision_pairs", "neighbors, sensed"],
    );
}

#[test]
fn order_out_of_range() {
    refused(&with("order = 3", "order = 0"), &["dynamics.order", "0", "from 1 to"]);
}

#[test]
fn overfull_region_is_warned_not_refused() {
    let s = with("radius = 2.5", "radius = 1.01");
    let dir = std::env::temp_dir().join(format!("corral-warn-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let big: Vec<String> = (0..30).map(|i| format!("[{}, 0.0]", 0.6 * i as f64)).collect();
    let s = s.replace("[[-3.0, 2.8], [-2.3, 3.3], [-3.6, 3.4], [-2.9, 4.0]]", &format!("[{}]", big.join(", ")));
    let f = dir.join("s.toml");
    std::fs::write(&f, s).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_corral"))
        .args(["eval", "--scenario"])
        .arg(&f)
        .args(["--state", "/nonexistent/state.json"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("warning: region.radius") && err.contains("Assumption 2.2"), "{err}");
    assert!(err.contains("/nonexistent/state.json"), "the run goes on past the warning: {err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_state_file() {
    let dir = std::env::temp_dir().join(format!("corral-state-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("state.json");
    std::fs::write(&f, r#"{"t":0,"q":[[[-3.0,2.8],[0,0]],[[-2.3,3.3],[0,0],[0,0]],[[-3.6,3.4],[0,0],[0,0]],[[-2.9,4.0],[0,0],[0,0]]],"theta_hat":[[0,0,0],[0,0,0],[0,0,0],[0,0,0]]}"#).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_corral"))
        .args(["eval", "--scenario", "scenarios/paper.toml", "--state"])
        .arg(&f)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("q[0]") && err.contains("m = 3"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
