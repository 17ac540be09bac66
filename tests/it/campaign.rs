//! Campaigns: the statistics of the trajectory claims over a declared law of initial
//! conditions, shards and their merge (byte-identical to the unsharded report for N = 1,
//! 2, 3, 7), the sequential test, resuming an interrupted campaign, gain sweeps.

use crate::common;

use corral::certify::campaign::records::{Record, Runs, Shard};
use corral::certify::campaign::{checkpoint, outcomes, runs, stats};
use corral::certify::spec::PropertySpec;
use corral::certify::{Property, Report, Status};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

/// properties/paper.toml made cheap for a test: small budgets, a campaign of `runs` runs,
/// no time limit that could cut a search (so the reports are deterministic).
fn spec_text(runs: usize, extra: &str) -> String {
    include_str!("../../properties/paper.toml")
        .replace("budget = 3000", "budget = 200")
        .replace("time_limit = 120.0", "time_limit = 600.0")
        .replace("restarts = 6", "restarts = 2")
        .replace("steps = 25", "steps = 5")
        .replace("starts = 12", "starts = 3")
        .replace("steps = 80", "steps = 30")
        + &format!("\n[campaign]\nruns = {runs}\n{extra}")
}

fn corral(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_corral")).args(args).stdin(Stdio::null()).output().unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Every file under `dir` but the manifest (whose `command` names the command that wrote
/// it), with its bytes.
fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    fn walk(root: &Path, d: &Path, out: &mut Vec<(String, Vec<u8>)>) {
        for e in std::fs::read_dir(d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                let rel = p.strip_prefix(root).unwrap().display().to_string();
                if rel != "manifest.json" {
                    out.push((rel, std::fs::read(&p).unwrap()));
                }
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out);
    out.sort();
    out
}

fn report(dir: &Path) -> Report {
    serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap()
}

/// The margins of claim `p` on the sampled runs that decide it, by hand: every run that
/// violated it and every run that reached t_end without violating it, in index order.
fn deciding(runs: &Runs, p: Property, sp: &PropertySpec) -> Vec<f64> {
    runs.sampled()
        .map(|x| (corral::certify::campaign::margins::trajectory_margin(&x.margins, p, sp), x.margins.complete))
        .filter(|&(m, complete)| m < 0.0 || complete)
        .map(|(m, _)| m)
        .collect()
}

/// The pointwise claims, which most campaign tests are not about (skipped to keep them short).
const POINTWISE: [&str; 5] =
    ["potential_properties", "pair_cancellation", "lyapunov_identity", "lyapunov_decrease", "continuity"];

/// `spec_text(runs, "")` with the claims `skip` skipped, written as `dir/spec.toml`.
fn lean_spec(dir: &Path, runs: usize, skip: &[&str]) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let list = skip.iter().map(|c| format!("\"{c}\"")).collect::<Vec<_>>().join(", ");
    let path = dir.join("spec.toml");
    let text = spec_text(runs, "");
    let text =
        if skip.is_empty() { text } else { text.replacen("seed = 1\n", &format!("seed = 1\nskip = [{list}]\n"), 1) };
    std::fs::write(&path, text).unwrap();
    path
}

/// `certify` of scenarios/paper.toml with `spec` and `extra` flags into `out`, which must exit
/// with `code`.
fn certify_ok(spec: &Path, extra: &[&str], out: &Path, code: i32) -> PathBuf {
    let mut a = vec!["certify", "--scenario", "scenarios/paper.toml", "--properties", s(spec)];
    a.extend(extra);
    a.extend(["--out", s(out)]);
    let o = corral(&a);
    assert_eq!(o.status.code(), Some(code), "{}", String::from_utf8_lossy(&o.stderr));
    out.to_path_buf()
}

/// `sweep` of scenarios/paper.toml with `spec` and `args` into `out`, which must exit 0.
fn sweep_ok(spec: &Path, args: &[&str], out: &Path) -> PathBuf {
    let mut a = vec!["sweep", "--scenario", "scenarios/paper.toml", "--properties", s(spec)];
    a.extend(args);
    a.extend(["--out", s(out)]);
    let o = corral(&a);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    out.to_path_buf()
}

/// The refusal of a command: exit 2, one line naming every fragment of `expect`.
fn refused(o: Output, expect: &[&str]) {
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    common::assert_refusal(o.status.code().unwrap_or(-1), &err, expect);
}

/// `merge --out out DIRS…`.
fn merge(dirs: &[&Path], out: &Path) -> Output {
    let mut args = vec!["merge", "--out", s(out)];
    args.extend(dirs.iter().map(|d| s(d)));
    corral(&args)
}

/// A copy of `from/file` as `base/name/file`, edited by `edit`: a forged shard. The forger
/// also writes the checksum of the runs it edited (a shard.json's `records_checksum`), so
/// that what refuses the forgery is the merge's own check of the runs, not the checksum
/// ([`forge_naive`] leaves the checksum as it was).
fn forge(from: &Path, file: &str, base: &Path, name: &str, edit: &dyn Fn(&mut serde_json::Value)) -> PathBuf {
    forge_with(from, file, base, name, edit, true)
}

