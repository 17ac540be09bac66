//! Scenario validation: each rule of the scenario format (src/scenario/check.rs) refuses bad input with one line that
//! names the field, the value and the rule, and exit status 2.

use crate::common;
use corral::system::CollisionPairs;

use std::process::Command;

const PAPER: &str = include_str!("../../scenarios/paper.toml");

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

/// Each rule of the format, broken once in scenarios/paper.toml: (what is changed, into
/// what, the fragments the one-line refusal must name).
const BROKEN: &[(&str, &str, &[&str])] = &[
    // danger not below communication; the region not bigger than communication
    ("danger = 0.5", "danger = 1.0", &["ranges.danger", "1", "smaller than ranges.communication"]),
    ("radius = 2.5", "radius = 0.9", &["region.radius", "0.9", "Assumption 2.2"]),
    // a pair exactly at R; coincident agents; a disconnected graph
    ("[-2.3, 3.3]", "[-2.0, 2.8]", &["agents.positions[1]", "distance R", "infinite"]),
    ("[-2.3, 3.3]", "[-3.0, 2.8]", &["agents.positions[1]", "distance 0"]),
    ("[-2.9, 4.0]", "[2.9, 4.0]", &["agents.positions", "not connected", "agent 4"]),
    // non-positive gains and tolerances
    ("target = 0.05", "target = -0.05", &["gains.target", "-0.05", "must be positive"]),
    ("kappa = [0.5, 4.0, 4.0]", "kappa = [0.5, 0.0, 4.0]", &["gains.kappa[1]", "must be positive"]),
    ("rtol = 1e-9", "rtol = 0.0", &["simulation.rtol", "must be positive"]),
    // Γ not symmetric positive definite
    (
        "gamma = 5.0",
        "gamma = [[1.0, 2.0, 0.0], [2.0, 1.0, 0.0], [0.0, 0.0, 1.0]]",
        &["gains.gamma", "positive definite"],
    ),
    ("gamma = 5.0", "gamma = [[1.0, 0.5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]", &["gains.gamma", "symmetric"]),
    // wrong lengths and shapes
    ("theta = [0.1, 0.5, 0.5]", "theta = [0.1, 0.5]", &["dynamics.theta", "p = 3"]),
    ("kappa = [0.5, 4.0, 4.0]", "kappa = [0.5, 4.0]", &["gains.kappa", "m = 3"]),
    ("[-2.3, 3.3]", "[-2.3, 3.3, 1.0]", &["agents.positions[1]", "exactly 2"]),
    // NaN and infinity
    ("barrier = 0.01", "barrier = nan", &["gains.barrier", "NaN", "finite"]),
    ("theta = [0.1, 0.5, 0.5]", "theta = [0.1, inf, 0.5]", &["dynamics.theta[1]", "inf", "finite"]),
    // unknown and missing keys
    ("danger = 0.5", "danger = 0.5\nsafety = 2.0", &["unknown field `safety`", "line"]),
    ("radius = 2.5\n", "", &["missing field `radius`"]),
    // unknown model and options
    ("\"integrator-chain-lip\"", "\"quadrotor\"", &["dynamics.model", "quadrotor", "must be one of"]),
    ("potentials = \"paper\"", "potentials = \"soft\"", &["options.potentials", "soft", "paper, smooth"]),
    ("collision_pairs = \"neighbors\"", "collision_pairs = \"all\"", &["options.collision_pairs", "neighbors, sensed"]),
    // an order out of range
    ("order = 3", "order = 0", &["dynamics.order", "0", "from 1 to"]),
];

