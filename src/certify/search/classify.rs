//! What an equilibrium of U is: the exact Hessian (dual numbers), its eigenvalues with the
//! zero modes that exact symmetries explain, and the closed-loop state on the
//! equilibrium's trajectory, simulated to show that it is one.
//!
//! The rotation of the whole swarm about q_0 is an exact symmetry of U (the target
//! potential is radial, the pair potentials depend on distances), so H has that zero mode
//! at every equilibrium; an agent inside Ω bound to a single partner can swing around it,
//! another exact zero mode. All other eigenvalues positive: a local minimum (modulo those
//! symmetries), expected to attract an open set of initial conditions; a negative
//! eigenvalue: a saddle, expected to attract only a thin set. In floating point these are
//! expectations: only a proved basin (src/proof/basin.rs) makes the first a fact.

use crate::geometry::dist;
use crate::graph;
use crate::model::Dynamics;
use crate::point::Point;
use crate::scalar::{v2, Dual, L1, P2};
use crate::sim::SimSettings;
use crate::system::System;
use nalgebra::{DMatrix, SymmetricEigen};
use serde::{Deserialize, Serialize};

pub use crate::field::Kind;

/// max_i |g_i|.
pub(super) fn norm_inf(g: &[[f64; 2]]) -> f64 {
    g.iter().map(|a| crate::geometry::norm(*a)).fold(0.0, f64::max)
}

/// Above this many coordinates (2N) a step works on H's non-zeros only: H², Hg and the
/// free step's length cost O(non-zeros), not O((2N)³). Below it, the dense products keep
/// the results of small problems bit for bit as they were.
pub(super) const SPARSE_FROM: usize = 256;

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
    /// Whether it is expected to be a counterexample on an open set of initial conditions
    /// (a local minimum in floating point; proved only with a basin).
    pub fn attracts_open_set(&self) -> bool {
        self.kind == Kind::LocalMinimum
    }
    /// One line for reports.
    pub fn describe(&self) -> String {
        let kind = match &self.kind {
            Kind::LocalMinimum => {
                "a local minimum of U (modulo the named symmetries) in floating point: expected, not proved here, to attract an open set of initial conditions"
                    .to_string()
            }
            Kind::Saddle { index } => format!(
                "a saddle of U with {index} negative eigenvalue(s) in floating point: expected, not proved, to attract only a thin set of initial conditions"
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

/// The system with G replaced by the graph of a configuration.
pub(super) fn with_graph<M: Dynamics + Clone>(sys: &System<M>, nb: Vec<Vec<usize>>) -> System<M> {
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
    if 2 * n > SPARSE_FROM {
        // g_j depends on q_i only for i ∈ ball(j, 1) of the interaction graph: one dual
        // evaluation per colour of a distance-2 colouring and coordinate gives every
        // column of that colour (Curtis–Powell–Reid), 2C evaluations instead of 2N
        let mut search = graph::BallSearch::new(n);
        let balls: Vec<Vec<usize>> = (0..n).map(|j| search.ball(inter.adj(), j, 1)).collect();
        let col = graph::Coloring::new(inter.adj(), &balls, 1);
        for (c, members) in col.members.iter().enumerate() {
            for a in 0..2 {
                let pd: Vec<P2<L1>> = p
                    .iter()
                    .enumerate()
                    .map(|(i, q)| {
                        let e = |b: usize| if col.color[i] == c && a == b { 1.0 } else { 0.0 };
                        [Dual::new(q[0], e(0)), Dual::new(q[1], e(1))]
                    })
                    .collect();
                let x = plant(sys, &pd);
                let g = crate::field::gradient(sys, &inter, &x, [Dual::from(0.0), Dual::from(0.0)]);
                for &(j, i) in members {
                    h[(2 * j, 2 * i + a)] = g[j][0].eps;
                    h[(2 * j + 1, 2 * i + a)] = g[j][1].eps;
                }
            }
        }
        // symmetric up to rounding; made exactly so on the non-zeros alone (the dense
        // transpose of 2N × 2N entries was half of a step at N = 1024)
        for (j, i) in col.members.iter().flatten().copied().filter(|&(j, i)| j < i) {
            for (r, c) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                let (a, b) = ((2 * j + r, 2 * i + c), (2 * i + c, 2 * j + r));
                let v = (h[a] + h[b]) * 0.5;
                h[a] = v;
                h[b] = v;
            }
        }
        for j in 0..n {
            let v = (h[(2 * j, 2 * j + 1)] + h[(2 * j + 1, 2 * j)]) * 0.5;
            h[(2 * j, 2 * j + 1)] = v;
            h[(2 * j + 1, 2 * j)] = v;
        }
        return h;
    }
    hessian_dense_into(sys, p, &inter, h)
}

/// The dense reference of [`hessian`]: one dual evaluation of g per coordinate.
pub fn hessian_dense<M: Dynamics>(sys: &System<M>, p: &[[f64; 2]]) -> DMatrix<f64> {
    let x0 = plant(sys, p);
    let inter = sys.interactions(&x0);
    hessian_dense_into(sys, p, &inter, DMatrix::zeros(2 * sys.n, 2 * sys.n))
}

fn hessian_dense_into<M: Dynamics>(
    sys: &System<M>,
    p: &[[f64; 2]],
    inter: &crate::system::Interactions,
    mut h: DMatrix<f64>,
) -> DMatrix<f64> {
    let n = sys.n;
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
        let g = crate::field::gradient(sys, inter, &x, [Dual::from(0.0), Dual::from(0.0)]);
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
    let nrm = crate::geometry::norm;
    let mut s: Vec<f64> = p.iter().enumerate().map(|(i, q)| nrm(sys.pot.target_grad(i, *q))).collect();
    for &(i, j) in &inter.collision {
        let d = 2.0 * nrm(sys.pot.collision_grad(i, j, v2::sub(p[i], p[j])));
        s[i] += d;
        s[j] += d;
    }
    for &(i, j) in &inter.barrier {
        let d = 2.0 * nrm(sys.pot.barrier_grad(i, j, v2::sub(p[i], p[j])));
        s[i] += d;
        s[j] += d;
    }
    s.into_iter().fold(0.0, f64::max)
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
        let partners: Vec<usize> = inter.adj()[i].clone();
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
    let graph_pairs = crate::geometry::graph_pairs(&sys.neighbors);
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
pub fn closed_loop_state<M: Dynamics>(sys: &System<M>, p: &[[f64; 2]], t0: f64) -> Point<f64> {
    let l = sys.layout();
    let c = sys.region.centre(t0);
    let mut pt = Point::zeros(l);
    pt.t = t0;
    pt.th = sys.theta.clone();
    for (i, q) in p.iter().enumerate() {
        pt.x[l.pos(i)] = [c[0] + q[0], c[1] + q[1]];
    }
    for rho in 2..=l.m {
        let st = sys.structure(&pt.x);
        let ctl = crate::controller::control(sys, &st, &pt);
        for i in 0..sys.n {
            let z = ctl.z[rho - 2][i];
            let x = &mut pt.x[l.q(i, rho)];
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
pub fn stationarity<M: Dynamics>(sys: &System<M>, p: &[[f64; 2]], pt: &Point<f64>, set: &SimSettings) -> Stationarity {
    let run = crate::sim::simulate(sys, pt, set, |_| {});
    let l = sys.layout();
    let mut drift = 0.0_f64;
    let mut dth = 0.0_f64;
    for s in &run.samples {
        let c = sys.region.centre(s.point.t);
        for (i, q) in p.iter().enumerate() {
            let x = s.point.x[l.pos(i)];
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
