//! The search for a configuration where every g_i = ∂U/∂q_{i,1} vanishes while an agent
//! is outside Ω: constrained Levenberg–Marquardt on ½|g(p)|² over the positions p
//! relative to q_0. Each step is one Clarabel QP,
//!
//! ```text
//!   min_δ ½|g + Hδ|² + ½μ|δ|²   (H = ∂g/∂p, the Hessian of U, exact by dual numbers)
//!   s.t.  p̂_kᵀ(p_k + δ_k) ≥ r_0 + margin           agent k stays outside (linearised)
//!         ‖p̃_ij + δ_i − δ_j‖ ≤ R − ε               neighbour pairs (second-order cones)
//!         n̂_ijᵀ(p̃_ij + δ_i − δ_j) ≥ R + ε          other pairs stay out of range (linearised)
//!         n̂_ijᵀ(p̃_ij + δ_i − δ_j) ≥ ε              every pair apart (linearised)
//!         ‖δ‖ ≤ Δ                                    trust region
//! ```
//!
//! The linearisations are conservative: |p + δ| ≥ p̂ᵀ(p + δ), so a step that satisfies
//! them satisfies the true constraints. Only pairs that a step of length Δ can bring to a
//! constraint enter the QP, so its size grows with the neighbourhoods, not with N².
//! G is the configuration's own graph (pairs within R at the start) and is kept fixed.

use super::classify::{classify, force_scale, gradient, hessian, norm_inf, with_graph, Equilibrium, SPARSE_FROM};
use super::scp::{self, Convex};
use crate::certify::spec::EqSettings;
use crate::geometry::dist;
use crate::graph;
use crate::model::Dynamics;
use crate::scalar::v2;
use crate::system::System;
use nalgebra::DMatrix;
use std::collections::BTreeMap;

/// What one start of the search ended with.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// the equilibrium, if the residual reached the tolerance with an agent outside
    pub found: Option<Equilibrium>,
    /// the smallest relative residual reached
    pub best_relative_residual: f64,
    /// LM steps
    pub steps: usize,
    /// Clarabel statuses of the QPs
    pub statuses: BTreeMap<String, usize>,
    /// why the start was not searched, if it was not
    pub rejected: Option<String>,
    /// where the search ended (relative to q_0)
    pub last: Vec<[f64; 2]>,
}

/// Whether `p` keeps the graph `nb` with margin ε, all pairs apart, agent k outside.
fn feasible(p: &[[f64; 2]], nb: &[Vec<usize>], big_r: f64, r0: f64, k: usize, set: &EqSettings) -> bool {
    crate::geometry::keeps_graph(p, nb, big_r, set.eps) && dist(p[k], [0.0, 0.0]) >= r0 + set.outside_margin
}

fn flat(g: &[[f64; 2]]) -> Vec<f64> {
    g.iter().flat_map(|a| [a[0], a[1]]).collect()
}

/// The symmetric Hessian by its non-zero columns (what the step takes above
/// `SPARSE_FROM` coordinates).
pub struct SparseSym {
    cols: Vec<Vec<(usize, f64)>>,
}

