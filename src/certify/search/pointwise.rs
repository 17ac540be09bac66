//! The pointwise claims — pair cancellation (20)–(21), the Lyapunov identity (17) and
//! V̇_m ≤ 0 — as functions of a state: each returns a violation (> threshold means
//! falsified) over any scalar, so that SCP can take exact gradients ([`run_scp`], within
//! the spec's domain); [`recheck_v_dot`] is the independent re-check by finite
//! differences of V_m with dense Jacobians.

use super::sampling;
use super::scp;
use crate::certify::property::Property;
use crate::certify::spec::PropertySpec;
use crate::error::Result;
use crate::lyapunov;
use crate::model::Dynamics;
use crate::point::Point;
use crate::scalar::{abs, v2, Scalar};
use crate::system::{JacobianMode, System};

/// Which pointwise claim.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pointwise {
    /// |V̇ − V̇_claimed| / scale
    Identity,
    /// V̇ / scale
    Decrease,
    /// |Σ g − Σ ∇P_0| / (1 + Σ|g|)
    Cancellation,
}

impl Pointwise {
    /// The property name.
    pub fn name(&self) -> &'static str {
        self.property().name()
    }
    /// The property.
    pub fn property(&self) -> Property {
        match self {
            Pointwise::Identity => Property::LyapunovIdentity,
            Pointwise::Decrease => Property::LyapunovDecrease,
            Pointwise::Cancellation => Property::PairCancellation,
        }
    }
    /// The spec's field that holds the threshold.
    pub fn tolerance_field(&self) -> &'static str {
        match self {
            Pointwise::Identity => "tolerances.identity",
            Pointwise::Decrease => "tolerances.decrease",
            Pointwise::Cancellation => "tolerances.cancellation",
        }
    }
    /// The threshold of the claim in a spec.
    pub fn threshold(&self, spec: &PropertySpec) -> f64 {
        match self {
            Pointwise::Identity => spec.tolerances.identity,
            Pointwise::Decrease => spec.tolerances.decrease,
            Pointwise::Cancellation => spec.tolerances.cancellation,
        }
    }
    /// Whether gradients pay (the cancellation is exact algebra: sampling only).
    pub fn smooth(&self) -> bool {
        !matches!(self, Pointwise::Cancellation)
    }
}

/// The violation of a claim at a point.
pub fn violation<M: Dynamics, D: Scalar>(sys: &System<M>, claim: Pointwise, pt: &Point<D>) -> D {
    let st = sys.structure(&pt.x);
    match claim {
        Pointwise::Identity => {
            let (vd, cl, sc) = lyapunov::v_dot_parts(sys, &st, pt);
            abs(vd - cl) / sc
        }
        Pointwise::Decrease => {
            let (vd, _, sc) = lyapunov::v_dot_parts(sys, &st, pt);
            vd / sc
        }
        Pointwise::Cancellation => {
            let c = sys.region.centre(pt.t);
            let g = crate::field::gradient(sys, &st.inter, &pt.x, c);
            let l = sys.layout();
            let mut s = v2::zero::<D>();
            let mut scale = D::one();
            for i in 0..sys.n {
                let t = sys.pot.target_grad(i, v2::sub(pt.x[l.pos(i)], c));
                s = v2::add(s, v2::sub(g[i], t));
                scale += abs(g[i][0]) + abs(g[i][1]);
            }
            (abs(s[0]) + abs(s[1])) / scale
        }
    }
}

/// Value and exact gradient (forward mode, one dual evaluation per coordinate).
pub fn value_and_gradient<M: Dynamics>(sys: &System<M>, claim: Pointwise, x: &[f64]) -> (f64, Vec<f64>) {
    let mut g = vec![0.0; x.len()];
    let mut v = f64::NAN;
    for j in 0..x.len() {
        let xd: Vec<crate::scalar::L1> =
            x.iter().enumerate().map(|(k, &a)| f64::seed(a, if k == j { 1.0 } else { 0.0 })).collect();
        let (re, eps) = f64::split(violation(sys, claim, &Point::from_decision(sys.layout(), &xd)));
        v = re;
        g[j] = eps;
    }
    (v, g)
}

