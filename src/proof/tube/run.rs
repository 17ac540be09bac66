//! The tube over a horizon: steps until t_end or until a step cannot be validated, and
//! what the boxes prove about distances and the region.

use super::flow::{ClosedLoop, Field};
use super::step::{step, Failure, Set};
use crate::model::Dynamics;
use crate::point::Point;
use crate::scalar::Interval;
use crate::system::{CollisionPairs, System};

/// How a tube is computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// the initial box: every coordinate within this of the initial state's
    pub radius: f64,
    /// the horizon (s)
    pub t_end: f64,
    /// the step size is chosen so that the centre's Taylor remainder is at most tol·h wide
    /// per step (so the centre contributes about tol·T to the width at T); it never decides
    /// soundness, only the width
    pub tol: f64,
    /// the first step (s)
    pub first_step: f64,
    /// the largest step (s)
    pub max_step: f64,
    /// a wall-clock limit: the tube stops at the first step after it ([`End::TimeLimit`])
    pub deadline: Option<std::time::Instant>,
    /// the most intervals the pieces may hold (pieces × 2 × dimension): the tube stops
    /// there ([`End::Budget`]), so that memory stays bounded whatever T and tol
    pub max_intervals: usize,
}

/// The default [`Settings::max_intervals`]: 5·10⁷ intervals, 800 MB.
pub const MAX_INTERVALS: usize = 50_000_000;

impl Settings {
    /// The defaults for a horizon and a radius.
    pub fn new(radius: f64, t_end: f64) -> Settings {
        Settings {
            radius,
            t_end,
            tol: 1e-8,
            first_step: 1e-4,
            max_step: 0.05,
            deadline: None,
            max_intervals: MAX_INTERVALS,
        }
    }
    /// The smallest step tried before the tube stops.
    pub fn min_step(&self) -> f64 {
        1e-9 * self.t_end.max(1.0)
    }
}

/// One validated step: a box holding every state of every trajectory from the initial
/// box at every time of [t0, t1].
#[derive(Debug, Clone, PartialEq)]
pub struct Piece {
    /// [t0, t1]
    pub t: [f64; 2],
    /// the box, in the integrator's coordinates (X then Θ̂)
    pub hull: Vec<Interval>,
    /// the box at t1 alone (narrower: without the motion over the step)
    pub end: Vec<Interval>,
}

/// Why the tube ends where it does.
#[derive(Debug, Clone, PartialEq)]
pub enum End {
    /// it reached t_end
    Reached,
    /// a signal asked it to stop
    Interrupted,
    /// the wall-clock limit of its settings passed
    TimeLimit,
    /// its pieces reached the budget of its settings (`max_intervals`)
    Budget,
    /// no step down to the smallest could be validated
    Stuck(Failure),
}

/// A tube: the pieces covering [0, reached] and the set at `reached`.
#[derive(Debug, Clone)]
pub struct Tube {
    /// how it was computed
    pub settings: Settings,
    /// consecutive pieces from the initial time
    pub pieces: Vec<Piece>,
    /// the set at the end of the last piece
    pub end_set: Set,
    /// why it ends there
    pub end: End,
    /// steps tried and not validated (then retried smaller)
    pub failed_steps: usize,
}

impl Tube {
    /// The time up to which the tube holds the trajectories.
    pub fn reached(&self) -> f64 {
        self.end_set.t
    }
}

/// The tube of the field `f` from the box `initial` ± radius (Lohner's method; the theorem
/// in proofs/validated-integration.md).
/// `progress` is told the time reached after each step.
pub fn enclose_field<F: Field>(f: &F, t0: f64, initial: &[f64], set: &Settings, mut progress: impl FnMut(f64)) -> Tube {
    let mut s = Set::from_box(t0, initial, set.radius);
    let mut pieces = Vec::new();
    let mut h = set.first_step.min(set.max_step);
    let mut failed = 0;
    let t_end = t0 + set.t_end;
    let end = loop {
        if s.t >= t_end {
            break End::Reached;
        }
        if crate::interrupt::requested() {
            break End::Interrupted;
        }
        if set.deadline.is_some_and(|d| std::time::Instant::now() >= d) {
            break End::TimeLimit;
        }
        if (pieces.len() + 1) * 2 * initial.len() > set.max_intervals {
            break End::Budget;
        }
        let remaining = t_end - s.t;
        // the last step lands on t_end exactly; a step just short of it is stretched
        let t1 = if h >= remaining * 0.999_999 { t_end } else { s.t + h };
        let hk = t1 - s.t;
        match step(f, &s, t1) {
            Ok(adv) => {
                pieces.push(Piece { t: [s.t, t1], hull: adv.segment, end: adv.set.hull.clone() });
                let grow = if adv.remainder > 0.0 {
                    (0.9 * (set.tol * hk / adv.remainder).powf(1.0 / 3.0)).clamp(0.2, 2.0)
                } else {
                    2.0
                };
                // never below the smallest step: a tol too small for the field only widens
                // the tube there, it does not make the steps vanish
                h = (hk * grow).clamp(set.min_step(), set.max_step);
                s = adv.set;
                progress(s.t);
            }
            Err(e) => {
                failed += 1;
                h = hk / 4.0;
                if h < set.min_step() {
                    break End::Stuck(e);
                }
            }
        }
    };
    Tube { settings: *set, pieces, end_set: s, end, failed_steps: failed }
}

