//! How a run approaches Ω when it is still outside at t_end: the signed distance to Ω
//! over the run's second half fitted by a decay law towards a limit,
//! d(t) ≈ d_∞ + A·f(t), with f an exponential e^{−λ(t − t_0)} or a power law
//! (t / t_0)^{−β}. A negative limit predicts entry at the time the law crosses zero; a
//! limit ≥ 0 predicts none (an equilibrium outside Ω would behave so).
//!
//! For each rate on a logarithmic grid (then refined by golden-section search) the limit
//! and amplitude are the weighted linear least-squares solution, weights 1/d² (floored at
//! a thousandth of the largest |d|): relative errors, so that the last, small part of the
//! approach counts as much as the first; the law with the better weighted R² is reported.
//!
//! What a fit may say ([`DecayFit::judged`]) is an extrapolation, and only when the fit is
//! good: weighted R² ≥ [`GOOD_FIT_R2`] (the law explains that share of the distance's
//! weighted variance over the window). A limit within [`DecayFit::boundary_tolerance`] of 0
//! is "converging to ∂Ω" — the fit cannot tell entry from a slow approach of the boundary —
//! a positive one "converging to a point outside Ω", and an entry time is given only for a
//! negative limit beyond that tolerance and only when it lies after t_end.

use serde::{Deserialize, Serialize};

/// Which decay law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Law {
    /// d_∞ + A e^{−λ(t − t_0)}, `rate` = λ (1/s)
    Exponential,
    /// d_∞ + A (t / t_0)^{−β}, `rate` = β
    Power,
}

/// A decay law fitted to the distance to Ω.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DecayFit {
    /// the law
    pub law: Law,
    /// λ (1/s) for the exponential, β for the power law
    pub rate: f64,
    /// d_∞ (m): the distance the law levels off at; negative = inside Ω
    pub limit: f64,
    /// A (m)
    pub amplitude: f64,
    /// coefficient of determination over the fitted window (weighted as the fit)
    pub r2: f64,
    /// the window fitted: t_0 and t_end (s)
    pub window: [f64; 2],
    /// the time the law crosses d = 0 (entry into Ω), when [`DecayFit::judged`] predicts
    /// one: a good fit, a limit inside Ω beyond the tolerance, after t_end (an extrapolation)
    pub entry: Option<f64>,
    /// what the fit says, once judged
    #[serde(default)]
    pub trend: Trend,
    /// the tolerance within which the limit counted as 0 when judged (m)
    #[serde(default)]
    pub tolerance: f64,
}

/// The smallest weighted R² at which a fit predicts anything.
pub const GOOD_FIT_R2: f64 = 0.99;

/// What a judged fit says about the approach.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Trend {
    /// not judged yet, or R² below [`GOOD_FIT_R2`]: no prediction
    #[default]
    PoorFit,
    /// the limit within the tolerance of 0: converging to ∂Ω, entry not predicted
    ToBoundary,
    /// the limit outside Ω beyond the tolerance: converging to a point outside
    ToOutside,
    /// the limit inside Ω beyond the tolerance and the crossing after t_end: entry predicted
    /// (an extrapolation)
    Entry,
    /// the limit inside Ω but the law crosses zero before t_end, where the run was outside:
    /// the law does not describe the run
    Inconsistent,
}

impl DecayFit {
    /// The law's distance at time t.
    pub fn at(&self, t: f64) -> f64 {
        self.limit + self.amplitude * basis(self.law, self.rate, self.window[0], t)
    }

    /// The tolerance within which a limit counts as 0: the integrator's absolute
    /// tolerance `atol`, or 1 % of the amplitude the law decays by, whichever is larger (the
    /// fit cannot place the limit closer than that).
    pub fn boundary_tolerance(&self, atol: f64) -> f64 {
        atol.max(0.01 * self.amplitude.abs())
    }

    /// The fit with its [`Trend`] and, only for a predicted entry, its entry time.
    pub fn judged(mut self, atol: f64) -> DecayFit {
        let tol = self.boundary_tolerance(atol);
        let crossing = self.entry;
        self.entry = None;
        self.tolerance = tol;
        self.trend = if self.r2.is_nan() || self.r2 < GOOD_FIT_R2 {
            Trend::PoorFit
        } else if self.limit.abs() <= tol {
            Trend::ToBoundary
        } else if self.limit > 0.0 {
            Trend::ToOutside
        } else {
            match crossing {
                Some(t) if t > self.window[1] => {
                    self.entry = Some(t);
                    Trend::Entry
                }
                _ => Trend::Inconsistent,
            }
        };
        self
    }

    /// One sentence for a report's note.
    pub fn describe(&self) -> String {
        let law = match self.law {
            Law::Exponential => format!(
                "d(t) ≈ {:.3e} + {:.3e}·e^(−{:.4}·(t − {:.1})) m",
                self.limit, self.amplitude, self.rate, self.window[0]
            ),
            Law::Power => format!(
                "d(t) ≈ {:.3e} + {:.3e}·(t/{:.1})^(−{:.3}) m",
                self.limit, self.amplitude, self.window[0], self.rate
            ),
        };
        let entry = match (self.trend, self.entry) {
            (Trend::Entry, Some(t)) => format!("extrapolated (not simulated): it would enter Ω at t ≈ {t:.1} s, after t_end"),
            (Trend::PoorFit, _) => format!("R² below {GOOD_FIT_R2} (the share of the distance's weighted variance the law must explain): no prediction"),
            (Trend::ToBoundary, _) => format!("converging to ∂Ω: the limit is within {:.1e} m of 0 (the integrator's atol or 1 % of the amplitude), so the fit cannot tell entry from a slow approach of the boundary", self.tolerance),
            (Trend::ToOutside, _) => "converging to a point outside Ω (an extrapolation): the limit lies outside beyond the tolerance".to_string(),
            (Trend::Inconsistent, _) | (Trend::Entry, None) => "the law would cross ∂Ω before t_end, where the run was outside: it does not describe the run, no prediction".to_string(),
        };
        format!("fitted over t ∈ [{:.1}, {:.1}] s: {law}, R² = {:.4}; {entry}", self.window[0], self.window[1], self.r2)
    }
}

