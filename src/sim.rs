//! Closed-loop simulation: plant + controller + adaptation law, integrated by DOP853,
//! with the per-sample quantities and the summary of contract.md.

use crate::controller;
use crate::error::{CorralError, Result};
use crate::field;
use crate::integrator::{self, Counts, Settings, Stop};
use crate::lyapunov;
use crate::model::Dynamics;
use crate::scenario::{Scenario, SimSettings};
use crate::system::{CollisionPairs, Point, System};
use serde::Serialize;
use std::io::Write;
use std::path::Path;

/// Flatten (X, Θ̂) into the integrator's vector.
pub fn pack(pt: &Point<f64>) -> Vec<f64> {
    let mut y: Vec<f64> = pt.x.iter().flat_map(|q| [q[0], q[1]]).collect();
    y.extend_from_slice(&pt.th);
    y
}

/// The point at time t of an integrator vector.
pub fn unpack<M: Dynamics>(sys: &System<M>, t: f64, y: &[f64]) -> Point<f64> {
    let nx = sys.n * sys.m();
    Point { t, x: (0..nx).map(|k| [y[2 * k], y[2 * k + 1]]).collect(), th: y[2 * nx..].to_vec() }
}

/// The closed-loop right-hand side (Ẋ, Θ̂̇) at a state. Outside the potentials' domain the
/// derivative is NaN, which makes the integrator reject the trial step.
pub fn rhs<M: Dynamics>(sys: &System<M>, t: f64, y: &[f64], dy: &mut [f64]) {
    let pt = unpack(sys, t, y);
    let st = sys.structure(&pt.x);
    let c = controller::control(sys, &st, &pt);
    let xd = sys.plant_field(&pt.x, &c.u);
    for (k, v) in xd.iter().enumerate() {
        dy[2 * k] = v[0];
        dy[2 * k + 1] = v[1];
    }
    dy[2 * xd.len()..].copy_from_slice(&c.theta_hat_dot);
}

/// Distances that the claims are about, at one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Distances {
    /// min over all pairs (∞ for N = 1)
    pub min_pair: f64,
    /// the pair (0-based) attaining it
    pub min_pair_agents: (usize, usize),
    /// min over the pairs that carry a collision potential (neighbours, or all with "sensed")
    pub min_collision_pair: f64,
    /// max over neighbour pairs (0 when there are none)
    pub max_neighbor: f64,
    /// the neighbour pair attaining it
    pub max_neighbor_agents: (usize, usize),
}

/// Pair distances at positions `x` (agent-major plant states).
pub fn distances<M: Dynamics>(sys: &System<M>, x: &[[f64; 2]]) -> Distances {
    let m = sys.m();
    let mut d = Distances {
        min_pair: f64::INFINITY,
        min_pair_agents: (0, 0),
        min_collision_pair: f64::INFINITY,
        max_neighbor: 0.0,
        max_neighbor_agents: (0, 0),
    };
    for i in 0..sys.n {
        for j in (i + 1)..sys.n {
            let (a, b) = (x[i * m], x[j * m]);
            let dist = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
            if dist < d.min_pair {
                d.min_pair = dist;
                d.min_pair_agents = (i, j);
            }
            let neighbor = sys.neighbors[i].binary_search(&j).is_ok();
            if neighbor || sys.collision_pairs == CollisionPairs::Sensed {
                d.min_collision_pair = d.min_collision_pair.min(dist);
            }
            if neighbor && dist > d.max_neighbor {
                d.max_neighbor = dist;
                d.max_neighbor_agents = (i, j);
            }
        }
    }
    d
}

/// One output sample of a simulation.
#[derive(Debug, Clone)]
pub struct Sample {
    /// the state
    pub point: Point<f64>,
    /// V_m
    pub v: f64,
    /// Σ_i P_{i,0}
    pub sum_target: f64,
    /// Σ_i Σ_{j∈H_i} P_{i,j}
    pub sum_collision: f64,
    /// pair distances
    pub dist: Distances,
    /// every agent inside Ω
    pub all_inside: bool,
}

/// A simulated run.
#[derive(Debug, Clone)]
pub struct Run {
    /// samples at the output times
    pub samples: Vec<Sample>,
    /// why it stopped
    pub stop: Stop,
    /// integrator counters
    pub counts: Counts,
    /// wall-clock time (s)
    pub wall_seconds: f64,
}

/// Evaluate the sample quantities at a state.
pub fn sample<M: Dynamics>(sys: &System<M>, point: Point<f64>) -> Sample {
    let st = sys.structure(&point.x);
    let v = lyapunov::lyapunov(sys, &st, &point);
    let c = sys.region.centre(point.t);
    let parts = field::potential(sys, &st.inter, &point.x, c);
    let dist = distances(sys, &point.x);
    let m = sys.m();
    let all_inside =
        (0..sys.n).all(|i| sys.pot.target_function([point.x[i * m][0] - c[0], point.x[i * m][1] - c[1]]) <= 0.0);
    Sample { point, v, sum_target: parts.target, sum_collision: parts.collision, dist, all_inside }
}