impl SparseSym {
    /// The non-zero entries of H, column by column.
    pub fn from_dense(h: &DMatrix<f64>) -> Self {
        let cols = (0..h.ncols())
            .map(|c| h.column(c).iter().enumerate().filter(|(_, v)| **v != 0.0).map(|(r, v)| (r, *v)).collect())
            .collect();
        SparseSym { cols }
    }
    /// H v.
    pub fn mul(&self, v: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; v.len()];
        for (c, col) in self.cols.iter().enumerate() {
            for &(r, h) in col {
                out[r] += h * v[c];
            }
        }
        out
    }
    /// The upper triangle (r ≤ c) of H² + μI as triplets, and its largest |entry|.
    /// (H²)_{rc} = Σ_k H_kr H_kc, as H is symmetric.
    pub fn square_plus(&self, mu: f64) -> (Vec<(usize, usize, f64)>, f64) {
        let n = self.cols.len();
        let mut acc = vec![0.0; n];
        let mut touched: Vec<usize> = Vec::new();
        let mut seen = vec![false; n];
        let (mut out, mut amax) = (Vec::new(), 0.0f64);
        for c in 0..n {
            for &(k, hkc) in &self.cols[c] {
                for &(r, hkr) in &self.cols[k] {
                    if r <= c {
                        if !seen[r] {
                            seen[r] = true;
                            touched.push(r);
                        }
                        acc[r] += hkr * hkc;
                    }
                }
            }
            if !seen[c] {
                seen[c] = true;
                touched.push(c);
            }
            acc[c] += mu;
            touched.sort_unstable();
            for &r in &touched {
                amax = amax.max(acc[r].abs());
                if acc[r] != 0.0 {
                    out.push((r, c, acc[r]));
                }
                acc[r] = 0.0;
                seen[r] = false;
            }
            touched.clear();
        }
        (out, amax)
    }
    /// |x| for (H² + μI) x = b, by conjugate gradients to a relative residual of 1e-8 (at
    /// most 4·dim iterations): the length of the free LM step, which only scales the
    /// trust region.
    pub fn solve_norm(&self, mu: f64, b: &[f64]) -> Option<f64> {
        let apply = |v: &[f64]| -> Vec<f64> {
            let hv = self.mul(v);
            self.mul(&hv).iter().zip(v).map(|(a, x)| a + mu * x).collect()
        };
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let mut x = vec![0.0; b.len()];
        let mut r = b.to_vec();
        let mut d = r.clone();
        let mut rr = dot(&r, &r);
        let stop = 1e-16 * rr;
        for _ in 0..4 * b.len().max(1) {
            if rr <= stop || rr == 0.0 {
                break;
            }
            let ad = apply(&d);
            let dad = dot(&d, &ad);
            // not positive definite along d (or not a number): no length
            if dad.is_nan() || dad <= 0.0 {
                return None;
            }
            let a = rr / dad;
            x.iter_mut().zip(&d).for_each(|(xi, di)| *xi += a * di);
            r.iter_mut().zip(&ad).for_each(|(ri, ai)| *ri -= a * ai);
            let rr_new = dot(&r, &r);
            let beta = rr_new / rr;
            rr = rr_new;
            d.iter_mut().zip(&r).for_each(|(di, ri)| *di = ri + beta * *di);
        }
        let n = dot(&x, &x).sqrt();
        n.is_finite().then_some(n)
    }
}

/// H and P = H² + μI of one LM step, dense for small problems and by non-zeros above
/// [`SPARSE_FROM`] coordinates.
enum StepMatrices {
    Dense { h: DMatrix<f64>, pm: DMatrix<f64> },
    Sparse { h: SparseSym, pm_upper: Vec<(usize, usize, f64)>, pm_amax: f64, mu: f64 },
}

impl StepMatrices {
    fn new(h: DMatrix<f64>, mu: f64) -> Self {
        if h.ncols() > SPARSE_FROM {
            let h = SparseSym::from_dense(&h);
            let (pm_upper, pm_amax) = h.square_plus(mu);
            StepMatrices::Sparse { h, pm_upper, pm_amax, mu }
        } else {
            let mut pm = &h * &h;
            for j in 0..h.ncols() {
                pm[(j, j)] += mu;
            }
            StepMatrices::Dense { h, pm }
        }
    }
    /// H v.
    fn h_mul(&self, v: &[f64]) -> Vec<f64> {
        match self {
            StepMatrices::Dense { h, .. } => (h * nalgebra::DVector::from_column_slice(v)).as_slice().to_vec(),
            StepMatrices::Sparse { h, .. } => h.mul(v),
        }
    }
    /// The length of the free LM step −P⁻¹Hg, if P is found positive definite.
    fn free_step_norm(&self, g: &[f64]) -> Option<f64> {
        let rhs: Vec<f64> = self.h_mul(g).iter().map(|v| -v).collect();
        match self {
            StepMatrices::Dense { pm, .. } => {
                pm.clone().cholesky().map(|c| c.solve(&nalgebra::DVector::from_column_slice(&rhs)).norm())
            }
            StepMatrices::Sparse { h, mu, .. } => h.solve_norm(*mu, &rhs),
        }
    }
    /// max |P_rc|.
    fn pm_amax(&self) -> f64 {
        match self {
            StepMatrices::Dense { pm, .. } => pm.amax(),
            StepMatrices::Sparse { pm_amax, .. } => *pm_amax,
        }
    }
    /// The non-zeros of the upper triangle of P·Δ²/scale as triplets (r ≤ c).
    fn pm_upper_scaled(&self, radius: f64, scale: f64) -> Vec<(usize, usize, f64)> {
        let mut upper = Vec::new();
        let mut put = |r: usize, c: usize, v: f64| {
            let v = v * radius * radius / scale;
            if v != 0.0 {
                upper.push((r, c, v));
            }
        };
        match self {
            StepMatrices::Dense { pm, .. } => {
                for c in 0..pm.ncols() {
                    for r in 0..=c {
                        put(r, c, pm[(r, c)]);
                    }
                }
            }
            StepMatrices::Sparse { pm_upper, .. } => pm_upper.iter().for_each(|&(r, c, v)| put(r, c, v)),
        }
        upper
    }
    /// |g + H d|², the linear model's residual after the step d.
    fn model_residual2(&self, g: &[f64], d: &[f64]) -> f64 {
        match self {
            StepMatrices::Dense { h, .. } => {
                (nalgebra::DVector::from_column_slice(g) + h * nalgebra::DVector::from_column_slice(d)).norm_squared()
            }
            StepMatrices::Sparse { h, .. } => h.mul(d).iter().zip(g).map(|(a, b)| (a + b) * (a + b)).sum(),
        }
    }
}

