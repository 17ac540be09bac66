//! Sound under legal inputs: no setting a user may legally write — a plant undefined away
//! from the formation, a scale of lengths and gains, a loose tolerance, close gaps, a
//! coarse output grid — makes a verdict stronger than the truth. One test per class of
//! defect; each failed on the code before the class was fixed.

use crate::common;

use corral::certify::{Property, Status};
use proptest::prelude::*;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn corral(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_corral")).args(args).stdin(Stdio::null()).output().unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The default spec, lighter (budget 300, fewer restarts and starts) with `extra` appended
/// and every `(from, to)` replaced.
fn spec_text(edits: &[(&str, &str)], extra: &str) -> String {
    let mut t = include_str!("../../properties/paper.toml")
        .replace("budget = 3000", "budget = 300")
        .replace("restarts = 6", "restarts = 2")
        .replace("starts = 12", "starts = 4")
        .replace("time_limit = 120.0", "time_limit = 600.0");
    for (a, b) in edits {
        assert!(t.contains(a), "{a}");
        t = t.replace(a, b);
    }
    t + extra
}

/// The claim `name` of a report.json.
fn claim<'a>(r: &'a Value, name: &str) -> &'a Value {
    r["properties"].as_array().unwrap().iter().find(|c| c["name"] == name).unwrap()
}

/// Every verdict of a report is earned: `holds` and `proved` stand on at least one check
/// and on a worst margin that passed (a number, never below its claim's pass line);
/// `falsified` has a witness.
fn earned(r: &Value) {
    for c in r["properties"].as_array().unwrap() {
        let (name, status) = (c["name"].as_str().unwrap(), c["status"].as_str().unwrap());
        match status {
            "holds" | "proved" => {
                assert!(c["checked"].as_u64().unwrap() > 0, "{name} {status} on zero checks");
                if let Some(w) = c["worst"].as_f64() {
                    assert!(w >= 0.0, "{name} {status} with a worst margin {w} < 0");
                }
            }
            "falsified" => assert!(c["witness"].is_string(), "{name} falsified without a witness"),
            _ => {}
        }
    }
}

/// `certify` into `out`; the exit code and report.json.
fn certify(args: &[&str], out: &Path) -> (i32, Value) {
    let mut a = vec!["certify"];
    a.extend(args);
    a.extend(["--out", s(out)]);
    let o = corral(&a);
    let code = o.status.code().unwrap_or(-1);
    assert!(matches!(code, 0 | 1 | 3), "exit {code}: {}", String::from_utf8_lossy(&o.stderr));
    (code, json(&out.join("report.json")))
}

