//! `corral::certify::campaign::decay`, tested from outside the library (moved from its source file: the
//! library is compiled once for the tests).

use corral::certify::campaign::decay::*;

fn samples(f: impl Fn(f64) -> f64, t0: f64, t1: f64, n: usize) -> (Vec<f64>, Vec<f64>) {
    let ts: Vec<f64> = (0..n).map(|k| t0 + (t1 - t0) * k as f64 / (n - 1) as f64).collect();
    let ds = ts.iter().map(|&t| f(t)).collect();
    (ts, ds)
}

#[test]
fn a_judged_fit_predicts_only_what_a_good_fit_after_t_end_shows() {
    // a good fit with a limit inside beyond the tolerance, crossing after t_end: entry
    let (ts, ds) = samples(|t| -1e-3 + 0.05 * (-0.3 * (t - 10.0)).exp(), 10.0, 20.0, 201);
    let f = fit(&ts, &ds).unwrap().judged(1e-9);
    assert_eq!(f.trend, Trend::Entry);
    assert!(f.entry.unwrap() > 20.0 && f.describe().contains("extrapolated"), "{}", f.describe());
    // a limit within atol of 0 is ∂Ω, not inside: no entry time
    let (ts, ds) = samples(|t| -1e-12 + 4e-3 * (-0.56 * (t - 14.0)).exp(), 14.0, 20.0, 121);
    let f = fit(&ts, &ds).unwrap().judged(1e-10);
    assert_eq!((f.trend, f.entry), (Trend::ToBoundary, None), "{f:?}");
    assert!(f.describe().contains("converging to ∂Ω"));
    // a limit outside: converging to a point outside
    let (ts, ds) = samples(|t| 0.3 + 0.1 * (-0.5 * (t - 10.0)).exp(), 10.0, 20.0, 101);
    assert_eq!(fit(&ts, &ds).unwrap().judged(1e-9).trend, Trend::ToOutside);
    // a poor fit (noise about a constant) predicts nothing, whatever its limit
    let (ts, ds) = samples(|t| 0.345 + 0.05 * (7.3 * t).sin(), 10.0, 20.0, 101);
    let f = fit(&ts, &ds).unwrap().judged(1e-9);
    assert!(f.r2 < GOOD_FIT_R2 && f.trend == Trend::PoorFit && f.entry.is_none(), "{f:?}");
    assert!(f.describe().contains("no prediction"));
    // a crossing before t_end while the run is outside is inconsistent, not an entry
    let mut g = fit(&ts, &ds).unwrap();
    (g.r2, g.limit, g.amplitude, g.entry) = (0.999, -0.1, 1.0, Some(15.0));
    assert_eq!(g.judged(1e-9).trend, Trend::Inconsistent);
}

#[test]
fn an_exponential_approach_is_recovered_with_its_entry_time() {
    // d = −1e-3 + 0.05 e^{−0.3 (t − 10)}: crosses zero at 10 + ln(50)/0.3
    let (ts, ds) = samples(|t| -1e-3 + 0.05 * (-0.3 * (t - 10.0)).exp(), 10.0, 20.0, 201);
    let f = fit(&ts, &ds).unwrap();
    assert_eq!(f.law, Law::Exponential);
    assert!((f.rate - 0.3).abs() < 1e-6 * 0.3, "{f:?}");
    assert!((f.limit + 1e-3).abs() < 1e-8 && f.r2 > 1.0 - 1e-12, "{f:?}");
    let want = 10.0 + 50f64.ln() / 0.3;
    assert!((f.entry.unwrap() - want).abs() < 1e-4, "{f:?} vs {want}");
    assert!((f.at(15.0) - ds[100]).abs() < 1e-9);
}

#[test]
fn a_power_law_is_told_from_an_exponential_and_a_positive_limit_predicts_no_entry() {
    let (ts, ds) = samples(|t| 2e-3 + 0.4 * (t / 10.0).powf(-1.5), 10.0, 40.0, 301);
    let f = fit(&ts, &ds).unwrap();
    assert_eq!(f.law, Law::Power, "{f:?}");
    assert!((f.rate - 1.5).abs() < 1e-5 && (f.limit - 2e-3).abs() < 1e-8, "{f:?}");
    assert_eq!(f.entry, None);
}

#[test]
fn too_few_or_non_finite_samples_give_no_fit() {
    assert!(fit(&[0.0, 1.0, 2.0], &[1.0, 0.5, 0.2]).is_none());
    assert!(fit(&[1.0, 2.0, 3.0, 4.0], &[1.0, f64::NAN, 0.2, 0.1]).is_none());
    assert!(fit(&[1.0, 1.0, 1.0, 1.0], &[1.0, 0.5, 0.2, 0.1]).is_none());
}