/// [`forge`] without updating the runs' checksum: a hand edit.
fn forge_naive(from: &Path, file: &str, base: &Path, name: &str, edit: &dyn Fn(&mut serde_json::Value)) -> PathBuf {
    forge_with(from, file, base, name, edit, false)
}

fn forge_with(
    from: &Path,
    file: &str,
    base: &Path,
    name: &str,
    edit: &dyn Fn(&mut serde_json::Value),
    checksum: bool,
) -> PathBuf {
    let d = base.join(name);
    std::fs::create_dir_all(&d).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(from.join(file)).unwrap()).unwrap();
    edit(&mut v);
    if checksum && v.get("records_checksum").is_some_and(|c| c.is_string()) {
        let runs: Runs = serde_json::from_value(v["runs"].clone()).unwrap();
        v["records_checksum"] = serde_json::json!(corral::certify::campaign::records::records_checksum(&runs));
    }
    std::fs::write(d.join(file), v.to_string()).unwrap();
    d
}

/// `certify --shard K/N` for K = 1..N and `merge` give the directory the unsharded run
/// writes, file for file and byte for byte (report.json, campaign.json, the witnesses and
/// every figure), for N = 1, 2, 3 and 7, with the shards given in any order.
#[test]
fn merged_shards_are_the_unsharded_certification() {
    let base = common::tmp("campaign-shards");
    let spec = lean_spec(&base, 13, &[]);
    let whole = certify_ok(&spec, &[], &base.join("whole"), 1);
    let r = report(&whole);
    assert!(!r.time_limit_cut, "a cut search would make the comparison meaningless");
    let expect = files(&whole);
    assert!(
        expect.iter().any(|(f, _)| f == "campaign.json") && expect.iter().any(|(f, _)| f.ends_with("_margins.png"))
    );
    for n in [1usize, 2, 3, 7] {
        let mut dirs: Vec<PathBuf> = (1..=n)
            .map(|k| certify_ok(&spec, &["--shard", &format!("{k}/{n}")], &base.join(format!("n{n}-k{k}")), 0))
            .collect();
        dirs.reverse();
        let merged = base.join(format!("merged-{n}"));
        let o = merge(&dirs.iter().map(|d| d.as_path()).collect::<Vec<_>>(), &merged);
        assert_eq!(o.status.code(), Some(1), "N = {n}: {}", String::from_utf8_lossy(&o.stderr));
        let got = files(&merged);
        assert_eq!(
            got.iter().map(|f| &f.0).collect::<Vec<_>>(),
            expect.iter().map(|f| &f.0).collect::<Vec<_>>(),
            "N = {n}: the files"
        );
        for ((f, a), (_, b)) in got.iter().zip(&expect) {
            assert!(a == b, "N = {n}: {f} differs from the unsharded run's");
        }
    }
    let _ = std::fs::remove_dir_all(&base);
}

/// On a loop with sampling, noise and packet loss the shards draw what the unsharded run
/// draws (each run's noise and loss are seeded by its initial state, not by the order the
/// runs are done in): `certify --shard K/2` merged is the unsharded directory byte for byte.
#[test]
fn shards_of_a_noisy_lossy_loop_merge_into_the_unsharded_certification() {
    let base = common::tmp("campaign-shards-links");
    let spec = lean_spec(&base, 4, &POINTWISE);
    let text = std::fs::read_to_string("scenarios/paper.toml").unwrap()
        + "\n[implementation]\nsample_period = 0.001\nnoise = 0.001\npacket_loss = 0.1\nseed = 3\n";
    let scenario = base.join("links.toml");
    std::fs::write(&scenario, text).unwrap();
    let run = |extra: &[&str], out: &Path| {
        let mut a = vec!["certify", "--scenario", s(&scenario), "--properties", s(&spec)];
        a.extend(extra);
        a.extend(["--out", s(out)]);
        let o = corral(&a);
        assert!(matches!(o.status.code(), Some(0 | 1 | 3)), "{}", String::from_utf8_lossy(&o.stderr));
        o.status.code()
    };
    let whole = base.join("whole");
    let code = run(&[], &whole);
    let r = report(&whole);
    assert!(!r.time_limit_cut, "a cut search would make the comparison meaningless");
    assert!(!r.implementation.is_empty(), "the report lists no departure");
    let dirs: Vec<PathBuf> = (1..=2)
        .map(|k| {
            let d = base.join(format!("k{k}"));
            run(&["--shard", &format!("{k}/2")], &d);
            d
        })
        .collect();
    let merged = base.join("merged");
    let o = merge(&[&dirs[1], &dirs[0]], &merged);
    assert_eq!(o.status.code(), code, "{}", String::from_utf8_lossy(&o.stderr));
    let (got, expect) = (files(&merged), files(&whole));
    assert_eq!(got.iter().map(|f| &f.0).collect::<Vec<_>>(), expect.iter().map(|f| &f.0).collect::<Vec<_>>());
    for ((f, a), (_, b)) in got.iter().zip(&expect) {
        assert!(a == b, "{f} differs from the unsharded run's");
    }
    let _ = std::fs::remove_dir_all(&base);
}

