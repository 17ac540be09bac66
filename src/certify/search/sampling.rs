//! Seeded sampling of admissible states: the baseline of every search, and the sampler
//! behind `corral residuals`.

pub use crate::certify::spec::Domain;
use crate::geometry;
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

/// The pairs (i, j), j ≠ i, of one agent meet the rule of [`admissible`].
fn admissible_pairs_of<M: Dynamics>(sys: &System<M>, x: &[[f64; 2]], i: usize, eps: f64) -> bool {
    let l = sys.layout();
    let q = x[l.pos(i)];
    (0..l.n)
        .filter(|&j| j != i)
        .all(|j| geometry::pair_admissible(geometry::dist(q, x[l.pos(j)]), sys.is_neighbor(i, j), sys.pot.big_r, eps))
}

/// One draw: the initial formation jittered and moved to a random place around the
/// region, random higher states and estimates; None when it is not admissible.
pub fn draw<M: Dynamics>(
    sys: &System<M>,
    initial: &Point<f64>,
    dom: &Domain,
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
    // jitter agent by agent, each move kept only if it leaves the state admissible
    // (a draw per try, so the stream stays reproducible). Only agent i's pairs change with
    // its move, so they are all that is checked: O(N) per try, not O(N²), with the same
    // outcome as checking every pair whenever the formation started admissible (and the
    // final check below refuses the draw when it did not)
    for i in 0..sys.n {
        for _ in 0..16 {
            let d = [rng.range(-dom.jitter, dom.jitter), rng.range(-dom.jitter, dom.jitter)];
            let old = x[i * m];
            x[i * m] = [old[0] + d[0], old[1] + d[1]];
            if admissible_pairs_of(sys, &x, i, dom.eps) {
                break;
            }
            x[i * m] = old;
        }
    }
    let th = sys.theta.iter().map(|&th| th + rng.range(-dom.estimate, dom.estimate)).collect();
    admissible(sys, &x, dom.eps).then_some(Point { t, x, th })
}

/// Distance of a state from the switching surfaces |q − q_0| = r_0 and |q̃_ij| = r.
pub fn distance_to_switching<M: Dynamics>(sys: &System<M>, pt: &Point<f64>) -> f64 {
    let l = sys.layout();
    let c = sys.region.centre(pt.t);
    let mut dmin = f64::INFINITY;
    for i in 0..sys.n {
        let q = pt.x[l.pos(i)];
        dmin = dmin.min((geometry::dist(q, c) - sys.pot.r0).abs());
        for j in (i + 1)..sys.n {
            dmin = dmin.min((geometry::dist(q, pt.x[l.pos(j)]) - sys.pot.r).abs());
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
