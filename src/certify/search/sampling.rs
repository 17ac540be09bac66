//! Seeded sampling of admissible states: the baseline of every search, and the sampler
//! behind `corral residuals`.

pub use crate::certify::spec::Domain;
use crate::geometry::{self, CellList};
use crate::model::Dynamics;
use crate::point::Point;
use crate::system::System;

pub use crate::rng::SplitMix;

/// True when every pair is farther than ε and every neighbour pair closer than R − ε.
/// `x` holds the plant states (agent-major).
pub fn admissible<M: Dynamics>(sys: &System<M>, x: &[[f64; 2]], eps: f64) -> bool {
    let l = sys.layout();
    let pos: Vec<[f64; 2]> = (0..l.n).map(|i| x[l.pos(i)]).collect();
    geometry::admissible(&pos, &sys.neighbors, sys.pot.big_r, eps)
}

/// One draw: the initial formation jittered and moved to a random place around the
/// region, random higher states and estimates; None when it is not admissible.
pub fn draw<M: Dynamics>(
    sys: &System<M>,
    initial: &Point<f64>,
    dom: &Domain,
    rng: &mut SplitMix,
) -> Option<Point<f64>> {
    draw_away(sys, initial, dom, None, rng)
}

/// [`draw`], and with `margin` = Some(μ) kept μ from the switching surfaces (what the
/// pointwise claims need with the paper's potentials): a draw with an agent within μ of
/// ∂Ω or of distance r from another has the jitter of each such agent drawn again, up to
/// 16 times per agent and in up to 4 rounds, each new jitter kept only if the agent's pairs
/// stay admissible and the agent μ from its surfaces; the draw is then returned as it is
/// (the caller's check of the margin decides). A draw already μ away is [`draw`]'s, bit for
/// bit: the repair draws from the stream after everything [`draw`] drew.
pub fn draw_away<M: Dynamics>(
    sys: &System<M>,
    initial: &Point<f64>,
    dom: &Domain,
    margin: Option<f64>,
    rng: &mut SplitMix,
) -> Option<Point<f64>> {
    let m = sys.m();
    let t = rng.range(dom.t_range[0], dom.t_range[1]);
    let c = sys.region.centre(t);
    let ang = rng.range(0.0, std::f64::consts::TAU);
    let rad = dom.offset * rng.uniform().sqrt();
    let n = sys.n as f64;
    let mean = (0..sys.n).fold([0.0, 0.0], |a, i| [a[0] + initial.x[i * m][0] / n, a[1] + initial.x[i * m][1] / n]);
    let shift = [c[0] + rad * ang.cos() - mean[0], c[1] + rad * ang.sin() - mean[1]];
    let mut x = initial.x.clone();
    for (k, q) in x.iter_mut().enumerate() {
        if k % m == 0 {
            q[0] += shift[0];
            q[1] += shift[1];
        } else {
            *q = [rng.range(-dom.higher, dom.higher), rng.range(-dom.higher, dom.higher)];
        }
    }
    // the formation's places before the jitter (the repair draws an agent's jitter anew
    // from its place)
    let home: Vec<[f64; 2]> = x.iter().step_by(m).copied().collect();
    let mut pos = home.clone();
    let (big_r, eps, nb) = (sys.pot.big_r, dom.eps, &sys.neighbors);
    let mut cells = CellList::pays(&pos, eps).then(|| CellList::new(&pos, eps));
    // jitter agent by agent, each move kept only if it leaves the state admissible (a draw
    // per try, so the stream stays reproducible). Only agent i's pairs change with its move,
    // so they are all that is checked — those within ε found in a cell list: O(deg + agents
    // near i) per try, with the same outcome as checking every pair whenever the formation
    // started admissible (and the final check below refuses the draw when it did not)
    for i in 0..sys.n {
        for _ in 0..16 {
            let d = [rng.range(-dom.jitter, dom.jitter), rng.range(-dom.jitter, dom.jitter)];
            let old = pos[i];
            pos[i] = [old[0] + d[0], old[1] + d[1]];
            if let Some(c) = cells.as_mut() {
                c.relocate(i, old, pos[i]);
            }
            if geometry::admissible_at(cells.as_ref(), &pos, nb, i, big_r, eps) {
                break;
            }
            if let Some(c) = cells.as_mut() {
                c.relocate(i, pos[i], old);
            }
            pos[i] = old;
        }
    }
    let th = sys.theta.iter().map(|&th| th + rng.range(-dom.estimate, dom.estimate)).collect();
    if let Some(mu) = margin {
        repair(sys, t, &home, &mut pos, &mut cells, dom, mu, rng);
    }
    for (i, p) in pos.iter().enumerate() {
        x[i * m] = *p;
    }
    geometry::admissible(&pos, nb, big_r, eps).then_some(Point { t, x, th })
}