/// merge refuses shards that are not the N parts of one certification: another seed,
/// another spec, a missing or repeated shard, an interrupted one, a run in the wrong
/// shard; `--shard` itself is checked.
#[test]
fn merge_refuses_shards_that_do_not_belong_together() {
    let base = common::tmp("campaign-merge-refusals");
    let spec = lean_spec(&base, 4, &POINTWISE);
    let shard = |k: usize, n: usize, seed: &str, name: &str| {
        certify_ok(&spec, &["--seed", seed, "--shard", &format!("{k}/{n}")], &base.join(name), 0)
    };
    let (a, b) = (shard(1, 2, "1", "a"), shard(2, 2, "1", "b"));
    let other_seed = shard(2, 2, "5", "c");
    let of3 = shard(2, 3, "1", "d");
    let out = base.join("merged");
    refused(merge(&[&a, &other_seed], &out), &["seed", "differs"]);
    refused(merge(&[&a, &of3], &out), &["shard count", "differs"]);
    refused(merge(&[&a], &out), &["shard 2/2", "missing"]);
    refused(merge(&[&a, &a, &b], &out), &["shard 1/2", "twice"]);
    // a run moved into the wrong shard
    let forged = forge(&b, "shard.json", &base, "forged", &|f| f["runs"]["records"][0]["index"] = serde_json::json!(2));
    refused(merge(&[&a, &forged], &out), &["runs", "run 2", "is not shard 2/2's"]);
    // an interrupted shard
    let forged = forge(&b, "shard.json", &base, "forged", &|f| f["interrupted"] = serde_json::json!(true));
    refused(merge(&[&a, &forged], &out), &["interrupted", "--resume"]);
    // the embedded spec altered, checksum kept
    let alter = |f: &mut serde_json::Value| f["spec"]["safety_fraction"] = serde_json::json!(0.2);
    let (x, y) =
        (forge(&a, "shard.json", &base, "altered-a", &alter), forge(&b, "shard.json", &base, "altered-b", &alter));
    refused(merge(&[&x, &y], &out), &["inputs", "altered"]);
    // the merge of the genuine pair is accepted
    let o = merge(&[&b, &a], &out);
    assert!(matches!(o.status.code(), Some(1) | Some(3)), "{}", String::from_utf8_lossy(&o.stderr));
    for (bad, expect) in
        [("0/3", "K must be from 1 to N"), ("4/3", "K must be from 1 to N"), ("a/b", "whole number"), ("3", "K/N")]
    {
        let o = corral(&["certify", "--scenario", "scenarios/paper.toml", "--shard", bad, "--out", s(&base.join("x"))]);
        refused(o, &["--shard", expect]);
    }
    let o =
        corral(&["certify", "--scenario", "scenarios/paper.toml", "--runs", "2000000", "--out", s(&base.join("x"))]);
    refused(o, &["--runs", "2000000", "at most"]);
    let _ = std::fs::remove_dir_all(&base);
}