/// Class 1, NaN is not a check: a plant undefined (a square root of a negative number)
/// away from the formation leaves the planted bug falsified, counts the states where the
/// claim is undefined apart, and a run that leaves the plant's domain is that run's
/// outcome, not the end of the certification.
#[test]
fn a_state_where_the_plant_is_undefined_is_no_check() {
    let dir = common::tmp("legal-nan");
    let hover = include_str!("../../scenarios/hovercraft.toml");
    let from = r#"phi = [["sin(y1/3)", "0"], ["0.5*cos(x1/3)", "0"]]"#;
    assert!(hover.contains(from));
    let nan =
        hover.replace(from, r#"phi = [["sin(y1/3)*sqrt(4 - (x1-5)^2 - (y1-2.2)^2)", "0"], ["0.5*cos(x1/3)", "0"]]"#);
    let sc = write(&dir, "nan.toml", &nan);
    let spec = write(&dir, "spec.toml", &spec_text(&[], ""));
    let (code, r) =
        certify(&["--scenario", s(&sc), "--properties", s(&spec), "--controller", "mutant-alpha2"], &dir.join("out"));
    assert_eq!(code, 1);
    earned(&r);
    let id = claim(&r, "lyapunov_identity");
    assert_eq!(id["status"], "falsified", "{id}");
    assert!(id["note"].as_str().unwrap().contains("undefined at"), "{id}");
    assert_ne!(claim(&r, "continuity")["status"], "holds");
    assert!(claim(&r, "lyapunov_along_runs")["checked"].as_u64().unwrap() > 0);
    let w = dir.join("out").join(id["witness"].as_str().unwrap());
    assert_eq!(corral(&["replay", s(&w)]).status.code(), Some(0));
    let _ = std::fs::remove_dir_all(&dir);
}

/// The paper's scenario with every length (region, ranges, positions) scaled by `l` and
/// the three potential gains by `g`.
fn scaled(l: f64, g: f64, potentials: &str) -> corral::scenario::Scenario {
    use corral::scenario::{AgentGain, PairGain};
    let mut raw = common::base();
    raw.region.radius *= l;
    raw.region.x = Default::default();
    raw.region.y = Default::default();
    raw.ranges.danger *= l;
    raw.ranges.communication *= l;
    for p in &mut raw.agents.positions {
        for x in p.iter_mut() {
            *x *= l;
        }
    }
    raw.gains.target = AgentGain::Shared(0.05 * g);
    raw.gains.collision = PairGain::Shared(0.3 * g);
    raw.gains.barrier = PairGain::Shared(0.01 * g);
    raw.options.potentials = potentials.into();
    corral::scenario::Scenario::from_schema(raw, &Default::default()).unwrap()
}

proptest! {
    #![proptest_config(common::cases(12))]

    /// Class 2, tolerances that scale: Properties 1–3 hold for both shapes of potentials
    /// at every scale of lengths and gains from 1e-3 to 1e3, so potential_properties is
    /// never falsified there (it was at region radius 18 m or collision gain 150: an
    /// absolute 1e-6 test of a gradient at a relative 1e-9 offset).
    #[test]
    fn potential_properties_hold_at_every_scale(
        l in -3.0f64..3.0,
        g in -3.0f64..3.0,
        smooth in any::<bool>(),
    ) {
        let (l, g) = (10f64.powf(l), 10f64.powf(g));
        let sc = scaled(l, g, if smooth { "smooth" } else { "paper" });
        let out = common::tmp("legal-scale");
        let sp = common::spec_only(&[Property::PotentialProperties]);
        let c = common::certify(&sc, &sp, 1, 200, &out);
        let claim = common::claim(&c.report, Property::PotentialProperties);
        let _ = std::fs::remove_dir_all(&out);
        prop_assert!(
            matches!(claim.status, Status::Proved | Status::Holds),
            "l = {l}, g = {g}: {:?} {:?}", claim.status, claim.note
        );
    }
}

/// Class 2 at the scales that exposed it: region radius 18 m, collision gain 150.
#[test]
fn potential_properties_hold_at_the_scales_that_broke_them() {
    use corral::scenario::PairGain;
    let out = common::tmp("legal-scale-cases");
    let sp = common::spec_only(&[Property::PotentialProperties]);
    let mut big = common::base();
    big.region.radius = 18.0;
    let mut strong = common::base();
    strong.gains.collision = PairGain::Shared(150.0);
    for raw in [big, strong] {
        let sc = corral::scenario::Scenario::from_schema(raw, &Default::default()).unwrap();
        let c = common::certify(&sc, &sp, 1, 300, &out);
        let claim = common::claim(&c.report, Property::PotentialProperties);
        assert!(matches!(claim.status, Status::Proved | Status::Holds), "{:?} {:?}", claim.status, claim.note);
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// Class 3, a tolerance never makes a counterexample: with `[equilibria] tol` as loose as
/// 1 or 0.01, region_convergence of the paper's scenario (no spurious equilibrium found at
/// the default tolerance) is not falsified; and a witness forged from a point that is no
/// equilibrium (the ring's initial state, its proof dropped, its spec's tol set to 1) is
/// not confirmed by replay.
#[test]
fn a_loose_equilibrium_tolerance_makes_no_counterexample() {
    let dir = common::tmp("legal-tol");
    let keep = "skip = [\"potential_properties\", \"pair_cancellation\", \"lyapunov_identity\", \"lyapunov_decrease\", \"continuity\"]\n";
    for tol in ["1.0", "0.01"] {
        let spec = write(
            &dir,
            &format!("spec-{tol}.toml"),
            &spec_text(&[("seed = 1\n", &format!("seed = 1\n{keep}")), ("tol = 1e-11", &format!("tol = {tol}"))], ""),
        );
        let (_, r) = certify(&["--scenario", "scenarios/paper.toml", "--properties", s(&spec)], &dir.join(tol));
        earned(&r);
        assert_ne!(claim(&r, "region_convergence")["status"], "falsified", "tol = {tol}");
    }
    // a genuine equilibrium witness of the ring, then forged
    let spec = write(&dir, "spec.toml", &spec_text(&[("seed = 1\n", &format!("seed = 1\n{keep}"))], ""));
    let ring = dir.join("ring");
    let (_, r) =
        certify(&["--scenario", "scenarios/ring.toml", "--potentials", "smooth", "--properties", s(&spec)], &ring);
    let rc = claim(&r, "region_convergence");
    assert_eq!(rc["status"], "falsified", "{rc}");
    let genuine = ring.join(rc["witness"].as_str().unwrap());
    assert_eq!(corral(&["replay", s(&genuine)]).status.code(), Some(0));
    let mut w = json(&genuine);
    let initial = json(Path::new("scenarios/states/ring-initial.json"));
    w["state"] = initial;
    w["proof"] = Value::Null;
    w["spec"]["equilibria"]["tol"] = serde_json::json!(1.0);
    let forged = write(&dir, "forged.json", &w.to_string());
    let code = corral(&["replay", s(&forged)]).status.code();
    assert!(matches!(code, Some(1) | Some(2)), "a forged equilibrium was confirmed: {code:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Class 4, smooth is smooth: gaps too close to tell a jump from a slope are refused, and
/// with the smooth potentials continuity is never falsified at legal gaps.
#[test]
fn gaps_that_cannot_tell_a_jump_from_a_slope_are_refused() {
    let dir = common::tmp("legal-gaps");
    let bad = write(&dir, "bad.toml", &spec_text(&[("gaps = [1e-2, 1e-4, 1e-6]", "gaps = [1e-2, 9.9e-3]")], ""));
    let o =
        corral(&["certify", "--scenario", "scenarios/paper.toml", "--properties", s(&bad), "--out", s(&dir.join("x"))]);
    common::assert_refusal(o.status.code().unwrap_or(-1), &String::from_utf8_lossy(&o.stderr), &["continuity.gaps"]);
    let only = "skip = [\"potential_properties\", \"pair_cancellation\", \"lyapunov_identity\", \"lyapunov_decrease\", \"lyapunov_along_runs\", \"collision_avoidance\", \"collision_pair_avoidance\", \"connectivity\", \"region_convergence\", \"bounded_estimates\"]\n";
    for (k, gaps) in ["[1e-2, 1e-4]", "[1e-1, 1e-3, 1e-5]", "[1e-2, 1e-4, 1e-6]"].iter().enumerate() {
        let spec = write(
            &dir,
            &format!("s{k}.toml"),
            &spec_text(
                &[
                    ("seed = 1\n", &format!("seed = 1\n{only}")),
                    ("gaps = [1e-2, 1e-4, 1e-6]", &format!("gaps = {gaps}")),
                ],
                "",
            ),
        );
        let (_, r) = certify(
            &[
                "--scenario",
                "scenarios/paper.toml",
                "--potentials",
                "smooth",
                "--properties",
                s(&spec),
                "--seed",
                &format!("{}", k + 2),
            ],
            &dir.join(format!("o{k}")),
        );
        earned(&r);
        let c = claim(&r, "continuity");
        assert_ne!(c["status"], "falsified", "gaps {gaps}: {c}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Class 5, margins between output samples: the trajectory claims decide the same with an
/// output grid of 0.01 s and of 5 s, with margins equal to the integration's accuracy.
#[test]
fn the_output_grid_changes_what_is_written_not_what_is_decided() {
    let dir = common::tmp("legal-grid");
    let keep = "skip = [\"potential_properties\", \"pair_cancellation\", \"lyapunov_identity\", \"lyapunov_decrease\", \"continuity\", \"region_convergence\"]\n";
    let spec = write(
        &dir,
        "spec.toml",
        &spec_text(&[("seed = 1\n", &format!("seed = 1\n{keep}"))], "\n[campaign]\nruns = 8\n"),
    );
    let paper = include_str!("../../scenarios/paper.toml");
    let mut reports = Vec::new();
    for dt in ["0.01", "5.0"] {
        let sc =
            write(&dir, &format!("paper-{dt}.toml"), &paper.replace("output_dt = 0.01", &format!("output_dt = {dt}")));
        let (_, r) = certify(&["--scenario", s(&sc), "--properties", s(&spec)], &dir.join(dt));
        earned(&r);
        reports.push(r);
    }
    for name in ["collision_avoidance", "collision_pair_avoidance", "connectivity", "lyapunov_along_runs"] {
        let (a, b) = (claim(&reports[0], name), claim(&reports[1], name));
        assert_eq!((&a["status"], &a["violations"]), (&b["status"], &b["violations"]), "{name}");
        let (x, y) = (a["worst"].as_f64().unwrap(), b["worst"].as_f64().unwrap());
        assert!((x - y).abs() <= 1e-5 * (1.0 + x.abs()), "{name}: worst {x} with 0.01 s, {y} with 5 s");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Class 6, symbolic links inside `--out`: a link where certify writes its witnesses, or
/// under a name an earlier manifest lists, is refused (exit 2, one line) and nothing
/// behind it is read, written or removed.
#[test]
fn nothing_behind_a_symbolic_link_in_the_output_directory_is_touched() {
    let dir = common::tmp("legal-links");
    let victim = dir.join("victim");
    std::fs::create_dir_all(&victim).unwrap();
    std::fs::write(victim.join("keep.txt"), "keep me").unwrap();
    std::fs::write(victim.join("lyapunov_identity.json"), "keep me too").unwrap();
    let before = |d: &Path| {
        let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| {
                let p = e.unwrap().path();
                (p.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read(&p).unwrap())
            })
            .collect();
        v.sort();
        v
    };
    let kept = before(&victim);
    let spec = write(&dir, "spec.toml", &spec_text(&[("budget = 300", "budget = 40")], "\n[campaign]\nruns = 2\n"));
    let run = |out: &Path| {
        corral(&[
            "certify",
            "--scenario",
            "scenarios/paper.toml",
            "--controller",
            "mutant-alpha2",
            "--properties",
            s(&spec),
            "--out",
            s(out),
        ])
    };
    // a genuine run first, so that the directory has a manifest and a counterexamples/
    let out = dir.join("out");
    assert_eq!(run(&out).status.code(), Some(1));
    let manifest = json(&out.join("manifest.json"));
    assert!(manifest.to_string().contains("counterexamples/"), "{manifest}");
    // counterexamples/ replaced by a link to the victim
    std::fs::remove_dir_all(out.join("counterexamples")).unwrap();
    std::os::unix::fs::symlink(&victim, out.join("counterexamples")).unwrap();
    let o = run(&out);
    common::assert_refusal(o.status.code().unwrap_or(-1), &String::from_utf8_lossy(&o.stderr), &["symbolic link"]);
    assert_eq!(before(&victim), kept);
    // a fresh directory whose counterexamples/ is a link
    let fresh = dir.join("fresh");
    std::fs::create_dir_all(&fresh).unwrap();
    std::os::unix::fs::symlink(&victim, fresh.join("counterexamples")).unwrap();
    let o = run(&fresh);
    common::assert_refusal(o.status.code().unwrap_or(-1), &String::from_utf8_lossy(&o.stderr), &["symbolic link"]);
    assert_eq!(before(&victim), kept);
    // a manifest entry under a link: link/keep.txt with out/link -> victim
    let other = dir.join("other");
    assert_eq!(run(&other).status.code(), Some(1));
    let mp = other.join("manifest.json");
    let mut m = json(&mp);
    let files = m["files"].as_array_mut().expect("a manifest lists its files");
    files.push(serde_json::json!({"path": "link/keep.txt", "bytes": 7, "fnv1a64": "0"}));
    std::fs::write(&mp, m.to_string()).unwrap();
    std::os::unix::fs::symlink(&victim, other.join("link")).unwrap();
    let o = run(&other);
    assert!(matches!(o.status.code(), Some(1) | Some(2)), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(before(&victim), kept);
    // the output directory itself may be a link (to scratch space): it is resolved once
    let real = dir.join("real");
    std::fs::create_dir_all(&real).unwrap();
    std::os::unix::fs::symlink(&real, dir.join("alias")).unwrap();
    assert_eq!(run(&dir.join("alias")).status.code(), Some(1));
    assert!(real.join("report.json").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

/// Class 8, checkpoints are evidence: a checkpoint whose runs are all declared undrawn, or
/// whose margins were improved under a rewritten checksum, is refused by `--resume`; a
/// campaign where most draws keep no admissible initial condition says so.
#[test]
fn a_forged_checkpoint_is_refused_and_undrawn_runs_are_said() {
    let dir = common::tmp("legal-checkpoint");
    let keep = "skip = [\"potential_properties\", \"pair_cancellation\", \"lyapunov_identity\", \"lyapunov_decrease\", \"continuity\", \"region_convergence\"]\n";
    let spec = write(
        &dir,
        "spec.toml",
        &spec_text(&[("seed = 1\n", &format!("seed = 1\n{keep}"))], "\n[campaign]\nruns = 6\n"),
    );
    let args = ["certify", "--scenario", "scenarios/paper.toml", "--properties", s(&spec)];
    // a finished run, its campaign turned into a checkpoint of a run killed outright
    let out = dir.join("out");
    let mut a = args.to_vec();
    a.extend(["--out", s(&out)]);
    assert_eq!(corral(&a).status.code(), Some(1));
    let runs = json(&out.join("campaign.json"));
    let r = json(&out.join("report.json"));
    let forge = |name: &str, edit: &dyn Fn(&mut Value)| -> PathBuf {
        let d = dir.join(name);
        std::fs::create_dir_all(&d).unwrap();
        let mut runs = runs.clone();
        runs["cut"] = serde_json::json!(true);
        edit(&mut runs);
        let parsed: corral::certify::campaign::records::Runs = serde_json::from_value(runs.clone()).unwrap();
        let ck = serde_json::json!({
            "format": "corral-checkpoint/1",
            "inputs": r["inputs"],
            "shard": { "index": 1, "count": 1 },
            "runs": runs,
            "records_checksum": corral::certify::campaign::records::records_checksum(&parsed),
        });
        std::fs::write(d.join(corral::certify::campaign::checkpoint::CHECKPOINT_FILE), ck.to_string()).unwrap();
        d
    };
    let resume = |d: &Path| {
        let mut a = args.to_vec();
        a.extend(["--resume", s(d)]);
        corral(&a)
    };
    // the genuine checkpoint resumes
    let genuine = forge("genuine", &|_| {});
    let o = resume(&genuine);
    assert_eq!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stderr));
    let all_undrawn = forge("undrawn", &|v| {
        let idx: Vec<Value> = v["records"].as_array().unwrap().iter().map(|r| r["index"].clone()).collect();
        v["records"] = serde_json::json!([]);
        let mut u: Vec<u64> = v["undrawn"].as_array().unwrap().iter().map(|x| x.as_u64().unwrap()).collect();
        u.extend(idx.iter().map(|x| x.as_u64().unwrap()));
        u.sort();
        v["undrawn"] = serde_json::json!(u);
    });
    let o = resume(&all_undrawn);
    common::assert_refusal(
        o.status.code().unwrap_or(-1),
        &String::from_utf8_lossy(&o.stderr),
        &["undrawn", "draws an admissible initial condition"],
    );
    let better = forge("margins", &|v| {
        for r in v["records"].as_array_mut().unwrap() {
            r["margins"]["collision"] = serde_json::json!(1.0);
            r["margins"]["v_rise"] = serde_json::json!([0.0, 0.0]);
        }
    });
    let o = resume(&better);
    common::assert_refusal(
        o.status.code().unwrap_or(-1),
        &String::from_utf8_lossy(&o.stderr),
        &["records", "differs from the same run simulated again"],
    );
    // rejection with one attempt: most draws keep no admissible initial condition, and the
    // report says so
    let rej = write(
        &dir,
        "rejection.toml",
        &spec_text(
            &[("seed = 1\n", &format!("seed = 1\n{keep}"))],
            "\n[campaign]\nruns = 12\nlaw = \"rejection\"\nmax_attempts = 1\n",
        ),
    );
    let (_, r) = certify(&["--scenario", "scenarios/paper.toml", "--properties", s(&rej)], &dir.join("rej"));
    earned(&r);
    let c = claim(&r, "collision_avoidance");
    assert!(c["note"].as_str().unwrap().contains("most draws were undrawn"), "{c}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Class 10: outputs take the user's umask (as figures do), `eval` refuses a time past the
/// largest magnitude, a leading byte-order mark is dropped, and 32 nested parentheses are
/// an expression like any other.
#[test]
fn smaller_classes() {
    let dir = common::tmp("legal-small");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("sim");
    let o = corral(&["simulate", "--scenario", "scenarios/paper.toml", "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    use std::os::unix::fs::PermissionsExt;
    // the test harness runs under the umask of its shell; the file's mode is 0666 under it
    let umask = {
        let o = Command::new("sh").args(["-c", "umask"]).output().unwrap();
        u32::from_str_radix(String::from_utf8_lossy(&o.stdout).trim(), 8).unwrap()
    };
    for f in ["summary.json", "trajectory.csv"] {
        let mode = std::fs::metadata(out.join(f)).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o666 & !umask, "{f}: mode {mode:o} under umask {umask:o}");
    }
    // eval at t = 1e308
    let mut st = json(Path::new("scenarios/states/paper-moving.json"));
    st["t"] = serde_json::json!(1e308);
    let f = write(&dir, "late.json", &st.to_string());
    let o = corral(&["eval", "--scenario", "scenarios/paper.toml", "--state", s(&f)]);
    common::assert_refusal(o.status.code().unwrap_or(-1), &String::from_utf8_lossy(&o.stderr), &["t", "1e308"]);
    // a byte-order mark
    let bom = write(&dir, "bom.toml", &format!("\u{feff}{}", include_str!("../../scenarios/paper.toml")));
    let o = corral(&["eval", "--scenario", s(&bom), "--state", "scenarios/states/paper-moving.json"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    // 32 nested parentheses
    let hover = include_str!("../../scenarios/hovercraft.toml");
    let deep = hover.replace("\"sin(y1/3)\"", &format!("\"{}sin(y1/3){}\"", "(".repeat(32), ")".repeat(32)));
    assert_ne!(deep, hover);
    corral::scenario::Scenario::parse(&deep, &Default::default()).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
}

/// Class 7, an interrupted run commits nothing over a good result: a merge stopped by a
/// signal (the stop flag raised before it commits) leaves the directory of an earlier
/// merge as it was, and says it was interrupted.
#[test]
fn an_interrupted_merge_commits_nothing() {
    common::in_own_process("legal::an_interrupted_merge_commits_nothing", interrupted_merge);
}

fn interrupted_merge() {
    let dir = common::tmp("legal-merge-stop");
    let keep = "skip = [\"potential_properties\", \"pair_cancellation\", \"lyapunov_identity\", \"lyapunov_decrease\", \"continuity\", \"region_convergence\"]\n";
    let spec = write(
        &dir,
        "spec.toml",
        &spec_text(&[("seed = 1\n", &format!("seed = 1\n{keep}"))], "\n[campaign]\nruns = 4\n"),
    );
    let shards: Vec<PathBuf> = (1..=2)
        .map(|k| {
            let d = dir.join(format!("s{k}"));
            let o = corral(&[
                "certify",
                "--scenario",
                "scenarios/paper.toml",
                "--properties",
                s(&spec),
                "--shard",
                &format!("{k}/2"),
                "--out",
                s(&d),
            ]);
            assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
            d
        })
        .collect();
    let out = dir.join("merged");
    let mut args = vec!["merge", "--out", s(&out)];
    args.extend(shards.iter().map(|d| s(d)));
    assert_eq!(corral(&args).status.code(), Some(1));
    let snapshot = |d: &Path| {
        let mut v = Vec::new();
        for e in std::fs::read_dir(d).unwrap() {
            let p = e.unwrap().path();
            if p.is_file() {
                v.push((p.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read(&p).unwrap()));
            }
        }
        v.sort();
        v
    };
    let good = snapshot(&out);
    corral::interrupt::request();
    let e = corral::certify::shard::merge(&shards, &out, &|_, _, _| {}, &corral::figures::witness::draw_all);
    corral::interrupt::reset();
    assert!(matches!(e, Err(corral::error::CorralError::Interrupted { .. })), "{:?}", e.map(|r| r.1));
    assert_eq!(snapshot(&out), good, "the interrupted merge changed the directory");
    let _ = std::fs::remove_dir_all(&dir);
}
