//! `corral::certify::campaign::sweep_files`, tested from outside the library (moved from its source file: the
//! library is compiled once for the tests).

use corral::certify::campaign::sweep::ClaimStat;
use corral::certify::campaign::sweep::{PointStat, Statistic, Vary};
use corral::certify::campaign::sweep_files::*;
use corral::certify::property::Property;
use corral::certify::spec::PropertySpec;
use std::path::Path;

#[test]
fn every_heatmap_cell_states_its_runs_interval_and_undrawn() {
    let varies = vec![Vary::parse("gains.target=0.1..0.2:2").unwrap()];
    let claims = |k: usize, n: usize| -> Vec<ClaimStat> {
        Property::ALL
            .iter()
            .filter(|p| p.is_campaign_claim())
            .map(|p| ClaimStat {
                claim: p.name().into(),
                violations: k,
                runs: n,
                interval: corral::certify::campaign::stats::clopper_pearson(k, n, 0.95),
            })
            .collect()
    };
    let point = |index: usize, runs: usize, undrawn: usize, k: usize| PointStat {
        index,
        values: vec![0.1 + 0.1 * index as f64],
        runs,
        undrawn,
        claims: claims(k, runs),
        min_separation: Some(0.01),
        median_time_to_enter: None,
        entered_fraction: 0.0,
        median_v0: None,
        cut: false,
    };
    let points = [point(0, 9, 1, 3), point(1, 10, 0, 0)];
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/properties/campaign.toml")).unwrap();
    let spec = PropertySpec::parse(&text).unwrap();
    let set = SweepSettings {
        varies: varies.clone(),
        seed: 1,
        time_limit: 10.0,
        statistic: Statistic::ViolationProbability,
        claim: Property::CollisionAvoidance,
    };
    let dir = tempfile::tempdir().unwrap();
    let seen = std::cell::RefCell::new(None);
    let draw = |_: &Path, m: &Heatmap| {
        *seen.borrow_mut() = Some(m.clone());
        Ok(())
    };
    write_outputs(dir.path(), &set, &spec, &points, &draw).unwrap();
    let m = seen.into_inner().unwrap();
    assert_eq!(m.cells[0][0], Some(3.0 / 9.0));
    assert_eq!(
        m.notes[0][0],
        vec![format!("[{:.2}, {:.2}]", m_ci(3, 9)[0], m_ci(3, 9)[1]), "3/9".into(), "1 undrawn".into()]
    );
    assert_eq!(m.notes[1][0][1], "0/10");
    assert_eq!(m.notes[1][0].len(), 2, "no undrawn word where none was undrawn");
    assert!(!m.title.contains("runs per point"), "{}", m.title);
    assert_eq!(m.fixed, Some((0.0, 1.0)));
    let md = std::fs::read_to_string(dir.path().join("sweep.md")).unwrap();
    assert!(md.contains("| runs | undrawn |") && md.contains("| 0.1 | 9 | 1 |"), "{md}");
}

fn m_ci(k: usize, n: usize) -> [f64; 2] {
    corral::certify::campaign::stats::clopper_pearson(k, n, 0.95).unwrap()
}