/// The QP of one LM step in the scaled step d = δ/Δ (so that Clarabel works on numbers of
/// order one however small the step): min ½dᵀ(Δ²P)d + (Δq)ᵀd within the constraints,
/// with P = H² + μI and q = Hg.
fn lm_step(
    mats: &StepMatrices,
    g: &[f64],
    p: &[[f64; 2]],
    nb: &[Vec<usize>],
    big_r: f64,
    r0: f64,
    k: usize,
    radius: f64,
    set: &EqSettings,
) -> (Option<Vec<f64>>, clarabel::solver::SolverStatus) {
    let q = mats.h_mul(g);
    let q_amax = q.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let scale = (radius * q_amax + radius * radius * mats.pm_amax()).max(1e-300);
    let upper = mats.pm_upper_scaled(radius, scale);
    let qs: Vec<f64> = q.iter().map(|v| v * radius / scale).collect();
    let mut c = Convex::default();
    // agent k outside: −p̂ᵀ d Δ ≤ |p_k| − r0 − margin
    let pk = p[k];
    let nk = dist(pk, [0.0, 0.0]).max(1e-300);
    c.linear
        .push((vec![(2 * k, -pk[0] / nk * radius), (2 * k + 1, -pk[1] / nk * radius)], nk - r0 - set.outside_margin));
    let reach = 2.0 * radius;
    for (i, j) in graph::pairs_within(p, big_r + set.eps + reach, false) {
        let d = v2::sub(p[i], p[j]);
        let nd = dist(p[i], p[j]).max(1e-300);
        let nh = [d[0] / nd, d[1] / nd];
        let lin = |bound: f64| {
            (
                vec![
                    (2 * i, -nh[0] * radius),
                    (2 * i + 1, -nh[1] * radius),
                    (2 * j, nh[0] * radius),
                    (2 * j + 1, nh[1] * radius),
                ],
                nd - bound,
            )
        };
        if nb[i].binary_search(&j).is_ok() {
            if nd > big_r - set.eps - reach {
                let rows = (0..2).map(|comp| vec![(2 * i + comp, radius), (2 * j + comp, -radius)]).collect();
                c.soc.push((big_r - set.eps, rows, d.to_vec()));
            }
            if nd < set.eps + reach {
                c.linear.push(lin(set.eps));
            }
        } else {
            c.linear.push(lin(big_r + set.eps));
        }
    }
    let (d, status) = scp::minimise_quadratic(&upper, &qs, &c, 1.0);
    (d.map(|d| d.iter().map(|v| v * radius).collect()), status)
}

