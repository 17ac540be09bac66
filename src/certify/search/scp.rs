//! Sequential convex programming: maximise a violation by trust-region steps, each a
//! convex problem (linearised objective, second-order-cone and linear constraints, a
//! second-order-cone trust region) solved by Clarabel. A step whose status is not
//! `Solved` (or `AlmostSolved`) is not trusted: the trust region shrinks and the step is
//! retried.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use std::collections::BTreeMap;

/// A second-order cone ‖M δ + v‖ ≤ t: (t, sparse rows of M, v).
pub type Cone = (f64, Vec<Vec<(usize, f64)>>, Vec<f64>);

/// A value with its gradient.
pub type Graded = (f64, Vec<f64>);

/// The convex constraints of one subproblem, in the step δ.
#[derive(Debug, Clone, Default)]
pub struct Convex {
    /// aᵀδ ≤ c, with a sparse
    pub linear: Vec<(Vec<(usize, f64)>, f64)>,
    /// ‖M δ + v‖ ≤ t, with M given by sparse rows
    pub soc: Vec<Cone>,
}

impl Convex {
    /// lo ≤ δ_j ≤ hi.
    pub fn bound(&mut self, j: usize, lo: f64, hi: f64) {
        self.linear.push((vec![(j, 1.0)], hi));
        self.linear.push((vec![(j, -1.0)], -lo));
    }
}

/// Solve max gᵀδ s.t. the constraints and ‖δ‖ ≤ Δ.
pub fn subproblem(g: &[f64], c: &Convex, radius: f64) -> (Option<Vec<f64>>, SolverStatus) {
    let q: Vec<f64> = g.iter().map(|x| -x).collect();
    solve(CscMatrix::zeros((g.len(), g.len())), &q, c, radius, 1e-8)
}

/// Solve min ½δᵀPδ + qᵀδ s.t. the constraints and ‖δ‖ ≤ Δ, with P positive semidefinite
/// given by its upper triangle as (row, column, value) triplets, row ≤ column.
pub fn minimise_quadratic(
    p_upper: &[(usize, usize, f64)],
    q: &[f64],
    c: &Convex,
    radius: f64,
) -> (Option<Vec<f64>>, SolverStatus) {
    let n = q.len();
    let (mut ii, mut jj, mut vv) = (Vec::new(), Vec::new(), Vec::new());
    for &(r, col, v) in p_upper {
        ii.push(r);
        jj.push(col);
        vv.push(v);
    }
    solve(CscMatrix::new_from_triplets(n, n, ii, jj, vv), q, c, radius, 1e-11)
}

/// Assemble the constraints (linear rows, then each cone as (t, M, v) ↦ (t, v − Mδ) in
/// a second-order cone, then the trust-region ball) and solve with Clarabel.
fn solve(p: CscMatrix<f64>, q: &[f64], c: &Convex, radius: f64, tol: f64) -> (Option<Vec<f64>>, SolverStatus) {
    let n = q.len();
    let (mut ii, mut jj, mut vv) = (Vec::new(), Vec::new(), Vec::new());
    let mut b = Vec::new();
    let mut cones = Vec::new();
    let mut row = 0;
    for (a, cc) in &c.linear {
        for &(j, v) in a {
            ii.push(row);
            jj.push(j);
            vv.push(v);
        }
        b.push(*cc);
        row += 1;
    }
    if !c.linear.is_empty() {
        cones.push(SupportedConeT::NonnegativeConeT(c.linear.len()));
    }
    let ball: Cone = (radius, (0..n).map(|j| vec![(j, 1.0)]).collect(), vec![0.0; n]);
    for (t, m, v) in c.soc.iter().chain(std::iter::once(&ball)) {
        b.push(*t);
        row += 1;
        for (r, mr) in m.iter().enumerate() {
            for &(j, val) in mr {
                ii.push(row);
                jj.push(j);
                vv.push(-val);
            }
            b.push(v[r]);
            row += 1;
        }
        cones.push(SupportedConeT::SecondOrderConeT(m.len() + 1));
    }
    let a = CscMatrix::new_from_triplets(row, n, ii, jj, vv);
    let settings = match DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(200)
        .tol_gap_abs(tol)
        .tol_gap_rel(tol)
        .tol_feas(tol)
        .build()
    {
        Ok(s) => s,
        Err(_) => return (None, SolverStatus::Unsolved),
    };
    let mut solver = match DefaultSolver::new(&p, q, &a, &b, &cones, settings) {
        Ok(s) => s,
        Err(_) => return (None, SolverStatus::Unsolved),
    };
    solver.solve();
    let status = solver.solution.status;
    let ok = matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved)
        && solver.solution.x.iter().all(|x| x.is_finite());
    (ok.then(|| solver.solution.x.clone()), status)
}

