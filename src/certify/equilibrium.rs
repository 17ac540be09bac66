//! The search for spurious equilibria (math.md §6, claim 6): configurations where every
//! g_i = ∂U/∂q_{i,1} vanishes while at least one agent is outside Ω.
//!
//! At such a configuration the closed loop has a trajectory on which nothing moves
//! relative to the region: positions q_0(t) + p_i, every z_ρ = 0 (the higher states are
//! the stabilising functions α_ρ, which then follow q_0's derivatives), Θ̂ = Θ. Then
//! V̇_m = −Σ κ_{i,1}|g_i|² = 0 and the agent outside stays outside for ever, whatever
//! Theorem 1 says.
//!
//! The search is constrained Levenberg–Marquardt on ½|g(p)|² over the positions p
//! relative to q_0. Each step is one Clarabel QP,
//!
//! ```text
//!   min_δ ½|g + Hδ|² + ½μ|δ|²   (H = ∂g/∂p, the Hessian of U, exact by num-dual)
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
//!
//! A point found is classified by the eigenvalues of H: the rotation of the whole swarm
//! about q_0 is an exact symmetry of U (the target potential is radial, the pair
//! potentials depend on distances), so H has that zero mode at every equilibrium; an
//! agent inside Ω bound to a single partner can swing around it, another exact zero mode.
//! All other eigenvalues positive: a local minimum (modulo those symmetries), which
//! attracts an open set of initial conditions. A negative eigenvalue: a saddle.

use super::scp::{self, Convex};
use crate::graph;
use crate::model::Dynamics;
use crate::scalar::{v2, L1, P2};
use crate::system::System;
use nalgebra::{DMatrix, SymmetricEigen};
use num_dual::Dual;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Search settings.
#[derive(Debug, Clone)]
pub struct EqSettings {
    /// Levenberg–Marquardt steps per start
    pub steps: usize,
    /// initial trust radius Δ (m, on the stacked positions)
    pub radius: f64,
    /// the agent kept outside stays at least this far outside ∂Ω (m)
    pub outside_margin: f64,
    /// neighbour pairs closer than R − ε, others farther than R + ε, all pairs farther than ε (m)
    pub eps: f64,
    /// converged when max_i |g_i| ≤ tol · (force scale)
    pub tol: f64,
}

impl Default for EqSettings {
    fn default() -> Self {
        EqSettings { steps: 80, radius: 0.2, outside_margin: 0.01, eps: 1e-4, tol: 1e-11 }
    }
}

/// How an equilibrium is classified by the eigenvalues of the Hessian of U.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// every eigenvalue outside the named symmetries positive
    LocalMinimum,
    /// `index` negative eigenvalues
    Saddle {
        /// number of negative eigenvalues
        index: usize,
    },
    /// no negative eigenvalue, but zero modes no symmetry explains (higher-order terms decide)
    Degenerate {
        /// unexplained zero eigenvalues
        unexplained: usize,
    },
}

/// An equilibrium found, with its classification.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Equilibrium {
    /// positions relative to q_0 (m)
    pub positions: Vec<[f64; 2]>,
    /// the configuration's graph G (pairs within R), 0-based, i < j
    pub graph: Vec<(usize, usize)>,
    /// U at the configuration
    pub energy: f64,
    /// max_i |g_i| (absolute)
    pub residual: f64,
    /// max_i |g_i| divided by the force scale (largest sum of |terms| of one g_i)
    pub relative_residual: f64,
    /// agents outside Ω (0-based) and how far outside (m)
    pub outside: Vec<(usize, f64)>,
    /// classification
    pub kind: Kind,
    /// eigenvalues of the Hessian of U, ascending
    pub eigenvalues: Vec<f64>,
    /// |λ| at or below this counts as zero
    pub zero_tolerance: f64,
    /// the zero modes explained by symmetries, named
    pub zero_modes: Vec<String>,
    /// LM steps taken
    pub steps: usize,
}

