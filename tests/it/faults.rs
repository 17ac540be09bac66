//! Faults of the machine rather than of the input: a full disk (a file-size limit stands
//! in for it: writes fail with EFBIG as they fail with ENOSPC on a full disk), a full
//! stdout, a run killed by SIGKILL, a forged manifest, and the wall-clock limits of
//! `compare` and `replay`. Whatever fails, the output directory holds one run's files and
//! nothing hidden.

use crate::common;

use std::path::Path;
use std::process::{Command, Stdio};

fn corral() -> Command {
    Command::new(env!("CARGO_BIN_EXE_corral"))
}

/// (exit code, stderr)
fn run(c: &mut Command) -> (i32, String) {
    let out = c.stdout(Stdio::null()).output().unwrap();
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stderr).into_owned())
}

/// Every entry of a directory, sorted, with the bytes of each file.
fn contents(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v = Vec::new();
    fn walk(root: &Path, dir: &Path, v: &mut Vec<(String, Vec<u8>)>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            let name = p.strip_prefix(root).unwrap().display().to_string();
            if p.is_dir() {
                v.push((name + "/", Vec::new()));
                walk(root, &p, v);
            } else {
                v.push((name, std::fs::read(&p).unwrap()));
            }
        }
    }
    walk(dir, dir, &mut v);
    v.sort();
    v
}

/// `corral ARGS` with writes limited to `blocks` KiB-blocks per file (`ulimit -f`), SIGXFSZ
/// ignored so that the write fails with EFBIG instead of killing the process.
fn with_file_limit(blocks: u32, args: &[&str]) -> (i32, String) {
    let script = format!("trap '' XFSZ; ulimit -f {blocks}; exec \"$0\" \"$@\"");
    // no checkpoint on the clock's schedule: whether one was due before the write failed
    // would depend on the machine's speed (a campaign's checkpoint is kept for --resume)
    run(Command::new("sh")
        .arg("-c")
        .arg(script)
        .arg(env!("CARGO_BIN_EXE_corral"))
        .args(args)
        .env("CORRAL_CHECKPOINT_EVERY", "86400"))
}

