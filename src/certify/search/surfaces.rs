//! The switching surfaces |q − q_0| = r_0 and |q̃_ij| = r: states on them found by
//! root-finding along sampled directions ([`draw`]), and the jumps of u and of V_m across
//! them measured against the gap between the two sides ([`measure`], [`Crossing`]).

use super::sampling::{self, SplitMix};
use crate::certify::spec::PropertySpec;
use crate::controller;
use crate::error::{CorralError, Result};
use crate::lyapunov;
use crate::model::Dynamics;
use crate::point::Point;
use crate::system::{CollisionPairs, System};
use serde::{Deserialize, Serialize};

/// A crossing of a switching surface and the jumps measured across it.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Crossing {
    /// the state on the surface
    pub state: crate::io::StateFile,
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
    /// The margin against a discontinuity, negative = discontinuous: a jump is one when
    /// at the smallest gap it exceeds `tol` and has not shrunk to a tenth of the jump at
    /// the largest gap (a continuous function's jump shrinks with the gap, at least
    /// linearly for a Lipschitz one); the margin is the smaller of those two distances,
    /// taken over u and V_m.
    pub fn margin(&self, tol: f64) -> f64 {
        [&self.jump_u, &self.jump_v]
            .iter()
            .map(|j| {
                let (first, last) = (j[0], j[j.len() - 1]);
                (tol - last).max(0.1 * first - last)
            })
            .fold(f64::INFINITY, f64::min)
    }
    /// A discontinuity: the margin is negative.
    pub fn discontinuous(&self, tol: f64) -> bool {
        self.margin(tol) < 0.0
    }
}

/// Refuse a crossing that is not one: the agent and partner must exist (and the partner be
/// a collision partner the option allows), the direction a unit vector, the state on the
/// surface (to 1e-9 relative) and both sides admissible at the largest gap.
pub fn on_surface<M: Dynamics>(sys: &System<M>, pt: &Point<f64>, c: &Crossing, spec: &PropertySpec) -> Result<()> {
    let n = sys.n;
    if c.agent >= n {
        return Err(CorralError::invalid("crossing.agent", c.agent, format!("must be an agent index below N = {n}")));
    }
    if let Some(j) = c.partner {
        let allowed =
            j < n && j != c.agent && (sys.collision_pairs == CollisionPairs::Sensed || sys.is_neighbor(c.agent, j));
        if !allowed {
            return Err(CorralError::invalid(
                "crossing.partner",
                j,
                format!("must be a collision partner of agent index {} (another agent, a neighbour unless pairs are sensed)", c.agent),
            ));
        }
    }
    let len = crate::geometry::norm(c.dir);
    if !(len.is_finite() && (len - 1.0).abs() <= 1e-9) {
        return Err(CorralError::invalid("crossing.dir", format!("{:?}", c.dir), "must be a unit vector"));
    }
    let l = sys.layout();
    let q = pt.x[l.pos(c.agent)];
    let (centre, rho) = match c.partner {
        Some(j) => (pt.x[l.pos(j)], sys.pot.r),
        None => (sys.region.centre(pt.t), sys.pot.r0),
    };
    let off = crate::geometry::dist(q, centre) - rho;
    if off.abs() > 1e-9 * rho.max(1.0) {
        return Err(CorralError::invalid(
            "state.q",
            format!("agent index {} at {off:.3e} m from the surface", c.agent),
            "must lie on the switching surface of the crossing (to 1e-9 relative)",
        ));
    }
    let g0 = c.gaps[0];
    for sgn in [-0.5, 0.5] {
        let mut x = pt.x.clone();
        x[l.pos(c.agent)][0] += sgn * g0 * c.dir[0];
        x[l.pos(c.agent)][1] += sgn * g0 * c.dir[1];
        if !sampling::admissible(sys, &x, spec.domain.eps) {
            return Err(CorralError::invalid(
                "state.q",
                "a side of the crossing",
                format!("is not admissible at the gap {g0} (pairs within ε = {} m)", spec.domain.eps),
            ));
        }
    }
    Ok(())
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
        state: crate::io::StateFile::from_point(sys, base),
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
