//! Proved equilibria (proofs/interval-arithmetic.md §3–§4): a Krawczyk test on g restricted
//! to a slice that removes the exact symmetries proves a unique zero in a box, and an
//! interval enclosure of the reduced Hessian over that box, brought near diagonal form by a
//! congruence, fixes its inertia by Gershgorin's theorem (a strict local minimum, or a
//! saddle of a proved index).
//!
//! The slice: U does not change under the rotation of the swarm about q_0, nor, while an
//! agent i inside Ω is bound to a single partner j and to nothing else, under the swing of
//! i about j. Each such symmetry ξ gives gᵀξ = 0 identically, so every equilibrium lies on
//! a curve of equilibria and g has no isolated zero. Holding one coordinate per symmetry at
//! its value (the coordinate where ξ is largest) leaves a square system in the other
//! coordinates; at one of its zeros the held components of g solve M g_F = 0, with M the
//! symmetries' components at the held coordinates, triangular with a diagonal the proof
//! bounds away from 0 over the box, so g_F = 0 too: the zero is an equilibrium of U.

use super::field::{IMatrix, Landscape};
use crate::field::Kind;
use crate::scalar::Interval;
use nalgebra::{DMatrix, SymmetricEigen};
use serde::{Deserialize, Serialize};

/// An exact symmetry of U that a slice coordinate removes.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Symmetry {
    /// the rotation of the whole swarm about q_0
    Rotation,
    /// the swing of the coordinate's agent about agent `about` (0-based)
    Swing {
        /// the partner (0-based)
        about: usize,
    },
}

/// One coordinate the slice holds at its value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Held {
    /// the agent (0-based)
    pub agent: usize,
    /// 0 for x, 1 for y
    pub axis: usize,
    /// the value it is held at (relative to q_0, m)
    pub value: f64,
    /// the symmetry it removes
    pub symmetry: Symmetry,
}

/// The norm W's radius is measured in.
pub const BASIN_NORM: &str = "min over rotations R_φ about q_0 of ‖R_φ p − c‖₂, p and c (the proof's centre) the 2N stacked positions relative to q_0";

/// A proved basin: every state with positions in W (radius `radius` about the minimum's
/// orbit, in [`BASIN_NORM`]) whose V_m exceeds U(q*) by less than `energy` keeps its
/// positions in W for as long as V_m does not increase.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Basin {
    /// ρ_W (m)
    pub radius: f64,
    /// a proved lower bound on min over ∂W of U − U(q*)
    pub energy: f64,
    /// the norm of `radius`
    pub norm: String,
    /// λ₀: 2(U(c + δ) − U(c) − g(c)ᵀδ) ≥ λ₀ρ² for every δ ⊥ ξ with |δ| = ρ (proved; the
    /// smallest over the energy bands of ∂W)
    pub min_eigenvalue: f64,
    /// the largest eigenvalue of a term's charge A_t a_taᵀ_t + B_t I over the bands: how much
    /// curvature one term can lose on W (proved bound)
    pub hessian_change: f64,
    /// a proved upper bound on |g(c)|₂
    pub gradient_norm: f64,
    /// agents outside Ω on the whole of W (0-based), with a proved lower bound on their
    /// distance outside (m)
    pub outside: Vec<(usize, f64)>,
    /// κ: the weight with which each term's cross term y·|e|² is charged to its stiff
    /// direction (each energy band also tries 0.3κ and 3κ; the proof is re-checked with it)
    pub kappa: f64,
}

