//! An independent, naive implementation of the exact controller for m ≤ 3, typed from the
//! design of docs/maths.md §3 with dense Jacobians formed explicitly, and checked against
//! corral's tower (`corral::controller::control`) on sampled states of both models.
//!
//! What it shares with corral: the model (Φ_k, G_k, through `Dynamics`), the region's
//! centre y_0 and its derivatives, the interaction structure (which pairs are collision
//! pairs and which are G's edges, `Interactions`), the scenario's gains and ranges, and the
//! dual numbers (`Scalar`, num-dual). It has its own U — φ, the switches and the
//! logarithms of (5), (7), (8) typed here ([`naive_u`]) — and its own gradient g, taken by
//! one dual seed per coordinate of its own U ([`naive_gradient`]), not corral's
//! `field::gradient`. Every quantity of the design is a dense matrix or vector over the
//! stacked variables
//!
//!     v = (X_1, …, X_m, Θ̂, y_0, …, y_m)      (2Nm + Np + 2(m+1) coordinates),
//!
//! and every Jacobian A_k = ∂α_{ρ−1}/∂X_k, B_l = ∂α_l/∂Θ̂, C_j = ∂α_{ρ−1}/∂y_j is formed
//! column by column, one dual-number seed per coordinate of v (so α_ρ at scalar D calls
//! α_{ρ−1} at the dual type over D once per column). The tower instead takes compressed
//! directional derivatives of the same recursion; agreement to rounding says that both
//! compute the formulas of §3, not merely that the tower is consistent with itself.

use crate::common;

use corral::model::Dynamics;
use corral::point::Point;
use corral::scalar::Scalar;
use corral::system::{Interactions, System};

type P2<D> = [D; 2];

/// φ of docs/maths.md (6): s² for the paper's shape, s^{m+1}/(1 + s)^{m−1} for the smooth one.
fn naive_phi<D: Scalar>(shape: corral::potential::Shape, s: D) -> D {
    match shape {
        corral::potential::Shape::Paper => s * s,
        corral::potential::Shape::Smooth { m } => s.powi(m as i32 + 1) / (s + D::one()).powi(m as i32 - 1),
    }
}

/// U = Σ_i P_{i,0} + Σ_{i≠j collision pairs} P_{i,j} + Σ_{i≠j in G} Q_{i,j} at positions
/// `pos`, typed from (5), (7), (8): P_{i,0} = (C_i/2) φ(|q_i − y_0|² − r_0²) outside Ω and 0
/// inside; P_{i,j} = (C_ij/2) φ(ln(r²/|q̃_ij|²)) closer than r and 0 beyond; Q_{i,j} =
/// (C'_ij/2) ln(R²/(R² − |q̃_ij|²)). Each unordered pair of `inter` stands for both orders.
fn naive_u<M: Dynamics, D: Scalar>(sys: &System<M>, inter: &Interactions, pos: &[P2<D>], y0: P2<D>) -> D {
    let pot = &sys.pot;
    let sq = |a: P2<D>, b: P2<D>| (a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]);
    let mut u = D::zero();
    for (i, &q) in pos.iter().enumerate() {
        let f = sq(q, y0) - D::c(pot.r0 * pot.r0);
        if f.val() > 0.0 {
            u += naive_phi(pot.shape, f) * D::c(0.5 * pot.c_target.of(i)[0]);
        }
    }
    for &(i, j) in &inter.collision {
        let d2 = sq(pos[i], pos[j]);
        if d2.val() < pot.r * pot.r {
            let s = (D::c(pot.r * pot.r) / d2).ln();
            u += naive_phi(pot.shape, s) * D::c(pot.c_collision.of(i, j));
        }
    }
    for &(i, j) in &inter.barrier {
        let big = D::c(pot.big_r * pot.big_r);
        u += (big / (big - sq(pos[i], pos[j]))).ln() * D::c(pot.c_barrier.of(i, j));
    }
    u
}

/// g = ∇U over the stacked positions (2N numbers), one dual seed per coordinate of
/// [`naive_u`].
fn naive_gradient<M: Dynamics, D: Scalar>(sys: &System<M>, inter: &Interactions, pos: &[P2<D>], y0: P2<D>) -> Vec<D> {
    let y0 = [D::seed(y0[0], D::zero()), D::seed(y0[1], D::zero())];
    (0..2 * pos.len())
        .map(|k| {
            let lifted: Vec<P2<D::Lift>> = pos
                .iter()
                .enumerate()
                .map(|(i, q)| {
                    let e = |c: usize| if k == 2 * i + c { D::one() } else { D::zero() };
                    [D::seed(q[0], e(0)), D::seed(q[1], e(1))]
                })
                .collect();
            D::split(naive_u(sys, inter, &lifted, y0)).1
        })
        .collect()
}

