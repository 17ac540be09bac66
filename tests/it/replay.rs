//! Replay against forged and tampered witnesses: every number that decides a verdict is
//! recomputed from the scenario, options and property spec the witness embeds, so a
//! witness edited to say more than its evidence is refused (bad input, exit 2) or not
//! confirmed (exit 1) — never confirmed, never a panic.

use crate::common;

use crate::common::{claim, shipped, spec_only, tmp};
use corral::certify::{self, Property, Witness};
use corral::io::StateFile;
use serde_json::{json, Value};

/// What replay made of a witness.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Outcome {
    /// refused as bad input (the JSON is no witness, or replay returned an error)
    Refused,
    /// replayed, violation not confirmed
    NotConfirmed,
    /// replayed and confirmed
    Confirmed,
}

fn outcome(v: &Value) -> Outcome {
    let Ok(w) = serde_json::from_value::<Witness>(v.clone()) else { return Outcome::Refused };
    match certify::replay(&w) {
        Err(_) => Outcome::Refused,
        Ok(r) if r.confirmed => Outcome::Confirmed,
        Ok(_) => Outcome::NotConfirmed,
    }
}

/// The genuine witnesses the forgeries start from: the planted bug's identity witness,
/// the paper potentials' continuity witness, the unprotected pair's collision witness,
/// and the ring's equilibrium witness.
fn genuine() -> [Value; 4] {
    let find = |name: &str, s: corral::scenario::Scenario, p: Property, budget: usize| -> Value {
        let out = tmp(name);
        let mut sp = spec_only(&[p]);
        sp.equilibria.starts = 2;
        let r = common::certify(&s, &sp, 3, budget, &out).report;
        let c = claim(&r, p);
        let path = if p == Property::RegionConvergence {
            out.join("counterexamples/region_convergence_equilibrium.json")
        } else {
            out.join(c.witness.as_ref().unwrap_or_else(|| panic!("{name}: no witness")))
        };
        let v: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let _ = std::fs::remove_dir_all(&out);
        assert_eq!(outcome(&v), Outcome::Confirmed, "{name}: the genuine witness replays");
        v
    };
    [
        find(
            "forge-id",
            shipped("paper", Some("mutant-alpha2"), Some("smooth"), None),
            Property::LyapunovIdentity,
            300,
        ),
        find("forge-cont", shipped("paper", None, Some("paper"), None), Property::Continuity, 400),
        find("forge-coll", shipped("paper", None, Some("paper"), None), Property::CollisionAvoidance, 100),
        find("forge-eq", common::ring(), Property::RegionConvergence, 10),
    ]
}

/// `v` with the changes `f` makes.
fn with(v: &Value, f: impl FnOnce(&mut Value)) -> Value {
    let mut v = v.clone();
    f(&mut v);
    v
}

/// `v` relabelled as a potential_properties witness (threshold 0), with the zero-inside
/// check of P_0 at distance `d` when given.
fn as_potentials(v: &Value, d: Option<f64>) -> Value {
    with(v, |v| {
        v["property"] = json!("potential_properties");
        v["threshold"] = json!(0.0);
        if let Some(d) = d {
            v["function_point"] = json!({"check": "target_zero_inside", "dir": [1.0, 0.0], "d": d, "d2": d});
        }
    })
}

/// The scenario's initial state as a state file (for forgeries made from scratch).
fn initial_state() -> Value {
    let s = common::paper();
    serde_json::to_value(StateFile::from_point(&s.system, &s.initial)).unwrap()
}