/// What an equilibrium proof shows, with the numbers a replay recomputes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EquilibriumProof {
    /// what was proved, in words
    pub statement: String,
    /// the box's centre: positions relative to q_0 (m)
    pub center: Vec<[f64; 2]>,
    /// the box: every coordinate not held within this of the centre (m)
    pub radius: f64,
    /// the coordinates the slice holds
    pub held: Vec<Held>,
    /// max over coordinates of width(K(X)) / width(X) (< 1: the Krawczyk image lies inside)
    pub contraction: f64,
    /// the zero lies within this of the centre in every free coordinate (m)
    pub zero_within: f64,
    /// the classification proved
    pub kind: Kind,
    /// Gershgorin intervals of QᵀH(X)Q (Q the midpoint Hessian's floating-point
    /// eigenvectors), ascending by lower end: every eigenvalue of QᵀHQ, for every Hessian H
    /// over the box, lies in their union (one in each only where the discs are disjoint);
    /// Q is orthogonal only in floating point, so they bound H's eigenvalues up to the
    /// factor ‖Q‖₂² (the basin proof divides by a proved bound on it)
    pub eigenvalues: Vec<[f64; 2]>,
    /// the largest width of an entry of the Hessian enclosure over the box
    pub hessian_width: f64,
    /// agents proved outside Ω on the whole box (0-based) with an enclosure of their distance to Ω (m)
    pub outside: Vec<(usize, [f64; 2])>,
    /// the dimension of the reduced system
    pub dimension: usize,
    /// the proved basin of a strict local minimum (proofs/interval-arithmetic.md §4), when
    /// one was looked for and proved
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub basin: Option<Basin>,
    /// why no basin was proved, when one was looked for
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub basin_unproved: Option<String>,
}

pub(super) fn ibox(center: &[[f64; 2]], radius: f64, held: &[Held]) -> Vec<[Interval; 2]> {
    center
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let mut b = [Interval::around(c[0], radius), Interval::around(c[1], radius)];
            for h in held.iter().filter(|h| h.agent == i) {
                b[h.axis] = Interval::point(h.value);
            }
            b
        })
        .collect()
}

/// The slice for an equilibrium at `p`: the rotation, and a swing for each agent inside Ω
/// with a single partner and no other term.
pub fn slice_for(land: &Landscape, p: &[[f64; 2]]) -> Vec<Held> {
    let n = land.n;
    let pbox: Vec<[Interval; 2]> = p.iter().map(|q| [Interval::point(q[0]), Interval::point(q[1])]).collect();
    let mut held = Vec::new();
    let mut swinging = vec![false; n];
    for i in 0..n {
        let partners: Vec<usize> =
            land.graph.iter().filter(|&&(a, b)| a == i || b == i).map(|&(a, b)| if a == i { b } else { a }).collect();
        if partners.len() == 1 && land.bound_only_to(&pbox, i, partners[0]) {
            let j = partners[0];
            let xi = [-(p[i][1] - p[j][1]), p[i][0] - p[j][0]];
            let axis = if xi[0].abs() >= xi[1].abs() { 0 } else { 1 };
            swinging[i] = true;
            held.push(Held { agent: i, axis, value: p[i][axis], symmetry: Symmetry::Swing { about: j } });
        }
    }
    // the rotation: ξ_i = (−y_i, x_i); the largest component among agents that do not swing
    let best = (0..n)
        .filter(|&i| !swinging[i])
        .flat_map(|i| [(i, 0, p[i][1].abs()), (i, 1, p[i][0].abs())])
        .max_by(|a, b| a.2.total_cmp(&b.2));
    if let Some((a, axis, _)) = best {
        held.insert(0, Held { agent: a, axis, value: p[a][axis], symmetry: Symmetry::Rotation });
    }
    held
}

/// Check that `held` is a slice the argument applies to over the box `x`: one rotation
/// at most, on an agent that does not swing; distinct swinging agents, each bound only to
/// its partner on the box; every held symmetry component bounded away from 0.
fn check_slice(land: &Landscape, x: &[[Interval; 2]], held: &[Held]) -> Result<(), String> {
    let mut seen = std::collections::BTreeSet::new();
    let rotations = held.iter().filter(|h| h.symmetry == Symmetry::Rotation).count();
    if rotations != 1 {
        return Err(format!("the slice must hold exactly one coordinate for the rotation about q_0, not {rotations}"));
    }
    for h in held {
        if h.agent >= land.n || h.axis > 1 {
            return Err(format!(
                "held coordinate (agent {}, axis {}) is out of range",
                h.agent.saturating_add(1),
                h.axis
            ));
        }
        if !seen.insert(h.agent) {
            return Err(format!("agent {} holds two coordinates", h.agent + 1));
        }
        let xi = match h.symmetry {
            Symmetry::Rotation => {
                let q = x[h.agent];
                if h.axis == 0 {
                    -q[1]
                } else {
                    q[0]
                }
            }
            Symmetry::Swing { about } => {
                if about >= land.n || about == h.agent {
                    return Err(format!("agent {} cannot swing about agent {}", h.agent + 1, about.saturating_add(1)));
                }
                if !land.bound_only_to(x, h.agent, about) {
                    return Err(format!(
                        "agent {} is not bound to agent {} alone on the box: its swing is not a symmetry",
                        h.agent + 1,
                        about + 1
                    ));
                }
                let d = [x[h.agent][0] - x[about][0], x[h.agent][1] - x[about][1]];
                if h.axis == 0 {
                    -d[1]
                } else {
                    d[0]
                }
            }
        };
        if xi.lo <= 0.0 && 0.0 <= xi.hi {
            return Err(format!(
                "the symmetry held at agent {}'s {} coordinate can vanish on the box (not transversal)",
                h.agent + 1,
                ["x", "y"][h.axis]
            ));
        }
    }
    Ok(())
}

