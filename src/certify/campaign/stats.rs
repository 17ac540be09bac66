//! Statistics of a campaign of runs: the exact (Clopper–Pearson) confidence interval of a
//! violation probability from k violations in n independent runs, and the order
//! statistics of the runs' margins ([`Quantiles`]).
//!
//! The interval [lo, hi] at level 1 − a is the set of p for which neither tail of the
//! binomial distribution Bin(n, p) at k is below a/2:
//!
//! ```text
//! lo: P(X ≥ k | p = lo) = a/2   (lo = 0 for k = 0)
//! hi: P(X ≤ k | p = hi) = a/2   (hi = 1 for k = n)
//! ```
//!
//! Both tails are sums of binomial terms computed in log space (ln C(n, j) from a table of
//! ln j!), monotone in p, and inverted by bisection to 1e-13; each end is the bracket's
//! outward end (lo the bracket's lower end, hi its upper end), so the interval contains
//! the exact one up to the tails' floating-point evaluation.

use serde::{Deserialize, Serialize};

/// ln j! for j = 0..=n.
pub fn ln_factorials(n: usize) -> Vec<f64> {
    let mut t = Vec::with_capacity(n + 1);
    t.push(0.0);
    for j in 1..=n {
        t.push(t[j - 1] + (j as f64).ln());
    }
    t
}

/// P(X ≥ k) for X ~ Bin(n, p).
pub fn upper_tail(lf: &[f64], n: usize, k: usize, p: f64) -> f64 {
    if k == 0 {
        return 1.0;
    }
    if p <= 0.0 {
        return 0.0;
    }
    if p >= 1.0 {
        return 1.0;
    }
    let (lp, lq) = (p.ln(), (-p).ln_1p());
    (k..=n).map(|j| (lf[n] - lf[j] - lf[n - j] + j as f64 * lp + (n - j) as f64 * lq).exp()).sum::<f64>().min(1.0)
}

/// A bracket [lo, hi] ⊂ [0, 1] of the p where the monotone `f` crosses `target` (f
/// increasing in p): f(lo) < target ≤ f(hi), hi − lo < 1e-13.
fn bisect(f: impl Fn(f64) -> f64, target: f64) -> [f64; 2] {
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-13 {
            break;
        }
    }
    [lo, hi]
}

/// The two-sided Clopper–Pearson interval at confidence `level` (e.g. 0.95) for k
/// violations in n runs; `None` for n = 0 or k > n.
pub fn clopper_pearson(k: usize, n: usize, level: f64) -> Option<[f64; 2]> {
    if n == 0 || k > n || !(0.0 < level && level < 1.0) {
        return None;
    }
    let half = 0.5 * (1.0 - level);
    let lf = ln_factorials(n);
    let lo = if k == 0 { 0.0 } else { bisect(|p| upper_tail(&lf, n, k, p), half)[0] };
    // P(X ≤ k) = 1 − P(X ≥ k + 1), decreasing in p: find where P(X ≥ k + 1) = 1 − a/2
    let hi = if k == n { 1.0 } else { bisect(|p| upper_tail(&lf, n, k + 1, p), 1.0 - half)[1] };
    Some([lo, hi])
}

/// Order statistics of the margins (nearest rank: the q-quantile of n sorted values is the
/// ⌈q·n⌉-th, so every number is a margin some run had).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Quantiles {
    /// smallest
    pub min: f64,
    /// 1 %
    pub p01: f64,
    /// 5 %
    pub p05: f64,
    /// 25 %
    pub p25: f64,
    /// 50 %
    pub median: f64,
    /// 75 %
    pub p75: f64,
    /// 95 %
    pub p95: f64,
    /// 99 %
    pub p99: f64,
    /// largest
    pub max: f64,
}

impl Quantiles {
    /// The quantiles of `v` (finite values only); None when none is finite.
    pub fn of(v: &[f64]) -> Option<Quantiles> {
        let mut v: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let q = |p: f64| v[((p * n as f64).ceil() as usize).clamp(1, n) - 1];
        Some(Quantiles {
            min: v[0],
            p01: q(0.01),
            p05: q(0.05),
            p25: q(0.25),
            median: q(0.5),
            p75: q(0.75),
            p95: q(0.95),
            p99: q(0.99),
            max: v[n - 1],
        })
    }
}