fn basis(law: Law, rate: f64, t0: f64, t: f64) -> f64 {
    match law {
        Law::Exponential => (-rate * (t - t0)).exp(),
        Law::Power => (t / t0).powf(-rate),
    }
}

/// Weighted least squares of d ≈ a + b·f over the samples: (a, b, weighted residual sum
/// of squares).
fn linear(ts: &[f64], ds: &[f64], ws: &[f64], f: impl Fn(f64) -> f64) -> (f64, f64, f64) {
    let fs: Vec<f64> = ts.iter().map(|&t| f(t)).collect();
    let sum = |g: &dyn Fn(usize) -> f64| (0..ts.len()).map(|k| ws[k] * g(k)).sum::<f64>();
    let (n, sf, sd) = (sum(&|_| 1.0), sum(&|k| fs[k]), sum(&|k| ds[k]));
    let (sff, sfd) = (sum(&|k| fs[k] * fs[k]), sum(&|k| fs[k] * ds[k]));
    let den = n * sff - sf * sf;
    let (a, b) = if den.abs() <= 1e-12 * n * sff {
        (sd / n, 0.0)
    } else {
        let b = (n * sfd - sf * sd) / den;
        ((sd - b * sf) / n, b)
    };
    (a, b, sum(&|k| (ds[k] - a - b * fs[k]).powi(2)))
}

/// Fit both laws to (t, d) samples over [t_0, t_end] and return the better one; None with
/// fewer than four samples, a window of zero length, or non-finite data.
pub fn fit(ts: &[f64], ds: &[f64]) -> Option<DecayFit> {
    if ts.len() < 4 || ts.len() != ds.len() || ts.iter().chain(ds).any(|v| !v.is_finite()) {
        return None;
    }
    let (t0, t1) = (ts[0], ts[ts.len() - 1]);
    let span = t1 - t0;
    if span <= 0.0 {
        return None;
    }
    let floor = 1e-3 * ds.iter().fold(0.0f64, |a, d| a.max(d.abs()));
    if floor <= 0.0 {
        return None;
    }
    let ws: Vec<f64> = ds.iter().map(|d| 1.0 / d.abs().max(floor).powi(2)).collect();
    let wsum: f64 = ws.iter().sum();
    let mean = ds.iter().zip(&ws).map(|(d, w)| w * d).sum::<f64>() / wsum;
    let sst: f64 = ds.iter().zip(&ws).map(|(d, w)| w * (d - mean).powi(2)).sum();
    let mut best: Option<DecayFit> = None;
    for law in [Law::Exponential, Law::Power] {
        // rates from a hundredth to a hundred e-foldings over the window (the power law's
        // e-folding count over [t_0, t_1] is β ln(t_1/t_0))
        let unit = match law {
            Law::Exponential => 1.0 / span,
            Law::Power if t0 > 0.0 => 1.0 / (t1 / t0).ln(),
            Law::Power => continue,
        };
        let sse = |rate: f64| linear(ts, ds, &ws, |t| basis(law, rate, t0, t)).2;
        let grid: Vec<f64> = (0..=160).map(|k| unit * 10f64.powf(-2.0 + 4.0 * k as f64 / 160.0)).collect();
        let k = (0..grid.len()).min_by(|&a, &b| sse(grid[a]).total_cmp(&sse(grid[b]))).unwrap_or(0);
        // golden-section refinement between the grid neighbours (in log rate)
        let (mut lo, mut hi) = (grid[k.saturating_sub(1)].ln(), grid[(k + 1).min(grid.len() - 1)].ln());
        let g = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..60 {
            let (a, b) = (hi - g * (hi - lo), lo + g * (hi - lo));
            if sse(a.exp()) <= sse(b.exp()) {
                hi = b;
            } else {
                lo = a;
            }
        }
        let rate = (0.5 * (lo + hi)).exp();
        let (limit, amplitude, e) = linear(ts, ds, &ws, |t| basis(law, rate, t0, t));
        let entry = (limit < 0.0 && amplitude > 0.0).then(|| match law {
            Law::Exponential => t0 + (amplitude / -limit).ln() / rate,
            Law::Power => t0 * (amplitude / -limit).powf(1.0 / rate),
        });
        let r2 = if sst > 0.0 { 1.0 - e / sst } else { 1.0 };
        let cand = DecayFit {
            law,
            rate,
            limit,
            amplitude,
            r2,
            window: [t0, t1],
            entry,
            trend: Trend::PoorFit,
            tolerance: 0.0,
        };
        if best.as_ref().is_none_or(|b| cand.r2 > b.r2) {
            best = Some(cand);
        }
    }
    best
}
