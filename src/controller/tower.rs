//! What the exact and the paper-literal controllers share: the backstepping quantities
//! up to a level ([`Tower`]), step 1 of the design (eqs. (10), (15)), the directional
//! derivative of a lower level by a dual-number evaluation one level up (`jvp`), the
//! compressed products over colour classes, and the assembly of α_ρ from its terms.

use crate::graph::Coloring;
use crate::model::Dynamics;
use crate::point::Point;
use crate::scalar::{v2, Multi, Scalar, LANES, P2};
use crate::system::System;
use std::any::Any;

use super::structure::Structure;

/// The backstepping quantities up to level ρ at one state.
#[derive(Debug, Clone)]
pub struct Tower<D> {
    /// α_1 … α_ρ (index k−1), each per agent.
    pub alpha: Vec<Vec<P2<D>>>,
    /// e_1 = g, e_k = z_k for k = 2..ρ (index k−1).
    pub e: Vec<Vec<P2<D>>>,
    /// τ_ρ, flattened per agent.
    pub tau: Vec<D>,
    /// β_ρ = Σ_{k=2}^{ρ} B_{k−1}ᵀ z_k, flattened per agent (zero where α is Θ̂-free).
    pub beta: Vec<D>,
}

impl<D: Scalar> Tower<D> {
    /// Split a tower computed one level up into its real parts and the ε part of its top α.
    pub(crate) fn split(t: Tower<D::Lift>) -> (Tower<D>, Vec<P2<D>>) {
        let sp = |v: &P2<D::Lift>| {
            let (a, da) = D::split(v[0]);
            let (b, db) = D::split(v[1]);
            ([a, b], [da, db])
        };
        let re_vec = |v: &[P2<D::Lift>]| v.iter().map(|x| sp(x).0).collect::<Vec<_>>();
        let eps = t.alpha.last().map(|a| a.iter().map(|x| sp(x).1).collect()).unwrap_or_default();
        // room for the level the caller pushes next
        let levels = |v: &[Vec<P2<D::Lift>>]| {
            let mut out = Vec::with_capacity(v.len() + 1);
            out.extend(v.iter().map(|a| re_vec(a)));
            out
        };
        let tower = Tower {
            alpha: levels(&t.alpha),
            e: levels(&t.e),
            tau: t.tau.iter().map(|&x| D::split(x).0).collect(),
            beta: t.beta.iter().map(|&x| D::split(x).0).collect(),
        };
        (tower, eps)
    }

    /// The ε part of the top α of a tower computed one level up, and nothing else of it
    /// (what a directional derivative keeps).
    pub(crate) fn top_eps(t: Tower<D::Lift>) -> Vec<P2<D>> {
        let eps = |v: &P2<D::Lift>| [D::split(v[0]).1, D::split(v[1]).1];
        t.alpha.last().map(|a| a.iter().map(eps).collect()).unwrap_or_default()
    }

    /// The tower one level higher: α_ρ, z_ρ, τ_ρ and β_ρ appended to this one.
    pub(crate) fn push(mut self, alpha: Vec<P2<D>>, z: Vec<P2<D>>, tau: Vec<D>, beta: Vec<D>) -> Tower<D> {
        self.alpha.push(alpha);
        self.e.push(z);
        self.tau = tau;
        self.beta = beta;
        self
    }
}

/// A recursion that computes the tower of one control law over any scalar; the products
/// of a level are derivatives of the level below taken through it.
pub(crate) trait Recursion {
    /// The tower up to level ρ at `pt`.
    fn tower<M: Dynamics, D: Scalar>(&self, sys: &System<M>, st: &Structure, pt: &Point<D>, rho: usize) -> Tower<D>;
}

/// Dα_ρ(pt)·dir: the directional derivative of α_ρ at `pt` along `dir`.
pub(crate) fn jvp<R: Recursion, M: Dynamics, D: Scalar>(
    law: &R,
    sys: &System<M>,
    st: &Structure,
    pt: &Point<D>,
    dir: &Point<D>,
    rho: usize,
) -> Vec<P2<D>> {
    Tower::<D>::top_eps(law.tower::<M, D::Lift>(sys, st, &pt.seed(dir), rho))
}

