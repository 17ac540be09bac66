//! What one simulated run measures for the trajectory claims: its robustness margins
//! ([`Margins`], negative = the claim fails on it), how a close pair met ([`Encounter`]),
//! and the initial conditions that keep the scenario's assumptions ([`draw_initial`]).

use crate::certify::property::Property;
use crate::certify::search::sampling::{self, SplitMix};
use crate::certify::spec::PropertySpec;
use crate::controller::custom::LawFailure;
use crate::geometry;
use crate::model::Dynamics;
use crate::point::Point;
use crate::sim::{self, SimSettings};
use crate::system::System;
use serde::{Deserialize, Serialize};

/// Robustness margins of one run (negative = the claim fails on it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Margins {
    /// min over time and all pairs of (distance − safety distance) (m)
    #[serde(with = "crate::io::nonfinite")]
    pub collision: f64,
    /// the pair (0-based) and time of that minimum
    pub collision_at: (usize, usize, f64),
    /// min over time of the distance between collision pairs (m; ∞ if none came within r)
    #[serde(with = "crate::io::nonfinite")]
    pub min_collision_pair: f64,
    /// min over time and collision pairs of (distance − safety distance) (m)
    #[serde(with = "crate::io::nonfinite")]
    pub collision_pair: f64,
    /// the collision pair (0-based) and time of that minimum
    pub collision_pair_at: (usize, usize, f64),
    /// max over time of the largest neighbour distance (m)
    #[serde(with = "crate::io::nonfinite")]
    pub max_neighbor: f64,
    /// min over time of (R − largest neighbour distance) (m)
    #[serde(with = "crate::io::nonfinite")]
    pub connectivity: f64,
    /// the neighbour pair (0-based) and time of that minimum
    pub connectivity_at: (usize, usize, f64),
    /// r_0 − largest distance of an agent from q_0 at the final time (m)
    #[serde(with = "crate::io::nonfinite")]
    pub region: f64,
    /// largest |θ̂_{i,l}| seen
    #[serde(with = "crate::io::nonfinite")]
    pub max_theta_hat: f64,
    /// largest rise of V_m above its lowest value so far, relative to max(1, |V_m(0)|),
    /// and when
    #[serde(with = "crate::io::nonfinite::pair")]
    pub v_rise: (f64, f64),
    /// whether the run reached t_end
    pub complete: bool,
    /// whether the wall-clock limit cut the run (then region_convergence says nothing)
    pub truncated: bool,
}