/// The tube of a scenario's closed loop from its initial state; `None` for a user's law.
pub fn enclose<M: Dynamics>(
    sys: &System<M>,
    initial: &Point<f64>,
    set: &Settings,
    progress: impl FnMut(f64),
) -> Option<Tube> {
    let f = ClosedLoop::new(sys)?;
    Some(enclose_field(&f, initial.t, &initial.to_state(), set, progress))
}

/// Recompute the tube from its settings and check that every piece holds the recomputed
/// one (the computation is deterministic): the first piece that does not, in words.
pub fn verify_field<F: Field>(f: &F, t0: f64, initial: &[f64], tube: &Tube) -> Result<(), String> {
    let again = enclose_field(f, t0, initial, &tube.settings, |_| {});
    if again.pieces.len() < tube.pieces.len() {
        return Err(format!("the recomputed tube has {} pieces, the tube {}", again.pieces.len(), tube.pieces.len()));
    }
    for (k, (a, b)) in tube.pieces.iter().zip(&again.pieces).enumerate() {
        if a.t != b.t {
            return Err(format!("piece {k}: times {:?}, recomputed {:?}", a.t, b.t));
        }
        if let Some(c) = (0..a.hull.len()).find(|&c| !(a.hull[c].lo <= b.hull[c].lo && b.hull[c].hi <= a.hull[c].hi)) {
            return Err(format!(
                "piece {k} (t ∈ [{}, {}]), coordinate {c}: [{:e}, {:e}] does not hold the recomputed [{:e}, {:e}]",
                a.t[0], a.t[1], a.hull[c].lo, a.hull[c].hi, b.hull[c].lo, b.hull[c].hi
            ));
        }
    }
    Ok(())
}

/// What a tube proves about the distances and the region, each an enclosure over every
/// time of [t0, reached] and every trajectory from the initial box.
#[derive(Debug, Clone, PartialEq)]
pub struct Proves {
    /// min over all pairs of |q_i − q_j| (∞ for one agent)
    pub min_pair_distance: Interval,
    /// min over the pairs carrying a collision potential (∞ when none)
    pub min_collision_pair_distance: Interval,
    /// max over neighbour pairs (0 when none)
    pub max_neighbor_distance: Interval,
    /// the first piece over which every agent is proved inside Ω at every time
    pub all_inside: Option<[f64; 2]>,
}

fn distance(h: &[Interval], ix: usize, jx: usize) -> Interval {
    let dx = h[ix] - h[jx];
    let dy = h[ix + 1] - h[jx + 1];
    (dx.sqr() + dy.sqr()).sqrt()
}

/// [min, min] of the lower and upper ends: where the minimum of a function over the union
/// of the pieces lies, given an enclosure of it over each.
fn lower(acc: Interval, d: Interval) -> Interval {
    Interval::new(acc.lo.min(d.lo), acc.hi.min(d.hi))
}

fn upper(acc: Interval, d: Interval) -> Interval {
    Interval::new(acc.lo.max(d.lo), acc.hi.max(d.hi))
}

/// The enclosures of [`Proves`] from a tube of `sys`'s closed loop.
pub fn proves<M: Dynamics>(sys: &System<M>, tube: &Tube) -> Proves {
    let l = sys.layout();
    let n = sys.n;
    let graph = crate::geometry::graph_pairs(&sys.neighbors);
    let inf = Interval::point(f64::INFINITY);
    let (mut all, mut coll, mut neigh) = (inf, inf, Interval::ZERO);
    let mut inside = None;
    let at = |i: usize| 2 * l.pos(i);
    let r0 = Interval::point(sys.pot.r0);
    for p in &tube.pieces {
        for i in 0..n {
            for j in i + 1..n {
                let d = distance(&p.hull, at(i), at(j));
                all = lower(all, d);
                let carries = match sys.collision_pairs {
                    CollisionPairs::Sensed => true,
                    CollisionPairs::Neighbors => sys.is_neighbor(i, j),
                };
                if carries {
                    coll = lower(coll, d);
                }
            }
        }
        for &(i, j) in &graph {
            neigh = upper(neigh, distance(&p.hull, at(i), at(j)));
        }
        if inside.is_none() {
            let c = sys.region.centre(Interval::new(p.t[0], p.t[1]));
            let all_in = (0..n).all(|i| {
                let k = at(i);
                ((p.hull[k] - c[0]).sqr() + (p.hull[k + 1] - c[1]).sqr()).hi <= r0.sqr().lo
            });
            if all_in {
                inside = Some(p.t);
            }
        }
    }
    Proves {
        min_pair_distance: all,
        min_collision_pair_distance: coll,
        max_neighbor_distance: neigh,
        all_inside: inside,
    }
}