/// The tower at level 1 (step 1) when `rho` is 1, else None; the recursions of every law
/// start here.
///
/// # Panics
/// When `D::LEVEL + ρ − 1` exceeds the nesting levels compiled in
/// ([`crate::scalar::MAX_LEVEL`]): a scenario of order above [`crate::scalar::MAX_ORDER`]
/// is refused before this is reached.
pub(crate) fn first_level<M: Dynamics, D: Scalar>(
    sys: &System<M>,
    st: &Structure,
    pt: &Point<D>,
    rho: usize,
) -> Option<Tower<D>> {
    assert!(D::LEVEL + rho - 1 <= crate::scalar::MAX_LEVEL, "order too high for the nesting levels compiled in");
    (rho == 1).then(|| step1(sys, st, pt))
}

/// Step 1 of the design: e_1 = g, α_1 = G_1⁻¹(−Φ_1 Θ̂ + 1⊗y_1 − K_1 g), τ_1 = Φ_1ᵀ g.
pub(crate) fn step1<M: Dynamics, D: Scalar>(sys: &System<M>, st: &Structure, pt: &Point<D>) -> Tower<D> {
    let (n, p) = (sys.n, sys.p());
    let l = sys.layout();
    let y0 = sys.region.centre(pt.t);
    let y1 = sys.region.derivative(pt.t, 1);
    let g = crate::field::gradient(sys, &st.inter, &pt.x, y0);
    let mut alpha = Vec::with_capacity(n);
    let mut tau = vec![D::zero(); n * p];
    // Φ_1's columns once per agent for both Φ_1 Θ̂ and Φ_1ᵀ g; nothing when Φ_1 ≡ 0
    let phi1 = !sys.model.phi_vanishes(1);
    let mut cols = vec![v2::zero(); p];
    for i in 0..n {
        let qb = sys.qbar(&pt.x, i, 1);
        let mut rhs = v2::sub(y1, v2::scale(D::c(sys.kappa(i, 1)), g[i]));
        if phi1 {
            sys.model.phi(1, qb, &mut cols);
            let th = &pt.th[l.theta_range(i)];
            for ((c, &t), o) in cols.iter().zip(th).zip(&mut tau[l.theta_range(i)]) {
                rhs = v2::sub(rhs, v2::scale(t, *c));
                *o += v2::dot(*c, g[i]);
            }
        }
        alpha.push(sys.model.gain_solve(1, qb, rhs));
    }
    Tower { alpha: vec![alpha], e: vec![g], tau, beta: vec![D::zero(); n * p] }
}

/// z_ρ = X_ρ − α_{ρ−1}.
pub(crate) fn z_of<M: Dynamics, D: Scalar>(sys: &System<M>, pt: &Point<D>, a_prev: &[P2<D>], rho: usize) -> Vec<P2<D>> {
    let l = sys.layout();
    (0..sys.n).map(|i| v2::sub(pt.x[l.q(i, rho)], a_prev[i])).collect()
}

/// The compressed products A_kᵀ-style over Φ's columns: for each colour class c and
/// parameter l, the direction (Φ_{a,k} e_l)_{a ∈ class, k < ρ}, its product through α_{ρ−1},
/// handed to `take(c, l, jv)`; a direction that vanishes (Φ_k e_l ≡ 0 on the class) is
/// skipped.
pub(crate) fn phi_column_products<R: Recursion, M: Dynamics, D: Scalar>(
    law: &R,
    sys: &System<M>,
    st: &Structure,
    pt: &Point<D>,
    col: &Coloring,
    rho: usize,
    mut take: impl FnMut(usize, usize, &[P2<D>]),
) {
    // at a point (f64), the products go [`LANES`] at a time through one evaluation in
    // `Multi`, bit for bit the same as one `Dual<f64>` evaluation each; α_{ρ−1} needs
    // nesting levels up to ρ − 1 over `Multi`, which has MULTI_LEVEL of them
    let in_lanes = (pt as &dyn Any).downcast_ref::<Point<f64>>().filter(|_| rho - 1 <= crate::scalar::MULTI_LEVEL);
    if let Some(p64) = in_lanes {
        return column_products_in_lanes(law, sys, st, p64, col, rho, |c, par, jv| {
            let jv = (jv as &dyn Any).downcast_ref::<Vec<P2<D>>>().expect("the scalar is f64");
            take(c, par, jv)
        });
    }
    let l = sys.layout();
    // one direction, its class's entries written before each product and cleared after
    let mut d = Point::zeros(l);
    for (c, class) in col.classes.iter().enumerate() {
        let phis = class_columns(sys, pt, class, rho);
        for par in (0..l.p).filter(|&par| !vanishes(&phis, par)) {
            for (at, cs) in class_entries(sys, class, rho).zip(&phis) {
                d.x[at] = cs[par];
            }
            let jv = jvp(law, sys, st, pt, &d, rho - 1);
            take(c, par, &jv);
            for at in class_entries(sys, class, rho) {
                d.x[at] = v2::zero();
            }
        }
    }
}