/// Redraw the jitter of the agents within μ of a switching surface (see [`draw_away`]);
/// `cells` is the cell list of side ε of `pos`, kept up to date.
#[allow(clippy::too_many_arguments)]
fn repair<M: Dynamics>(
    sys: &System<M>,
    t: f64,
    home: &[[f64; 2]],
    pos: &mut [[f64; 2]],
    cells: &mut Option<CellList>,
    dom: &Domain,
    mu: f64,
    rng: &mut SplitMix,
) {
    let (big_r, eps, nb, reach) = (sys.pot.big_r, dom.eps, &sys.neighbors, sys.pot.r + mu);
    for _ in 0..4 {
        let near = near_switching(sys, t, pos, mu);
        if near.is_empty() {
            return;
        }
        let mut far = CellList::pays(pos, reach).then(|| CellList::new(pos, reach));
        for i in near {
            for _ in 0..16 {
                let d = [rng.range(-dom.jitter, dom.jitter), rng.range(-dom.jitter, dom.jitter)];
                let old = pos[i];
                let new = [home[i][0] + d[0], home[i][1] + d[1]];
                pos[i] = new;
                for c in [cells.as_mut(), far.as_mut()].into_iter().flatten() {
                    c.relocate(i, old, new);
                }
                if geometry::admissible_at(cells.as_ref(), pos, nb, i, big_r, eps)
                    && agent_away(sys, t, pos, far.as_ref(), i, mu)
                {
                    break;
                }
                for c in [cells.as_mut(), far.as_mut()].into_iter().flatten() {
                    c.relocate(i, new, old);
                }
                pos[i] = old;
            }
        }
    }
}

/// The agents (ascending) within μ of ∂Ω or in a pair within μ of distance r.
fn near_switching<M: Dynamics>(sys: &System<M>, t: f64, pos: &[[f64; 2]], mu: f64) -> Vec<usize> {
    let c = sys.region.centre(t);
    let (r0, r) = (sys.pot.r0, sys.pot.r);
    let mut near: Vec<bool> = pos.iter().map(|&q| (geometry::dist(q, c) - r0).abs() <= mu).collect();
    let mut mark = |i: usize, j: usize| {
        if (geometry::dist(pos[i], pos[j]) - r).abs() <= mu {
            near[i] = true;
            near[j] = true;
        }
        true
    };
    if CellList::pays(pos, r + mu) {
        geometry::close_pairs(pos, r + mu, &mut mark);
    } else {
        for i in 0..pos.len() {
            for j in i + 1..pos.len() {
                mark(i, j);
            }
        }
    }
    (0..pos.len()).filter(|&i| near[i]).collect()
}

/// Whether agent i is farther than μ from ∂Ω and from distance r to every other agent
/// (`cells` of side ≥ r + μ, or every pair compared).
fn agent_away<M: Dynamics>(
    sys: &System<M>,
    t: f64,
    pos: &[[f64; 2]],
    cells: Option<&CellList>,
    i: usize,
    mu: f64,
) -> bool {
    let q = pos[i];
    let away = |j: usize| j == i || (geometry::dist(q, pos[j]) - sys.pot.r).abs() > mu;
    (geometry::dist(q, sys.region.centre(t)) - sys.pot.r0).abs() > mu
        && match cells.filter(|c| c.covers(q)) {
            Some(c) => c.near(q).all(away),
            None => (0..pos.len()).all(away),
        }
}

/// Distance of a state from the switching surfaces |q − q_0| = r_0 and |q̃_ij| = r, or r
/// when that is smaller: min(distance, r). A pair within r of its surface is closer than
/// 2r, so the pairs are those a cell list of side 2r finds — O(N + close pairs) — and the
/// value is exact whenever it is below r (every use compares it with a margin far below r).
pub fn distance_to_switching<M: Dynamics>(sys: &System<M>, pt: &Point<f64>) -> f64 {
    let l = sys.layout();
    let c = sys.region.centre(pt.t);
    let pos: Vec<[f64; 2]> = (0..sys.n).map(|i| pt.x[l.pos(i)]).collect();
    let r = sys.pot.r;
    let mut dmin = pos.iter().fold(r, |a, &q| a.min((geometry::dist(q, c) - sys.pot.r0).abs()));
    let mut pair = |i: usize, j: usize| {
        dmin = dmin.min((geometry::dist(pos[i], pos[j]) - r).abs());
        true
    };
    if CellList::pays(&pos, 2.0 * r) {
        geometry::close_pairs(&pos, 2.0 * r, &mut pair);
    } else {
        for i in 0..pos.len() {
            for j in i + 1..pos.len() {
                pair(i, j);
            }
        }
    }
    dmin
}

/// Positions of N agents whose communication graph (pairs within R) is connected: each new
/// agent placed at a distance drawn from `spacing` (as fractions of R) from a random earlier
/// one, kept only if it is farther than `min_dist` from every agent and no pair lies within
/// `eps` of R. The generator behind the tests' random formations.
pub fn connected_formation(
    n: usize,
    centre: [f64; 2],
    big_r: f64,
    spacing: (f64, f64),
    min_dist: f64,
    eps: f64,
    rng: &mut SplitMix,
) -> Vec<[f64; 2]> {
    let mut pos = vec![centre];
    while pos.len() < n {
        let anchor = pos[(rng.uniform() * pos.len() as f64) as usize % pos.len()];
        let d = rng.range(spacing.0, spacing.1) * big_r;
        let a = rng.range(0.0, std::f64::consts::TAU);
        let q = [anchor[0] + d * a.cos(), anchor[1] + d * a.sin()];
        let ok = pos.iter().all(|p| {
            let dd = geometry::dist(*p, q);
            dd > min_dist && (dd - big_r).abs() > eps
        });
        if ok {
            pos.push(q);
        }
    }
    pos
}