#[test]
fn the_naive_gradient_is_corral_s_gradient() {
    for (s, label) in [(common::paper(), "paper"), (common::shipped("paper", None, Some("smooth"), None), "smooth")] {
        let sys = &s.system;
        let x = &s.initial.x;
        let inter = sys.interactions(x);
        let m = sys.m();
        for shift in [0.0, 0.37, -1.1] {
            let pos: Vec<P2<f64>> = (0..sys.n).map(|i| [x[i * m][0] + shift, x[i * m][1] - 0.5 * shift]).collect();
            let mut full = x.clone();
            for i in 0..sys.n {
                full[i * m] = pos[i];
            }
            let y0 = sys.region.centre(0.0);
            let mine = naive_gradient(sys, &inter, &pos, y0);
            let theirs: Vec<f64> = corral::field::gradient(sys, &inter, &full, y0).into_iter().flatten().collect();
            let scale = theirs.iter().fold(1.0f64, |a, v| a.max(v.abs()));
            for (k, (a, b)) in mine.iter().zip(&theirs).enumerate() {
                assert!((a - b).abs() <= 1e-12 * scale, "{label} shift {shift}: g[{k}] {a} against {b}");
            }
        }
    }
}

/// The largest relative difference allowed between the naive design and the tower: both
/// evaluate the same formulas in floating point, but with their own φ (s^{m+1}/(1+s)^{m−1}
/// here, s²(s/(1+s))^{m−1} in src/potential.rs) and their own order of operations, and the
/// tower's nested derivatives amplify those roundings (1.96e-12 measured on the generated
/// vessel with the smooth potentials): ten times rounding of 1e-12, five orders below the
/// smallest planted error `the_comparison_sees_a_dropped_term` must see (above 1e-6).
const AGREE: f64 = 1e-11;

/// Where each block of v starts.
#[derive(Clone, Copy)]
struct Blocks {
    n: usize,
    m: usize,
    p: usize,
}

impl Blocks {
    /// X_k (k = 1..m), coordinate c of 2N
    fn x(&self, k: usize) -> usize {
        2 * self.n * (k - 1)
    }
    fn theta(&self) -> usize {
        2 * self.n * self.m
    }
    /// y_j (j = 0..m)
    fn y(&self, j: usize) -> usize {
        self.theta() + self.n * self.p + 2 * j
    }
    fn len(&self) -> usize {
        self.y(self.m + 1)
    }
}

/// What step ρ of the design yields.
struct Stage<D> {
    /// α_ρ, 2N
    alpha: Vec<D>,
    /// τ_ρ, Np
    tau: Vec<D>,
    /// e_ρ (g for ρ = 1, z_ρ after), 2N
    e: Vec<D>,
    /// z_2..z_ρ, each 2N
    z: Vec<Vec<D>>,
}

struct Naive<'a, M: Dynamics> {
    sys: &'a System<M>,
    inter: &'a Interactions,
    b: Blocks,
}

/// y = M x for a dense M (rows).
fn mat_vec<D: Scalar>(m: &[Vec<D>], x: &[D]) -> Vec<D> {
    m.iter().map(|row| row.iter().zip(x).fold(D::zero(), |a, (&r, &v)| a + r * v)).collect()
}

/// y = Mᵀ x.
fn mat_t_vec<D: Scalar>(m: &[Vec<D>], x: &[D]) -> Vec<D> {
    let cols = m.first().map_or(0, |r| r.len());
    (0..cols).map(|c| m.iter().zip(x).fold(D::zero(), |a, (row, &v)| a + row[c] * v)).collect()
}

/// A·B for dense matrices.
fn mat_mat<D: Scalar>(a: &[Vec<D>], b: &[Vec<D>]) -> Vec<Vec<D>> {
    let cols = b.first().map_or(0, |r| r.len());
    a.iter()
        .map(|row| (0..cols).map(|c| row.iter().zip(b).fold(D::zero(), |s, (&x, brow)| s + x * brow[c])).collect())
        .collect()
}