/// Φ_k's columns at each agent of a colour class for k < ρ, in the order of
/// [`class_entries`]: the class's seed direction of parameter l holds column l of each.
fn class_columns<M: Dynamics, D: Scalar>(
    sys: &System<M>,
    pt: &Point<D>,
    class: &[usize],
    rho: usize,
) -> Vec<Vec<P2<D>>> {
    let mut cols = vec![v2::zero(); sys.p()];
    let mut out = Vec::with_capacity(class.len() * (rho - 1));
    for &i in class {
        for k in 1..rho {
            sys.model.phi(k, sys.qbar(&pt.x, i, k), &mut cols);
            out.push(cols.clone());
        }
    }
    out
}

/// Where a class's seed direction is written: q_{i,k} for each agent i of the class, k < ρ.
fn class_entries<'a, M: Dynamics>(sys: &System<M>, class: &'a [usize], rho: usize) -> impl Iterator<Item = usize> + 'a {
    let l = sys.layout();
    class.iter().flat_map(move |&i| (1..rho).map(move |k| l.q(i, k)))
}

/// Φ_k e_l ≡ 0 on the class for every k < ρ (e.g. a parameter entering only higher
/// orders): the product vanishes and is skipped.
fn vanishes<D: Scalar>(phis: &[Vec<P2<D>>], par: usize) -> bool {
    phis.iter().all(|cs| cs[par][0].is_exact_zero() && cs[par][1].is_exact_zero())
}

/// [`phi_column_products`] at a point: the same directions in the same order, each a lane
/// of a [`Multi`] evaluation of α_{ρ−1}, [`LANES`] per evaluation.
fn column_products_in_lanes<R: Recursion, M: Dynamics>(
    law: &R,
    sys: &System<M>,
    st: &Structure,
    pt: &Point<f64>,
    col: &Coloring,
    rho: usize,
    mut take: impl FnMut(usize, usize, &Vec<P2<f64>>),
) {
    let l = sys.layout();
    let lift = |p: &Point<f64>| Point {
        t: Multi::from_re(p.t),
        x: p.x.iter().map(|q| [Multi::from_re(q[0]), Multi::from_re(q[1])]).collect(),
        th: p.th.iter().map(|&a| Multi::from_re(a)).collect(),
    };
    let mut lanes: Point<Multi> = lift(pt);
    let mut pending: Vec<(usize, usize)> = Vec::with_capacity(LANES);
    let mut flush = |lanes: &mut Point<Multi>, pending: &mut Vec<(usize, usize)>| {
        if pending.is_empty() {
            return;
        }
        let t = law.tower::<M, Multi>(sys, st, lanes, rho - 1);
        let top = t.alpha.last().expect("a tower has a level");
        for (k, &(c, par)) in pending.iter().enumerate() {
            let jv: Vec<P2<f64>> = top.iter().map(|a| [a[0].eps[k], a[1].eps[k]]).collect();
            take(c, par, &jv);
        }
        pending.clear();
        *lanes = lift(pt);
    };
    for (c, class) in col.classes.iter().enumerate() {
        let phis = class_columns(sys, pt, class, rho);
        for par in (0..l.p).filter(|&par| !vanishes(&phis, par)) {
            let lane = pending.len();
            for (at, cs) in class_entries(sys, class, rho).zip(&phis) {
                lanes.x[at][0].eps[lane] = cs[par][0];
                lanes.x[at][1].eps[lane] = cs[par][1];
            }
            pending.push((c, par));
            if pending.len() == LANES {
                flush(&mut lanes, &mut pending);
            }
        }
    }
    flush(&mut lanes, &mut pending);
}