/// The campaign's numbers are what its records say: k of n with the Clopper–Pearson
/// interval (the one-sided bound when k = 0), nearest-rank quantiles that are margins of
/// runs, outcome classes that partition the sampled runs; every class of violations has a
/// witness that replays.
#[test]
fn campaign_statistics_are_what_the_records_say() {
    let out = common::tmp("campaign-stats");
    let sp = PropertySpec::parse(&spec_text(24, "")).unwrap();
    let sc = common::paper();
    let rs = corral::certify::RunSettings { seed: 3, budget: 200, time_limit: 600.0, out: out.clone() };
    let r = corral::certify::certify(&sc, &sp, &rs, &|_, _, _| {}).unwrap().report;
    let runs: Runs = serde_json::from_str(&std::fs::read_to_string(out.join("campaign.json")).unwrap()).unwrap();
    assert_eq!(runs.records.len() + runs.undrawn.len(), 25);
    let c = r.campaign.as_ref().unwrap();
    assert_eq!((c.runs, c.simulated + c.undrawn), (24, 24));
    for p in Property::ALL.iter().copied().filter(|p| p.is_campaign_claim()) {
        let claim = common::claim(&r, p);
        let margins = deciding(&runs, p, &sp);
        let k = margins.iter().filter(|m| **m < 0.0).count();
        assert_eq!((claim.violations, claim.runs), (Some(k), Some(margins.len())), "{p}");
        assert_eq!(claim.interval, stats::clopper_pearson(k, margins.len(), 0.95), "{p}");
        if let Some([lo, hi]) = claim.interval {
            let phat = k as f64 / margins.len() as f64;
            assert!(lo <= phat && phat <= hi, "{p}");
        }
        assert_eq!(claim.upper95.is_some(), k == 0, "{p}");
        let q = claim.margin_quantiles.as_ref().unwrap();
        for v in [q.min, q.p01, q.p05, q.p25, q.median, q.p75, q.p95, q.p99, q.max] {
            assert!(margins.contains(&v), "{p}: a quantile that no run had");
        }
        assert!(q.min <= q.p25 && q.p25 <= q.median && q.median <= q.p75 && q.p75 <= q.max);
        let total: usize = claim.outcomes.iter().map(|o| o.runs).sum();
        assert_eq!(total, runs.sampled().count(), "{p}: the classes partition the sampled runs");
        let frac: f64 = claim.outcomes.iter().map(|o| o.fraction).sum();
        assert!((frac - 1.0).abs() < 1e-12);
        for o in &claim.outcomes {
            let violating = runs.sampled().any(|x| {
                let (class, _, bad) = outcomes::class_of(x, p, &sp);
                class == o.class && bad
            });
            if let Some(w) = &o.witness {
                assert!(violating);
                let wit: corral::certify::Witness =
                    serde_json::from_str(&std::fs::read_to_string(out.join(w)).unwrap()).unwrap();
                assert!(corral::certify::replay(&wit).unwrap().confirmed, "{p}: {} witness does not replay", o.class);
            }
        }
        if claim.status == Status::Falsified {
            assert!(claim.outcomes.iter().any(|o| o.witness.is_some()), "{p}");
        }
        assert!(claim.figures.contains(&format!("{}_margins.png", p.name())), "{p}: the histogram");
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// Wald's test stops the campaign at the first run where it decides, and where it stops is
/// what the log-likelihood ratio over the full campaign's records says.
#[test]
fn the_sequential_test_stops_where_the_likelihood_ratio_decides() {
    let sc = common::paper();
    let seq = "[campaign.sequential]\nclaim = \"collision_avoidance\"\np0 = 0.1\np1 = 0.4\nalpha = 0.05\nbeta = 0.05\n";
    let sp = PropertySpec::parse(&spec_text(40, seq)).unwrap();
    let full_spec = PropertySpec::parse(&spec_text(40, "")).unwrap();
    let full = runs::run(&sc, &full_spec, 1, 600.0, Shard::WHOLE, None, &|_, _, _| {}, None);
    // by hand: the deciding runs in index order
    let (lo, hi) = ((0.05f64 / 0.95).ln(), (0.95f64 / 0.05).ln());
    let (mut llr, mut stop) = (0.0, None);
    for x in full.sampled() {
        let m = corral::certify::campaign::margins::trajectory_margin(&x.margins, Property::CollisionAvoidance, &sp);
        if m < 0.0 {
            llr += (0.4f64 / 0.1).ln();
        } else if x.margins.complete {
            llr += (0.6f64 / 0.9).ln();
        } else {
            continue;
        }
        if llr <= lo || llr >= hi {
            stop = Some(x.index);
            break;
        }
    }
    let stop = stop.expect("a violation rate near 0.5 decides within 40 runs");
    let got = runs::run(&sc, &sp, 1, 600.0, Shard::WHOLE, None, &|_, _, _| {}, None);
    let q = got.sequential.as_ref().unwrap();
    assert_eq!(q.stopped_at, Some(stop));
    assert_eq!(q.decision, if llr >= hi { "p >= p1" } else { "p <= p0" });
    assert_eq!(got.records.last().unwrap().index, stop);
    assert!(!got.cut());
    let same: Vec<&Record> = full.records.iter().filter(|r| r.index <= stop).collect();
    assert_eq!(got.records.iter().collect::<Vec<_>>(), same, "the records up to the stop are the full campaign's");
    // the spec's test is checked
    for (bad, field) in [
        (seq.replace("p1 = 0.4", "p1 = 0.05"), "campaign.sequential.p1"),
        (seq.replace("claim = \"collision_avoidance\"", "claim = \"region_convergence\""), "campaign.sequential.claim"),
        (seq.replace("alpha = 0.05", "alpha = 0.7"), "campaign.sequential.alpha"),
    ] {
        let e = PropertySpec::parse(&spec_text(40, &bad)).unwrap_err().to_string();
        assert!(e.contains(field), "{e}");
    }
}

/// Why no interval follows a sequential stop, by simulation of the stopping rule itself:
/// Wald's test on Bernoulli(p) draws (the rule `the_sequential_test_stops_where_the_
/// likelihood_ratio_decides` ties to corral's), then the fixed-n 95 % Clopper–Pearson
/// interval on the stopped sample. Its coverage falls clearly below 95 % (the review
/// measured 0.916 at p = 0.146 with the test at 0.05/0.15), while the test's own decisions
/// keep Wald's error bounds α/(1 − β) and β/(1 − α), which is what the report states.
/// 20 000 replications from a fixed seed: the Monte Carlo standard error is 0.0016.
#[test]
fn after_a_sequential_stop_the_fixed_n_interval_under_covers_and_the_test_keeps_its_error_rates() {
    let wald = |p: f64, p0: f64, p1: f64, a: f64, b: f64, rng: &mut corral::certify::sampling::SplitMix| {
        let (lo, hi) = ((b / (1.0 - a)).ln(), ((1.0 - b) / a).ln());
        let (mut llr, mut n, mut k) = (0.0, 0usize, 0usize);
        while llr > lo && llr < hi && n < 100_000 {
            n += 1;
            if rng.range(0.0, 1.0) < p {
                k += 1;
                llr += (p1 / p0).ln();
            } else {
                llr += ((1.0 - p1) / (1.0 - p0)).ln();
            }
        }
        (n, k, llr >= hi)
    };
    let reps = 20_000;
    for (p, p0, p1) in [(0.146, 0.05, 0.15), (0.436, 0.3, 0.5)] {
        let mut rng = corral::certify::sampling::SplitMix(2026);
        let covered = (0..reps)
            .filter(|_| {
                let (n, k, _) = wald(p, p0, p1, 0.05, 0.05, &mut rng);
                let [lo, hi] = stats::clopper_pearson(k, n, 0.95).unwrap();
                lo <= p && p <= hi
            })
            .count() as f64
            / reps as f64;
        assert!(covered < 0.94, "p = {p}: coverage {covered} (a fixed-n interval would cover at least 0.95)");
    }
    // the decisions: H1 at p = p0 and H0 at p = p1 no more often than Wald's bounds
    let (p0, p1, a, b) = (0.05, 0.15, 0.05, 0.05);
    let mut rng = corral::certify::sampling::SplitMix(7);
    let wrong_h1 = (0..reps).filter(|_| wald(p0, p0, p1, a, b, &mut rng).2).count() as f64 / reps as f64;
    let wrong_h0 = (0..reps).filter(|_| !wald(p1, p0, p1, a, b, &mut rng).2).count() as f64 / reps as f64;
    let se = 3.0 * (0.06f64 * 0.94 / reps as f64).sqrt();
    assert!(wrong_h1 <= a / (1.0 - b) + se && wrong_h0 <= b / (1.0 - a) + se, "{wrong_h1} {wrong_h0}");
}

/// A campaign a sequential test stopped gives no confidence interval and no upper bound,
/// and report.md says what the probabilities are about: the law, the runs, the stop.
#[test]
fn a_sequentially_stopped_campaign_reports_the_decision_without_an_interval() {
    let sc = common::paper();
    let seq = "[campaign.sequential]\nclaim = \"collision_avoidance\"\np0 = 0.1\np1 = 0.4\nalpha = 0.05\nbeta = 0.05\n";
    let mut sp = PropertySpec::parse(&spec_text(40, seq)).unwrap();
    sp.skip =
        Property::ALL.iter().filter(|p| **p != Property::CollisionAvoidance).map(|p| p.name().to_string()).collect();
    let out = std::env::temp_dir().join(format!("corral-seq-report-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let c = common::certify(&sc, &sp, 1, 200, &out);
    let ca = c.report.properties.iter().find(|p| p.name == Property::CollisionAvoidance).unwrap();
    let q = c.report.campaign.as_ref().unwrap().sequential.as_ref().unwrap();
    assert!(q.stopped_at.is_some(), "{q:?}");
    assert_eq!((ca.interval, ca.upper95), (None, None), "{:?}", ca.note);
    let note = ca.note.as_deref().unwrap();
    assert!(note.contains("no confidence interval") && note.contains("stopped the campaign"), "{note}");
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.contains("sampled runs") && md.contains("Wald's sequential test") && md.contains("initial conditions drawn"),
        "{md}"
    );
    let _ = std::fs::remove_dir_all(&out);
}

/// The rejection law keeps the graph in every draw it makes, and a run's initial condition
/// depends on its index alone; the per-agent law is the one the trajectory claims always
/// used.
#[test]
fn initial_conditions_depend_on_the_index_alone() {
    let sc = common::paper();
    let sys = &sc.system;
    let rej = PropertySpec::parse(&spec_text(10, "law = \"rejection\"\nmax_attempts = 50\n")).unwrap();
    let per = PropertySpec::parse(&spec_text(10, "")).unwrap();
    let mut drawn = 0;
    for k in 1..200 {
        let a = runs::initial_of(&sc, &rej, 7, k);
        assert_eq!(a, runs::initial_of(&sc, &rej, 7, k));
        if let Some(p) = a {
            drawn += 1;
            let pos = p.positions(sys.layout());
            assert!(corral::geometry::keeps_graph(&pos, &sys.neighbors, sys.pot.big_r, rej.domain.eps));
        }
        let mut rng = corral::certify::sampling::SplitMix::stream(7 ^ 0x7A7, k as u64);
        let old = corral::certify::campaign::margins::draw_initial(sys, &sc.initial, &per.domain, &mut rng);
        assert_eq!(runs::initial_of(&sc, &per, 7, k), old);
    }
    assert!(drawn > 150, "{drawn} of 199 drawn");
    let e = PropertySpec::parse(&spec_text(10, "max_attempts = 5\n")).unwrap_err().to_string();
    assert!(e.contains("campaign.max_attempts") && e.contains("rejection"), "{e}");
}

/// A campaign interrupted part-way keeps its runs in campaign.json; `--resume` completes
/// it to the uninterrupted report, byte for byte.
#[test]
fn an_interrupted_campaign_resumes_to_the_same_report() {
    let (base, spec, whole, cut) = stopped_at_first_checkpoint("campaign-resume", 80, "-TERM");
    let runs: Runs = serde_json::from_str(&std::fs::read_to_string(cut.join("campaign.json")).unwrap()).unwrap();
    assert!(
        runs.cut && runs.records.len() < 81,
        "{} runs: the interrupt came too late to test anything",
        runs.records.len()
    );
    assert!(report(&cut).interrupted);
    let o = corral(&["certify", "--scenario", "scenarios/paper.toml", "--properties", s(&spec), "--resume", s(&cut)]);
    assert_eq!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(files(&cut), files(&whole));
    let _ = std::fs::remove_dir_all(&base);
}

/// A campaign of `runs` runs certified whole into `base/whole`, and again into `base/cut`
/// stopped by `signal` (`-TERM`, or `-KILL`) at its first checkpoint (one after every
/// chunk of runs: a point of its own progress, not of the clock's): (base, spec, whole,
/// cut).
fn stopped_at_first_checkpoint(name: &str, runs: usize, signal: &str) -> (PathBuf, PathBuf, PathBuf, PathBuf) {
    let base = common::tmp(name);
    let spec = lean_spec(&base, runs, &POINTWISE);
    let (whole, cut) = (base.join("whole"), base.join("cut"));
    certify_ok(&spec, &["--threads", "1"], &whole, 1);
    let mut child = Command::new(env!("CARGO_BIN_EXE_corral"))
        .args(["certify", "--scenario", "scenarios/paper.toml", "--properties", s(&spec), "--threads", "1"])
        .args(["--out", s(&cut)])
        .env("CORRAL_CHECKPOINT_EVERY", "0")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let ck = cut.join(checkpoint::CHECKPOINT_FILE);
    common::wait_for(&mut child, "its first checkpoint", || ck.is_file());
    let _ = Command::new("kill").args([signal, &child.id().to_string()]).status();
    let st = child.wait().unwrap();
    if signal == "-TERM" {
        assert_eq!(st.code(), Some(130));
    }
    (base, spec, whole, cut)
}

/// `corral sweep` over two numbers: a row per grid point with the value set in the
/// scenario (the danger radius shows in the safety distance), sharded and merged to the
/// same files; bad --vary refused.
#[test]
fn sweeps_tabulate_the_grid_and_merge_from_shards() {
    let base = common::tmp("campaign-sweep");
    let spec = lean_spec(&base, 4, &[]);
    let vary = ["--vary", "gains.collision=0.1..0.5:2", "--vary", "ranges.danger=0.3..0.5:3"];
    let whole = sweep_ok(&spec, &vary, &base.join("whole"));
    let csv = std::fs::read_to_string(whole.join("sweep.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows.len(), 7);
    assert!(rows[0].starts_with("gains.collision,ranges.danger,runs,undrawn,collision_avoidance_violations"));
    assert!(rows[1].starts_with("0.1,0.3,4,") && rows[6].starts_with("0.5,0.5,4,"), "{csv}");
    assert!(whole.join("sweep.png").is_file() && whole.join("sweep.md").is_file());
    let dirs: Vec<PathBuf> = (1..=4)
        .map(|k| sweep_ok(&spec, &[&vary[..], &["--shard", &format!("{k}/4")]].concat(), &base.join(format!("k{k}"))))
        .collect();
    let merged = base.join("merged");
    let o = merge(&dirs.iter().rev().map(|d| d.as_path()).collect::<Vec<_>>(), &merged);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(files(&merged), files(&whole));
    for (bad, expect) in [
        ("gains.collision", "PATH=LO..HI:K"),
        ("gains.collision=0.1..x:3", "HI must be a finite number"),
        ("gains.collision=0.1..0.2:0", "K must be from 1 to 1000"),
        ("gains.nothing=0.1..0.2:2", "no number at this path"),
        ("gains.collision=-1..0.2:2", "gains.collision"),
    ] {
        let o = corral(&[
            "sweep",
            "--scenario",
            "scenarios/paper.toml",
            "--vary",
            bad,
            "--runs",
            "1",
            "--out",
            s(&base.join("x")),
        ]);
        refused(o, &[expect]);
    }
    let _ = std::fs::remove_dir_all(&base);
}

/// The campaign tables of README are read from results/campaign-K (scripts/tables.py):
/// every record there is what corral simulates for its index (checked on 17 of them, spread
/// over the 2,001), and every claim's statistics are what the records say.
#[test]
fn the_committed_campaigns_are_reproduced() {
    for pairs in ["neighbors", "sensed"] {
        let dir = Path::new("results").join(format!("campaign-{pairs}"));
        let r = report(&dir);
        let runs: Runs = serde_json::from_str(&std::fs::read_to_string(dir.join("campaign.json")).unwrap()).unwrap();
        let sp = PropertySpec::load(Path::new("properties/campaign.toml")).unwrap();
        let sc = common::shipped("paper", None, None, Some(pairs));
        assert_eq!(r.inputs.len(), 16);
        assert_eq!(r.campaign.as_ref().unwrap().runs, 2000);
        let n = runs.records.len();
        for j in 0..17 {
            let rec = &runs.records[j * (n - 1) / 16];
            let p = runs::initial_of(&sc, &sp, r.seed, rec.index).unwrap();
            let (again, _) = runs::simulate_record(&sc, &sp, rec.index, &p, None).unwrap();
            assert_eq!(
                serde_json::to_string(&again).unwrap(),
                serde_json::to_string(rec).unwrap(),
                "{pairs}: run {}",
                rec.index
            );
        }
        for p in Property::ALL.iter().copied().filter(|p| p.is_campaign_claim()) {
            let claim = common::claim(&r, p);
            let m = deciding(&runs, p, &sp);
            let k = m.iter().filter(|x| **x < 0.0).count();
            assert_eq!((claim.violations, claim.runs), (Some(k), Some(m.len())), "{pairs}: {p}");
            assert_eq!(claim.interval, stats::clopper_pearson(k, m.len(), 0.95));
            assert_eq!(claim.margin_quantiles, stats::Quantiles::of(&m));
            let mut classes = outcomes::classes(&runs, p, &sp);
            for (c, o) in classes.iter_mut().zip(&claim.outcomes) {
                c.witness = o.witness.clone();
            }
            assert_eq!(classes, claim.outcomes, "{pairs}: {p}");
        }
    }
}

/// The sweep tables of README are read from results/sweep-K/sweep.csv: a corner of each
/// grid, swept again on its own, gives the committed row.
#[test]
#[ignore = "slow (about 80 s): two 100-run sweep points; .ci/run runs it"]
fn the_committed_sweeps_are_reproduced() {
    let base = common::tmp("campaign-sweep-rows");
    for pairs in ["sensed", "neighbors"] {
        let csv = std::fs::read_to_string(format!("results/sweep-{pairs}/sweep.csv")).unwrap();
        let row = csv.lines().find(|l| l.starts_with("0.7,0.2,")).expect("the corner C = 0.7, r = 0.2");
        let out = base.join(pairs);
        let o = corral(&[
            "sweep",
            "--scenario",
            "scenarios/paper.toml",
            "--collision-pairs",
            pairs,
            "--vary",
            "gains.collision=0.7..0.7:1",
            "--vary",
            "ranges.danger=0.2..0.2:1",
            "--runs",
            "100",
            // a week: no wall-clock limit may cut the runs that the row compares
            "--time-limit",
            "604800",
            "--out",
            s(&out),
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
        let again = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
        assert!(again.lines().nth(1).is_some_and(|l| l.ends_with(",false")), "the rerun was cut: {again}");
        assert_eq!(again.lines().nth(1), Some(row), "{pairs}");
    }
    let _ = std::fs::remove_dir_all(&base);
}

/// A campaign killed outright (SIGKILL: no report, no campaign.json) leaves its checkpoint
/// in the output directory; `--resume` continues from it and ends with the files an
/// uninterrupted run writes, the checkpoint removed.
#[test]
#[ignore = "slow (about 50 s): a 120-run campaign twice; .ci/run runs it (an_interrupted_campaign_resumes_to_the_same_report covers resume in the fast suite)"]
fn a_killed_campaign_resumes_from_its_checkpoint() {
    let (base, spec, whole, cut) = stopped_at_first_checkpoint("campaign-kill", 120, "-KILL");
    let ck = cut.join(checkpoint::CHECKPOINT_FILE);
    assert!(!cut.join("report.json").exists());
    let kept: checkpoint::Checkpoint = serde_json::from_str(&std::fs::read_to_string(&ck).unwrap()).unwrap();
    assert!(!kept.runs.records.is_empty() && kept.runs.records.len() < 121, "{} runs", kept.runs.records.len());
    let resume = |extra: &[&str]| {
        let mut a = vec!["certify", "--scenario", "scenarios/paper.toml", "--properties", s(&spec), "--threads", "1"];
        a.extend(extra);
        a.extend(["--resume", s(&cut)]);
        corral(&a)
    };
    // another seed is refused, naming the checkpoint
    refused(resume(&["--seed", "9"]), &["campaign.checkpoint.json", "differs"]);
    let o = resume(&[]);
    assert_eq!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!ck.exists(), "the checkpoint outlived the commit");
    assert_eq!(files(&cut), files(&whole));
    let _ = std::fs::remove_dir_all(&base);
}

/// Shard, report and sweep files read back are input: a witness path that leaves the
/// directory, runs listed twice, missing or both drawn and undrawn, a merge into one of its
/// own shards and a sweep shard altered under its checksum are refused with one line
/// (exit 2), and no file outside the output directory is touched.
#[test]
fn forged_shard_files_are_refused() {
    let base = common::tmp("campaign-forged");
    // lyapunov_identity kept (a pointwise claim a shard carries), the others skipped
    let spec = lean_spec(&base, 4, &["potential_properties", "pair_cancellation", "lyapunov_decrease", "continuity"]);
    let shard = |k: usize| {
        let sh = format!("{k}/2");
        certify_ok(&spec, &["--shard", &sh, "--controller", "mutant-alpha2"], &base.join(format!("s{k}")), 0)
    };
    let (a, b) = (shard(1), shard(2));
    let victim = base.join("victim.txt");
    std::fs::write(&victim, "keep me").unwrap();
    let forge =
        |from: &Path, name: &str, edit: &dyn Fn(&mut serde_json::Value)| forge(from, "shard.json", &base, name, edit);
    let out = base.join("out");
    // which shard carries lyapunov_identity (position 3 of the parts: 3 mod 2 = 1, shard 2)
    let f: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(b.join("shard.json")).unwrap()).unwrap();
    assert_eq!(f["claims"][0]["name"], "lyapunov_identity");
    assert!(f["claims"][0]["witness"].is_string(), "the mutant's identity witness");
    let v = victim.display().to_string();
    for (name, path) in [("abs", v.as_str()), ("up", "../victim.txt"), ("deep", "a/b/c.json")] {
        let d = forge(&b, name, &|x| x["claims"][0]["witness"] = serde_json::json!(path));
        refused(merge(&[&a, &d], &out), &["witness", "must be a file of the output directory"]);
    }
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "keep me");
    let d = forge(&a, "dup", &|x| {
        let r = x["runs"]["records"][0].clone();
        x["runs"]["records"].as_array_mut().unwrap().insert(0, r);
    });
    refused(merge(&[&d, &b], &out), &["runs.records", "once each"]);
    let d = forge(&a, "missing", &|x| {
        x["runs"]["records"].as_array_mut().unwrap().pop();
    });
    refused(merge(&[&d, &b], &out), &["runs.records", "must be there"]);
    let d = forge(&a, "overlap", &|x| x["runs"]["undrawn"] = serde_json::json!([2]));
    refused(merge(&[&d, &b], &out), &["runs.undrawn", "run 2", "either drawn or not"]);
    // a hand edit of a margin, the checksum left as it was
    let d = forge_naive(&a, "shard.json", &base, "naive", &|x| {
        x["runs"]["records"][0]["margins"]["collision"] = serde_json::json!(1.0)
    });
    refused(merge(&[&d, &b], &out), &["records_checksum", "altered"]);
    // every margin improved and the checksum rewritten: the runs simulated again differ
    let d = forge(&a, "margins", &|x| {
        for r in x["runs"]["records"].as_array_mut().unwrap() {
            r["margins"]["collision"] = serde_json::json!(1.0);
        }
    });
    refused(merge(&[&d, &b], &out), &["runs.records", "differs from the same run simulated again"]);
    // a record's V_m(0) altered
    let d = forge(&a, "v0", &|x| x["runs"]["records"][0]["v0"] = serde_json::json!(1.0));
    refused(merge(&[&d, &b], &out), &["runs.records", "is not of this campaign"]);
    // a drawn run declared undrawn (its record dropped)
    let d = forge(&a, "undrawn", &|x| {
        let k = x["runs"]["records"][0]["index"].clone();
        x["runs"]["records"].as_array_mut().unwrap().remove(0);
        let undrawn = x["runs"]["undrawn"].as_array_mut().unwrap();
        undrawn.push(k);
        undrawn.sort_by_key(|v| v.as_u64());
    });
    refused(merge(&[&d, &b], &out), &["runs.undrawn", "draws an admissible initial condition"]);
    // merging into one of the shards is refused and the shard survives
    refused(merge(&[&a, &b], &a), &["--out", "one of the shard directories"]);
    assert!(a.join("shard.json").is_file());
    // resume: a forged witness path in report.json
    let whole = certify_ok(&spec, &["--controller", "mutant-alpha2"], &base.join("whole"), 1);
    let mut r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(whole.join("report.json")).unwrap()).unwrap();
    r["interrupted"] = serde_json::json!(true);
    let k = r["properties"].as_array().unwrap().iter().position(|c| c["name"] == "lyapunov_identity").unwrap();
    r["properties"][k]["witness"] = serde_json::json!(v);
    std::fs::write(whole.join("report.json"), r.to_string()).unwrap();
    let o = corral(&[
        "certify",
        "--scenario",
        "scenarios/paper.toml",
        "--properties",
        s(&spec),
        "--controller",
        "mutant-alpha2",
        "--resume",
        s(&whole),
    ]);
    refused(o, &["lyapunov_identity.witness", "must be a file of the output directory"]);
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "keep me");
    // a sweep shard altered under its checksum
    let sw = |k: usize| {
        let sh = format!("{k}/2");
        sweep_ok(
            &spec,
            &["--vary", "gains.collision=0.2..0.4:2", "--runs", "2", "--shard", &sh],
            &base.join(format!("w{k}")),
        )
    };
    let (w1, w2) = (sw(1), sw(2));
    for (name, edit) in [
        (
            "claim",
            Box::new(|x: &mut serde_json::Value| x["claim"] = serde_json::json!("connectivity"))
                as Box<dyn Fn(&mut serde_json::Value)>,
        ),
        ("values", Box::new(|x: &mut serde_json::Value| x["points"][0]["values"] = serde_json::json!([0.9]))),
        (
            "counts",
            Box::new(|x: &mut serde_json::Value| x["points"][0]["claims"][0]["violations"] = serde_json::json!(99)),
        ),
    ] {
        let d = self::forge(&w2, "sweep-shard.json", &base, &format!("wf-{name}"), &*edit);
        let o = merge(&[&w1, &d], &base.join("wout"));
        assert_eq!(o.status.code(), Some(2), "{name}: {}", String::from_utf8_lossy(&o.stderr));
    }
    let o = merge(&[&w1, &w2], &base.join("wout"));
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    for bad in ["gains.collision=1...2:2", " gains.collision=1..2:2", "gains.collision=1..2: 2"] {
        let o = corral(&["sweep", "--scenario", "scenarios/paper.toml", "--vary", bad, "--out", s(&base.join("x"))]);
        refused(o, &["--vary"]);
    }
    for bad in [" 1/2", "1/ 2", "+1/2", "01/2"] {
        let o = corral(&["certify", "--scenario", "scenarios/paper.toml", "--shard", bad, "--out", s(&base.join("x"))]);
        refused(o, &["--shard"]);
    }
    let _ = std::fs::remove_dir_all(&base);
}
