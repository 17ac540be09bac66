//! The trajectory claims on a tube (`[proof]` in the property spec,
//! `corral::certify::claims::tube`): proved on the tube's box and horizon when its margin
//! enclosure is above 0, the sampled witness made a proved one when it is below, nothing
//! concluded from a tube that stopped short; tube.json beside report.json is the tube
//! `corral enclose` computes; bad `[proof]` settings are refused naming the field.

use crate::common;
use corral::certify::report::verdict::TubeProof;
use corral::certify::spec::{ProofSpec, PropertySpec};
use corral::certify::{Property, Status};
use corral::proof::tube;
use corral::scenario::{Overrides, Scenario};
use std::process::Command;

const TUBE_CLAIMS: [Property; 3] =
    [Property::CollisionAvoidance, Property::CollisionPairAvoidance, Property::Connectivity];

fn spec(horizon: f64, radius: f64) -> PropertySpec {
    let mut sp = common::spec_only(&TUBE_CLAIMS);
    sp.trajectories = 3;
    sp.proof = Some(ProofSpec { horizon, radius, tol: None });
    sp.validate().unwrap();
    sp
}

/// The paper's scenario with smooth potentials and sensed pairs, agents 1 and 2 placed
/// `gap` apart.
fn paper_with_gap(gap: Option<f64>) -> Scenario {
    let mut text = std::fs::read_to_string("scenarios/paper.toml").unwrap();
    if let Some(g) = gap {
        text = text.replace("[[-3.0, 2.8], [-2.3, 3.3]", &format!("[[-3.0, 2.8], [{}, 2.8]", -3.0 + g));
    }
    let ov =
        Overrides { potentials: Some("smooth".into()), collision_pairs: Some("sensed".into()), ..Overrides::default() };
    Scenario::parse(&text, &ov).unwrap()
}

fn tube_of(c: &corral::certify::ClaimReport) -> &TubeProof {
    c.proof.as_ref().and_then(|p| p.tube.as_ref()).expect("a tube record")
}

#[test]
fn a_tube_proves_the_trajectory_claims_on_its_box_and_horizon() {
    let s = paper_with_gap(None);
    let dir = tempfile::tempdir().unwrap();
    let (horizon, radius) = (0.004, 1e-7);
    let c = common::certify(&s, &spec(horizon, radius), 1, 3000, dir.path());
    // tube.json is the tube `corral enclose` writes for the same box and horizon, to the bit
    let set = tube::Settings::new(radius, horizon);
    let tb = tube::enclose(&s.system, &s.initial, &set, |_| {}).unwrap();
    let doc = tube::document(&s, &tb).unwrap();
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("tube.json")).unwrap()).unwrap();
    assert_eq!(written, doc);
    // and it re-checks from its contents alone
    let again = tube::replay::replay(&written, None).unwrap();
    assert!(again.confirmed, "{}", again.detail);
    let pr = tube::proves(&s.system, &tb);
    let safety = 0.1 * s.system.pot.r;
    for p in TUBE_CLAIMS {
        let cl = common::claim(&c.report, p);
        assert_eq!(cl.status, Status::Proved, "{p}: {:?}", cl.note);
        assert!(cl.proved);
        let t = tube_of(cl);
        assert_eq!((t.t0, t.horizon, t.reached, t.radius, t.steps), (0.0, horizon, horizon, radius, tb.pieces.len()));
        assert!(!t.covers_campaign, "4 ms of 20 s, a box of 1e-7 m against the campaign's 4.8 m");
        let [lo, hi] = t.margin.unwrap();
        assert!(lo > 0.0 && lo <= hi);
        // the margin is the enclosure of the claim's quantity measured as the runs measure it
        let q = match p {
            Property::Connectivity => {
                [s.system.pot.big_r - pr.max_neighbor_distance.hi, s.system.pot.big_r - pr.max_neighbor_distance.lo]
            }
            _ => [pr.min_pair_distance.lo - safety, pr.min_pair_distance.hi - safety],
        };
        assert!((lo - q[0]).abs() <= 1e-15 && (hi - q[1]).abs() <= 1e-15, "{p}: {:?} against {q:?}", t.margin);
        // the words say on what it is proved, and what the rest rests on
        let words = cl.verdict_words();
        assert!(words.starts_with("proved on [0, 0.004] s for the box of ρ = 1e-7"), "{words}");
        assert!(words.contains("beyond it not falsified in 2 runs"), "{words}");
        assert!(cl.method.contains("tube"), "{}", cl.method);
    }
    // every file the report names is there, the tube among them
    assert!(corral::certify::shard::files_of(common::claim(&c.report, Property::Connectivity))
        .contains(&"tube.json".to_string()));
    // a resumed run does not carry a tube's verdict over: it computes the tube again, so a
    // forged one in the interrupted report does not survive
    let mut cut = c.report.clone();
    cut.interrupted = true;
    for cl in cut.properties.iter_mut().filter(|c| TUBE_CLAIMS.contains(&c.name)) {
        cl.proof.as_mut().unwrap().tube.as_mut().unwrap().margin = Some([1e9, 1e9]);
        cl.note = Some("forged".into());
    }
    let rs = corral::certify::RunSettings { seed: 1, budget: 3000, time_limit: 600.0, out: dir.path().to_path_buf() };
    let sp = spec(horizon, radius);
    let resumed =
        corral::certify::certify_planned(&s, &sp, &rs, &|_, _, _| {}, Some(&cut), corral::certify::Plan::default())
            .unwrap()
            .report;
    let json = |r: &corral::certify::Report| serde_json::to_string(r).unwrap();
    assert_eq!(json(&resumed), json(&c.report));
}