/// The products along unit Θ̂-directions: for each colour class c and parameter l, the
/// direction e_l on every agent of the class, its product through α_{ρ−1}, handed to
/// `take(c, l, jv)`.
pub(crate) fn theta_unit_products<R: Recursion, M: Dynamics, D: Scalar>(
    law: &R,
    sys: &System<M>,
    st: &Structure,
    pt: &Point<D>,
    classes: &[Vec<usize>],
    c: usize,
    rho: usize,
    mut take: impl FnMut(usize, &[P2<D>]),
) {
    let l = sys.layout();
    let mut d = Point::zeros(l);
    for par in 0..l.p {
        for &i in &classes[c] {
            d.th[l.theta(i, par)] = D::one();
        }
        let jv = jvp(law, sys, st, pt, &d, rho - 1);
        take(par, &jv);
        for &i in &classes[c] {
            d.th[l.theta(i, par)] = D::zero();
        }
    }
}

/// α_ρ from its terms: G_ρ α_ρ = −K_ρ z_ρ − G_{ρ−1}ᵀ e_{ρ−1} − Φ_ρ θ + (a + b), with the
/// coupling term −G_{ρ−1}ᵀ e_{ρ−1} left out when `coupling` is false (a planted bug).
pub(crate) fn assemble_alpha<M: Dynamics, D: Scalar>(
    sys: &System<M>,
    pt: &Point<D>,
    rho: usize,
    z: &[P2<D>],
    e_prev: &[P2<D>],
    theta: &[D],
    a: &[P2<D>],
    b: &[P2<D>],
    coupling: bool,
) -> Vec<P2<D>> {
    let l = sys.layout();
    (0..sys.n)
        .map(|i| {
            let qb = sys.qbar(&pt.x, i, rho);
            let mut rhs = v2::scale(D::c(-sys.kappa(i, rho)), z[i]);
            if coupling {
                rhs = v2::sub(rhs, sys.model.gain_tr_mul(rho - 1, sys.qbar(&pt.x, i, rho - 1), e_prev[i]));
            }
            rhs = v2::sub(rhs, sys.model.phi_mul(rho, qb, &theta[l.theta_range(i)]));
            rhs = v2::add(rhs, v2::add(a[i], b[i]));
            sys.model.gain_solve(rho, qb, rhs)
        })
        .collect()
}

/// The products through α_1 in closed form, exact for every model. α_1 = G_1⁻¹ s with
/// s_i = −Φ_{1,i} θ̂_i + y_1 − K_1 g_i (eq. (10)) is affine in Θ̂ and reaches other agents
/// only through g = ∇U, whose Jacobian ∇²U is symmetric. Level 2 therefore needs no
/// colouring and no seed per colour:
/// - B_1 = ∂α_1/∂Θ̂ is block-diagonal, B_{1,i} = −G_{1,i}⁻¹ Φ_{1,i} ([`b1_mul`], [`b1_tr_mul`]);
/// - (∂α_1/∂X_1)ᵀ z is one directional derivative of g plus a per-agent gradient
///   ([`alpha1_vjp`]).
pub(crate) mod level1 {
    use super::*;

    /// B_1 v = (−G_{1,i}⁻¹ Φ_{1,i} v_i)_i for a stacked parameter vector v.
    pub(crate) fn b1_mul<M: Dynamics, D: Scalar>(sys: &System<M>, pt: &Point<D>, v: &[D]) -> Vec<P2<D>> {
        let l = sys.layout();
        (0..sys.n)
            .map(|i| {
                let qb = sys.qbar(&pt.x, i, 1);
                let f = sys.model.phi_mul(1, qb, &v[l.theta_range(i)]);
                sys.model.gain_solve(1, qb, v2::scale(-D::one(), f))
            })
            .collect()
    }