#[test]
fn forged_and_tampered_witnesses_are_refused_or_not_confirmed() {
    use Outcome::*;
    let [id, cont, coll, eq] = genuine();
    let agent = cont["crossing"]["agent"].as_u64().unwrap();
    // the identity witness relabelled as a decrease witness at the paper scenario's initial
    // state, under the exact controller and the paper's potentials
    let at_initial_state = with(&id, |v| {
        v["property"] = json!("lyapunov_decrease");
        v["options"]["controller"] = json!("exact");
        v["options"]["potentials"] = json!("paper");
        v["state"] = initial_state();
    });
    let cases: Vec<(&str, Value, Outcome)> = vec![
        // the pointwise identity witness
        ("identity: threshold −1", with(&id, |v| v["threshold"] = json!(-1.0)), Refused),
        ("identity: threshold 0.5", with(&id, |v| v["threshold"] = json!(0.5)), Refused),
        (
            "identity: controller edited to exact",
            with(&id, |v| v["options"]["controller"] = json!("exact")),
            NotConfirmed,
        ),
        (
            "identity: spec tolerance negative",
            with(&id, |v| v["spec"]["tolerances"]["identity"] = json!(-1.0)),
            Refused,
        ),
        (
            "identity: exact controller, tolerance 1e-300 in spec and witness",
            with(&id, |v| {
                v["options"]["controller"] = json!("exact");
                v["spec"]["tolerances"]["identity"] = json!(1e-300);
                v["threshold"] = json!(1e-300);
            }),
            NotConfirmed,
        ),
        ("identity: relabelled as decrease", with(&id, |v| v["property"] = json!("lyapunov_decrease")), Refused),
        (
            "decrease: forged at the paper scenario's initial state, exact controller, threshold −1",
            with(&at_initial_state, |v| v["threshold"] = json!(-1.0)),
            Refused,
        ),
        (
            "decrease: the same with the spec's threshold",
            with(&at_initial_state, |v| v["threshold"] = v["spec"]["tolerances"]["decrease"].clone()),
            NotConfirmed,
        ),
        (
            "identity: two agents at one point",
            with(&id, |v| v["state"]["q"][1][0] = v["state"]["q"][0][0].clone()),
            Refused,
        ),
        ("identity: an order missing", with(&id, |v| v["state"]["q"][0].as_array_mut().unwrap().truncate(2)), Refused),
        ("identity: scenario text garbage", with(&id, |v| v["scenario_source"] = json!("name = [")), Refused),
        ("identity: unknown controller", with(&id, |v| v["options"]["controller"] = json!("foo")), Refused),
        ("unknown property", with(&id, |v| v["property"] = json!("foo")), Refused),
        ("a claim without witnesses", with(&id, |v| v["property"] = json!("bounded_estimates")), Refused),
        ("relabelled as potential_properties (no function point)", as_potentials(&id, None), Refused),
        (
            "potential_properties: forged where P_0 is zero inside Ω, as it should be",
            as_potentials(&id, Some(0.5)),
            NotConfirmed,
        ),
        ("potential_properties: the zero-inside check applied far outside Ω", as_potentials(&id, Some(50.0)), Refused),
        ("no spec", with(&id, |v| drop(v.as_object_mut().unwrap().remove("spec"))), Refused),
        // the continuity witness
        ("continuity: threshold 10", with(&cont, |v| v["threshold"] = json!(10.0)), Refused),
        ("continuity: agent 99", with(&cont, |v| v["crossing"]["agent"] = json!(99)), Refused),
        ("continuity: partner = agent", with(&cont, |v| v["crossing"]["partner"] = json!(agent)), Refused),
        ("continuity: zero direction", with(&cont, |v| v["crossing"]["dir"] = json!([0.0, 0.0])), Refused),
        ("continuity: gaps [1, 0.9]", with(&cont, |v| v["crossing"]["gaps"] = json!([1.0, 0.9])), Refused),
        (
            "continuity: smooth potentials, gaps [1, 0.9], state off every surface",
            with(&cont, |v| {
                v["options"]["potentials"] = json!("smooth");
                v["crossing"]["gaps"] = json!([1.0, 0.9]);
                v["spec"]["continuity"]["gaps"] = json!([1.0, 0.9]);
                let q = &mut v["state"]["q"][agent as usize][0];
                q[0] = json!(q[0].as_f64().unwrap() + 0.3);
            }),
            Refused,
        ),
        (
            "continuity: state moved 1 mm off the surface",
            with(&cont, |v| {
                let q = &mut v["state"]["q"][agent as usize][0];
                q[1] = json!(q[1].as_f64().unwrap() + 1e-3);
            }),
            Refused,
        ),
        (
            "continuity: potentials edited to smooth",
            with(&cont, |v| v["options"]["potentials"] = json!("smooth")),
            NotConfirmed,
        ),
        // the collision witness
        ("collision: threshold 10 (as a safety distance)", with(&coll, |v| v["threshold"] = json!(10.0)), Refused),
        (
            "collision: spec safety fraction 20",
            with(&coll, |v| {
                v["spec"]["safety_fraction"] = json!(20.0);
                v["threshold"] = json!(10.0);
            }),
            Refused,
        ),
        (
            "collision: an agent moved out of the graph",
            with(&coll, |v| {
                let q = &mut v["state"]["q"][0][0];
                q[0] = json!(q[0].as_f64().unwrap() + 5.0);
            }),
            Refused,
        ),
        ("collision: reported margin tampered", with(&coll, |v| v["margin"] = json!(1000.0)), Confirmed),
        (
            "collision: relabelled as collision_pair_avoidance (agents 1 and 4 are no collision pair)",
            with(&coll, |v| v["property"] = json!("collision_pair_avoidance")),
            NotConfirmed,
        ),
        (
            "collision: relabelled as lyapunov_along_runs (threshold is the safety distance)",
            with(&coll, |v| v["property"] = json!("lyapunov_along_runs")),
            Refused,
        ),
        // the equilibrium witness
        ("equilibrium: threshold 1", with(&eq, |v| v["threshold"] = json!(1.0)), Refused),
        (
            "region_convergence: a run witness without its equilibrium",
            with(&eq, |v| drop(v.as_object_mut().unwrap().remove("equilibrium"))),
            Refused,
        ),
        (
            "equilibrium: classified as a local minimum",
            with(&eq, |v| v["equilibrium"]["equilibrium"]["kind"] = json!("local_minimum")),
            NotConfirmed,
        ),
        (
            // out of the box of its proof: bad input
            "equilibrium: pulled 4 % inwards",
            with(&eq, |v| {
                for q in v["state"]["q"].as_array_mut().unwrap() {
                    for c in 0..2 {
                        q[0][c] = json!(0.96 * q[0][c].as_f64().unwrap());
                    }
                }
            }),
            Refused,
        ),
        (
            // and with the proof removed, a floating-point witness that does not replay
            "equilibrium: pulled 4 % inwards, no proof",
            with(&eq, |v| {
                v.as_object_mut().unwrap().remove("proof");
                for q in v["state"]["q"].as_array_mut().unwrap() {
                    for c in 0..2 {
                        q[0][c] = json!(0.96 * q[0][c].as_f64().unwrap());
                    }
                }
            }),
            NotConfirmed,
        ),
        (
            "equilibrium: its proof holds a coordinate that does not exist",
            with(&eq, |v| v["proof"]["held"][0]["axis"] = json!(7)),
            NotConfirmed,
        ),
        (
            "equilibrium: its proof's box is not finite",
            with(&eq, |v| v["proof"]["radius"] = json!(1e308)),
            NotConfirmed,
        ),
        (
            "equilibrium: its proof's box shrunk below what the Krawczyk test needs",
            with(&eq, |v| v["proof"]["radius"] = json!(1e-300)),
            NotConfirmed,
        ),
    ];
    assert!(cases.len() >= 20);
    let mut wrong = Vec::new();
    for (name, v, expected) in &cases {
        let got = outcome(v);
        if got != *expected {
            wrong.push(format!("{name}: expected {expected:?}, got {got:?}"));
        }
    }
    assert!(wrong.is_empty(), "{} of {} cases wrong:\n{}", wrong.len(), cases.len(), wrong.join("\n"));

    // the tampered margin is not what replay reports: it recomputes it, negative (violated)
    // and equal to the search's re-check; the witness's margin is the report's
    let w: Witness = serde_json::from_value(with(&coll, |v| v["margin"] = json!(1000.0))).unwrap();
    let r = certify::replay(&w).unwrap();
    assert!((r.margin - w.recheck[0]).abs() <= 1e-9 && r.margin < 0.0, "{r:?}");
    let genuine: Witness = serde_json::from_value(coll.clone()).unwrap();
    assert!((genuine.margin - r.margin).abs() <= 1e-3 * r.margin.abs(), "{} vs {}", genuine.margin, r.margin);
    assert!(
        r.detail
            .as_deref()
            .is_some_and(|d| d.contains("agents 1 and 4") && d.contains("stay closer than the safety distance")),
        "{r:?}"
    );

    // from the command line: one line and exit 2 for a refusal, 1 for not confirmed, 0 confirmed
    let dir = tmp("forge-cli");
    std::fs::create_dir_all(&dir).unwrap();
    for (file, v, code) in [
        ("refused.json", with(&cont, |v| v["crossing"]["agent"] = json!(99)), 2),
        ("not-confirmed.json", with(&id, |v| v["options"]["controller"] = json!("exact")), 1),
        ("confirmed.json", coll.clone(), 0),
    ] {
        let path = dir.join(file);
        std::fs::write(&path, serde_json::to_string(&v).unwrap()).unwrap();
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_corral")).arg("replay").arg(&path).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{file}: {err}");
        if code == 2 {
            assert_eq!(err.trim_end().lines().count(), 1, "{err}");
            assert!(err.contains("witness.crossing.agent"), "{err}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `replay --time-limit` gives a re-simulation the time its embedded spec did not: a
/// collision witness whose spec allows a microsecond is undecided (exit 3), the same file
/// with `--time-limit 600` is confirmed (exit 0), and a limit that is no time is refused
/// naming the flag (exit 2).
#[test]
fn replay_takes_a_time_limit_of_its_own() {
    let out = tmp("replay-time-limit");
    let mut sp = spec_only(&[Property::CollisionAvoidance]);
    sp.equilibria.starts = 2;
    let s = shipped("paper", None, Some("paper"), None);
    let r = common::certify(&s, &sp, 3, 100, &out).report;
    let w = out.join(claim(&r, Property::CollisionAvoidance).witness.as_ref().expect("a collision witness"));
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(&w).unwrap()).unwrap();
    // the witness embeds the settings the run used (the spec's own were other), as replay reads them
    assert_ne!((sp.budget, sp.time_limit), (100, 600.0));
    assert_eq!(
        (v["spec"]["seed"].as_u64(), v["spec"]["budget"].as_u64(), v["spec"]["time_limit"].as_f64()),
        (Some(3), Some(100), Some(600.0))
    );
    v["spec"]["time_limit"] = json!(1e-6);
    let short = out.join("short.json");
    std::fs::write(&short, serde_json::to_string(&v).unwrap()).unwrap();
    let replay = |extra: &[&str]| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_corral"))
            .arg("replay")
            .arg(&short)
            .args(extra)
            .output()
            .unwrap();
        (o.status.code(), String::from_utf8_lossy(&o.stdout).to_string() + &String::from_utf8_lossy(&o.stderr))
    };
    let (code, text) = replay(&[]);
    assert_eq!(code, Some(3), "{text}");
    assert!(text.contains("UNDECIDED") && text.contains("--time-limit"), "{text}");
    let (code, text) = replay(&["--time-limit", "600"]);
    assert_eq!(code, Some(0), "{text}");
    for bad in ["0", "-1", "nan", "1e9"] {
        let (code, text) = replay(&[&format!("--time-limit={bad}")]);
        assert_eq!(code, Some(2), "{bad}: {text}");
        assert!(text.contains("--time-limit"), "{bad}: {text}");
    }
    let _ = std::fs::remove_dir_all(&out);
}