/// A disk that fills during the run: the run fails with exit 2 and one line naming the
/// file, the directory holds the earlier run's files byte for byte, and nothing hidden.
#[test]
fn a_full_disk_leaves_the_earlier_run_in_place() {
    let dir = common::tmp("faults-full");
    let out = dir.display().to_string();
    let (code, err) = run(corral().args(["simulate", "--scenario", "scenarios/paper.toml", "--out", &out]));
    assert_eq!(code, 0, "{err}");
    let before = contents(&dir);
    // trajectory.csv is some 190 kB: a 100 KiB limit stops it halfway
    let (code, err) = with_file_limit(100, &["simulate", "--scenario", "scenarios/ring.toml", "--out", &out]);
    common::assert_refusal(code, &err, &["trajectory.csv", "File too large"]);
    assert_eq!(contents(&dir), before, "the earlier run was touched");
    // certify: the witnesses are written before the report; a limit that lets the
    // witnesses through and stops a later file leaves the directory as it was too
    for blocks in [1, 8, 64] {
        let (code, err) = with_file_limit(
            blocks,
            &["certify", "--scenario", "scenarios/paper.toml", "--budget", "100", "--out", &out],
        );
        assert_eq!(code, 2, "limit {blocks}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert_eq!(contents(&dir), before, "limit {blocks}: the earlier run was touched");
    }
    // into a directory that did not exist, nothing at all is left
    let fresh = common::tmp("faults-full-fresh");
    let (code, _) = with_file_limit(
        100,
        &["simulate", "--scenario", "scenarios/paper.toml", "--out", &fresh.display().to_string()],
    );
    assert_eq!(code, 2);
    assert!(!fresh.exists(), "a failed run left the directory it created");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A full stdout (`> /dev/full`) is an error (exit 2, said once), unlike a closed pipe.
#[test]
fn a_full_stdout_is_an_error() {
    let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") else { return };
    let out = corral()
        .args(["residuals", "--scenario", "scenarios/paper.toml", "--samples", "5"])
        .stdout(full)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("stdout") && err.contains("No space left"), "{err}");
}

/// A run killed by SIGKILL cannot remove its staging directory; the next run into the same
/// directory removes it (its process is gone) and leaves a live process's one alone.
#[test]
fn a_killed_runs_staging_directory_is_removed_by_the_next_run() {
    let dir = common::tmp("faults-killed");
    let spec = dir.with_extension("toml");
    let text = include_str!("../../properties/paper.toml").replace("seed = 1", "seed = 1\ntrajectories = 400");
    std::fs::write(&spec, text).unwrap();
    let mut child = corral()
        .args(["certify", "--scenario", "scenarios/paper.toml", "--controller", "paper", "--collision-pairs", "sensed"])
        .arg("--properties")
        .arg(&spec)
        .arg("--out")
        .arg(&dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    common::wait_for(&mut child, "its staging directory", || {
        dir.is_dir() && std::fs::read_dir(&dir).unwrap().count() > 0
    });
    child.kill().unwrap();
    child.wait().unwrap();
    let orphan: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(orphan.len(), 1, "{orphan:?}");
    // a staging directory of a process that is alive (this test) stays
    let live = dir.join(format!(".corral-staging-{}-live", std::process::id()));
    std::fs::create_dir_all(&live).unwrap();
    let (code, err) = run(corral().args(["simulate", "--scenario", "scenarios/paper.toml", "--out"]).arg(&dir));
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("removed 1 staging directory left by a killed run"), "{err}");
    assert!(!dir.join(&orphan[0]).exists());
    assert!(live.exists());
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_file(&spec);
}

/// An earlier manifest is read only for paths inside the output directory: a forged one
/// listing `../x` or an absolute path removes nothing outside.
#[test]
fn a_forged_manifest_removes_nothing_outside_its_directory() {
    let base = common::tmp("faults-manifest");
    let dir = base.join("out");
    std::fs::create_dir_all(&dir).unwrap();
    let victim = base.join("victim.txt");
    std::fs::write(&victim, "keep").unwrap();
    let manifest = serde_json::json!({
        "command": "simulate", "corral_version": "0",
        "files": [
            {"path": "../victim.txt", "bytes": 4, "fnv1a64": "0"},
            {"path": victim.display().to_string(), "bytes": 4, "fnv1a64": "0"},
            {"path": "old.csv", "bytes": 1, "fnv1a64": "0"}
        ]
    });
    std::fs::write(dir.join("manifest.json"), manifest.to_string()).unwrap();
    std::fs::write(dir.join("old.csv"), "x").unwrap();
    let (code, err) = run(corral().args(["simulate", "--scenario", "scenarios/paper.toml", "--out"]).arg(&dir));
    assert_eq!(code, 0, "{err}");
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "keep");
    assert!(!dir.join("old.csv").exists(), "a file of the earlier run inside the directory is removed");
    let _ = std::fs::remove_dir_all(&base);
}

/// `compare` honours its wall-clock limit: seeds it cuts are counted as cut, not missed.
#[test]
fn compare_honours_its_time_limit() {
    let out = corral()
        .args(["compare", "--scenario", "scenarios/paper.toml", "--property", "connectivity"])
        .args(["--seeds", "4", "--budget", "1000000", "--time-limit", "1"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let rows: Vec<&str> = text.lines().skip(2).collect();
    assert_eq!(rows.len(), 2, "{text}");
    for r in rows {
        assert!(r.contains("0/4 (4 cut by the time limit)"), "{r}");
    }
}

/// `replay` of a run witness honours the time limit of the spec it embeds: a limit too
/// short for the re-simulation makes the replay undecided (exit 3), never confirmed or
/// "not confirmed".
#[test]
fn replay_honours_the_embedded_time_limit() {
    let dir = common::tmp("faults-replay");
    let (code, err) =
        run(corral().args(["certify", "--scenario", "scenarios/paper.toml", "--budget", "50", "--out"]).arg(&dir));
    assert_eq!(code, 1, "{err}");
    let path = dir.join("counterexamples/collision_avoidance.json");
    let mut w: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let (code, err) = run(corral().arg("replay").arg(&path));
    assert_eq!(code, 0, "the genuine witness replays: {err}");
    w["spec"]["time_limit"] = serde_json::json!(1e-6);
    let short = dir.join("short.json");
    std::fs::write(&short, w.to_string()).unwrap();
    let out = corral().arg("replay").arg(&short).output().unwrap();
    let said = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(3), "{said}");
    assert!(said.contains("UNDECIDED"), "{said}");
    let _ = std::fs::remove_dir_all(&dir);
}