impl Equilibrium {
    /// Whether it is a counterexample on an open set of initial conditions.
    pub fn attracts_open_set(&self) -> bool {
        self.kind == Kind::LocalMinimum
    }
    /// One line for reports.
    pub fn describe(&self) -> String {
        let kind = match &self.kind {
            Kind::LocalMinimum => {
                "a local minimum of U (modulo the named symmetries): it attracts an open set of initial conditions"
                    .to_string()
            }
            Kind::Saddle { index } => format!(
                "a saddle of U with {index} negative eigenvalue(s): it attracts only a thin set of initial conditions"
            ),
            Kind::Degenerate { unexplained } => {
                format!("degenerate: no negative eigenvalue but {unexplained} zero mode(s) no symmetry explains")
            }
        };
        let smallest_pos =
            self.eigenvalues.iter().copied().filter(|&l| l > self.zero_tolerance).fold(f64::INFINITY, f64::min);
        format!(
            "{} of {} agents outside Ω (up to {:.4} m), max |g_i| = {:.2e} ({:.1e} relative); {kind}; eigenvalues {:.3e} … {:.3e}, smallest positive {:.3e}; zero modes: {}",
            self.outside.len(),
            self.positions.len(),
            self.outside.iter().map(|o| o.1).fold(0.0, f64::max),
            self.residual,
            self.relative_residual,
            self.eigenvalues.first().copied().unwrap_or(0.0),
            self.eigenvalues.last().copied().unwrap_or(0.0),
            smallest_pos,
            if self.zero_modes.is_empty() { "none".to_string() } else { self.zero_modes.join(", ") }
        )
    }
}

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

/// The system with G replaced by the graph of a configuration.
fn with_graph<M: Dynamics + Clone>(sys: &System<M>, nb: Vec<Vec<usize>>) -> System<M> {
    System { neighbors: nb, ..sys.clone() }
}

/// Plant states (agent-major) with the positions `p` and zero higher states.
fn plant<D: crate::scalar::Scalar, M: Dynamics>(sys: &System<M>, p: &[P2<D>]) -> Vec<P2<D>> {
    let m = sys.m();
    let mut x = vec![v2::zero(); sys.n * m];
    for (i, pi) in p.iter().enumerate() {
        x[i * m] = *pi;
    }
    x
}

/// g at positions `p` relative to q_0 (the region centre at the origin).
pub fn gradient<M: Dynamics>(sys: &System<M>, p: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let x = plant(sys, p);
    let inter = sys.interactions(&x);
    crate::field::gradient(sys, &inter, &x, [0.0, 0.0])
}

/// H = ∂g/∂p, the Hessian of U (2N × 2N), column by column with dual numbers: exact.
pub fn hessian<M: Dynamics>(sys: &System<M>, p: &[[f64; 2]]) -> DMatrix<f64> {
    let n = sys.n;
    let x0 = plant(sys, p);
    let inter = sys.interactions(&x0);
    let mut h = DMatrix::zeros(2 * n, 2 * n);
    for k in 0..2 * n {
        let pd: Vec<P2<L1>> = p
            .iter()
            .enumerate()
            .map(|(i, q)| {
                let e = |c: usize| if 2 * i + c == k { 1.0 } else { 0.0 };
                [Dual::new(q[0], e(0)), Dual::new(q[1], e(1))]
            })
            .collect();
        let x = plant(sys, &pd);
        let g = crate::field::gradient(sys, &inter, &x, [Dual::from(0.0), Dual::from(0.0)]);
        for (i, gi) in g.iter().enumerate() {
            h[(2 * i, k)] = gi[0].eps;
            h[(2 * i + 1, k)] = gi[1].eps;
        }
    }
    // symmetric up to rounding; make it exactly so for the eigen-decomposition
    let ht = h.transpose();
    (h + ht) * 0.5
}