/// The columns `from..from + width` of a dense matrix.
fn columns<D: Scalar>(m: &[Vec<D>], from: usize, width: usize) -> Vec<Vec<D>> {
    m.iter().map(|r| r[from..from + width].to_vec()).collect()
}

impl<M: Dynamics> Naive<'_, M> {
    /// q̄_{i,k} read from v.
    fn qbar<D: Scalar>(&self, v: &[D], i: usize, k: usize) -> Vec<P2<D>> {
        (1..=k).map(|kk| [v[self.b.x(kk) + 2 * i], v[self.b.x(kk) + 2 * i + 1]]).collect()
    }

    /// Φ_k stacked: the 2N × Np block-diagonal matrix of the agents' Φ_{i,k}(q̄_{i,k}).
    fn phi<D: Scalar>(&self, v: &[D], k: usize) -> Vec<Vec<D>> {
        let Blocks { n, p, .. } = self.b;
        let mut out = vec![vec![D::zero(); n * p]; 2 * n];
        let mut cols = vec![[D::zero(); 2]; p];
        for i in 0..n {
            self.sys.model.phi(k, &self.qbar(v, i, k), &mut cols);
            for (l, col) in cols.iter().enumerate() {
                out[2 * i][i * p + l] = col[0];
                out[2 * i + 1][i * p + l] = col[1];
            }
        }
        out
    }

    /// G_{i,k}(q̄_{i,k}) of agent i.
    fn gain<D: Scalar>(&self, v: &[D], i: usize, k: usize) -> [[D; 2]; 2] {
        self.sys.model.gain(k, &self.qbar(v, i, k))
    }

    /// Γ x for the stacked Γ = diag(Γ_i).
    fn gamma<D: Scalar>(&self, x: &[D]) -> Vec<D> {
        let p = self.b.p;
        x.chunks(p)
            .enumerate()
            .flat_map(|(i, xi)| {
                let g = self.sys.gamma.of(i);
                (0..p).map(move |a| (0..p).fold(D::zero(), |s, c| s + xi[c] * g[a * p + c])).collect::<Vec<_>>()
            })
            .collect()
    }

    /// The Jacobian of α_ρ(v) with respect to the coordinates `from..from + width` of v: one
    /// seeded evaluation of step ρ at the dual type per column.
    fn jacobian<D: Scalar>(&self, v: &[D], rho: usize, from: usize, width: usize) -> Vec<Vec<D>> {
        let rows = 2 * self.b.n;
        let mut jac = vec![vec![D::zero(); width]; rows];
        for c in 0..width {
            let seeded: Vec<D::Lift> = v
                .iter()
                .enumerate()
                .map(|(k, &x)| D::seed(x, if k == from + c { D::one() } else { D::zero() }))
                .collect();
            let a = self.stage::<D::Lift>(&seeded, rho).alpha;
            for (r, ar) in a.into_iter().enumerate() {
                jac[r][c] = D::split(ar).1;
            }
        }
        jac
    }

    /// Step ρ of the design at v, as docs/maths.md §3 writes it.
    fn stage<D: Scalar>(&self, v: &[D], rho: usize) -> Stage<D> {
        let Blocks { n, p, .. } = self.b;
        let sys = self.sys;
        let y = |j: usize| [v[self.b.y(j)], v[self.b.y(j) + 1]];
        if rho == 1 {
            // e_1 = g, α_1 = G_1⁻¹(−Φ_1 Θ̂ + 1⊗y_1 − K_1 g), τ_1 = Φ_1ᵀ g
            let l = sys.layout();
            let mut x = vec![[D::zero(); 2]; l.n * l.m];
            for i in 0..n {
                for k in 1..=l.m {
                    x[l.q(i, k)] = [v[self.b.x(k) + 2 * i], v[self.b.x(k) + 2 * i + 1]];
                }
            }
            let pos: Vec<P2<D>> = (0..n).map(|i| x[l.q(i, 1)]).collect();
            let g: Vec<D> = naive_gradient(sys, self.inter, &pos, y(0));
            let phi = self.phi(v, 1);
            let phi_th = mat_vec(&phi, &v[self.b.theta()..self.b.theta() + n * p]);
            let mut alpha = Vec::with_capacity(2 * n);
            for i in 0..n {
                let k1 = D::c(sys.kappa(i, 1));
                let rhs = [-phi_th[2 * i] + y(1)[0] - k1 * g[2 * i], -phi_th[2 * i + 1] + y(1)[1] - k1 * g[2 * i + 1]];
                alpha.extend(solve(&self.gain(v, i, 1), rhs));
            }
            let tau = mat_t_vec(&phi, &g);
            return Stage { alpha, tau, e: g, z: Vec::new() };
        }
        let prev = self.stage(v, rho - 1);
        let xr = &v[self.b.x(rho)..self.b.x(rho) + 2 * n];
        let z: Vec<D> = xr.iter().zip(&prev.alpha).map(|(&a, &b)| a - b).collect();
        // A_k = ∂α_{ρ−1}/∂X_k, B_{ρ−1} = ∂α_{ρ−1}/∂Θ̂, C_j = ∂α_{ρ−1}/∂y_j, dense
        let jac = self.jacobian(v, rho - 1, 0, self.b.len());
        let a = |k: usize| columns(&jac, self.b.x(k), 2 * n);
        let b_prev = columns(&jac, self.b.theta(), n * p);
        let c = |j: usize| columns(&jac, self.b.y(j), 2);
        // w_ρ = Φ_ρ − Σ_{k<ρ} A_k Φ_k
        let mut w = self.phi(v, rho);
        for k in 1..rho {
            let ap = mat_mat(&a(k), &self.phi(v, k));
            for (wr, apr) in w.iter_mut().zip(&ap) {
                for (x, &d) in wr.iter_mut().zip(apr) {
                    *x -= d;
                }
            }
        }
        // τ_ρ = τ_{ρ−1} + w_ρᵀ z_ρ
        let tau: Vec<D> = prev.tau.iter().zip(mat_t_vec(&w, &z)).map(|(&a, b)| a + b).collect();
        let theta = &v[self.b.theta()..self.b.theta() + n * p];
        let mut rhs: Vec<D> = z.iter().enumerate().map(|(r, &zr)| -D::c(sys.kappa(r / 2, rho)) * zr).collect();
        let mut add = |v2: Vec<D>, sign: f64| {
            for (r, x) in rhs.iter_mut().zip(v2) {
                *r += x * D::c(sign);
            }
        };
        // −G_{ρ−1}ᵀ e_{ρ−1}
        let mut gte = Vec::with_capacity(2 * n);
        for i in 0..n {
            let g = self.gain(v, i, rho - 1);
            let e = [prev.e[2 * i], prev.e[2 * i + 1]];
            gte.push(g[0][0] * e[0] + g[1][0] * e[1]);
            gte.push(g[0][1] * e[0] + g[1][1] * e[1]);
        }
        add(gte, -1.0);
        // −w_ρ Θ̂
        add(mat_vec(&w, theta), -1.0);
        // + Σ_{k<ρ} A_k G_k X_{k+1}
        for k in 1..rho {
            let mut gx = Vec::with_capacity(2 * n);
            for i in 0..n {
                let g = self.gain(v, i, k);
                let q = [v[self.b.x(k + 1) + 2 * i], v[self.b.x(k + 1) + 2 * i + 1]];
                gx.push(g[0][0] * q[0] + g[0][1] * q[1]);
                gx.push(g[1][0] * q[0] + g[1][1] * q[1]);
            }
            add(mat_vec(&a(k), &gx), 1.0);
        }
        // + Σ_{j<ρ} C_j y_{j+1}
        for j in 0..rho {
            add(mat_vec(&c(j), &y(j + 1)), 1.0);
        }
        // + B_{ρ−1} Γ τ_ρ
        add(mat_vec(&b_prev, &self.gamma(&tau)), 1.0);
        // + Σ_{k=2}^{ρ−1} w_ρ Γ B_{k−1}ᵀ z_k
        for k in 2..rho {
            let b_k = self.jacobian(v, k - 1, self.b.theta(), n * p);
            let zk = &prev.z[k - 2];
            add(mat_vec(&w, &self.gamma(&mat_t_vec(&b_k, zk))), 1.0);
        }
        let mut alpha = Vec::with_capacity(2 * n);
        for i in 0..n {
            alpha.extend(solve(&self.gain(v, i, rho), [rhs[2 * i], rhs[2 * i + 1]]));
        }
        let mut zs = prev.z;
        zs.push(z.clone());
        Stage { alpha, tau, e: z, z: zs }
    }

    /// The stacked variables of a state.
    fn variables(&self, pt: &Point<f64>) -> Vec<f64> {
        let l = self.sys.layout();
        let mut v = Vec::with_capacity(self.b.len());
        for k in 1..=l.m {
            for i in 0..l.n {
                v.extend(pt.x[l.q(i, k)]);
            }
        }
        v.extend(&pt.th);
        for j in 0..=l.m {
            v.extend(self.sys.region.derivative(pt.t, j));
        }
        v
    }
}

