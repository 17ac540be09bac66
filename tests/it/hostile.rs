//! Hostile input: sizes, counts and times beyond what the machine can do are refused
//! before they are used, endless inputs are cut, type errors name their field path, usage
//! errors are one line, a closed stdout ends quietly, and a scenario that overflows at
//! t = 0 is bad input. Every refusal is exit 2 and one line on stderr, never a panic.

use crate::common;

use std::io::Write;
use std::process::{Command, Stdio};

/// Run corral; (exit code, stderr).
fn corral(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_corral")).args(args).output().unwrap();
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stderr).into_owned())
}

/// The refusal: exit 2, one line, no panic, naming every fragment.
fn refused(args: &[&str], expect: &[&str]) {
    let (code, err) = corral(args);
    common::assert_refusal(code, &err, expect);
}

fn file(name: &str, text: &str) -> String {
    let dir = common::tmp("hostile-files");
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::File::create(&p).unwrap().write_all(text.as_bytes()).unwrap();
    p.display().to_string()
}

/// The hidden entries of a directory (staging directories, temporary files).
fn hidden_files(dir: &std::path::Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect()
}

fn paper_with(from: &str, to: &str) -> String {
    let src = include_str!("../../scenarios/paper.toml");
    assert!(src.contains(from), "{from}");
    src.replace(from, to)
}

fn spec_with(from: &str, to: &str) -> String {
    let src = include_str!("../../properties/paper.toml");
    assert!(src.contains(from), "{from}");
    src.replace(from, to)
}

#[test]
fn times_budgets_and_counts_are_bounded() {
    let out = common::tmp("hostile-out").display().to_string();
    let paper = ["--scenario", "scenarios/paper.toml"];
    fn certify<'a>(paper: &[&'a str], out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
        [&["certify"], paper, &["--out", out], extra].concat()
    }
    refused(&certify(&paper, &out, &["--time-limit", "1e308"]), &["--time-limit", "1e308", "a week"]);
    refused(&certify(&paper, &out, &["--budget", "18446744073709551615"]), &["--budget"]);
    refused(&certify(&paper, &out, &["--threads", "100000"]), &["--threads"]);
    let spec = file("huge-limit.toml", &spec_with("time_limit = 120.0", "time_limit = 1e19"));
    refused(&certify(&paper, &out, &["--properties", &spec]), &["time_limit", "1e19"]);
    let spec = file("huge-runs.toml", &spec_with("seed = 1", "seed = 1\ntrajectories = 100000000000"));
    refused(&certify(&paper, &out, &["--properties", &spec]), &["trajectories", "100000000000"]);
    fn residuals<'a>(paper: &[&'a str], extra: &[&'a str]) -> Vec<&'a str> {
        [&["residuals"], paper, extra].concat()
    }
    refused(&residuals(&paper, &["--samples", "18446744073709551615"]), &["--samples"]);
    refused(&residuals(&paper, &["--samples", "0"]), &["--samples"]);
    refused(&residuals(&paper, &["--order", "1000000000000"]), &["--order", "from 1 to 6"]);
    refused(
        &[&["compare"], &paper[..], &["--property", "lyapunov_identity", "--seeds", "18446744073709551615"]].concat(),
        &["--seeds"],
    );
}

#[test]
fn scenario_sizes_are_bounded() {
    let s = file("rows.toml", &paper_with("output_dt = 0.01", "output_dt = 1e-9"));
    refused(&["simulate", "--scenario", &s, "--out", "/tmp/corral-never"], &["simulation.output_dt", "output samples"]);
    let s = file("long.toml", &paper_with("t_end = 20.0", "t_end = 1e12"));
    refused(&["simulate", "--scenario", &s, "--out", "/tmp/corral-never"], &["simulation.t_end", "1e12"]);
    let s = file("wide.toml", &paper_with("radius = 2.5", "radius = 1e308"));
    refused(&["figures", "--scenario", &s, "--out", "/tmp/corral-never"], &["region.radius", "1e308"]);
    // an input that never ends is cut after 64 MiB
    refused(&["simulate", "--scenario", "/dev/zero", "--out", "/tmp/corral-never"], &["/dev/zero", "64 MiB"]);
}