#[test]
fn every_rule_refuses_with_field_value_and_rule() {
    for (from, to, expect) in BROKEN {
        refused(&with(from, to), expect);
    }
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

const HOVERCRAFT: &str = include_str!("../../scenarios/hovercraft.toml");

fn hovercraft_with(from: &str, to: &str) -> String {
    assert!(HOVERCRAFT.contains(from), "{from}");
    HOVERCRAFT.replace(from, to)
}

/// Each rule of `model = "expr"` (src/models/expr/): the field path of the entry, the
/// expression, and the position in it.
#[test]
fn bad_expressions_name_the_entry_and_the_position() {
    let cases: &[(&str, &str, &[&str])] = &[
        // an unknown name
        (
            "\"sin(y1/3)\"",
            "\"sin(z1/3)\"",
            &["dynamics.level[0].phi[0][0]", "\"sin(z1/3)\"", "position 5", "unknown name \"z1\""],
        ),
        // a state of a higher level than the table's
        ("\"0.5*cos(x1/3)\"", "\"0.5*cos(x2/3)\"", &["dynamics.level[0].phi[1][0]", "position 9", "level 2"]),
        // syntax
        ("\"sin(y1/3)\"", "\"sin(y1/3\"", &["dynamics.level[0].phi[0][0]", "position 9", "expected ')'"]),
        ("\"sin(y1/3)\"", "\"sin(y1/3))\"", &["dynamics.level[0].phi[0][0]", "position 10", "unexpected ')'"]),
        ("\"sin(y1/3)\"", "\"sin(y1 # 3)\"", &["position 8", "unexpected character '#'"]),
        ("\"sin(y1/3)\"", "\"sin(y1/0)\"", &["position 7", "divides by the constant 0"]),
        ("\"sin(y1/3)\"", "\"max(y1)\"", &["position 1", "max takes 2 arguments"]),
        ("\"sin(y1/3)\"", "\"ln(0)*y1\"", &["position 1", "not a finite number"]),
        ("\"sin(y1/3)\"", "\"\"", &["dynamics.level[0].phi[0][0]", "is empty"]),
        // a wrong shape
        (
            "gain = [[\"1\", \"-0.4*tanh(y2)\"], [\"0.4*tanh(x2)\", \"1\"]]",
            "gain = [[\"1\", \"0\", \"0\"], [\"0\", \"1\"]]",
            &["dynamics.level[1].gain", "2×2"],
        ),
        ("theta = [0.4, 0.6]", "theta = [0.4, 0.6, 1.0]", &["dynamics.level[0].phi[0]", "2 columns", "p = 3"]),
        // one table per order
        ("order = 2", "order = 3", &["dynamics.level", "2 tables", "dynamics.order = 3"]),
        // a singular or non-finite G_k, Φ_k
        (
            "gain = [[\"1\", \"0\"], [\"0\", \"1\"]]",
            "gain = [[\"1\", \"2\"], [\"0.5\", \"1\"]]",
            &["dynamics.level[0].gain", "singular"],
        ),
        (
            "gain = [[\"1\", \"-0.4*tanh(y2)\"]",
            "gain = [[\"x2\", \"-0.4*tanh(y2)\"]",
            &["dynamics.level[1].gain", "\"x2\"", "at agent 1's initial state, singular"],
        ),
        (
            "\"0.5*cos(x1/3)\"",
            "\"ln(x1 - 4.5)\"",
            &["dynamics.level[0].phi[1][0]", "\"ln(x1 - 4.5)\"", "-inf at agent 1's initial state"],
        ),
        // non-smooth functions only when accepted
        (
            "\"0.5*cos(x1/3)\"",
            "\"abs(x1)\"",
            &[
                "dynamics.level[0].phi[1][0]",
                "position 1",
                "abs is not differentiable",
                "dynamics.accept_nonsmooth = true",
            ],
        ),
        // the tables belong to model = "expr"
        ("model = \"expr\"", "model = \"vessel\"", &["dynamics.level", "only with model = \"expr\""]),
    ];
    for (from, to, expect) in cases {
        refused(&hovercraft_with(from, to), expect);
    }
    let huge = format!("\"{}\"", "x1+".repeat(2000) + "1");
    refused(&hovercraft_with("\"sin(y1/3)\"", &huge), &["dynamics.level[0].phi[0][0]", "at most 4096"]);
    let deep = format!("\"{}y1{}\"", "(".repeat(80), ")".repeat(80));
    refused(&hovercraft_with("\"sin(y1/3)\"", &deep), &["dynamics.level[0].phi[0][0]", "deeper than 64"]);
}

/// A non-smooth expression model runs when the file accepts it, and its report flags it.
#[test]
fn an_accepted_nonsmooth_model_is_flagged_in_the_report() {
    let text = hovercraft_with("\"0.5*cos(x1/3)\"", "\"0.5*cos(x1/3) + 0.1*abs(y1 - 2)\"")
        .replace("order = 2\n", "order = 2\naccept_nonsmooth = true\n");
    let dir = std::env::temp_dir().join(format!("corral-nonsmooth-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("s.toml"), text).unwrap();
    let s = corral::scenario::Scenario::load(&dir.join("s.toml"), &Default::default()).unwrap();
    let sp = common::spec_only(&[corral::certify::Property::LyapunovIdentity]);
    let c = common::certify(&s, &sp, 1, 4, &dir.join("out"));
    assert_eq!(c.report.nonsmooth_model.len(), 1, "{:?}", c.report.nonsmooth_model);
    assert!(
        c.report.nonsmooth_model[0].contains("dynamics.level[0].phi[1][0]")
            && c.report.nonsmooth_model[0].contains("abs")
    );
    let md = std::fs::read_to_string(dir.join("out/report.md")).unwrap();
    assert!(md.contains("Non-smooth model"), "{md}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Gains per agent and per pair: lengths, signs and the symmetry of pair tables.
#[test]
fn per_agent_and_pair_gains_are_checked() {
    let table = |rows: &str| with("collision = 0.3", &format!("collision = {rows}"));
    refused(
        &table("[[1, 0.3, 0.3, 0.3], [0.3, 1, 0.3, 0.3], [0.3, 0.3, 1, 0.5], [0.3, 0.3, 0.3, 1]]"),
        &["gains.collision[2][3]", "0.5", "must equal gains.collision[3][2] = 0.3", "C_ij = C_ji", "(17)"],
    );
    refused(&table("[[1, 0.3], [0.3, 1]]"), &["gains.collision", "N×N table (N = 4)"]);
    refused(
        &table("[[1, 0.3, 0.3, 0.3], [0.3, 1, 0.3, 0.3], [0.3, 0.3, 1, -0.3], [0.3, 0.3, -0.3, 1]]"),
        &["gains.collision[2][3]", "must be positive"],
    );
    refused(&with("barrier = 0.01", "barrier = [[1, 2, 3, 4]]"), &["gains.barrier", "N×N table"]);
    refused(&with("target = 0.05", "target = [0.05, 0.05]"), &["gains.target", "2 entries", "N = 4"]);
    refused(&with("target = 0.05", "target = [0.05, 0.05, 0.0, 0.05]"), &["gains.target[2]", "must be positive"]);
    refused(
        &with("kappa = [0.5, 4.0, 4.0]", "kappa = [[0.5, 4.0, 4.0], [0.5, 4.0, 4.0], [0.5, 4.0], [0.5, 4.0, 4.0]]"),
        &["gains.kappa[2]", "m = 3"],
    );
    refused(&with("kappa = [0.5, 4.0, 4.0]", "kappa = [[0.5, 4.0, 4.0]]"), &["gains.kappa", "1 entries", "N = 4"]);
    refused(&with("gamma = 5.0", "gamma = [5.0, 5.0, -1.0, 5.0]"), &["gains.gamma[2]", "must be positive"]);
    let eye = "[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]";
    let bad = "[[1.0, 0.2, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]";
    refused(&with("gamma = 5.0", &format!("gamma = [{eye}, {eye}, {eye}, {bad}]")), &["gains.gamma[3]", "symmetric"]);
    // accepted: a symmetric table, per-agent lists
    let (code, err) = run_eval(&with(
        "collision = 0.3",
        "collision = [[1, 0.3, 0.2, 0.3], [0.3, 1, 0.3, 0.3], [0.2, 0.3, 1, 0.5], [0.3, 0.3, 0.5, 1]]",
    ));
    assert_eq!(code, 0, "{err}");
    let (code, err) = run_eval(&with("gamma = 5.0", &format!("gamma = [{eye}, {eye}, {eye}, {eye}]")));
    assert_eq!(code, 0, "{err}");
}

/// A state file where an expression model's plant is not defined (G_2 singular at
/// q_{1,2} = (−1, 0)) is refused at `q[0]`, with the model's rule.
#[test]
fn a_state_where_the_plant_is_singular_is_refused() {
    let text = hovercraft_with("gain = [[\"1\", \"-0.4*tanh(y2)\"]", "gain = [[\"1 + x2\", \"-0.4*tanh(y2)\"]");
    let dir = std::env::temp_dir().join(format!("corral-singular-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("s.toml"), text).unwrap();
    // the scenario's own positions, agent 1 moving at (−1, 0)
    let pos = ["[4.5, 2.0]", "[5.2, 2.4]", "[4.6, 2.9]", "[5.3, 1.6]", "[5.9, 2.1]"];
    let qs: Vec<String> = pos
        .iter()
        .enumerate()
        .map(|(i, p)| format!("[{p}, {}]", if i == 0 { "[-1.0, 0.0]" } else { "[0.0, 0.0]" }))
        .collect();
    std::fs::write(
        dir.join("state.json"),
        format!(r#"{{"t": 0, "q": [{}], "theta_hat": [[0,0],[0,0],[0,0],[0,0],[0,0]]}}"#, qs.join(", ")),
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_corral"))
        .args(["eval", "--scenario"])
        .arg(dir.join("s.toml"))
        .arg("--state")
        .arg(dir.join("state.json"))
        .output()
        .unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    common::assert_refusal(
        out.status.code().unwrap_or(-1),
        &String::from_utf8_lossy(&out.stderr),
        &["q[0]", "agent 1's plant is not defined here", "dynamics.level[1].gain", "singular"],
    );
}

/// The sparse form of a pair table is the dense table it stands for: the same C_ij for
/// every pair, the same controller bit for bit, the same text back from the schema; its
/// rules (agents from 1 to N, two different agents, each pair once, positive gains, no
/// other key) refuse with the entry's path. A dense table past 1000 agents and a TOML
/// input of more than 2^20 values are refused before they are read, naming the sparse form.
#[test]
fn a_sparse_pair_table_is_its_dense_table() {
    use corral::scenario::{PairGain, RawScenario, Scenario};
    let dense = "collision = [[1, 0.7, 0.3, 0.3], [0.7, 1, 0.3, 0.3], [0.3, 0.3, 1, 0.2], [0.3, 0.3, 0.2, 1]]";
    let sparse = "collision = { default = 0.3, pairs = [[1, 2, 0.7], [4, 3, 0.2]] }";
    let (d, sp) = (with("collision = 0.3", dense), with("collision = 0.3", sparse));
    let sd = Scenario::parse(&d, &Default::default()).unwrap();
    let ss = Scenario::parse(&sp, &Default::default()).unwrap();
    let (gd, gs) = (&sd.system.pot.c_collision, &ss.system.pot.c_collision);
    for i in 0..4 {
        for j in (0..4).filter(|&j| j != i) {
            assert_eq!(gd.of(i, j), gs.of(i, j), "C_{}{}", i + 1, j + 1);
        }
    }
    assert_eq!((gd.min(), gs.min()), (0.2, 0.2));
    let (ed, es) =
        (corral::lyapunov::evaluate(&sd.system, &sd.initial), corral::lyapunov::evaluate(&ss.system, &ss.initial));
    assert_eq!(ed.control.u, es.control.u);
    assert_eq!((ed.v, ed.v_dot), (es.v, es.v_dot));
    // the schema writes the sparse form back and reads it as it was
    let again = RawScenario::parse(&ss.schema.to_toml().unwrap()).unwrap();
    assert_eq!(again, ss.schema);
    assert!(matches!(again.gains.collision, PairGain::Sparse { .. }));
    // every pair listed: the default stands for none
    let all = "collision = { default = 0.01, pairs = [[1, 2, 0.5], [1, 3, 0.5], [1, 4, 0.5], [2, 3, 0.5], [2, 4, 0.5], [3, 4, 0.5]] }";
    let s = Scenario::parse(&with("collision = 0.3", all), &Default::default()).unwrap();
    assert_eq!(s.system.pot.c_collision.min(), 0.5);
    let (code, err) = run_eval(&sp);
    assert_eq!(code, 0, "{err}");
    let table = |t: &str| with("collision = 0.3", &format!("collision = {t}"));
    refused(&table("{ default = 0.3, pairs = [[0, 2, 0.7]] }"), &["gains.collision.pairs[0]", "from 1 to N = 4"]);
    refused(&table("{ default = 0.3, pairs = [[1, 5, 0.7]] }"), &["gains.collision.pairs[0]", "from 1 to N = 4"]);
    refused(&table("{ default = 0.3, pairs = [[2, 2, 0.7]] }"), &["gains.collision.pairs[0]", "two different agents"]);
    refused(
        &table("{ default = 0.3, pairs = [[1, 2, 0.7], [2, 1, 0.7]] }"),
        &["gains.collision.pairs", "agents 1 and 2", "listed twice"],
    );
    refused(&table("{ default = 0.3, pairs = [[1, 2, -0.7]] }"), &["gains.collision.pairs[0][2]", "must be positive"]);
    refused(&table("{ default = 0, pairs = [] }"), &["gains.collision.default", "must be positive"]);
    refused(&table("{ default = 0.3, pair = [] }"), &["gains.collision", "pair"]);
    refused(&table("{ default = 0.3, pairs = [[1, 2]] }"), &["gains.collision.pairs[0]"]);
    // past 1000 agents a dense table is refused before it is checked entry by entry
    let mut raw =
        RawScenario::parse(&corral::scenario::generate::lattice(1001, 0.8, CollisionPairs::Sensed).unwrap()).unwrap();
    raw.gains.collision = PairGain::Table(vec![vec![0.3; 1001]; 1001]);
    let e = Scenario::from_schema(raw, &Default::default()).unwrap_err().to_string();
    assert!(e.contains("gains.collision") && e.contains("N = 1001") && e.contains("sparse form"), "{e}");
    // more than 2^20 values: refused before the TOML is parsed, naming the key holding them
    let n = corral::io::files::MAX_TOML_VALUES / 4 + 1;
    let big = format!("[1, {}]", vec!["1"; n].join(", "));
    let huge = with("collision = 0.3", &format!("collision = [{big}, {big}, {big}, {big}]"));
    refused(&huge, &["gains.collision", "values", "at most 1048576", "sparse form"]);
}
