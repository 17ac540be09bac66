//! Continuity across the switching surfaces |q − q_0| = r_0 and |q̃_ij| = r: states on
//! both sides are found by root-finding along sampled directions, and the jump of u and
//! of V_m is measured against the gap between them. A jump that does not shrink with the
//! gap is a discontinuity.

use super::property::{Claim, Kind, Property};
use super::report::{ClaimReport, Group};
use super::sampling::{self, SplitMix};
use super::witness::{Replay, View, Witness, WitnessPlot};
use super::{elapsed_over, Context};
use crate::controller;
use crate::error::{CorralError, Result};
use crate::lyapunov;
use crate::model::Dynamics;
use crate::model::Model;
use crate::point::Point;
use crate::scenario::Scenario;
use crate::system::{CollisionPairs, System};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// `continuity`: u and V_m do not jump across the switching surfaces.
pub struct Continuity;

impl Claim for Continuity {
    const KIND: Kind = Kind::Surface;
    const GROUP: Group = Group::ProofStep;
    fn search<M: Model>(ctx: &Context<M>) -> Result<ClaimReport> {
        search_continuity(ctx)
    }
    fn replay<M: Model>(s: &Scenario<M>, w: &Witness) -> Result<Replay> {
        let sys = &s.system;
        let spec = &w.spec;
        w.expect_threshold(spec.tolerances.continuity, "tolerances.continuity")?;
        let c = w
            .crossing
            .as_ref()
            .ok_or_else(|| CorralError::invalid("crossing", "null", "a continuity witness needs its crossing"))?;
        if c.gaps != spec.continuity.gaps {
            return Err(CorralError::invalid(
                "crossing.gaps",
                format!("{:?}", c.gaps),
                format!("must be the embedded spec's continuity.gaps = {:?}", spec.continuity.gaps),
            ));
        }
        let pt = w.point(sys)?;
        on_surface(sys, &pt, c, spec)?;
        let mut gaps = c.gaps.clone();
        let last = *gaps.last().unwrap_or(&1e-6);
        gaps.push(last / 10.0);
        let again = measure(sys, &pt, c.agent, c.partner, c.dir, &gaps);
        Ok(Replay::of(again.margin(spec.tolerances.continuity), 0.0))
    }
}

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
fn on_surface<M: Dynamics>(
    sys: &System<M>,
    pt: &Point<f64>,
    c: &Crossing,
    spec: &super::spec::PropertySpec,
) -> Result<()> {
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

/// The continuity claim.
fn search_continuity<M: Model>(ctx: &Context<M>) -> Result<ClaimReport> {
    let (s, spec, run, progress) = (ctx.scenario, ctx.spec, ctx.run, ctx.progress);
    let sys = &s.system;
    let start = Instant::now();
    let dom = &spec.domain;
    let gaps = &spec.continuity.gaps;
    let cost = 2 * gaps.len();
    let draws = (run.budget / cost).max(1);
    let tol = spec.tolerances.continuity;
    let mut found: Vec<(usize, Crossing)> = Vec::new();
    let mut checked = 0;
    let mut worst = f64::INFINITY;
    let mut k0 = 0;
    let mut first_hit = None;
    while k0 < draws && !elapsed_over(&start, run.time_limit) {
        let k1 = (k0 + 32).min(draws);
        let got: Vec<Option<Crossing>> = (k0..k1)
            .into_par_iter()
            .map(|k| {
                let mut rng = SplitMix::stream(run.seed ^ 0xC0A7, k as u64);
                draw(sys, &s.initial, dom, gaps, &mut rng)
            })
            .collect();
        for (k, c) in (k0..k1).zip(got) {
            if let Some(c) = c {
                checked += 1;
                worst = worst.min(c.margin(tol));
                if c.discontinuous(tol) {
                    if first_hit.is_none() {
                        first_hit = Some((k + 1) * cost);
                    }
                    found.push((k, c));
                }
            }
        }
        progress("continuity", k1 * cost, run.budget);
        k0 = k1;
        if !found.is_empty() {
            break;
        }
    }
    // the search ends early only on a discontinuity found, or when time is up
    let time_limit_cut = k0 < draws && found.is_empty();
    // the worst discontinuities of the chunk where the first was found (the search stops
    // there), worst first
    found.sort_by(|a, b| a.1.margin(tol).total_cmp(&b.1.margin(tol)).then(a.0.cmp(&b.0)));
    found.truncate(3);
    let mut spurious = 0;
    let mut witness = None;
    for (_, c) in found {
        let pt = c.state.to_point(sys)?;
        let mut w = Witness::new(
            Property::Continuity,
            s,
            spec,
            c.state.clone(),
            c.margin(tol),
            tol,
            "switching-surface root finding",
        )?;
        w.crossing = Some(c.clone());
        let r = Continuity::replay(s, &w)?;
        if r.confirmed {
            w.recheck = [r.margin, r.error];
            witness = Some(w.write(&run.out, "continuity")?);
            ctx.plot(WitnessPlot {
                file: "counterexamples/continuity".into(),
                title: w.state_title(),
                system: sys.clone(),
                view: View::State(pt),
            });
            break;
        }
        spurious += 1;
    }
    let note = Some(match sys.pot.shape {
        crate::potential::Shape::Paper if sys.m() >= 2 => {
            "the paper's potentials are C¹ only: u needs their m-th derivatives".to_string()
        }
        _ => format!("jump of u and V_m across ∂Ω and |q̃_ij| = r at gaps {gaps:?}"),
    } + "; margin = the smaller of (tolerance − relative jump at the smallest gap) and (a tenth of the jump at the largest gap − the jump at the smallest), over u and V_m; the witness is the worst discontinuity among those of the batch where the search stopped at the first");
    Ok(ClaimReport {
        status: ClaimReport::status_from_witness(&witness),
        checked,
        worst: worst.is_finite().then_some(worst),
        threshold: Some(tol),
        witness,
        evaluations: k0 * cost,
        first_counterexample_at: first_hit,
        spurious,
        note,
        time_limit_cut,
        ..ClaimReport::new(Property::Continuity, "switching-surface root finding")
    }
    .settle(checked))
}