/// The independent re-check of a V̇ claim: V̇ by Richardson-extrapolated central finite
/// differences of V_m along the true field, with dense Jacobian products (no colouring,
/// no AD of V_m), against (17). Returns (violation, its error bound).
pub fn recheck_v_dot<M: Dynamics + Clone>(sys: &System<M>, claim: Pointwise, pt: &Point<f64>) -> (f64, f64) {
    let mut dense = sys.clone();
    dense.jacobian = JacobianMode::Dense;
    let st = dense.structure(&pt.x);
    let c = crate::controller::control(&dense, &st, pt);
    let field = lyapunov::closed_loop_field(&dense, pt, &c);
    let terms = lyapunov::claimed_terms(&dense, &c);
    let claimed = -terms.iter().sum::<f64>();
    let scale = 1.0 + terms.iter().sum::<f64>();
    let norm =
        field.x.iter().map(|q| q[0].abs() + q[1].abs()).chain(field.th.iter().map(|a| a.abs())).fold(1.0, f64::max);
    let at = |s: f64| {
        let q = Point {
            t: pt.t + s,
            x: pt.x.iter().zip(&field.x).map(|(a, b)| [a[0] + s * b[0], a[1] + s * b[1]]).collect(),
            th: pt.th.iter().zip(&field.th).map(|(a, b)| a + s * b).collect(),
        };
        lyapunov::lyapunov(&dense, &st, &q)
    };
    let h = 1e-4 / norm;
    let (vp, vm, vp2, vm2) = (at(h), at(-h), at(h / 2.0), at(-h / 2.0));
    let (d1, d2) = ((vp - vm) / (2.0 * h), (vp2 - vm2) / (h));
    let rich = (4.0 * d2 - d1) / 3.0;
    // error bound: the truncation estimate |d2 − d1|, the rounding of the differences (each
    // V_m taken as accurate to 1e-12 of the largest |V_m|: then rich errs by at most
    // 3·1e-12·|V|/h), and a floor
    let v_max = vp.abs().max(vm.abs()).max(vp2.abs()).max(vm2.abs());
    let err = (d2 - d1).abs() + 3e-12 * v_max / h + 1e-10 * scale;
    let v = match claim {
        Pointwise::Identity => (rich - claimed).abs() / scale,
        Pointwise::Decrease => rich / scale,
        Pointwise::Cancellation => violation(&dense, claim, pt),
    };
    (v, err / scale)
}

/// Refuse a state outside the claim's domain: every pair farther than the spec's ε,
/// neighbours closer than R − ε, and with the paper's potentials at least the switching
/// margin from the switching surfaces (where they are smooth enough for (17)).
pub fn in_domain<M: Dynamics>(sys: &System<M>, spec: &PropertySpec, pt: &Point<f64>) -> Result<()> {
    let eps = spec.domain.eps;
    if !sampling::admissible(sys, &pt.x, eps) {
        return Err(crate::error::CorralError::invalid(
            "state.q",
            "the positions",
            format!("are not admissible: some pair is within ε = {eps} m of another agent, or a neighbour pair within ε of R"),
        ));
    }
    if !margin_ok(sys, spec, pt) {
        return Err(crate::error::CorralError::invalid(
            "state.q",
            format!("{:.3e} m from a switching surface", sampling::distance_to_switching(sys, pt)),
            format!(
                "must be at least domain.switching_margin = {} m from the switching surfaces with the paper's potentials",
                spec.domain.switching_margin
            ),
        ));
    }
    Ok(())
}

/// A draw of the pointwise claims' domain: [`sampling::draw`], kept the spec's switching
/// margin from the switching surfaces with the paper's potentials (the agents of a draw
/// that comes too close have their jitter drawn again: [`sampling::draw_away`]); None when
/// no admissible state far enough came of it.
pub fn draw_in_domain<M: Dynamics>(
    sys: &System<M>,
    spec: &PropertySpec,
    initial: &Point<f64>,
    rng: &mut sampling::SplitMix,
) -> Option<Point<f64>> {
    let smooth = matches!(sys.pot.shape, crate::potential::Shape::Smooth { .. });
    let margin = (!smooth).then_some(spec.domain.switching_margin);
    sampling::draw_away(sys, initial, &spec.domain, margin, rng).filter(|pt| margin_ok(sys, spec, pt))
}

/// Whether a state is far enough from the switching surfaces for the smooth claims: always
/// with the smooth potentials, else beyond the spec's `domain.switching_margin`.
pub fn margin_ok<M: Dynamics>(sys: &System<M>, spec: &PropertySpec, pt: &Point<f64>) -> bool {
    matches!(sys.pot.shape, crate::potential::Shape::Smooth { .. })
        || sampling::distance_to_switching(sys, pt) > spec.domain.switching_margin
}

/// SCP on a pointwise claim from x0, within the spec's domain: the box, the pair cones and
/// linearisations, the switching-surface margin and sides.
pub fn run_scp<M: Dynamics>(
    sys: &System<M>,
    spec: &PropertySpec,
    claim: Pointwise,
    x0: Vec<f64>,
    settings: &scp::ScpSettings,
    budget: usize,
    threshold: f64,
) -> scp::ScpResult {
    let eps = spec.domain.eps;
    let layout = sys.layout();
    let value = |x: &[f64]| violation(sys, claim, &Point::from_decision(layout, x));
    let grad = |x: &[f64]| value_and_gradient(sys, claim, x);
    let cons = |x: &[f64]| domain_constraints(sys, spec, x);
    let feas = |x: &[f64]| {
        let pt = Point::from_decision(layout, x);
        in_box(sys, spec, &x0, x)
            && sampling::admissible(sys, &pt.x, eps)
            && margin_ok(sys, spec, &pt)
            && same_sides(sys, &x0, x)
    };
    scp::maximise(x0.clone(), &value, &grad, &cons, &feas, settings, budget, threshold)
}

