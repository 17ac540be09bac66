//! Trajectory claims (Theorem 1): no two agents collide, neighbour pairs stay closer than
//! R, every agent ends inside Ω, and the estimates stay bounded — checked on simulated
//! runs from the scenario's own initial state and from sampled initial conditions that
//! keep the scenario's assumptions (the same neighbour graph, no pair at R).

use crate::model::Dynamics;
use crate::sampling::{self, SplitMix};
use crate::scenario::SimSettings;
use crate::sim;
use crate::system::{Point, System};

/// Robustness margins of one run (negative = the claim fails on it).
#[derive(Debug, Clone)]
pub struct Margins {
    /// min over time and all pairs of (distance − safety distance) (m)
    pub collision: f64,
    /// the pair (0-based) and time of that minimum
    pub collision_at: (usize, usize, f64),
    /// min over time of the distance between collision pairs (m; ∞ if none came within r)
    pub min_collision_pair: f64,
    /// max over time of the largest neighbour distance (m)
    pub max_neighbor: f64,
    /// min over time of (R − largest neighbour distance) (m)
    pub connectivity: f64,
    /// the neighbour pair (0-based) and time of that minimum
    pub connectivity_at: (usize, usize, f64),
    /// r_0 − largest distance of an agent from q_0 at the final time (m)
    pub region: f64,
    /// largest |θ̂_{i,l}| seen
    pub max_theta_hat: f64,
    /// whether the run reached t_end
    pub complete: bool,
    /// whether the wall-clock limit cut the run (then region_convergence says nothing)
    pub truncated: bool,
}

/// Simulate from `initial` and measure the margins.
pub fn margins<M: Dynamics>(
    sys: &System<M>,
    initial: &Point<f64>,
    set: &SimSettings,
    safety: f64,
    deadline: Option<std::time::Instant>,
) -> Margins {
    simulate_margins(sys, initial, set, safety, deadline).0
}

/// [`margins`], with the simulated run.
pub fn simulate_margins<M: Dynamics>(
    sys: &System<M>,
    initial: &Point<f64>,
    set: &SimSettings,
    safety: f64,
    deadline: Option<std::time::Instant>,
) -> (Margins, sim::Run) {
    let run = sim::simulate_until(sys, initial, set, deadline, |_| {});
    let truncated = matches!(&run.stop, crate::integrator::Stop::Event { reason, .. } if reason == sim::DEADLINE);
    let mut g = Margins {
        collision: f64::INFINITY,
        collision_at: (0, 0, 0.0),
        min_collision_pair: f64::INFINITY,
        max_neighbor: 0.0,
        connectivity: f64::INFINITY,
        connectivity_at: (0, 0, 0.0),
        region: f64::NEG_INFINITY,
        max_theta_hat: 0.0,
        complete: run.stop == crate::integrator::Stop::ReachedEnd,
        truncated,
    };
    for s in &run.samples {
        let d = &s.dist;
        if d.min_pair - safety < g.collision {
            g.collision = d.min_pair - safety;
            g.collision_at = (d.min_pair_agents.0, d.min_pair_agents.1, s.point.t);
        }
        g.min_collision_pair = g.min_collision_pair.min(d.min_collision_pair);
        g.max_neighbor = g.max_neighbor.max(d.max_neighbor);
        if sys.pot.big_r - d.max_neighbor < g.connectivity {
            g.connectivity = sys.pot.big_r - d.max_neighbor;
            g.connectivity_at = (d.max_neighbor_agents.0, d.max_neighbor_agents.1, s.point.t);
        }
        g.max_theta_hat = s.point.th.iter().fold(g.max_theta_hat, |a, b| a.max(b.abs()));
    }
    if let Some(last) = run.samples.last() {
        let m = sys.m();
        let c = sys.region.centre(last.point.t);
        let far = (0..sys.n)
            .map(|i| ((last.point.x[i * m][0] - c[0]).powi(2) + (last.point.x[i * m][1] - c[1]).powi(2)).sqrt())
            .fold(0.0, f64::max);
        g.region = sys.pot.r0 - far;
    }
    if truncated {
        g.region = f64::NAN;
    } else if !g.complete {
        // a run that stopped early (a barrier breach, a blow-up) did not end inside Ω
        g.region = g.region.min(-0.0);
    }
    (g, run)
}

/// An initial condition satisfying the scenario's assumptions: the formation jittered
/// with the same neighbour graph (neighbours closer than R − ε, others farther than
/// R + ε, all pairs farther than ε) and moved up to `offset` from where it started;
/// higher states and estimates as in the scenario.
pub fn draw_initial<M: Dynamics>(
    sys: &System<M>,
    initial: &Point<f64>,
    dom: &sampling::Domain,
    rng: &mut SplitMix,
) -> Option<Point<f64>> {
    let m = sys.m();
    let ang = rng.range(0.0, std::f64::consts::TAU);
    let rad = dom.offset * rng.uniform().sqrt();
    let mut x = initial.x.clone();
    for i in 0..sys.n {
        x[i * m][0] += rad * ang.cos();
        x[i * m][1] += rad * ang.sin();
    }
    let keeps_graph = |x: &[[f64; 2]]| {
        let pos: Vec<[f64; 2]> = x.iter().step_by(m).copied().collect();
        keeps_graph(&pos, &sys.neighbors, sys.pot.big_r, dom.eps)
    };
    for i in 0..sys.n {
        for _ in 0..16 {
            let old = x[i * m];
            x[i * m] = [old[0] + rng.range(-dom.jitter, dom.jitter), old[1] + rng.range(-dom.jitter, dom.jitter)];
            if keeps_graph(&x) {
                break;
            }
            x[i * m] = old;
        }
    }
    keeps_graph(&x).then(|| Point { t: initial.t, x, th: initial.th.clone() })
}

/// Whether positions keep the graph `nb` with margin ε: neighbour pairs closer than R − ε,
/// other pairs farther than R + ε, every pair farther than ε.
pub fn keeps_graph(pos: &[[f64; 2]], nb: &[Vec<usize>], big_r: f64, eps: f64) -> bool {
    let n = pos.len();
    (0..n).all(|i| {
        (i + 1..n).all(|j| {
            let (a, b) = (pos[i], pos[j]);
            let d = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
            d > eps && if nb[i].binary_search(&j).is_ok() { d < big_r - eps } else { d > big_r + eps }
        })
    })
}
