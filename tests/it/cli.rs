//! One consistent command line: every flag a command accepts it honours, JSON is indented
//! unless `--compact`, tables have headers, `--help` points to the formats, and a pair
//! closer than r is a warning naming it.

use std::process::Command;

/// (exit code, stdout, stderr)
fn corral(args: &[&str]) -> (i32, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_corral")).args(args).output().unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn the_template_is_a_valid_scenario_with_every_key() {
    let (code, text, err) = corral(&["template"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(text.trim_end(), include_str!("../../scenarios/template.toml").trim_end());
    let s = corral::scenario::Scenario::parse(&text, &Default::default()).unwrap();
    assert_eq!(s.name, "my-swarm");
    // every top-level table and every key of the schema is written out (or shown commented)
    for key in [
        "[dynamics]",
        "model",
        "order",
        "theta",
        "[region]",
        "radius",
        "poly",
        "sin",
        "[agents]",
        "positions",
        "higher_states",
        "theta_hat",
        "[ranges]",
        "danger",
        "communication",
        "[gains]",
        "target",
        "collision",
        "barrier",
        "kappa",
        "gamma",
        "[options]",
        "controller",
        "potentials",
        "collision_pairs",
        "[simulation]",
        "t_end",
        "rtol",
        "atol",
        "output_dt",
    ] {
        assert!(text.contains(key), "{key}");
    }
    // derived from the schema: every key the template's scenario serialises to — with the
    // optional keys given non-default values so that they serialise too — is written out
    // or shown commented as `key =` in the template
    let mut raw = corral::scenario::schema::RawScenario::parse(&text).unwrap();
    raw.dynamics.accept_nonsmooth = true;
    raw.simulation.method = "auto".into();
    raw.implementation.saturation = Some(5.0);
    raw.implementation.sample_period = Some(0.01);
    raw.adaptation.sigma = Some(0.1);
    raw.adaptation.lower = Some(corral::scenario::ParamList::Shared(vec![-1.0; 3]));
    raw.adaptation.upper = Some(corral::scenario::ParamList::Shared(vec![1.0; 3]));
    let tree: serde_json::Value = serde_json::to_value(&raw).unwrap();
    for (table, body) in tree.as_object().unwrap() {
        let Some(body) = body.as_object() else { continue };
        for key in body.keys() {
            assert!(
                text.contains(&format!("{key} =")) || text.contains(&format!("# {key} =")),
                "the template does not show [{table}] {key}"
            );
        }
    }
    // derived from the registry: every controller name, quoted
    for name in corral::laws::Controller::names() {
        assert!(text.contains(&format!("\"{name}\"")), "the template does not list controller {name}");
    }
    // the template never overwrites a file
    let p = std::env::temp_dir().join(format!("corral-template-{}.toml", std::process::id()));
    let _ = std::fs::remove_file(&p);
    assert_eq!(corral(&["template", "--out", p.to_str().unwrap()]).0, 0);
    let (code, _, err) = corral(&["template", "--out", p.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("never overwritten"), "{err}");
    let _ = std::fs::remove_file(&p);
}

/// `generate lattice` writes a scenario that `simulate` reads; it never overwrites a file,
/// `--pairs neighbors` changes only the collision pairs, and a size, spacing or pair set
/// outside the rules is one line naming the flag, exit 2.
#[test]
fn generate_lattice_writes_a_scenario_that_runs() {
    let dir = std::env::temp_dir().join(format!("corral-generate-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("lattice.toml");
    let f = file.to_str().unwrap();
    let (code, _, err) = corral(&["generate", "lattice", "--n", "9", "--out", f]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = corral(&["generate", "lattice", "--n", "9", "--out", f]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("never overwritten"), "{err}");
    // stdout is the same text as the file
    let (code, text, _) = corral(&["generate", "lattice", "--n", "9"]);
    assert_eq!(code, 0);
    assert_eq!(text.trim_end(), std::fs::read_to_string(&file).unwrap().trim_end());
    let mut short = text.replace("t_end = 20.0", "t_end = 0.5");
    short.push('\n');
    std::fs::write(&file, short).unwrap();
    let out = dir.join("run");
    let (code, summary, err) = corral(&["simulate", "--scenario", f, "--out", out.to_str().unwrap(), "--compact"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&summary).unwrap();
    assert_eq!(v["scenario"], "lattice-9");
    assert_eq!(v["stop"]["kind"], "reached_end");
    // --pairs neighbors: the paper's collision pairs, and the comment says how it was made
    let (code, neighbors, _) = corral(&["generate", "lattice", "--n", "9", "--pairs", "neighbors"]);
    assert_eq!(code, 0);
    assert_eq!(neighbors.matches("collision_pairs = ").count(), 1, "{neighbors}");
    assert!(neighbors.contains("collision_pairs = \"neighbors\""), "{neighbors}");
    assert!(neighbors.contains("--n 9 --spacing 0.8 --pairs neighbors`"), "{neighbors}");
    assert_eq!(neighbors.replace("\"neighbors\"", "\"sensed\"").replace(" --pairs neighbors", ""), text);
    for (args, field) in [
        (["--n", "0"], "--n"),
        (["--n", "100001"], "--n"),
        (["--spacing", "1.0"], "--spacing"),
        (["--pairs", "every"], "--pairs"),
    ] {
        let mut a = vec!["generate", "lattice"];
        if field == "--spacing" || field == "--pairs" {
            a.extend(["--n", "4"]);
        }
        a.extend(args);
        let (code, _, err) = corral(&a);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(field), "{err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn residuals_honour_controller_and_potentials() {
    let (code, text, err) = corral(&[
        "residuals",
        "--scenario",
        "scenarios/paper.toml",
        "--samples",
        "3",
        "--controller",
        "paper",
        "--potentials",
        "smooth",
    ]);
    assert_eq!(code, 0, "{err}");
    let rows: Vec<&str> = text.lines().skip(2).collect();
    assert_eq!(rows.len(), 1, "{text}");
    assert!(rows[0].contains("| paper | smooth |"), "{}", rows[0]);
    let (_, all, _) = corral(&["residuals", "--scenario", "scenarios/paper.toml", "--samples", "3"]);
    assert_eq!(all.lines().count(), 2 + 4, "{all}");
}

#[test]
fn json_is_indented_unless_compact() {
    let args = ["eval", "--scenario", "scenarios/paper.toml", "--state", "scenarios/states/paper-moving.json"];
    let (code, pretty, err) = corral(&args);
    assert_eq!(code, 0, "{err}");
    assert!(pretty.lines().count() > 10);
    let (_, compact, _) = corral(&[&args[..], &["--compact"]].concat());
    assert_eq!(compact.trim_end().lines().count(), 1);
    let a: serde_json::Value = serde_json::from_str(&pretty).unwrap();
    let b: serde_json::Value = serde_json::from_str(&compact).unwrap();
    assert_eq!(a, b);
}

#[test]
fn eval_with_a_radius_prints_enclosures_of_the_point_values_and_refuses_a_bad_radius() {
    let args =
        ["eval", "--scenario", "scenarios/vessel.toml", "--state", "scenarios/states/vessel-moving.json", "--compact"];
    let (code, point, err) = corral(&args);
    assert_eq!(code, 0, "{err}");
    let point: serde_json::Value = serde_json::from_str(&point).unwrap();
    for r in ["0", "1e-6"] {
        let (code, out, err) = corral(&[&args[..], &["--radius", r]].concat());
        assert_eq!(code, 0, "{err}");
        let enc: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert_eq!(enc["radius"].as_f64(), r.parse().ok());
        assert_eq!(enc["unbounded"], serde_json::json!([]));
        // every number of the point evaluation lies in its enclosure
        let holds = |e: &serde_json::Value, v: &serde_json::Value| {
            let (lo, hi, x) = (e[0].as_f64().unwrap(), e[1].as_f64().unwrap(), v.as_f64().unwrap());
            lo <= x && x <= hi
        };
        for k in ["V", "V_dot", "V_dot_claimed"] {
            assert!(holds(&enc[k], &point[k]), "{k} at ρ = {r}: {} not in {}", point[k], enc[k]);
        }
        for (i, agent) in point["u"].as_array().unwrap().iter().enumerate() {
            for c in 0..2 {
                assert!(holds(&enc["u"][i][c], &agent[c]), "u[{i}][{c}] at ρ = {r}");
            }
        }
    }
    for bad in ["-1", "NaN", "inf"] {
        let (code, _, err) = corral(&[&args[..], &[&format!("--radius={bad}")]].concat());
        assert_eq!(code, 2, "--radius={bad}");
        assert!(err.contains("--radius") && err.lines().count() == 1, "{err}");
    }
}

#[test]
fn every_help_points_to_the_formats() {
    for cmd in ["simulate", "figures", "certify", "compare", "replay", "eval", "enclose", "residuals", "template"] {
        let (code, text, _) = corral(&[cmd, "--help"]);
        assert_eq!(code, 0);
        assert!(text.contains("docs/formats.md"), "{cmd}");
    }
    let (_, text, _) = corral(&["--help"]);
    assert!(text.contains("docs/formats.md"));
    assert!(std::path::Path::new("docs/formats.md").exists());
}

/// The paper scenario brings the non-neighbours 1 and 4 to 0.227 m < r = 0.5 m: a warning
/// says so and that no collision potential protects them, and summary.json lists the pair;
/// with collision_pairs = "sensed" every pair is protected.
#[test]
fn a_pair_closer_than_r_is_a_warning() {
    let out = std::env::temp_dir().join(format!("corral-cli-close-{}", std::process::id()));
    let o = out.to_str().unwrap();
    let (code, text, err) = corral(&["simulate", "--scenario", "scenarios/paper.toml", "--out", o, "--compact"]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("warning: agents 1 and 4 came within 0.227 m (r = 0.5 m)"), "{err}");
    assert!(err.contains("not protected"), "{err}");
    let summary: serde_json::Value = serde_json::from_str(&text).unwrap();
    let close = summary["pairs_within_danger"].as_array().unwrap();
    assert_eq!(close[0]["agents"], serde_json::json!([1, 4]));
    assert_eq!(close[0]["protected"], serde_json::json!(false));
    let d = close[0]["min_distance"].as_f64().unwrap();
    assert!((d - summary["min_pair_distance"].as_f64().unwrap()).abs() < 1e-15);
    // sorted, all below r
    let ds: Vec<f64> = close.iter().map(|c| c["min_distance"].as_f64().unwrap()).collect();
    assert!(ds.windows(2).all(|w| w[0] <= w[1]) && ds.iter().all(|&d| d < 0.5), "{ds:?}");
    let (_, text, _) = corral(&[
        "simulate",
        "--scenario",
        "scenarios/paper.toml",
        "--out",
        o,
        "--compact",
        "--collision-pairs",
        "sensed",
    ]);
    let summary: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert!(summary["pairs_within_danger"].as_array().unwrap().iter().all(|c| c["protected"] == true));
    let _ = std::fs::remove_dir_all(&out);
}

/// docs/formats.md agrees with the binary by derivation: every command `corral --help`
/// lists has a row in the exit-code table (§8), and every shipped scenario is named in §1.
#[test]
fn the_formats_name_every_command_and_every_shipped_scenario() {
    let (code, help, _) = corral(&["--help"]);
    assert_eq!(code, 0);
    let formats = std::fs::read_to_string("docs/formats.md").unwrap();
    let exits = &formats[formats.find("## 8. Exit codes").expect("§8")..];
    let rows: Vec<&str> =
        exits.lines().skip(1).take_while(|l| !l.starts_with("## ")).filter(|l| l.starts_with("| `")).collect();
    let commands: Vec<&str> = help
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .collect();
    assert!(commands.len() >= 10, "{commands:?}");
    for c in &commands {
        let tick = format!("`{c}`");
        assert!(
            rows.iter().any(|r| r.split('|').nth(1).is_some_and(|cell| cell.contains(&tick))),
            "no exit-code row for {c}"
        );
    }
    let section = &formats[..formats.find("\n## 2.").expect("§2")];
    for e in std::fs::read_dir("scenarios").unwrap() {
        let name = e.unwrap().file_name().into_string().unwrap();
        if name.ends_with(".toml") {
            assert!(
                section.contains(&format!("`scenarios/{name}`")),
                "docs/formats.md §1 does not name scenarios/{name}"
            );
        }
    }
}

/// `corral versus`: each controller certified with the same seed and budget into its own
/// directory; versus.json states each one's verdicts as its report.json does, and versus.md
/// is one table with a column per controller. Bad lists are refused with one line naming
/// `--controllers`.
#[test]
fn versus_puts_the_controllers_side_by_side() {
    let out = crate::common::tmp("versus");
    let o = out.to_str().unwrap();
    let (code, stdout, err) = corral(&[
        "versus",
        "--scenario",
        "scenarios/paper.toml",
        "--controllers",
        "exact,mutant-tau-sign",
        "--budget",
        "60",
        "--runs",
        "3",
        "--out",
        o,
    ]);
    assert_eq!(code, 1, "a claim is falsified under some controller: {err}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("versus.json")).unwrap()).unwrap();
    assert_eq!(v["controllers"], serde_json::json!(["exact", "mutant-tau-sign"]));
    for (k, c) in ["exact", "mutant-tau-sign"].iter().enumerate() {
        let r: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join(c).join("report.json")).unwrap()).unwrap();
        assert_eq!((&r["seed"], &r["budget"], &r["controller"]), (&v["seed"], &v["budget"], &serde_json::json!(c)));
        let props = r["properties"].as_array().unwrap();
        assert_eq!(props.len(), v["claims"].as_array().unwrap().len());
        for (p, claim) in props.iter().zip(v["claims"].as_array().unwrap()) {
            let cell = &claim["per_controller"][k];
            assert_eq!((&claim["claim"], &cell["controller"]), (&p["name"], &serde_json::json!(c)));
            assert_eq!((&cell["status"], &cell["checked"], &cell["worst"]), (&p["status"], &p["checked"], &p["worst"]));
            if let Some(w) = p["witness"].as_str() {
                assert_eq!(cell["witness"], serde_json::json!(format!("{c}/{w}")));
                assert!(out.join(cell["witness"].as_str().unwrap()).is_file());
            }
        }
    }
    // the planted bug is caught where the exact controller holds
    let identity = v["claims"].as_array().unwrap().iter().find(|c| c["claim"] == "lyapunov_identity").unwrap();
    assert_eq!(identity["per_controller"][0]["status"], "holds");
    assert_eq!(identity["per_controller"][1]["status"], "falsified");
    // one table: every row has a cell per controller (no stray | inside a cell)
    let md = std::fs::read_to_string(out.join("versus.md")).unwrap();
    assert_eq!(stdout.trim_end(), md.trim_end());
    for row in md.lines().filter(|l| l.starts_with('|')) {
        let cells = row.replace("\\|", "").matches('|').count();
        assert_eq!(cells, 4, "{row}");
    }
    // the directory reused with other controllers: nothing of the first run's is left
    let (code, _, err) = corral(&[
        "versus",
        "--scenario",
        "scenarios/paper.toml",
        "--controllers",
        "exact,paper",
        "--budget",
        "20",
        "--runs",
        "2",
        "--out",
        o,
    ]);
    assert!(code == 0 || code == 1 || code == 3, "{err}");
    assert!(
        out.join("paper/report.json").is_file() && !out.join("mutant-tau-sign").exists(),
        "a stale directory stays"
    );
    let _ = std::fs::remove_dir_all(&out);
    for (list, says) in [("exact,nope", "\"nope\""), ("exact,exact", "named twice"), ("exact", "at least two")] {
        let bad = crate::common::tmp("versus-bad");
        let (code, _, err) = corral(&[
            "versus",
            "--scenario",
            "scenarios/paper.toml",
            "--controllers",
            list,
            "--out",
            bad.to_str().unwrap(),
        ]);
        assert_eq!(code, 2, "{list}: {err}");
        assert!(err.lines().count() == 1 && err.contains("--controllers") && err.contains(says), "{list}: {err}");
        assert!(!bad.exists(), "nothing written for {list}");
    }
}

#[test]
fn enclose_writes_a_tube_named_as_the_trajectory_and_refuses_bad_settings() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tube");
    let sim = dir.path().join("sim");
    let scenario = ["--scenario", "scenarios/paper.toml", "--potentials", "smooth"];
    let (code, _, err) = corral(&[&["simulate"], &scenario[..], &["--out", sim.to_str().unwrap()]].concat());
    assert_eq!(code, 0, "{err}");
    let csv = std::fs::read_to_string(sim.join("trajectory.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let args =
        [&["enclose"], &scenario[..], &["--t-end", "0.0005", "--radius", "1e-9", "--out", out.to_str().unwrap()]]
            .concat();
    // twice into the same directory: the second run replaces the first
    for _ in 0..2 {
        let (code, stdout, err) = corral(&args);
        assert_eq!(code, 0, "{err}");
        let summary: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        assert_eq!(summary["complete"], true);
    }
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("tube.json")).unwrap()).unwrap();
    let columns: Vec<&str> = doc["columns"].as_array().unwrap().iter().map(|c| c.as_str().unwrap()).collect();
    assert_eq!(columns[..], header[1..1 + columns.len()], "the state's columns of trajectory.csv, in order");
    assert!(header[1 + columns.len()] == "V", "and nothing of the state left out");
    let segs = doc["segments"].as_array().unwrap();
    assert!(!segs.is_empty());
    let mut t = 0.0;
    for s in segs {
        assert_eq!(s["t"][0].as_f64(), Some(t), "consecutive segments");
        t = s["t"][1].as_f64().unwrap();
        for c in &columns {
            let b = &s["box"][*c];
            assert!(b[0].as_f64().unwrap() <= b[1].as_f64().unwrap(), "{c}");
        }
    }
    assert_eq!(t, 0.0005, "the segments cover [0, T]");
    assert_eq!(doc["proves"]["no_collision"], "proved");
    let names: Vec<String> =
        std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    let mut names = names;
    names.sort();
    assert_eq!(names, ["manifest.json", "tube.json", "tube.png"], "nothing else");

    let bad: [(&str, &str); 10] = [
        ("--radius", "-1"),
        ("--radius", "NaN"),
        ("--radius", "inf"),
        ("--t-end", "0"),
        ("--t-end", "-1"),
        ("--t-end", "NaN"),
        ("--t-end", "1e9"),
        ("--tol", "0"),
        ("--tol", "1e-300"),
        ("--tol", "NaN"),
    ];
    let fresh = dir.path().join("refused");
    for (flag, value) in bad {
        let (code, _, err) = corral(
            &[&["enclose"], &scenario[..], &[&format!("{flag}={value}"), "--out", fresh.to_str().unwrap()]].concat(),
        );
        assert_eq!(code, 2, "{flag}={value}");
        assert!(err.contains(flag) && err.lines().count() == 1, "{flag}={value}: {err}");
        assert!(!fresh.exists(), "a refused run writes nothing");
    }
    // a loop the theorem does not cover (sampled control) is not the continuous closed loop
    let sampled = dir.path().join("sampled.toml");
    let text = std::fs::read_to_string("scenarios/paper.toml").unwrap() + "\n[implementation]\nsample_period = 0.01\n";
    std::fs::write(&sampled, text).unwrap();
    let (code, _, err) =
        corral(&["enclose", "--scenario", sampled.to_str().unwrap(), "--out", fresh.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("implementation") && err.contains("sampled") && err.lines().count() == 1, "{err}");
}

#[test]
fn replay_rechecks_a_tube_from_its_file_alone() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tube");
    let (code, _, err) = corral(&[
        "enclose",
        "--scenario",
        "scenarios/paper.toml",
        "--potentials",
        "smooth",
        "--t-end",
        "0.0005",
        "--radius",
        "1e-9",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let file = out.join("tube.json");
    let (code, stdout, err) = corral(&["replay", file.to_str().unwrap()]);
    assert_eq!(code, 0, "{stdout}{err}");
    assert!(stdout.starts_with("tube: confirmed"), "{stdout}");
    let doc: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    let forged = dir.path().join("forged.json");
    let replay = |d: &serde_json::Value| {
        std::fs::write(&forged, serde_json::to_string(d).unwrap()).unwrap();
        corral(&["replay", forged.to_str().unwrap()])
    };
    // a bound moved inward by one ulp, a word made stronger, a horizon claimed that was not
    // reached: each is recomputed and not confirmed (exit 1), naming what differs
    let mut d = doc.clone();
    let lo = d["segments"][0]["box"]["q1_1_x"][0].as_f64().unwrap();
    d["segments"][0]["box"]["q1_1_x"][0] = serde_json::json!(f64::from_bits(lo.to_bits() - 1));
    let (code, stdout, _) = replay(&d);
    assert_eq!(code, 1, "{stdout}");
    assert!(stdout.contains("NOT confirmed") && stdout.contains("segment 0") && stdout.contains("q1_1_x"), "{stdout}");
    let mut d = doc.clone();
    d["proves"]["max_neighbor_distance"][1] = serde_json::json!(0.5);
    let (code, stdout, _) = replay(&d);
    assert_eq!(code, 1, "{stdout}");
    assert!(stdout.contains("proves.max_neighbor_distance"), "{stdout}");
    let mut d = doc.clone();
    d["reached"] = serde_json::json!(0.0004);
    let (code, stdout, _) = replay(&d);
    assert_eq!(code, 1, "{stdout}");
    assert!(stdout.contains("reached"), "{stdout}");
    // malformed or refused settings: one line naming the field, exit 2
    for (path, value, name) in [
        ("/scenario_source", serde_json::Value::Null, "tube.scenario_source"),
        ("/t_end", serde_json::json!(1e9), "tube.t_end"),
        ("/radius", serde_json::json!(-1.0), "tube.radius"),
        ("/settings/max_step", serde_json::json!(0.0), "tube.settings.max_step"),
    ] {
        let mut d = doc.clone();
        *d.pointer_mut(path).unwrap() = value;
        let (code, _, err) = replay(&d);
        crate::common::assert_refusal(code, &err, &[name]);
    }
}