/// The stop reason of a run cut by [`simulate_until`]'s wall-clock deadline.
pub const DEADLINE: &str = "wall-clock limit reached";

/// Simulate the closed loop from `initial` with the scenario's settings.
pub fn simulate<M: Dynamics>(
    sys: &System<M>,
    initial: &Point<f64>,
    set: &SimSettings,
    progress: impl FnMut(f64),
) -> Run {
    simulate_until(sys, initial, set, None, progress)
}

/// [`simulate`], stopped (with the reason [`DEADLINE`]) once the wall clock passes `deadline`.
pub fn simulate_until<M: Dynamics>(
    sys: &System<M>,
    initial: &Point<f64>,
    set: &SimSettings,
    deadline: Option<std::time::Instant>,
    progress: impl FnMut(f64),
) -> Run {
    let start = std::time::Instant::now();
    let settings =
        Settings { rtol: set.rtol, atol: set.atol, h_max: set.output_dt.max(0.1), max_steps: 5_000_000, deadline };
    let y0 = pack(initial);
    let check = |t: f64, y: &[f64]| {
        let pt = unpack(sys, t, y);
        let d = distances(sys, &pt.x);
        if d.max_neighbor >= sys.pot.big_r {
            let (i, j) = d.max_neighbor_agents;
            return Some(format!(
                "barrier breach: neighbours {} and {} at distance {} ≥ R",
                i + 1,
                j + 1,
                d.max_neighbor
            ));
        }
        if d.min_collision_pair <= 0.0 {
            return Some("barrier breach: a collision pair reached distance 0".to_string());
        }
        None
    };
    let sol = integrator::integrate(
        |t, y, dy| rhs(sys, t, y, dy),
        initial.t,
        &y0,
        initial.t + set.t_end,
        set.output_dt,
        &settings,
        check,
        progress,
    );
    let samples = sol.t.iter().zip(&sol.y).map(|(&t, y)| sample(sys, unpack(sys, t, y))).collect();
    Run { samples, stop: sol.stop, counts: sol.counts, wall_seconds: start.elapsed().as_secs_f64() }
}

/// summary.json of `corral simulate` (field names as in contract.md).
#[derive(Debug, Clone, Serialize)]
#[allow(non_snake_case)]
pub struct Summary {
    /// scenario name
    pub scenario: String,
    /// controller, potentials, collision pairs
    pub controller: String,
    /// potentials option
    pub potentials: String,
    /// collision-pairs option
    pub collision_pairs: String,
    /// final time reached (s)
    pub t_end: f64,
    /// why the run stopped
    pub stop: Stop,
    /// first sample time after which every agent stays in Ω (null if never)
    pub all_inside_time: Option<f64>,
    /// Σ_i P_{i,0} at the end
    pub final_sum_target_potential: f64,
    /// Σ P_{i,j} at the end
    pub final_sum_collision_potential: f64,
    /// min over all pairs and all samples (m)
    pub min_pair_distance: f64,
    /// the agents (1-based) of that pair
    pub min_pair_agents: [usize; 2],
    /// min over collision pairs (m)
    pub min_collision_pair_distance: f64,
    /// max over neighbour pairs (m)
    pub max_neighbor_distance: f64,
    /// V_m(0)
    pub V0: f64,
    /// largest rise of V_m between consecutive samples (0 if it never rose)
    pub max_V_increase: f64,
    /// the time at which that rise ends (null if none)
    pub max_V_increase_time: Option<f64>,
    /// certified lower bound on collision-pair distances from V_m ≤ V0 (math.md §5)
    pub certified_min_separation: f64,
    /// certified upper bound on neighbour distances from V_m ≤ V0
    pub certified_max_neighbor_distance: f64,
    /// did every sample respect the certified bounds
    pub certified_bounds_respected: bool,
    /// accepted integrator steps
    pub steps: usize,
    /// rejected integrator steps
    pub rejected_steps: usize,
    /// right-hand-side evaluations
    pub rhs_evaluations: usize,
    /// wall-clock seconds of the integration and sampling
    pub wall_seconds: f64,
}