    /// out += B_1ᵀ z = (−Φ_{1,i}ᵀ G_{1,i}⁻ᵀ z_i)_i.
    pub(crate) fn b1_tr_mul<M: Dynamics, D: Scalar>(sys: &System<M>, pt: &Point<D>, z: &[P2<D>], out: &mut [D]) {
        let l = sys.layout();
        for i in 0..sys.n {
            let qb = sys.qbar(&pt.x, i, 1);
            let v = sys.model.gain_tr_solve(1, qb, z[i]);
            sys.model.phi_tr_mul(1, qb, v2::scale(-D::one(), v), &mut out[l.theta_range(i)]);
        }
    }

    /// r = (∂α_1/∂X_1)ᵀ z, r_i = Σ_j (∂α_{1,j}/∂q_i)ᵀ z_j, given g at `pt`.
    ///
    /// With v_j = G_{1,j}⁻ᵀ z_j, the part through g is −K_1 Σ_j (∂g_j/∂q_i)ᵀ v_j =
    /// −K_1 (∇²U v)_i by the symmetry of ∇²U: one directional derivative of g along v. The
    /// rest is agent i's own: the gradient in q_i of z_iᵀ G_{1,i}(q_i)⁻¹ (−Φ_{1,i}(q_i) θ̂_i +
    /// y_1 − K_1 g_i) with g_i held fixed, two directional derivatives of the model.
    pub(crate) fn alpha1_vjp<M: Dynamics, D: Scalar>(
        sys: &System<M>,
        st: &Structure,
        pt: &Point<D>,
        g: &[P2<D>],
        z: &[P2<D>],
    ) -> Vec<P2<D>> {
        let l = sys.layout();
        // ∇²U is symmetric: Σ_i (∂g_i/∂X)ᵀ κ_i G_1⁻ᵀ z_i = ∇²U w with w_i = κ_i G_1⁻ᵀ z_i. A
        // shared κ_1 is factored out of the product (multiplied after it)
        let shared = sys.kappa.is_shared().then(|| sys.kappa(0, 1));
        let lift = |a: D| D::seed(a, D::zero());
        let lift2 = |a: P2<D>| [lift(a[0]), lift(a[1])];
        let eps = |a: D::Lift| D::split(a).1;
        // ∇²U v by one dual evaluation of g along the positions' direction v
        let mut x: Vec<P2<D::Lift>> = pt.x.iter().map(|&q| lift2(q)).collect();
        for i in 0..sys.n {
            let qb = sys.qbar(&pt.x, i, 1);
            let mut v = sys.model.gain_tr_solve(1, qb, z[i]);
            if shared.is_none() {
                v = v2::scale(D::c(sys.kappa(i, 1)), v);
            }
            let q = pt.x[l.pos(i)];
            x[l.pos(i)] = [D::seed(q[0], v[0]), D::seed(q[1], v[1])];
        }
        let y0 = lift2(sys.region.centre(pt.t));
        let hv = crate::field::gradient(sys, &st.inter, &x, y0);
        let y1 = lift2(sys.region.derivative(pt.t, 1));
        let th_all: Vec<D::Lift> = pt.th.iter().map(|&a| lift(a)).collect();
        (0..sys.n)
            .map(|i| {
                let hvi = [eps(hv[i][0]), eps(hv[i][1])];
                let mut r = v2::scale(D::c(-shared.unwrap_or(1.0)), hvi);
                let q = pt.x[l.pos(i)];
                let th = &th_all[l.theta_range(i)];
                let gi = v2::scale(D::Lift::c(sys.kappa(i, 1)), lift2(g[i]));
                for (c, rc) in r.iter_mut().enumerate() {
                    let mut dq = [D::zero(), D::zero()];
                    dq[c] = D::one();
                    let qb = [[D::seed(q[0], dq[0]), D::seed(q[1], dq[1])]];
                    let s = v2::sub(v2::sub(y1, gi), sys.model.phi_mul(1, &qb, th));
                    let a = sys.model.gain_solve(1, &qb, s);
                    *rc += eps(a[0]) * z[i][0] + eps(a[1]) * z[i][1];
                }
                r
            })
            .collect()
    }
}