/// Y·v for a point matrix Y and an interval vector v.
fn mat_vec(y: &DMatrix<f64>, v: &[Interval]) -> Vec<Interval> {
    (0..y.nrows()).map(|i| (0..y.ncols()).fold(Interval::ZERO, |acc, j| acc + v[j] * y[(i, j)])).collect()
}

/// A·B for a point matrix A and an interval matrix B (square, n × n).
pub(super) fn point_times(a: &DMatrix<f64>, b: &IMatrix) -> IMatrix {
    let n = b.n;
    let mut out = IMatrix::zeros(n);
    for i in 0..n {
        for k in 0..n {
            let aik = a[(i, k)];
            if aik == 0.0 {
                continue;
            }
            for j in 0..n {
                out.a[i * n + j] += b.at(k, j) * aik;
            }
        }
    }
    out
}

/// B·A for an interval matrix B and a point matrix A.
pub(super) fn times_point(b: &IMatrix, a: &DMatrix<f64>) -> IMatrix {
    let n = b.n;
    let mut out = IMatrix::zeros(n);
    for i in 0..n {
        for k in 0..n {
            let bik = b.at(i, k);
            for j in 0..n {
                let akj = a[(k, j)];
                if akj != 0.0 {
                    out.a[i * n + j] += bik * akj;
                }
            }
        }
    }
    out
}

/// The inertia of every symmetric matrix in the enclosure `h`: the congruence QᵀhQ with Q
/// the midpoint's eigenvectors, then Gershgorin intervals (ascending). A kind when every
/// interval lies on one side of 0: then no matrix in `h` is singular, Q is invertible
/// (QᵀAQ is), and Sylvester's law of inertia gives A the signs of the intervals.
pub fn inertia(h: &IMatrix) -> (Option<Kind>, Vec<[f64; 2]>) {
    let n = h.n;
    let eig = SymmetricEigen::new(h.mid());
    let q = eig.eigenvectors;
    let m = point_times(&q.transpose(), &times_point(h, &q));
    let mut discs: Vec<[f64; 2]> = (0..n)
        .map(|i| {
            let r =
                (0..n).filter(|&j| j != i).fold(Interval::ZERO, |acc, j| acc + Interval::point(m.at(i, j).mag())).hi;
            let c = m.at(i, i);
            [(c - Interval::point(r)).lo, (c + Interval::point(r)).hi]
        })
        .collect();
    discs.sort_by(|a, b| a[0].total_cmp(&b[0]));
    let negative = discs.iter().filter(|d| d[1] < 0.0).count();
    let positive = discs.iter().filter(|d| d[0] > 0.0).count();
    let kind = if negative + positive < n || discs.iter().any(|d| !(d[0].is_finite() && d[1].is_finite())) {
        None
    } else if negative == 0 {
        Some(Kind::LocalMinimum)
    } else {
        Some(Kind::Saddle { index: negative })
    };
    (kind, discs)
}