/// G⁻¹ r for a 2×2 G.
fn solve<D: Scalar>(g: &[[D; 2]; 2], r: [D; 2]) -> [D; 2] {
    let det = g[0][0] * g[1][1] - g[0][1] * g[1][0];
    [(g[1][1] * r[0] - g[0][1] * r[1]) / det, (g[0][0] * r[1] - g[1][0] * r[0]) / det]
}

/// |a − b| / (1 + max(|a|, |b|)) over two vectors.
fn worst(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(&x, &y)| common::rel(x, y)).fold(0.0, f64::max)
}

/// u, Θ̂̇ and z of the naive implementation against the tower at sampled states.
fn agrees(s: &corral::scenario::Scenario, states: usize) -> f64 {
    let sys = &s.system;
    let l = sys.layout();
    let mut worst_rel = 0.0f64;
    let mut checked = 0;
    for seed in 0..(20 * states as u64) {
        if checked == states {
            break;
        }
        let Some(pt) = common::state(s, seed) else { continue };
        checked += 1;
        let st = sys.structure(&pt.x);
        let naive = Naive { sys, inter: &st.inter, b: Blocks { n: l.n, m: l.m, p: l.p } };
        let out = naive.stage(&naive.variables(&pt), l.m);
        let tower = corral::controller::control(sys, &st, &pt);
        let u: Vec<f64> = tower.u.iter().flatten().copied().collect();
        worst_rel = worst_rel.max(worst(&out.alpha, &u));
        worst_rel = worst_rel.max(worst(&naive.gamma(&out.tau), &tower.theta_hat_dot));
        for (zn, zt) in out.z.iter().zip(&tower.z) {
            let zt: Vec<f64> = zt.iter().flatten().copied().collect();
            worst_rel = worst_rel.max(worst(zn, &zt));
        }
        assert_eq!(out.z.len(), l.m - 1);
    }
    assert_eq!(checked, states, "too few admissible states");
    eprintln!("{} (m = {}): {states} states, worst relative difference {worst_rel:.2e}", s.name, l.m);
    worst_rel
}