/// The summary of a run.
pub fn summarize<M: Dynamics>(s: &Scenario, sys: &System<M>, run: &Run) -> Summary {
    let first = &run.samples[0];
    let last = run.samples.last().unwrap_or(first);
    let v0 = first.v;
    let mut all_inside_time = None;
    for smp in run.samples.iter().rev() {
        if smp.all_inside {
            all_inside_time = Some(smp.point.t);
        } else {
            break;
        }
    }
    let (mut max_inc, mut max_inc_t) = (0.0_f64, None);
    for w in run.samples.windows(2) {
        let d = w[1].v - w[0].v;
        if d > max_inc {
            max_inc = d;
            max_inc_t = Some(w[1].point.t);
        }
    }
    let min_pair = run.samples.iter().min_by(|a, b| a.dist.min_pair.total_cmp(&b.dist.min_pair)).unwrap_or(first);
    let min_cp = run.samples.iter().map(|x| x.dist.min_collision_pair).fold(f64::INFINITY, f64::min);
    let max_nb = run.samples.iter().map(|x| x.dist.max_neighbor).fold(0.0, f64::max);
    let sep = sys.pot.certified_min_separation(v0);
    let nbd = sys.pot.certified_max_neighbor_distance(v0);
    Summary {
        scenario: s.name.clone(),
        controller: s.options.controller.clone(),
        potentials: s.options.potentials.clone(),
        collision_pairs: s.options.collision_pairs.clone(),
        t_end: last.point.t,
        stop: run.stop.clone(),
        all_inside_time,
        final_sum_target_potential: last.sum_target,
        final_sum_collision_potential: last.sum_collision,
        min_pair_distance: min_pair.dist.min_pair,
        min_pair_agents: [min_pair.dist.min_pair_agents.0 + 1, min_pair.dist.min_pair_agents.1 + 1],
        min_collision_pair_distance: min_cp,
        max_neighbor_distance: max_nb,
        V0: v0,
        max_V_increase: max_inc,
        max_V_increase_time: max_inc_t,
        certified_min_separation: sep,
        certified_max_neighbor_distance: nbd,
        certified_bounds_respected: min_cp >= sep && max_nb <= nbd,
        steps: run.counts.steps,
        rejected_steps: run.counts.rejected,
        rhs_evaluations: run.counts.rhs_evaluations,
        wall_seconds: run.wall_seconds,
    }
}

/// Write a file atomically: to `path.tmp` first, then rename, so that a failure never
/// leaves a half-written file in place of a good one.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = path.with_extension(format!("{}.tmp", path.extension().and_then(|e| e.to_str()).unwrap_or("")));
    let mut f = std::fs::File::create(&tmp).map_err(|e| CorralError::io(&tmp, e))?;
    f.write_all(bytes).map_err(|e| CorralError::io(&tmp, e))?;
    f.sync_all().map_err(|e| CorralError::io(&tmp, e))?;
    drop(f);
    std::fs::rename(&tmp, path).map_err(|e| CorralError::io(path, e))
}

/// Create an output directory (and parents); refuse a path that is an existing file.
pub fn ensure_dir(dir: &Path) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        return Err(CorralError::invalid("--out", dir.display(), "exists and is not a directory"));
    }
    std::fs::create_dir_all(dir).map_err(|e| CorralError::io(dir, e))
}

/// trajectory.csv of contract.md.
pub fn trajectory_csv<M: Dynamics>(sys: &System<M>, run: &Run) -> String {
    let (n, m, p) = (sys.n, sys.m(), sys.p());
    let mut h = vec!["t".to_string()];
    for i in 1..=n {
        for k in 1..=m {
            h.push(format!("q{i}_{k}_x"));
            h.push(format!("q{i}_{k}_y"));
        }
    }
    for i in 1..=n {
        for j in 1..=p {
            h.push(format!("theta_hat{i}_{j}"));
        }
    }
    for c in ["V", "sum_target_potential", "sum_collision_potential", "min_pair_distance", "max_neighbor_distance"] {
        h.push(c.to_string());
    }
    let mut out = h.join(",");
    out.push('\n');
    for s in &run.samples {
        let mut row = vec![format!("{}", s.point.t)];
        row.extend(s.point.x.iter().flat_map(|q| [format!("{}", q[0]), format!("{}", q[1])]));
        row.extend(s.point.th.iter().map(|v| format!("{v}")));
        let mp = if s.dist.min_pair.is_finite() { format!("{}", s.dist.min_pair) } else { String::new() };
        row.extend([
            format!("{}", s.v),
            format!("{}", s.sum_target),
            format!("{}", s.sum_collision),
            mp,
            format!("{}", s.dist.max_neighbor),
        ]);
        out.push_str(&row.join(","));
        out.push('\n');
    }
    out
}

/// `corral simulate`: run and write trajectory.csv and summary.json into `dir`.
pub fn simulate_to_dir(s: &Scenario, dir: &Path, progress: impl FnMut(f64)) -> Result<(Run, Summary)> {
    ensure_dir(dir)?;
    let run = simulate(&s.system, &s.initial, &s.sim, progress);
    let summary = summarize(s, &s.system, &run);
    write_atomic(&dir.join("trajectory.csv"), trajectory_csv(&s.system, &run).as_bytes())?;
    let json =
        serde_json::to_string_pretty(&summary).map_err(|e| CorralError::invalid("summary", "json", e.to_string()))?;
    write_atomic(&dir.join("summary.json"), json.as_bytes())?;
    Ok((run, summary))
}