/// Re-prove the equilibrium in the box (`center`, `radius`, `held`): the Krawczyk test,
/// the slice's symmetries, the Hessian's inertia, the graph's constancy and the agents
/// outside Ω, all over the box. Every number in the result is computed here.
pub fn verify(land: &Landscape, center: &[[f64; 2]], radius: f64, held: &[Held]) -> Result<EquilibriumProof, String> {
    let n = land.n;
    if center.len() != n {
        return Err(format!("the box has {} agents, the scenario {n}", center.len()));
    }
    if !(radius.is_finite() && radius > 0.0 && radius <= 1.0) {
        return Err(format!("radius {radius} must be finite, positive and at most 1 m"));
    }
    if center.iter().flatten().any(|v| !v.is_finite()) {
        return Err("the box's centre is not finite".into());
    }
    for h in held {
        if h.agent >= n || h.axis > 1 {
            return Err(format!(
                "held coordinate (agent {}, axis {}) is out of range",
                h.agent.saturating_add(1),
                h.axis
            ));
        }
        if center[h.agent][h.axis] != h.value {
            return Err(format!(
                "held coordinate of agent {} is {} in the centre, {} in the slice",
                h.agent + 1,
                center[h.agent][h.axis],
                h.value
            ));
        }
    }
    let x = ibox(center, radius, held);
    check_slice(land, &x, held)?;
    // the graph is the same on the whole box: pairs of G below R (the barrier's domain,
    // checked by the Hessian), every other pair beyond R
    let big = Interval::point(land.pot.big_r).sqr();
    for i in 0..n {
        for j in i + 1..n {
            if !land.graph.contains(&(i, j)) {
                let d2 = (x[i][0] - x[j][0]).sqr() + (x[i][1] - x[j][1]).sqr();
                if d2.lo <= big.hi {
                    return Err(format!(
                        "agents {} and {} can come within R in the box: the graph is not constant there",
                        i + 1,
                        j + 1
                    ));
                }
            }
        }
    }
    let free: Vec<usize> = (0..2 * n).filter(|&k| !held.iter().any(|h| 2 * h.agent + h.axis == k)).collect();
    let dim = free.len();
    let hx = land.hessian(&x).map_err(|e| e.to_string())?;
    let j = hx.select(&free);
    let cbox: Vec<[Interval; 2]> = center.iter().map(|c| [Interval::point(c[0]), Interval::point(c[1])]).collect();
    let gc_all = land.gradient(&cbox).map_err(|e| e.to_string())?;
    let gc: Vec<Interval> = free.iter().map(|&k| gc_all[k]).collect();
    let y = j.mid().try_inverse().ok_or("the reduced Hessian's midpoint is singular")?;
    // K(X) = x̃ − Y g(x̃) + (I − Y J(X)) (X − x̃)
    let yg = mat_vec(&y, &gc);
    let yj = point_times(&y, &j);
    let mut contraction = 0.0_f64;
    let mut within = 0.0_f64;
    for (r, &k) in free.iter().enumerate() {
        let mut acc = Interval::ZERO - yg[r];
        for (c, &kc) in free.iter().enumerate() {
            let cij = if r == c { Interval::ONE - yj.at(r, c) } else { -yj.at(r, c) };
            // X − x̃, rounded outwards like X itself
            let dx = x[kc / 2][kc % 2] - Interval::point(center[kc / 2][kc % 2]);
            acc += cij * dx;
        }
        let xk = x[k / 2][k % 2];
        let kk = acc + center[k / 2][k % 2];
        if !kk.interior_of(&xk) {
            return Err(format!(
                "Krawczyk: K(X) is not inside X at agent {}'s {} coordinate ({:.3e} of the box's width)",
                k / 2 + 1,
                ["x", "y"][k % 2],
                kk.width() / xk.width()
            ));
        }
        contraction = contraction.max(kk.width() / xk.width());
        within = within.max(acc.mag());
    }
    let (kind, eigenvalues) = inertia(&j);
    let kind = kind.ok_or("the Hessian enclosure does not fix the sign of every eigenvalue")?;
    let r0 = Interval::point(land.pot.r0);
    let outside: Vec<(usize, [f64; 2])> = x
        .iter()
        .enumerate()
        .filter_map(|(i, q)| {
            let d = (q[0].sqr() + q[1].sqr()).sqrt() - r0;
            (d.lo > 0.0).then_some((i, [d.lo, d.hi]))
        })
        .collect();
    if outside.is_empty() {
        return Err("no agent is outside Ω on the whole box".into());
    }
    let what = match &kind {
        Kind::LocalMinimum => {
            "a strict local minimum of U on the slice (the reduced Hessian is positive definite on the whole box)"
                .to_string()
        }
        Kind::Saddle { index } => {
            format!("a saddle of U on the slice with exactly {index} negative eigenvalue(s) on the whole box")
        }
        Kind::Degenerate { .. } => unreachable!("inertia returns a minimum or a saddle"),
    };
    Ok(EquilibriumProof {
        statement: format!(
            "g = ∇U has exactly one zero on the slice in the box (centre ± {radius:.1e} m in the {dim} free coordinates; {} coordinate(s) held for the symmetries), it is an equilibrium of U, {what}, and {} of {n} agents are outside Ω on the whole box (each by at least {:.4e} m)",
            held.len(),
            outside.len(),
            outside.iter().map(|o| o.1[0]).fold(f64::INFINITY, f64::min)
        ),
        center: center.to_vec(),
        radius,
        held: held.to_vec(),
        contraction,
        zero_within: within,
        kind,
        eigenvalues,
        hessian_width: j.max_width(),
        outside,
        dimension: dim,
        basin: None,
        basin_unproved: None,
    })
}