#[test]
fn a_tube_that_proves_a_violation_makes_the_witness_a_proved_one() {
    // agents 1 and 2 start 0.45 m apart, inside the danger range r = 0.5 m; with the safety
    // distance at r the claim is violated from t = 0 by every trajectory of the box
    let s = paper_with_gap(Some(0.45));
    let mut sp = spec(0.002, 1e-7);
    sp.safety_fraction = 1.0;
    let dir = tempfile::tempdir().unwrap();
    let c = common::certify(&s, &sp, 1, 3000, dir.path());
    for p in [Property::CollisionAvoidance, Property::CollisionPairAvoidance] {
        let cl = common::claim(&c.report, p);
        assert_eq!(cl.verdict(), "falsified (proved)", "{p}: {:?}", cl.note);
        let [lo, hi] = tube_of(cl).margin.unwrap();
        assert!(hi < 0.0 && lo <= hi && hi > -0.0501, "{p}: [{lo}, {hi}]");
        // the witness beside the proof replays
        let w = common::witness(dir.path(), cl);
        assert!(corral::certify::replay(&w).unwrap().confirmed, "{p}");
    }
    let conn = common::claim(&c.report, Property::Connectivity);
    assert_eq!(conn.status, Status::Proved, "{:?}", conn.note);
}

#[test]
fn a_tube_that_stops_short_decides_nothing() {
    // from a box of 1e-3 the tube stops near 2.3 ms: the claims keep the runs' verdict
    let s = paper_with_gap(None);
    let dir = tempfile::tempdir().unwrap();
    let c = common::certify(&s, &spec(0.004, 1e-3), 1, 3000, dir.path());
    for p in TUBE_CLAIMS {
        let cl = common::claim(&c.report, p);
        assert_eq!(cl.status, Status::Holds, "{p}: {:?}", cl.note);
        assert!(!cl.proved && cl.proof.is_none());
        let note = cl.note.as_deref().unwrap();
        assert!(note.contains("decides nothing") && note.contains("no step from there could be validated"), "{note}");
        assert!(cl.verdict_words().starts_with("not falsified in 2 runs"));
    }
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("tube.json")).unwrap()).unwrap();
    assert_eq!(doc["complete"], false);
}

#[test]
fn bad_proof_settings_are_refused_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let base = std::fs::read_to_string("properties/paper.toml").unwrap();
    let out = dir.path().join("out");
    let cases: [(&str, &[&str]); 7] = [
        ("horizon = 0.0", &["proof.horizon", "positive"]),
        ("horizon = -1.0", &["proof.horizon"]),
        ("horizon = nan", &["proof.horizon"]),
        ("horizon = 1e9", &["proof.horizon", "simulation.t_end = 20"]),
        ("horizon = 0.01\nradius = -1.0", &["proof.radius", "≥ 0"]),
        ("horizon = 0.01\nradius = inf", &["proof.radius"]),
        ("horizon = 0.01\ntol = 0.0", &["proof.tol"]),
    ];
    for (table, expect) in cases {
        let path = dir.path().join("spec.toml");
        std::fs::write(&path, format!("{base}\n[proof]\n{table}\n")).unwrap();
        let o = Command::new(env!("CARGO_BIN_EXE_corral"))
            .args(["certify", "--scenario", "scenarios/paper.toml", "--properties"])
            .arg(&path)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        common::assert_refusal(o.status.code().unwrap(), &String::from_utf8_lossy(&o.stderr), expect);
        assert!(!out.exists(), "{table}: a refused run writes nothing");
    }
    // a loop a tube does not hold (sampled control)
    let sampled = dir.path().join("sampled.toml");
    let text = std::fs::read_to_string("scenarios/paper.toml").unwrap() + "\n[implementation]\nsample_period = 0.01\n";
    std::fs::write(&sampled, text).unwrap();
    let path = dir.path().join("spec.toml");
    std::fs::write(&path, format!("{base}\n[proof]\nhorizon = 0.01\n")).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_corral"))
        .args(["certify", "--scenario"])
        .arg(&sampled)
        .arg("--properties")
        .arg(&path)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    common::assert_refusal(
        o.status.code().unwrap(),
        &String::from_utf8_lossy(&o.stderr),
        &["implementation", "sampled"],
    );
    assert!(!out.exists());
}

#[test]
fn a_tube_over_the_whole_horizon_and_the_campaigns_support_proves_the_claim_as_searched() {
    // two neighbours over a horizon of 0.05 s; the campaign draws the scenario's own state
    // (no shift, no jitter), so a box of 1e-9 holds every initial condition it can draw
    let mut s = common::pair();
    s.sim.t_end = 0.05;
    let mut sp = spec(0.05, 1e-9);
    sp.domain.offset = 0.0;
    sp.domain.jitter = 0.0;
    let dir = tempfile::tempdir().unwrap();
    let c = common::certify(&s, &sp, 1, 3000, dir.path());
    for p in TUBE_CLAIMS {
        let cl = common::claim(&c.report, p);
        assert_eq!(cl.status, Status::Proved, "{p}: {:?}", cl.note);
        assert!(tube_of(cl).covers_campaign, "{p}");
        assert_eq!(cl.verdict_words(), "proved on [0, 0.05] s for every initial condition the campaign draws");
        assert!(cl
            .proof
            .as_ref()
            .unwrap()
            .statement
            .contains("holds every initial condition the campaign's law draws"));
    }
    // with a jitter the box of 1e-9 no longer holds the campaign's draws
    sp.domain.jitter = 1e-6;
    let dir = tempfile::tempdir().unwrap();
    let c = common::certify(&s, &sp, 1, 3000, dir.path());
    let cl = common::claim(&c.report, Property::Connectivity);
    assert_eq!(cl.status, Status::Proved);
    assert!(!tube_of(cl).covers_campaign);
}
