//! The tables of README.md and proofs/ are written by `scripts/tables.py write` from the
//! commands that produce them; this re-runs a fast subset of their rows with the binary
//! under test and fails when a committed row no longer matches (wall-clock columns aside).
//! One test per table, so that the test harness runs them beside the other tests (as one
//! test they were the suite's last 38 s). The vessel's verdict rows take minutes each:
//! `scripts/tables.py check --all` covers them.

use std::process::Command;

/// The tables with a fast subset, each checked by a test below.
const CHECKED: [&str; 11] = [
    "verdicts",
    "verdicts-hovercraft",
    "residuals",
    "compare",
    "campaign",
    "sweep-sensed",
    "sweep-neighbors",
    "margins",
    "drift",
    "drift-campaign",
    "lattice-runs",
];

/// Checked only by `scripts/tables.py check --all` (every row takes minutes).
const ALL_ONLY: [&str; 1] = ["verdicts-vessel"];

fn tables(args: &[&str]) -> String {
    let out = Command::new("python3")
        .arg("scripts/tables.py")
        .args(args)
        .args(["--bin", env!("CARGO_BIN_EXE_corral")])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("python3 runs scripts/tables.py (.ci/run installs it)");
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "{text}");
    text
}

/// `tables.py check TABLE` passes, and it compared rows, not nothing.
fn check(table: &str) {
    let text = tables(&["check", table]);
    let line = text.lines().find(|l| l.starts_with(&format!("{table}: "))).unwrap_or_else(|| panic!("{text}"));
    let n: usize = line.split_whitespace().nth(1).and_then(|v| v.parse().ok()).unwrap_or(0);
    assert!(n > 0, "{line}");
}

macro_rules! table_tests {
    ($($test:ident => $table:literal),* $(,)?) => {
        $(
            #[test]
            fn $test() {
                check($table);
            }
        )*
        /// Every table above is in CHECKED, and nothing else.
        const TESTED: &[&str] = &[$($table),*];
    };
}

table_tests! {
    verdicts => "verdicts",
    verdicts_hovercraft => "verdicts-hovercraft",
    residuals => "residuals",
    compare => "compare",
    campaign => "campaign",
    sweep_sensed => "sweep-sensed",
    sweep_neighbors => "sweep-neighbors",
    margins => "margins",
    drift => "drift",
    drift_campaign => "drift-campaign",
    lattice_runs => "lattice-runs",
}

/// Every table `tables.py` knows is checked by a test here or named as `--all` only: a
/// new table cannot go unchecked.
#[test]
fn every_table_is_checked() {
    let listed: Vec<String> =
        tables(&["list"]).lines().filter_map(|l| l.split_whitespace().next().map(str::to_string)).collect();
    assert!(!listed.is_empty());
    let mut known: Vec<&str> = CHECKED.iter().chain(&ALL_ONLY).copied().collect();
    known.sort_unstable();
    let mut names: Vec<&str> = listed.iter().map(String::as_str).collect();
    names.sort_unstable();
    assert_eq!(names, known);
    assert_eq!(TESTED, CHECKED);
}