/// Search for an equilibrium from positions `start` relative to q_0.
pub fn search<M: Dynamics + Clone>(sys: &System<M>, start: &[[f64; 2]], set: &EqSettings) -> Outcome {
    let mut out = Outcome {
        found: None,
        best_relative_residual: f64::INFINITY,
        steps: 0,
        statuses: BTreeMap::new(),
        rejected: None,
        last: start.to_vec(),
    };
    let (big_r, r0) = (sys.pot.big_r, sys.pot.r0);
    let nb = graph::neighbors(start, big_r);
    if !graph::is_connected(&nb) {
        out.rejected = Some("the start's graph is not connected (Assumption 2.1)".into());
        return out;
    }
    // the agent farthest from q_0 is kept outside; pushed out if it is not
    let mut p = start.to_vec();
    let k = (0..p.len()).max_by(|&a, &b| dist(p[a], [0.0; 2]).total_cmp(&dist(p[b], [0.0; 2]))).unwrap_or(0);
    let dk = dist(p[k], [0.0; 2]);
    let want = r0 + 2.0 * set.outside_margin;
    if dk < want {
        let s = want / dk.max(1e-12);
        p[k] = if dk > 1e-12 { [p[k][0] * s, p[k][1] * s] } else { [want, 0.0] };
    }
    if !feasible(&p, &nb, big_r, r0, k, set) {
        out.rejected = Some("the start has a pair within ε of R or of another agent".into());
        return out;
    }
    let sys = with_graph(sys, nb.clone());
    let mut g = gradient(&sys, &p);
    let mut gn = norm_inf(&g);
    let mut radius = set.radius;
    let mut lambda = 1e-3;
    for _ in 0..set.steps {
        let scale = force_scale(&sys, &p).max(1e-300);
        out.best_relative_residual = out.best_relative_residual.min(gn / scale);
        if gn <= set.tol * scale || radius < 1e-14 {
            break;
        }
        out.steps += 1;
        let h = hessian(&sys, &p);
        let gf = flat(&g);
        let g2: f64 = gf.iter().map(|v| v * v).sum();
        let mu = lambda * g2.sqrt() * h.amax().max(1e-300);
        // the unconstrained LM step's length sets the scale of the QP's trust region
        let mats = StepMatrices::new(h, mu);
        let free = mats.free_step_norm(&gf).unwrap_or(radius);
        let r = radius.min(2.0 * free).max(1e-15);
        let (step, status) = lm_step(&mats, &gf, &p, &nb, big_r, r0, k, r, set);
        *out.statuses.entry(format!("{status:?}")).or_insert(0) += 1;
        let Some(d) = step else {
            radius *= 0.5;
            continue;
        };
        let pn: Vec<[f64; 2]> = p.iter().enumerate().map(|(i, q)| [q[0] + d[2 * i], q[1] + d[2 * i + 1]]).collect();
        if !feasible(&pn, &nb, big_r, r0, k, set) {
            radius = 0.5 * r;
            continue;
        }
        let gnew = gradient(&sys, &pn);
        let new2: f64 = flat(&gnew).iter().map(|v| v * v).sum();
        // predicted decrease of ½|g|² by the linear model
        let pred = 0.5 * (g2 - mats.model_residual2(&gf, &d));
        let actual = 0.5 * (g2 - new2);
        if actual > 0.0 && new2.is_finite() {
            let ratio = if pred > 0.0 { actual / pred } else { 1.0 };
            p = pn;
            g = gnew;
            gn = norm_inf(&g);
            if ratio > 0.75 {
                radius = (2.0 * radius).min(10.0 * set.radius);
                lambda = (lambda / 3.0).max(1e-9);
            } else if ratio < 0.25 {
                radius = 0.5 * r;
                lambda *= 2.0;
            }
        } else {
            radius = 0.5 * r;
            lambda *= 4.0;
        }
    }
    let scale = force_scale(&sys, &p).max(1e-300);
    out.best_relative_residual = out.best_relative_residual.min(gn / scale);
    out.last = p.clone();
    let outside: Vec<(usize, f64)> =
        p.iter().enumerate().map(|(i, q)| (i, dist(*q, [0.0; 2]) - r0)).filter(|o| o.1 > 0.0).collect();
    if gn <= set.tol * scale && !outside.is_empty() {
        let mut e = classify(&sys, &p);
        e.steps = out.steps;
        out.found = Some(e);
    }
    out
}