/// Simulate from `initial` and measure the margins; the simulated run beside them. A run
/// where a user's control law failed measures nothing: its failure instead.
pub fn simulate_margins<M: Dynamics>(
    sys: &System<M>,
    initial: &Point<f64>,
    set: &SimSettings,
    safety: f64,
    deadline: Option<std::time::Instant>,
) -> Result<(Margins, sim::Run), LawFailure> {
    let run = sim::simulate_monitored(sys, initial, set, deadline);
    if let Some(f) = &run.failure {
        return Err(f.clone());
    }
    let truncated = matches!(run.stop, sim::Stop::Deadline { .. });
    // every margin from the accepted steps and the interpolant between them
    // (sim::Extremes), never from the output grid
    let e = &run.extremes;
    let (min_pair, pair, at) = e.min_pair;
    let (min_cp, cpair, cat) = e.min_collision_pair;
    let (max_nb, npair, nat) = e.max_neighbor;
    let mut g = Margins {
        collision: min_pair - safety,
        collision_at: (pair.0, pair.1, at),
        min_collision_pair: min_cp,
        collision_pair: min_cp - safety,
        collision_pair_at: (cpair.0, cpair.1, cat),
        max_neighbor: max_nb,
        connectivity: sys.pot.big_r - max_nb,
        connectivity_at: (npair.0, npair.1, nat),
        region: f64::NEG_INFINITY,
        max_theta_hat: 0.0,
        v_rise: e.v_rise.unwrap_or((f64::NEG_INFINITY, 0.0)),
        complete: run.stop == sim::Stop::ReachedEnd,
        truncated,
    };
    for s in &run.samples {
        g.max_theta_hat = s.point.th.iter().fold(g.max_theta_hat, |a, b| a.max(b.abs()));
    }
    if let Some(last) = run.samples.last() {
        let l = sys.layout();
        let c = sys.region.centre(last.point.t);
        let far = (0..sys.n).map(|i| geometry::dist(last.point.x[l.pos(i)], c)).fold(0.0, f64::max);
        g.region = sys.pot.r0 - far;
    }
    if truncated {
        g.region = f64::NAN;
    } else if !g.complete {
        // a run that stopped early (a barrier breach, a blow-up) did not end inside Ω
        g.region = g.region.min(-0.0);
    }
    Ok((g, run))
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
    // only agent i's pairs change with its move: they are all that is checked (those within
    // R + ε found in a cell list), with the outcome of checking every pair whenever the
    // formation started keeping the graph; the final check refuses a draw that does not
    let (big_r, eps, nb) = (sys.pot.big_r, dom.eps, &sys.neighbors);
    let mut pos: Vec<[f64; 2]> = x.iter().step_by(m).copied().collect();
    let mut cells = geometry::CellList::pays(&pos, big_r + eps).then(|| geometry::CellList::new(&pos, big_r + eps));
    for i in 0..sys.n {
        for _ in 0..16 {
            let old = pos[i];
            pos[i] = [old[0] + rng.range(-dom.jitter, dom.jitter), old[1] + rng.range(-dom.jitter, dom.jitter)];
            if let Some(c) = cells.as_mut() {
                c.relocate(i, old, pos[i]);
            }
            if geometry::keeps_graph_at(cells.as_ref(), &pos, nb, i, big_r, eps) {
                break;
            }
            if let Some(c) = cells.as_mut() {
                c.relocate(i, pos[i], old);
            }
            pos[i] = old;
        }
    }
    for (i, p) in pos.iter().enumerate() {
        x[i * m] = *p;
    }
    geometry::keeps_graph(&pos, nb, big_r, eps).then(|| Point { t: initial.t, x, th: initial.th.clone() })
}

impl Margins {
    /// The pair (0-based) a collision claim's margin is attained by.
    pub fn pair_of(&self, p: Property) -> Option<(usize, usize)> {
        match p {
            Property::CollisionAvoidance => Some((self.collision_at.0, self.collision_at.1)),
            Property::CollisionPairAvoidance if self.collision_pair.is_finite() => {
                Some((self.collision_pair_at.0, self.collision_pair_at.1))
            }
            Property::Connectivity => Some((self.connectivity_at.0, self.connectivity_at.1)),
            _ => None,
        }
    }
    /// When the claim's margin is attained (s).
    pub fn time_of(&self, p: Property) -> Option<f64> {
        match p {
            Property::CollisionAvoidance => Some(self.collision_at.2),
            Property::CollisionPairAvoidance => Some(self.collision_pair_at.2),
            Property::Connectivity => Some(self.connectivity_at.2),
            Property::LyapunovAlongRuns => Some(self.v_rise.1),
            _ => None,
        }
    }
}

/// The margin a trajectory claim is judged by (negative = violated); for
/// region_convergence, r_0 − the farthest agent's distance from q_0 at t_end.
pub fn trajectory_margin(g: &Margins, p: Property, spec: &PropertySpec) -> f64 {
    match p {
        Property::CollisionAvoidance => g.collision,
        Property::CollisionPairAvoidance => g.collision_pair,
        Property::Connectivity => g.connectivity,
        Property::LyapunovAlongRuns => spec.tolerances.v_rise - g.v_rise.0.max(0.0),
        _ => g.region,
    }
}

/// How the closest pair of a collision witness behaves, by one rule (docs/formats.md,
/// "outcome classes"): a pair still closer than the safety distance at the run's end
/// [`Converges`](Encounter::Converges) — it stays together, whatever its distance does in
/// between — and a pair at least the safety distance apart again at the end
/// [`PassesClose`](Encounter::PassesClose).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Encounter {
    /// still closer than the safety distance at the run's end
    Converges {
        /// the agents (1-based)
        agents: [usize; 2],
        /// their distance at t_end (m)
        distance_at_end: f64,
        /// d ln(distance) / dt over the last fifth of the run (1/s): negative while the
        /// pair is still closing
        log_rate: f64,
        /// the smallest distance (m)
        #[serde(default)]
        closest: f64,
        /// when (s)
        #[serde(default)]
        at: f64,
    },
    /// closer than the safety distance once, at least the safety distance apart at the
    /// run's end
    PassesClose {
        /// the agents (1-based)
        agents: [usize; 2],
        /// the smallest distance (m)
        closest: f64,
        /// when (s)
        at: f64,
        /// their distance at t_end (m)
        distance_at_end: f64,
    },
}