#[test]
fn the_naive_controller_agrees_with_the_tower_on_integrator_chains() {
    for m in 1..=3 {
        for potentials in ["smooth", "paper"] {
            let s = common::generated(
                "integrator-chain-lip",
                m,
                &[[-3.0, 2.8], [-2.3, 3.3], [-3.6, 3.4], [-2.9, 4.0]],
                potentials,
                "sensed",
            );
            let r = agrees(&s, 12);
            assert!(r <= AGREE, "m = {m}, {potentials}: {r:e}");
        }
    }
}

#[test]
fn the_naive_controller_agrees_with_the_tower_on_the_vessel() {
    // unmatched uncertainty at every order: the B and w Γ Bᵀ z terms all matter; a
    // generated vessel problem has a full tridiagonal Γ and a curved path
    let positions = [[-3.0, 2.8], [-2.3, 3.3], [-3.6, 3.4], [-2.9, 4.0]];
    for potentials in ["smooth", "paper"] {
        let s = common::generated("vessel", 3, &positions, potentials, "sensed");
        let r = agrees(&s, 8);
        assert!(r <= AGREE, "generated vessel, {potentials}: {r:e}");
    }
    for potentials in ["smooth", "paper"] {
        let s = common::with_controller(&common::vessel(), "exact");
        let s = s
            .with_options(&corral::scenario::Overrides { potentials: Some(potentials.into()), ..Default::default() })
            .unwrap();
        let r = agrees(&s, 8);
        assert!(r <= AGREE, "vessel, {potentials}: {r:e}");
    }
}

/// The planted bug `mutant-b-gamma-tau` drops B_{ρ−1}Γτ_ρ: the naive implementation, which
/// has it, disagrees with the mutant on the vessel (where α depends on Θ̂) — the comparison
/// can fail.
#[test]
fn the_comparison_sees_a_dropped_term() {
    for bug in ["mutant-b-gamma-tau", "mutant-tau-sign", "mutant-gamma-inverse"] {
        let s = common::with_controller(&common::vessel(), bug);
        let r = agrees(&s, 3);
        assert!(r > 1e-6, "{bug}: {r:e}");
    }
}