/// Whether every agent stays on its side of ∂Ω and of r for every pair (the switching
/// surfaces are not crossed by an SCP step: across them the gradient means nothing).
fn same_sides<M: Dynamics>(sys: &System<M>, x0: &[f64], x: &[f64]) -> bool {
    let l = sys.layout();
    let (a, b) = (Point::from_decision(l, x0), Point::from_decision(l, x));
    let side = |p: &Point<f64>, i: usize, j: Option<usize>| {
        let q = p.x[l.pos(i)];
        let (c, rho) = match j {
            Some(j) => (p.x[l.pos(j)], sys.pot.r),
            None => (sys.region.centre(p.t), sys.pot.r0),
        };
        crate::geometry::dist(q, c) < rho
    };
    (0..sys.n).all(|i| {
        side(&a, i, None) == side(&b, i, None) && (i + 1..sys.n).all(|j| side(&a, i, Some(j)) == side(&b, i, Some(j)))
    })
}

/// The box of the search around its start: t in t_range, positions within the jitter and
/// offset of where they started, higher states and estimates within their ranges.
fn box_bounds<M: Dynamics>(sys: &System<M>, spec: &PropertySpec, x0: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let d = &spec.domain;
    let layout = sys.layout();
    let mut lo = vec![0.0; x0.len()];
    let mut hi = vec![0.0; x0.len()];
    lo[0] = d.t_range[0];
    hi[0] = d.t_range[1];
    for i in 0..layout.n {
        for k in 1..=layout.m {
            for c in 0..2 {
                let j = layout.decision_q(i, k, c);
                let (l, h) = if k == 1 {
                    (x0[j] - 2.0 * d.jitter - 1.0, x0[j] + 2.0 * d.jitter + 1.0)
                } else {
                    (-d.higher, d.higher)
                };
                lo[j] = l;
                hi[j] = h;
            }
        }
    }
    for (l, th) in sys.theta.iter().enumerate() {
        lo[layout.decision_theta(l)] = th - d.estimate;
        hi[layout.decision_theta(l)] = th + d.estimate;
    }
    (lo, hi)
}

fn in_box<M: Dynamics>(sys: &System<M>, spec: &PropertySpec, x0: &[f64], x: &[f64]) -> bool {
    let (lo, hi) = box_bounds(sys, spec, x0);
    x.iter().zip(lo.iter().zip(&hi)).all(|(v, (l, h))| *v >= *l - 1e-12 && *v <= *h + 1e-12)
}

/// The convex subproblem's constraints at x: the box, neighbour pairs closer than R − ε
/// as second-order cones, all pairs farther than ε linearised.
fn domain_constraints<M: Dynamics>(sys: &System<M>, spec: &PropertySpec, x: &[f64]) -> scp::Convex {
    let mut c = scp::Convex::default();
    let (lo, hi) = box_bounds(sys, spec, x);
    for j in 0..x.len() {
        c.bound(j, lo[j] - x[j], hi[j] - x[j]);
    }
    let layout = sys.layout();
    let idx = |i: usize, comp: usize| layout.decision_q(i, 1, comp);
    let eps = spec.domain.eps;
    for i in 0..sys.n {
        for j in (i + 1)..sys.n {
            let d = [x[idx(i, 0)] - x[idx(j, 0)], x[idx(i, 1)] - x[idx(j, 1)]];
            if sys.is_neighbor(i, j) {
                // ‖q̃ + δ_i − δ_j‖ ≤ R − ε
                let rows = (0..2).map(|comp| vec![(idx(i, comp), 1.0), (idx(j, comp), -1.0)]).collect();
                c.soc.push((sys.pot.big_r - eps, rows, d.to_vec()));
            }
            // n̂ᵀ(q̃ + δ_i − δ_j) ≥ ε, n̂ = q̃/|q̃|
            let nrm = (d[0] * d[0] + d[1] * d[1]).sqrt().max(1e-12);
            let nh = [d[0] / nrm, d[1] / nrm];
            c.linear.push((
                vec![(idx(i, 0), -nh[0]), (idx(i, 1), -nh[1]), (idx(j, 0), nh[0]), (idx(j, 1), nh[1])],
                nrm - eps,
            ));
        }
    }
    c
}