impl Encounter {
    /// The encounter of agents `pair` (0-based) along `run`, against the safety distance
    /// `safety` (m).
    pub fn of<M: Dynamics>(sys: &System<M>, run: &sim::Run, pair: (usize, usize), safety: f64) -> Option<Encounter> {
        let l = sys.layout();
        let d: Vec<(f64, f64)> = run
            .samples
            .iter()
            .map(|s| (s.point.t, geometry::dist(s.point.x[l.pos(pair.0)], s.point.x[l.pos(pair.1)])))
            .collect();
        Encounter::from_distances([pair.0 + 1, pair.1 + 1], &d, safety)
    }

    /// The encounter of the pair `agents` (1-based) from its distance `d` as (t, m) pairs in
    /// time order; None without samples or when a distance is not finite.
    pub fn from_distances(agents: [usize; 2], d: &[(f64, f64)], safety: f64) -> Option<Encounter> {
        if d.iter().any(|x| !x.0.is_finite() || !x.1.is_finite()) {
            return None;
        }
        let (&(t_end, d_end), &(at, closest)) = (d.last()?, d.iter().min_by(|a, b| a.1.total_cmp(&b.1))?);
        let tail = &d[(4 * d.len() / 5).min(d.len().saturating_sub(2))..];
        let (t0, d0) = tail[0];
        let log_rate = if t_end > t0 && d0 > 0.0 && d_end > 0.0 { (d_end / d0).ln() / (t_end - t0) } else { 0.0 };
        Some(if d_end < safety {
            Encounter::Converges { agents, distance_at_end: d_end, log_rate, closest, at }
        } else {
            Encounter::PassesClose { agents, closest, at, distance_at_end: d_end }
        })
    }

    /// One sentence.
    pub fn describe(&self) -> String {
        use crate::numfmt::sig;
        match self {
            Encounter::Converges { agents, distance_at_end, log_rate, closest, at } => format!(
                "agents {} and {} stay closer than the safety distance: {} m apart at t_end ({}, d ln d/dt = {} /s over the last fifth of the run), closest {} m at t = {at:.2} s",
                agents[0],
                agents[1],
                sig(*distance_at_end, 3),
                if *log_rate < 0.0 { "still closing" } else { "not closing" },
                sig(*log_rate, 3),
                sig(*closest, 3),
            ),
            Encounter::PassesClose { agents, closest, at, distance_at_end } => format!(
                "agents {} and {} pass close once: {} m at t = {at:.2} s, {} m apart at t_end",
                agents[0],
                agents[1],
                sig(*closest, 3),
                sig(*distance_at_end, 3)
            ),
        }
    }
}

/// The threshold a trajectory claim's measured quantity is compared with, from the spec:
/// the safety distance for the collision claims, the tolerance for V_m's rise, else 0.
pub fn threshold<M: Dynamics>(sys: &System<M>, spec: &PropertySpec, p: Property) -> f64 {
    match p {
        Property::CollisionAvoidance | Property::CollisionPairAvoidance => spec.safety_fraction * sys.pot.r,
        Property::LyapunovAlongRuns => spec.tolerances.v_rise,
        _ => 0.0,
    }
}

/// A stop's name, for notes.
pub fn stop_name(stop: &crate::sim::Stop) -> String {
    use crate::sim::Stop;
    match stop {
        Stop::ReachedEnd => "reached t_end".into(),
        Stop::Event { t, .. } => format!("a barrier breach at t = {t:.3} s"),
        Stop::Deadline { t } => format!("the time limit at t = {t:.3} s"),
        Stop::NonFinite { t } => format!("non-finite at t = {t:.3} s"),
        Stop::StepSizeCollapsed { t, .. } => format!("step size collapsed at t = {t:.3} s"),
        Stop::StepLimit { t, .. } => format!("step limit at t = {t:.3} s"),
        Stop::Failed { message, .. } => message.clone(),
    }
}