/// The largest sum of |terms| of one g_i: the scale the residual is measured on.
pub fn force_scale<M: Dynamics>(sys: &System<M>, p: &[[f64; 2]]) -> f64 {
    let x = plant(sys, p);
    let inter = sys.interactions(&x);
    let nrm = |a: [f64; 2]| (a[0] * a[0] + a[1] * a[1]).sqrt();
    let mut s: Vec<f64> = p.iter().map(|q| nrm(sys.pot.target_grad(*q))).collect();
    for &(i, j) in &inter.collision {
        let d = 2.0 * nrm(sys.pot.collision_grad(v2::sub(p[i], p[j])));
        s[i] += d;
        s[j] += d;
    }
    for &(i, j) in &inter.barrier {
        let d = 2.0 * nrm(sys.pot.barrier_grad(v2::sub(p[i], p[j])));
        s[i] += d;
        s[j] += d;
    }
    s.into_iter().fold(0.0, f64::max)
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

/// Whether `p` keeps the graph `nb` with margin ε, all pairs apart, agent k outside.
fn feasible(p: &[[f64; 2]], nb: &[Vec<usize>], big_r: f64, r0: f64, k: usize, set: &EqSettings) -> bool {
    super::trajectory::keeps_graph(p, nb, big_r, set.eps) && dist(p[k], [0.0, 0.0]) >= r0 + set.outside_margin
}

fn norm_inf(g: &[[f64; 2]]) -> f64 {
    g.iter().map(|a| (a[0] * a[0] + a[1] * a[1]).sqrt()).fold(0.0, f64::max)
}

fn flat(g: &[[f64; 2]]) -> Vec<f64> {
    g.iter().flat_map(|a| [a[0], a[1]]).collect()
}

/// The QP of one LM step in the scaled step d = δ/Δ (so that Clarabel works on numbers of
/// order one however small the step): min ½dᵀ(Δ²P)d + (Δq)ᵀd within the constraints,
/// with P = H² + μI (`pm`) and q = Hg.
fn lm_step(
    h: &DMatrix<f64>,
    pm: &DMatrix<f64>,
    g: &[f64],
    p: &[[f64; 2]],
    nb: &[Vec<usize>],
    big_r: f64,
    r0: f64,
    k: usize,
    radius: f64,
    set: &EqSettings,
) -> (Option<Vec<f64>>, clarabel::solver::SolverStatus) {
    let n2 = g.len();
    let q = h * nalgebra::DVector::from_column_slice(g);
    let scale = (radius * q.amax() + radius * radius * pm.amax()).max(1e-300);
    let mut upper = Vec::new();
    for c in 0..n2 {
        for r in 0..=c {
            let v = pm[(r, c)] * radius * radius / scale;
            if v != 0.0 {
                upper.push((r, c, v));
            }
        }
    }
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
        let mut pm = &h * &h;
        for j in 0..gf.len() {
            pm[(j, j)] += mu;
        }
        let rhs = -(&h * nalgebra::DVector::from_column_slice(&gf));
        let free = pm.clone().cholesky().map(|c| c.solve(&rhs).norm()).unwrap_or(radius);
        let r = radius.min(2.0 * free).max(1e-15);
        let (step, status) = lm_step(&h, &pm, &gf, &p, &nb, big_r, r0, k, r, set);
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
        let dv = nalgebra::DVector::from_column_slice(&d);
        let lin = nalgebra::DVector::from_column_slice(&gf) + &h * &dv;
        let pred = 0.5 * (g2 - lin.norm_squared());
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

/// Classify an equilibrium of `sys` (whose G is the configuration's graph) at `p`.
pub fn classify<M: Dynamics>(sys: &System<M>, p: &[[f64; 2]]) -> Equilibrium {
    let n = sys.n;
    let h = hessian(sys, p);
    let eig = SymmetricEigen::new(h.clone());
    let mut lams: Vec<f64> = eig.eigenvalues.iter().copied().collect();
    lams.sort_by(f64::total_cmp);
    let lmax = lams.iter().fold(0.0_f64, |a, b| a.max(b.abs()));
    let tol = 1e-8 * lmax.max(1e-300);
    // candidate symmetry modes: the rotation about q_0, and swings of an agent inside Ω
    // bound to one partner around that partner
    let mut modes: Vec<(String, nalgebra::DVector<f64>)> = Vec::new();
    let rot = nalgebra::DVector::from_iterator(2 * n, p.iter().flat_map(|q| [-q[1], q[0]]));
    modes.push(("rotation of the swarm about q_0".into(), rot));
    let x = plant(sys, p);
    let inter = sys.interactions(&x);
    for i in 0..n {
        let inside = dist(p[i], [0.0; 2]) < sys.pot.r0;
        let partners: Vec<usize> = inter.adj[i].clone();
        if inside && partners.len() == 1 {
            let j = partners[0];
            let mut v = nalgebra::DVector::zeros(2 * n);
            v[2 * i] = -(p[i][1] - p[j][1]);
            v[2 * i + 1] = p[i][0] - p[j][0];
            modes.push((format!("swing of agent {} about agent {}", i + 1, j + 1), v));
        }
    }
    let mut named = Vec::new();
    let mut basis: Vec<nalgebra::DVector<f64>> = Vec::new();
    for (name, v) in modes {
        let nv = v.norm();
        if nv == 0.0 {
            continue;
        }
        let v = v / nv;
        if (&h * &v).norm() <= tol.max(1e-9 * lmax) {
            // independent of the modes already named
            let mut w = v.clone();
            for b in &basis {
                w -= b * b.dot(&v);
            }
            if w.norm() > 1e-6 {
                basis.push(w.normalize());
                named.push(name);
            }
        }
    }
    let zeros = lams.iter().filter(|l| l.abs() <= tol).count();
    let negative = lams.iter().filter(|&&l| l < -tol).count();
    let kind = if negative > 0 {
        Kind::Saddle { index: negative }
    } else if zeros > named.len() {
        Kind::Degenerate { unexplained: zeros - named.len() }
    } else {
        Kind::LocalMinimum
    };
    let g = gradient(sys, p);
    let residual = norm_inf(&g);
    let graph_pairs: Vec<(usize, usize)> =
        (0..n).flat_map(|i| sys.neighbors[i].iter().filter(move |&&j| j > i).map(move |&j| (i, j))).collect();
    let energy = crate::field::potential(sys, &inter, &x, [0.0, 0.0]).total();
    Equilibrium {
        positions: p.to_vec(),
        graph: graph_pairs,
        energy,
        residual,
        relative_residual: residual / force_scale(sys, p).max(1e-300),
        outside: p
            .iter()
            .enumerate()
            .map(|(i, q)| (i, dist(*q, [0.0; 2]) - sys.pot.r0))
            .filter(|o| o.1 > 0.0)
            .collect(),
        kind,
        eigenvalues: lams,
        zero_tolerance: tol,
        zero_modes: named,
        steps: 0,
    }
}

/// The closed-loop state on the equilibrium's trajectory at time t0: positions q_0(t0) + p,
/// estimates exact (Θ̂ = Θ), higher states with every z_ρ = 0 (set level by level:
/// z_ρ = q_ρ − α_{ρ−1}(q̄_{ρ−1}) does not depend on q_ρ, so one pass is exact).
/// `sys` must carry the configuration's graph.
pub fn closed_loop_state<M: Dynamics>(sys: &System<M>, p: &[[f64; 2]], t0: f64) -> crate::system::Point<f64> {
    let m = sys.m();
    let c = sys.region.centre(t0);
    let mut pt = crate::system::Point::zeros(sys.n, m, sys.p());
    pt.t = t0;
    pt.th = sys.theta.clone();
    for (i, q) in p.iter().enumerate() {
        pt.x[i * m] = [c[0] + q[0], c[1] + q[1]];
    }
    for rho in 2..=m {
        let st = sys.structure(&pt.x);
        let ctl = crate::controller::control(sys, &st, &pt);
        for i in 0..sys.n {
            let z = ctl.z[rho - 2][i];
            let x = &mut pt.x[i * m + rho - 1];
            *x = [x[0] - z[0], x[1] - z[1]];
        }
    }
    pt
}

/// How far a simulated run from [`closed_loop_state`] strays from the equilibrium.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Stationarity {
    /// simulated horizon (s)
    pub horizon: f64,
    /// max over time and agents of |q_i(t) − q_0(t) − p_i| (m)
    pub max_drift: f64,
    /// max over time of |Θ̂ − Θ|_∞
    pub max_estimate_change: f64,
    /// how the run ended
    pub stop: String,
}

/// Simulate from the equilibrium's closed-loop state and measure the drift.
pub fn stationarity<M: Dynamics>(
    sys: &System<M>,
    p: &[[f64; 2]],
    pt: &crate::system::Point<f64>,
    set: &crate::scenario::SimSettings,
) -> Stationarity {
    let run = crate::sim::simulate(sys, pt, set, |_| {});
    let m = sys.m();
    let mut drift = 0.0_f64;
    let mut dth = 0.0_f64;
    for s in &run.samples {
        let c = sys.region.centre(s.point.t);
        for (i, q) in p.iter().enumerate() {
            let x = s.point.x[i * m];
            drift = drift.max(dist([x[0] - c[0], x[1] - c[1]], *q));
        }
        for (a, b) in s.point.th.iter().zip(&sys.theta) {
            dth = dth.max((a - b).abs());
        }
    }
    Stationarity { horizon: set.t_end, max_drift: drift, max_estimate_change: dth, stop: format!("{:?}", run.stop) }
}

/// The system with the graph of positions `p` (relative to q_0).
pub fn system_for<M: Dynamics + Clone>(sys: &System<M>, p: &[[f64; 2]]) -> System<M> {
    with_graph(sys, graph::neighbors(p, sys.pot.big_r))
}