/// Prove the equilibrium near `p`: the slice of [`slice_for`], then boxes of growing radius
/// (from ten times the Newton step at the centre up to 1e-3 m) until [`verify`] succeeds.
/// The reason of the last failure otherwise.
pub fn prove(land: &Landscape, p: &[[f64; 2]]) -> Result<EquilibriumProof, String> {
    let held = slice_for(land, p);
    let scale = p.iter().flatten().fold(1.0_f64, |a, v| a.max(v.abs()));
    let mut radius = 1e-13 * scale;
    let mut last = String::from("no box tried");
    while radius <= 1e-3 {
        match verify(land, p, radius, &held) {
            Ok(proof) => return Ok(proof),
            Err(e) => last = e,
        }
        radius *= 10.0;
    }
    Err(match near_null(land, p, &held) {
        Some(why) => format!("{last}; {why}"),
        None => last,
    })
}

/// Why a Krawczyk test cannot apply, when it is so: the floating-point Hessian reduced to
/// the slice's free coordinates has an eigenvalue within 1e-6 of its largest in magnitude —
/// a direction along which the equilibrium is not isolated to working precision (a hinge of
/// equilibria, or agents inside Ω held only by pair forces) that the slice does not hold.
/// Such an equilibrium lies on a manifold of equilibria; proving it would need a Morse–Bott
/// argument (the tangent directions proved to be equilibria, the transverse Hessian proved
/// definite), which corral does not make. Names the eigenvalue and the agents carrying
/// the direction.
pub fn near_null(land: &Landscape, p: &[[f64; 2]], held: &[Held]) -> Option<String> {
    let h = land.hessian(&ibox(p, 0.0, held)).ok()?;
    let free: Vec<usize> = (0..2 * land.n).filter(|&k| !held.iter().any(|x| 2 * x.agent + x.axis == k)).collect();
    let eig = nalgebra::SymmetricEigen::new(h.select(&free).mid());
    let top = eig.eigenvalues.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    let (k, low) = eig.eigenvalues.iter().copied().enumerate().min_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))?;
    if !(top > 0.0 && low.abs() <= 1e-6 * top) {
        return None;
    }
    let v = eig.eigenvectors.column(k);
    let mut share = vec![0.0_f64; land.n];
    for (r, &c) in free.iter().enumerate() {
        share[c / 2] += v[r] * v[r];
    }
    let mut agents: Vec<usize> = (0..land.n).collect();
    agents.sort_by(|&a, &b| share[b].total_cmp(&share[a]));
    let carried: Vec<String> = agents
        .iter()
        .take_while(|&&a| share[a] >= 0.05)
        .take(6)
        .map(|&a| format!("{} ({:.0} %)", a + 1, 100.0 * share[a]))
        .collect();
    Some(format!(
        "the reduced Hessian has a near-null direction (eigenvalue {low:.3e}, {:.1e} of the largest), carried by agent(s) {}: the equilibrium is not isolated on the slice (a manifold of equilibria, or a direction flatter than working precision), so a Krawczyk test, which needs an isolated zero, cannot apply; a Morse–Bott proof (the tangent directions proved to be equilibria, the transverse Hessian proved definite) is not implemented",
        low.abs() / top,
        carried.join(", ")
    ))
}