/// SCP settings.
#[derive(Debug, Clone)]
pub struct ScpSettings {
    /// steps per restart
    pub steps: usize,
    /// initial trust radius
    pub radius: f64,
    /// smallest trust radius before stopping
    pub min_radius: f64,
    /// wall-clock instant after which no further step is taken (also on a stop request,
    /// [`crate::interrupt`]); `None`: only the budget and the radius stop the search
    pub deadline: Option<std::time::Instant>,
}

impl ScpSettings {
    /// The settings of a spec's `[scp]` table, with `factor` times its steps.
    pub fn from_spec(spec: &crate::certify::spec::Scp, factor: usize, min_radius: f64) -> Self {
        ScpSettings { steps: spec.steps * factor, radius: spec.radius, min_radius, deadline: None }
    }
}

/// What one SCP run found.
#[derive(Debug, Clone)]
pub struct ScpResult {
    /// the best point
    pub x: Vec<f64>,
    /// its violation
    pub value: f64,
    /// objective evaluations (a gradient counts as its dimension)
    pub evaluations: usize,
    /// Clarabel statuses seen, by name
    pub statuses: BTreeMap<String, usize>,
    /// evaluations spent when the value first exceeded `target` (if it did)
    pub first_hit: Option<usize>,
    /// whether the deadline or a stop request ended the search before its budget
    pub cut: bool,
}

/// Maximise `value(x)` from `x0`. `grad(x)` returns the value and its gradient;
/// `constraints(x)` the convex subproblem's constraints in δ at x; `feasible(x)` the
/// exact (non-convex) domain test a step must pass. Stops early once the value exceeds
/// `target`, or when `budget` evaluations are spent.
#[allow(clippy::too_many_arguments)]
pub fn maximise(
    x0: Vec<f64>,
    value: &dyn Fn(&[f64]) -> f64,
    grad: &dyn Fn(&[f64]) -> Graded,
    constraints: &dyn Fn(&[f64]) -> Convex,
    feasible: &dyn Fn(&[f64]) -> bool,
    s: &ScpSettings,
    budget: usize,
    target: f64,
) -> ScpResult {
    let n = x0.len();
    let mut statuses = BTreeMap::new();
    let mut x = x0;
    let (mut v, mut g) = grad(&x);
    let mut evaluations = n + 1;
    let mut first_hit = (v > target).then_some(evaluations);
    let mut radius = s.radius;
    let mut cut = false;
    for _ in 0..s.steps {
        if first_hit.is_some() || evaluations + n + 2 > budget || radius < s.min_radius {
            break;
        }
        if crate::interrupt::requested() || s.deadline.is_some_and(|d| std::time::Instant::now() > d) {
            cut = true;
            break;
        }
        let gn = g.iter().map(|a| a * a).sum::<f64>().sqrt();
        if !(gn.is_finite() && gn > 0.0) {
            break;
        }
        let (step, status) = subproblem(&g, &constraints(&x), radius);
        *statuses.entry(format!("{status:?}")).or_insert(0) += 1;
        let Some(d) = step else {
            radius *= 0.5;
            continue;
        };
        let xn: Vec<f64> = x.iter().zip(&d).map(|(a, b)| a + b).collect();
        if !feasible(&xn) {
            radius *= 0.5;
            continue;
        }
        let vn = value(&xn);
        evaluations += 1;
        if vn.is_finite() && vn > v {
            x = xn;
            let (v2, g2) = grad(&x);
            evaluations += n;
            v = v2;
            g = g2;
            radius = (radius * 1.5).min(10.0 * s.radius);
            if v > target {
                first_hit = Some(evaluations);
            }
        } else {
            radius *= 0.5;
        }
    }
    ScpResult { x, value: v, evaluations, statuses, first_hit, cut }
}