#[test]
fn type_errors_name_the_field_path() {
    let s = file("type.toml", &paper_with("collision = 0.3", "collision = \"0.3\""));
    refused(&["simulate", "--scenario", &s, "--out", "/tmp/corral-never"], &["gains.collision", "invalid type"]);
    let s = file("kappa.toml", &paper_with("kappa = [0.5, 4.0, 4.0]", "kappa = [0.5, \"x\", 4.0]"));
    refused(&["simulate", "--scenario", &s, "--out", "/tmp/corral-never"], &["gains.kappa[1]"]);
    let st = file("state.json", r#"{"t": 0, "q": [[[1, "a"]]], "theta_hat": []}"#);
    refused(&["eval", "--scenario", "scenarios/paper.toml", "--state", &st], &["q[0][0][1]", "invalid type"]);
    let spec = file("range.toml", &spec_with("t_range = [0.0, 20.0]", "t_range = [0.0, 20.0, \"junk\"]"));
    refused(
        &["certify", "--scenario", "scenarios/paper.toml", "--properties", &spec, "--out", "/tmp/corral-never"],
        &["domain.t_range[2]"],
    );
    let spec = file("long-range.toml", &spec_with("t_range = [0.0, 20.0]", "t_range = [0.0, 20.0, 30.0]"));
    refused(
        &["certify", "--scenario", "scenarios/paper.toml", "--properties", &spec, "--out", "/tmp/corral-never"],
        &["domain.t_range", "invalid length 3"],
    );
    let spec = file("spec.toml", &spec_with("restarts = 6", "restarts = \"six\""));
    refused(
        &["certify", "--scenario", "scenarios/paper.toml", "--properties", &spec, "--out", "/tmp/corral-never"],
        &["scp.restarts"],
    );
}

#[test]
fn usage_errors_are_one_line_with_a_pointer() {
    refused(&["simulate", "--bogus"], &["--bogus", "corral simulate --help"]);
    refused(&["frobnicate"], &["frobnicate", "corral --help"]);
}

#[test]
fn values_that_overflow_at_t0_are_bad_input() {
    let s = file("overflow.toml", &paper_with("target = 0.05", "target = 1e300"));
    refused(&["simulate", "--scenario", &s, "--out", "/tmp/corral-never"], &["V_m(0)", "finite"]);
}

#[test]
fn a_closed_stdout_ends_quietly() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_corral"))
        .args(["residuals", "--scenario", "scenarios/paper.toml", "--samples", "5"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(out.status.code(), Some(0), "{err}");
}

#[test]
fn a_run_that_stops_early_exits_one() {
    // the paper-literal controller on the vessel with the paper's potentials loses its step
    // size before t = 0.4 s (tests/it/snapshots): simulate says so with exit 1
    let s = file(
        "vessel-stop.toml",
        &include_str!("../../scenarios/vessel.toml")
            .replace("controller = \"exact\"", "controller = \"paper\"")
            .replace("potentials = \"smooth\"", "potentials = \"paper\"")
            .replace("t_end = 20.0", "t_end = 0.5"),
    );
    let out = common::tmp("hostile-stop");
    let (code, err) = corral(&["simulate", "--scenario", &s, "--out", out.to_str().unwrap()]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("StepSizeCollapsed"), "{err}");
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("step_size_collapsed"));
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn potential_properties_honour_the_time_limit() {
    use corral::certify::{self, Property, RunSettings};
    let s = common::paper();
    let out = common::tmp("hostile-pot");
    let rs = RunSettings { seed: 1, budget: 100_000_000, time_limit: 0.05, out: out.clone() };
    let r =
        certify::certify(&s, &common::spec_only(&[Property::PotentialProperties]), &rs, &|_, _, _| {}).unwrap().report;
    let c = common::claim(&r, Property::PotentialProperties);
    assert!(c.time_limit_cut && c.checked > 0 && c.checked < 300_000_000, "{}", c.checked);
    let _ = std::fs::remove_dir_all(&out);
}

/// A reused output directory holds the files of one run: a rerun that finds fewer
/// witnesses removes the stale ones (replay cannot confirm what the report does not list),
/// manifest.json lists exactly the run's files, and no staging directory survives.
#[test]
fn a_reused_output_directory_holds_one_run() {
    let dir = common::tmp("reused-out");
    let out = dir.display().to_string();
    let spec_dir = common::tmp("reused-out-spec");
    std::fs::create_dir_all(&spec_dir).unwrap();
    let spec = spec_dir.join("spec.toml").display().to_string();
    std::fs::write(&spec, spec_with("time_limit = 120.0", "time_limit = 120.0\ntrajectories = 2")).unwrap();
    let certify = |potentials: &str| {
        corral(
            &["certify", "--scenario", "scenarios/paper.toml", "--potentials", potentials, "--budget", "200"]
                .into_iter()
                .chain(["--properties", spec.as_str(), "--out", out.as_str()])
                .collect::<Vec<_>>(),
        )
    };
    let (code, err) = certify("paper");
    assert!(code == 1 || code == 3, "{code} {err}");
    assert!(dir.join("counterexamples/continuity.json").exists(), "the paper's potentials jump");
    // a user's own file beside the outputs is left alone
    std::fs::write(dir.join("notes.txt"), "mine").unwrap();
    let (code, err) = certify("smooth");
    assert!(code == 1 || code == 3, "{code} {err}");
    assert!(!dir.join("counterexamples/continuity.json").exists(), "stale witness left behind");
    assert!(!dir.join("counterexamples/continuity.png").exists(), "stale figure left behind");
    assert!(dir.join("notes.txt").exists());
    let manifest: corral::io::staging::Manifest =
        serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
    let report: corral::certify::Report =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
    let listed: Vec<&str> = manifest.files.iter().map(|e| e.path.as_str()).collect();
    for w in report.properties.iter().filter_map(|p| p.witness.as_deref()) {
        assert!(listed.contains(&w), "{w} not in the manifest");
    }
    for e in &manifest.files {
        let bytes = std::fs::read(dir.join(&e.path)).unwrap();
        assert_eq!(format!("{:016x}", corral::io::staging::fnv1a64(&bytes)), e.fnv1a64, "{}", e.path);
    }
    // the stale files' directory goes with them when nothing of this run is in it
    let mut on_disk = Vec::new();
    for entry in std::fs::read_dir(dir.join("counterexamples")).into_iter().flatten() {
        on_disk.push(format!("counterexamples/{}", entry.unwrap().file_name().to_string_lossy()));
    }
    assert_eq!(
        dir.join("counterexamples").exists(),
        listed.iter().any(|f| f.starts_with("counterexamples/")),
        "counterexamples/ is there exactly when the run wrote into it"
    );
    for f in &on_disk {
        assert!(listed.contains(&f.as_str()), "{f} is on disk but not the run's");
    }
    let leftovers = hidden_files(&dir);
    assert!(leftovers.is_empty(), "{leftovers:?}");
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&spec_dir);
}

/// A run refused as bad input changes nothing in its output directory.
#[test]
fn a_refused_run_leaves_its_output_directory_as_it_was() {
    let dir = common::tmp("refused-out");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("summary.json"), "old").unwrap();
    let bad = file("bad-tend.toml", &paper_with("t_end = 20.0", "t_end = -1.0"));
    let (code, _) = corral(&["simulate", "--scenario", &bad, "--out", &dir.display().to_string()]);
    assert_eq!(code, 2);
    let names: Vec<String> =
        std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert_eq!(names, vec!["summary.json".to_string()]);
    assert_eq!(std::fs::read_to_string(dir.join("summary.json")).unwrap(), "old");
    let _ = std::fs::remove_dir_all(&dir);
}

