//! Continuity across the switching surfaces |q − q_0| = r_0 and |q̃_ij| = r: states on
//! both sides are found by root-finding along sampled directions, and the jump of u and
//! of V_m is measured against the gap between them. A jump that does not shrink with the
//! gap is a discontinuity.

use crate::controller;
use crate::lyapunov;
use crate::model::Dynamics;
use crate::sampling::{self, SplitMix};
use crate::system::{CollisionPairs, Point, System};
use serde::{Deserialize, Serialize};

/// A crossing of a switching surface and the jumps measured across it.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Crossing {
    /// the state on the surface
    pub state: crate::state::StateFile,
    /// the agent moved (0-based)
    pub agent: usize,
    /// the partner for a pair surface, None for ∂Ω
    pub partner: Option<usize>,
    /// unit direction the agent is moved along
    pub dir: [f64; 2],
    /// the gaps used
    pub gaps: Vec<f64>,
    /// ‖u(+) − u(−)‖ / (1 + ‖u‖) per gap
    pub jump_u: Vec<f64>,
    /// |V(+) − V(−)| / (1 + |V|) per gap
    pub jump_v: Vec<f64>,
}

impl Crossing {
    /// The jump at the smallest gap, of u or V_m, whichever is larger.
    pub fn worst(&self) -> f64 {
        self.jump_u.last().copied().unwrap_or(0.0).max(self.jump_v.last().copied().unwrap_or(0.0))
    }
    /// A discontinuity: the jump at the smallest gap exceeds `tol` and has not shrunk to a
    /// tenth of the jump at the largest gap (a continuous function's jump shrinks with the
    /// gap, at least linearly for a Lipschitz one).
    pub fn discontinuous(&self, tol: f64) -> bool {
        [&self.jump_u, &self.jump_v].iter().any(|j| {
            let (first, last) = (j[0], j[j.len() - 1]);
            last > tol && last >= 0.1 * first
        })
    }
}

/// The smallest |s| with |p + s·d − c| = ρ, if any within |s| ≤ 2.
fn root(p: [f64; 2], d: [f64; 2], c: [f64; 2], rho: f64) -> Option<f64> {
    let w = [p[0] - c[0], p[1] - c[1]];
    let a = d[0] * d[0] + d[1] * d[1];
    let b = 2.0 * (d[0] * w[0] + d[1] * w[1]);
    let cc = w[0] * w[0] + w[1] * w[1] - rho * rho;
    let disc = b * b - 4.0 * a * cc;
    if disc < 0.0 || a == 0.0 {
        return None;
    }
    let sq = disc.sqrt();
    let (s1, s2) = ((-b - sq) / (2.0 * a), (-b + sq) / (2.0 * a));
    let s = if s1.abs() < s2.abs() { s1 } else { s2 };
    (s.abs() <= 2.0).then_some(s)
}

/// Measure the jumps across the surface at `base` (already on it) moving `agent` along `dir`.
pub fn measure<M: Dynamics>(
    sys: &System<M>,
    base: &Point<f64>,
    agent: usize,
    partner: Option<usize>,
    dir: [f64; 2],
    gaps: &[f64],
) -> Crossing {
    let m = sys.m();
    let (mut ju, mut jv) = (Vec::new(), Vec::new());
    for &h in gaps {
        let side = |s: f64| {
            let mut q = base.clone();
            q.x[agent * m][0] += s * dir[0];
            q.x[agent * m][1] += s * dir[1];
            let st = sys.structure(&q.x);
            (controller::control(sys, &st, &q).u, lyapunov::lyapunov(sys, &st, &q))
        };
        let (up, vp) = side(0.5 * h);
        let (um, vm) = side(-0.5 * h);
        let du = up.iter().zip(&um).map(|(a, b)| (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sum::<f64>().sqrt();
        let un = up.iter().map(|a| a[0] * a[0] + a[1] * a[1]).sum::<f64>().sqrt();
        ju.push(du / (1.0 + un));
        jv.push((vp - vm).abs() / (1.0 + vp.abs()));
    }
    Crossing {
        state: crate::state::StateFile::from_point(sys, base),
        agent,
        partner,
        dir,
        gaps: gaps.to_vec(),
        jump_u: ju,
        jump_v: jv,
    }
}

/// One draw of the continuity search: an admissible state, an agent, a surface (∂Ω or a
/// collision pair's |q̃| = r) and a direction; the crossing along it, measured.
pub fn draw<M: Dynamics>(
    sys: &System<M>,
    initial: &Point<f64>,
    dom: &sampling::Domain,
    gaps: &[f64],
    rng: &mut SplitMix,
) -> Option<Crossing> {
    let pt = sampling::draw(sys, initial, dom, rng)?;
    let m = sys.m();
    let agent = (rng.uniform() * sys.n as f64) as usize % sys.n;
    let ang = rng.range(0.0, std::f64::consts::TAU);
    let dir = [ang.cos(), ang.sin()];
    let p = pt.x[agent * m];
    let candidates: Vec<usize> = match sys.collision_pairs {
        CollisionPairs::Neighbors => sys.neighbors[agent].clone(),
        CollisionPairs::Sensed => (0..sys.n).filter(|&j| j != agent).collect(),
    };
    let pair = !candidates.is_empty() && rng.uniform() < 0.5;
    let (partner, c, rho) = if pair {
        let j = candidates[(rng.uniform() * candidates.len() as f64) as usize % candidates.len()];
        (Some(j), pt.x[j * m], sys.pot.r)
    } else {
        (None, sys.region.centre(pt.t), sys.pot.r0)
    };
    let s = root(p, dir, c, rho)?;
    let mut base = pt.clone();
    base.x[agent * m] = [p[0] + s * dir[0], p[1] + s * dir[1]];
    // both sides must stay admissible
    let g0 = gaps[0];
    for sgn in [-0.5, 0.5] {
        let mut q = base.x.clone();
        q[agent * m][0] += sgn * g0 * dir[0];
        q[agent * m][1] += sgn * g0 * dir[1];
        if !sampling::admissible(sys, &q, dom.eps) {
            return None;
        }
    }
    Some(measure(sys, &base, agent, partner, dir, gaps))
}
