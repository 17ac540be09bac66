//! `corral drift`: the three adaptation laws on one loop — each law's curve is the run of the
//! scenario with that `[adaptation]` written by hand, projection keeps the estimates in its
//! box where the tuning law leaves it, the campaign contains the own run, the files agree
//! with one another, and bad flags are refused with exit 2.

use corral::certify::campaign::drift::{compare, csv, parse_box, DriftSettings, LAWS};
use corral::certify::spec::PropertySpec;
use corral::scenario::{Overrides, Scenario};
use std::path::Path;

/// The paper scenario on its continuous loop for `t_end` s, its outputs every 0.05 s.
fn short(t_end: f64) -> String {
    let base = std::fs::read_to_string("scenarios/paper.toml").unwrap();
    let cut = base.find("[simulation]").unwrap();
    let rest = &base[cut..];
    let end = rest[1..].find("\n[").map_or(rest.len(), |k| k + 1);
    format!(
        "{}{}\n[simulation]\nt_end = {t_end}\nrtol = 1e-9\natol = 1e-9\noutput_dt = 0.05\n",
        &base[..cut],
        &rest[end..]
    )
}

fn settings() -> DriftSettings {
    DriftSettings { sigma: 0.5, bounds: [-1.0, 1.0], seed: 1, time_limit: 600.0 }
}

/// On the paper's continuous loop over 3 s (one sampled run per campaign): each law's curve
/// is max_{i,l} |θ̂_{i,l}| of an independent run of the scenario with that `[adaptation]`
/// written out here, to the bit; the tuning law's estimates pass 1 in the transient and the
/// projection onto [−1, 1] keeps them within 1e-6 of the box (the continuous loop: the
/// projection acts at every step); the campaign's largest |θ̂| is at least the own run's
/// (its run 0 is the own run); drift.csv holds the curves.
#[test]
fn each_law_is_the_scenario_run_with_that_adaptation() {
    let text = short(3.0);
    let mut spec = PropertySpec::load(Path::new("properties/paper.toml")).unwrap();
    spec.campaign.runs = Some(1);
    let d = compare(&text, &Overrides::default(), &spec, &settings(), &|_, _, _| {}).unwrap();
    assert_eq!(d.laws.iter().map(|l| l.law.as_str()).collect::<Vec<_>>(), LAWS);
    assert!(d.departures.is_empty(), "{:?}", d.departures);
    let by_hand = [
        "[adaptation]\nlaw = \"tuning\"\n",
        "[adaptation]\nlaw = \"sigma\"\nsigma = 0.5\n",
        "[adaptation]\nlaw = \"projection\"\nlower = [-1, -1, -1]\nupper = [1, 1, 1]\n",
    ];
    for (l, extra) in d.laws.iter().zip(by_hand) {
        let s = Scenario::parse(&format!("{text}\n{extra}"), &Overrides::default()).unwrap();
        let run = corral::sim::simulate(&s.system, &s.initial, &s.sim, |_| {});
        let want: Vec<f64> =
            run.samples.iter().map(|x| x.point.th.iter().fold(0.0, |a: f64, b| a.max(b.abs()))).collect();
        assert_eq!(l.max_theta_hat, want, "{}", l.law);
        assert_eq!(l.t.len(), 61, "{}", l.law);
        assert_eq!(l.stop, "reached t_end");
        assert_eq!(l.campaign.runs, 2);
        assert_eq!(l.campaign.verdict, "inconclusive");
        assert!(l.campaign.largest >= l.largest, "{}: {} < {}", l.law, l.campaign.largest, l.largest);
    }
    assert!(d.laws[0].largest > 1.0, "the tuning law stayed in the box: {}", d.laws[0].largest);
    assert!(d.laws[2].largest <= 1.0 + 1e-6, "projection let |θ̂| reach {}", d.laws[2].largest);
    let table = csv(&d);
    let mut lines = table.lines();
    assert_eq!(lines.next(), Some("t,max_abs_theta_hat_tuning,max_abs_theta_hat_sigma,max_abs_theta_hat_projection"));
    for (k, line) in lines.enumerate() {
        let v: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        assert_eq!(v[0], d.laws[0].t[k]);
        for (j, l) in d.laws.iter().enumerate() {
            assert_eq!(v[j + 1], l.max_theta_hat[k], "row {k}, {}", l.law);
        }
    }
}

/// Bad flags and a law the scenario cannot take are refused in one line with exit 2 and
/// nothing written; a good comparison exits 3 (bounded for all time is inconclusive) and
/// writes drift.json, drift.csv, drift.md and drift.png together.
#[test]
fn drift_refuses_bad_flags_and_writes_its_files_together() {
    assert_eq!(parse_box("-1..2").unwrap(), [-1.0, 2.0]);
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("short.toml");
    std::fs::write(&f, short(1.0)).unwrap();
    let out = dir.path().join("d");
    let corral = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_corral"))
            .arg("drift")
            .arg("--scenario")
            .arg(&f)
            .arg("--out")
            .arg(&out)
            .args(args)
            .output()
            .unwrap()
    };
    for (args, want) in [
        (vec!["--sigma", "0", "--box=-1..1"], "--sigma = 0: must be a positive number"),
        (vec!["--sigma", "nan", "--box=-1..1"], "--sigma = NaN: must be a positive number"),
        (vec!["--sigma", "0.5", "--box", "1..-1"], "--box = 1..-1: must be LO..HI with finite LO < HI"),
        (vec!["--sigma", "0.5", "--box", "one..2"], "--box = \"one..2\": must be LO..HI"),
        // the paper's initial estimates are 0: a box that leaves them out is the scenario's error
        (
            vec!["--sigma", "0.5", "--box", "0.1..1"],
            "must lie in the projection's box [0.1, 1] (with adaptation.law = \"projection\")",
        ),
    ] {
        let o = corral(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(want) && err.trim_end().lines().count() == 1, "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
    let o = corral(&["--sigma", "0.5", "--box=-1..1", "--runs", "0"]);
    assert_eq!(o.status.code(), Some(3), "{}", String::from_utf8_lossy(&o.stderr));
    for name in ["drift.json", "drift.csv", "drift.md", "drift.png"] {
        assert!(out.join(name).is_file(), "{name} missing");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("drift.json")).unwrap()).unwrap();
    assert_eq!(json["format"], "corral-drift/1");
    assert_eq!(json["laws"].as_array().unwrap().len(), 3);
    assert_eq!(json["laws"][0]["campaign"]["runs"], 1);
    let md = std::fs::read_to_string(out.join("drift.md")).unwrap();
    assert!(md.contains("**inconclusive** under every law"), "{md}");
}