/// SIGINT during `certify`: the claim in progress stops at its next check, the report of
/// the claims done is written with the others `not_checked` (reason: interrupted), every
/// witness found is listed, exit 130, no staging directory left; SIGINT during `simulate`
/// writes nothing.
#[test]
fn an_interrupted_run_reports_what_it_finished() {
    let dir = common::tmp("interrupted");
    let spec_dir = common::tmp("interrupted-spec");
    std::fs::create_dir_all(&spec_dir).unwrap();
    let spec = spec_dir.join("spec.toml");
    // many runs: the trajectory claims are still going when the signal comes. (With the
    // paper-literal law and sensed pairs, as this test once ran, the scenario's own run
    // creeps towards a step-size collapse at t = 17.8 s for over two minutes, and the first
    // checkpoint waited for the claim's 120 s limit to cut it.)
    std::fs::write(&spec, spec_with("time_limit = 120.0", "time_limit = 120.0\ntrajectories = 400")).unwrap();
    let child = Command::new(env!("CARGO_BIN_EXE_corral"))
        .args(["certify", "--scenario", "scenarios/paper.toml"])
        .arg("--properties")
        .arg(&spec)
        .arg("--out")
        .arg(&dir)
        .env("CORRAL_CHECKPOINT_EVERY", "0")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // the signal comes once the campaign has finished runs (its first checkpoint)
    let mut child = child;
    let ck = dir.join(corral::certify::campaign::checkpoint::CHECKPOINT_FILE);
    common::wait_for(&mut child, "its first checkpoint", || ck.is_file());
    let sent = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(sent.success());
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130), "{}", String::from_utf8_lossy(&out.stderr));
    let report: corral::certify::Report =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
    assert!(report.interrupted);
    let skipped: Vec<_> = report
        .properties
        .iter()
        .filter(|p| p.note.as_deref().is_some_and(|n| n.contains("interrupted")))
        .map(|p| p.status)
        .collect();
    assert!(!skipped.is_empty());
    assert!(skipped.iter().all(|s| matches!(
        s,
        corral::certify::Status::NotChecked
            | corral::certify::Status::Inconclusive
            | corral::certify::Status::Falsified
    )));
    assert!(!report
        .properties
        .iter()
        .any(|p| p.status == corral::certify::Status::Holds
            && p.note.as_deref().is_some_and(|n| n.contains("interrupted"))));
    for w in report.properties.iter().filter_map(|p| p.witness.as_deref()) {
        assert!(dir.join(w).exists(), "{w}");
    }
    let hidden = hidden_files(&dir);
    assert!(hidden.is_empty(), "{hidden:?}");
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&spec_dir);
}
