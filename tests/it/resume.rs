//! `certify --resume`: an interrupted certification continued with the same inputs ends
//! with the report an uninterrupted run writes, byte for byte, and the same files. The
//! stop flag is process-wide, so this file holds the tests that raise it in-process.

use crate::common;

use corral::certify::{self, Property, Report, RunSettings};
use std::process::{Command, Stdio};

fn spec_text() -> String {
    include_str!("../../properties/paper.toml").replace("seed = 1", "seed = 1\ntrajectories = 40")
}

/// In-process: a stop requested when a given claim reports progress leaves the claims
/// before it finished and the rest interrupted; resuming from that report gives the
/// uninterrupted report, for a stop in each group of claims.
#[test]
#[ignore = "slow (about 35 s): four certifications of every claim; .ci/run runs it (resume_on_the_command_line_completes_the_directory covers resume in the fast suite)"]
fn a_resumed_certification_is_the_uninterrupted_one() {
    common::in_own_process("resume::a_resumed_certification_is_the_uninterrupted_one", resumed_in_process);
}

fn resumed_in_process() {
    let s = common::paper();
    let sp = certify::spec::PropertySpec::parse(&spec_text()).unwrap();
    let out = common::tmp("resume-lib");
    let rs = RunSettings { seed: 1, budget: 600, time_limit: 600.0, out: out.clone() };
    let whole = certify::certify(&s, &sp, &rs, &|_, _, _| {}).unwrap().report;
    assert!(!whole.interrupted && !whole.time_limit_cut);
    let json = |r: &Report| serde_json::to_string_pretty(r).unwrap();
    // (the progress label at which to stop, the claim it stops)
    for (label, stop_at) in [
        ("trajectories", Property::CollisionAvoidance),
        ("lyapunov_identity", Property::LyapunovIdentity),
        ("continuity", Property::Continuity),
    ] {
        corral::interrupt::reset();
        let stop = |name: &str, _: usize, _: usize| {
            if name == label {
                corral::interrupt::request();
            }
        };
        let cut = certify::certify(&s, &sp, &rs, &stop).unwrap().report;
        corral::interrupt::reset();
        assert!(cut.interrupted, "{stop_at}");
        let i = Property::ALL.iter().position(|&p| p == stop_at).unwrap();
        for (k, c) in cut.properties.iter().enumerate() {
            assert_eq!(c.interrupted, k >= i, "{stop_at}: {}", c.name);
            if k < i {
                assert_eq!(serde_json::to_string(c).unwrap(), serde_json::to_string(&whole.properties[k]).unwrap());
            }
        }
        let resumed =
            certify::certify_planned(&s, &sp, &rs, &|_, _, _| {}, Some(&cut), certify::Plan::default()).unwrap().report;
        assert_eq!(json(&resumed), json(&whole), "stopped at {stop_at}");
    }
    // other inputs: refused, naming the field
    let cut = Report { interrupted: true, ..whole.clone() };
    let other = RunSettings { seed: 2, ..rs.clone() };
    let e = certify::certify_planned(&s, &sp, &other, &|_, _, _| {}, Some(&cut), certify::Plan::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("--resume: report.json seed") && e.contains("differs from this run's 2"), "{e}");
    let _ = std::fs::remove_dir_all(&out);
}

/// The command line: SIGINT part-way, then `--resume DIR`: the directory ends holding the
/// files an uninterrupted run writes, byte for byte; resuming a finished run is refused.
#[test]
fn resume_on_the_command_line_completes_the_directory() {
    let base = common::tmp("resume-cli");
    std::fs::create_dir_all(&base).unwrap();
    let spec = base.join("spec.toml");
    std::fs::write(&spec, spec_text()).unwrap();
    let (whole, cut) = (base.join("whole"), base.join("cut"));
    let certify = |extra: &[&std::ffi::OsStr]| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_corral"));
        c.args(["certify", "--scenario", "scenarios/paper.toml", "--properties"]).arg(&spec).args(extra);
        c.stdout(Stdio::null()).stderr(Stdio::piped());
        c
    };
    let st = certify(&["--out".as_ref(), whole.as_os_str()]).status().unwrap();
    assert_eq!(st.code(), Some(1));
    // a checkpoint after every chunk of runs: the signal comes once the campaign has
    // finished some runs, whatever the machine's speed
    let mut child = certify(&["--out".as_ref(), cut.as_os_str()]).env("CORRAL_CHECKPOINT_EVERY", "0").spawn().unwrap();
    let ck = cut.join(corral::certify::campaign::checkpoint::CHECKPOINT_FILE);
    common::wait_for(&mut child, "its first checkpoint", || ck.is_file());
    assert!(Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap().success());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", String::from_utf8_lossy(&o.stderr));
    let o = certify(&["--resume".as_ref(), cut.as_os_str()]).output().unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stderr));
    let files = |d: &std::path::Path| {
        let mut v: Vec<(String, Vec<u8>)> = Vec::new();
        for sub in ["", "counterexamples"] {
            for e in std::fs::read_dir(d.join(sub)).unwrap() {
                let p = e.unwrap().path();
                if p.is_file() {
                    v.push((p.strip_prefix(d).unwrap().display().to_string(), std::fs::read(&p).unwrap()));
                }
            }
        }
        v.sort();
        v
    };
    let (a, b) = (files(&whole), files(&cut));
    let names = |v: &[(String, Vec<u8>)]| v.iter().map(|f| f.0.clone()).collect::<Vec<_>>();
    // the witnesses of the outcome classes are among them (a resume once dropped them)
    assert!(names(&a).iter().any(|f| f.starts_with("counterexamples/") && f.contains('-')), "{:?}", names(&a));
    assert_eq!(names(&a), names(&b));
    for (x, y) in a.iter().zip(&b) {
        assert!(x.1 == y.1, "{} differs", x.0);
    }
    let o = certify(&["--resume".as_ref(), cut.as_os_str()]).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    common::assert_refusal(o.status.code().unwrap_or(-1), &err, &["interrupted", "nothing to resume"]);
    let _ = std::fs::remove_dir_all(&base);
}
