//! The tables of README.md and proofs/ are written by `scripts/tables.py write` from the
//! commands that produce them; this re-runs a fast subset of their rows with the binary
//! under test and fails when a committed row no longer matches (wall-clock columns aside).
//! The vessel's verdict rows take minutes each: `scripts/tables.py check --all` covers
//! them.

#[test]
fn committed_tables_match_a_fresh_run() {
    let out = std::process::Command::new("python3")
        .args(["scripts/tables.py", "check", "--bin", env!("CARGO_BIN_EXE_corral")])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("python3 runs scripts/tables.py (.ci/run installs it)");
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "{text}");
    // it compared rows, not nothing
    for table in [
        "verdicts",
        "verdicts-hovercraft",
        "residuals",
        "compare",
        "lattice-runs",
        "margins",
        "drift",
        "drift-campaign",
    ] {
        let line = text.lines().find(|l| l.starts_with(&format!("{table}: "))).unwrap_or_else(|| panic!("{text}"));
        let n: usize = line.split_whitespace().nth(1).and_then(|v| v.parse().ok()).unwrap_or(0);
        assert!(n > 0, "{line}");
    }
}
