//! The integrator's order, the closed-loop runs of the paper scenario, determinism, a
//! closed-form single agent, and the command line's handling of bad output paths.

use crate::common;

use corral::scenario::{Overrides, Scenario};
use corral::sim::dop853::{self as integrator, Settings};
use corral::sim::{self, Stop};
use std::process::Command;

/// ẏ = y cos t, y(0) = 1: y(t) = exp(sin t). Halving the step must divide the error by
/// about 2⁸ (order 8); the test accepts an observed order above 7.5 on a range of steps
/// where truncation dominates rounding. Non-autonomous, so every node c_i matters.
#[test]
fn dop853_has_order_eight() {
    let f = |t: f64, y: &[f64], dy: &mut [f64]| dy[0] = y[0] * t.cos();
    let exact = 3f64.sin().exp();
    let err = |n: usize| (integrator::fixed_steps(f, 0.0, &[1.0], 3.0, n)[0] - exact).abs();
    let (e1, e2, e3) = (err(6), err(12), err(24));
    let p1 = (e1 / e2).log2();
    let p2 = (e2 / e3).log2();
    assert!(p1 > 7.5 && p2 > 7.5, "observed orders {p1:.2}, {p2:.2} (errors {e1:.2e} {e2:.2e} {e3:.2e})");
}

/// The adaptive driver meets its tolerance on the same problem and lands on the grid.
#[test]
fn adaptive_meets_tolerance_and_lands_on_grid() {
    let f = |t: f64, y: &[f64], dy: &mut [f64]| dy[0] = y[0] * t.cos();
    let s = Settings { rtol: 1e-10, atol: 1e-10, h_max: 1.0, max_steps: 100_000, deadline: None, halt: None };
    let sol = integrator::integrate(f, 0.0, &[1.0], 10.0, 0.5, &s, |_, _, _| None::<()>, |_| {});
    assert_eq!(sol.stop, integrator::Stop::ReachedEnd);
    assert_eq!(sol.t.len(), 21);
    for (k, (&t, y)) in sol.t.iter().zip(&sol.y).enumerate() {
        assert_eq!(t, 0.5 * k as f64);
        assert!((y[0] - t.sin().exp()).abs() < 1e-8, "t = {t}: {}", y[0]);
    }
    // f(t0), one for the starting step, 11 stages per attempted step, one FSAL per accepted step
    let c = sol.counts;
    assert_eq!(c.rhs_evaluations, 2 + 11 * (c.steps + c.rejected) + c.steps);
}

/// A stiff linear system, y' = A(y − φ(t)) + φ'(t) with φ = (sin t, cos t) and A of
/// eigenvalues −1 and −10⁴: DOP853 is held to h·10⁴ ≲ 6 throughout, `auto` switches to
/// RODAS4 after Hairer's stiffness test and needs a tenth of the evaluations; `rodas4` and
/// `auto` both land on the exact solution φ (the fast mode decays from y(0) = φ(0)).
#[test]
fn auto_switches_to_rodas4_where_stability_limits_the_step() {
    use corral::sim::Method;
    use nalgebra::DMatrix;
    let a = [[-5000.5, 4999.5], [4999.5, -5000.5]];
    let phi = |t: f64| [t.sin(), t.cos()];
    let dphi = |t: f64| [t.cos(), -t.sin()];
    let f = |t: f64, y: &[f64], dy: &mut [f64]| {
        let (p, dp) = (phi(t), dphi(t));
        for r in 0..2 {
            dy[r] = a[r][0] * (y[0] - p[0]) + a[r][1] * (y[1] - p[1]) + dp[r];
        }
    };
    let jac = |t: f64, _y: &[f64], jm: &mut DMatrix<f64>, ft: &mut [f64]| {
        let (dp, ddp) = (dphi(t), [-t.sin(), -t.cos()]);
        for r in 0..2 {
            jm[(r, 0)] = a[r][0];
            jm[(r, 1)] = a[r][1];
            ft[r] = -(a[r][0] * dp[0] + a[r][1] * dp[1]) + ddp[r];
        }
    };
    let s = Settings { rtol: 1e-8, atol: 1e-8, h_max: 0.1, max_steps: 1_000_000, deadline: None, halt: None };
    let run = |m| integrator::integrate_with(m, f, jac, 0.0, &phi(0.0), 10.0, 0.5, &s, |_, _, _| None::<()>, |_| {});
    let (dop, auto, ros) = (run(Method::Dop853), run(Method::Auto), run(Method::Rodas4));
    for sol in [&dop, &auto, &ros] {
        assert_eq!(sol.stop, integrator::Stop::ReachedEnd);
        for (t, y) in sol.t.iter().zip(&sol.y) {
            let p = phi(*t);
            assert!((y[0] - p[0]).abs() < 1e-6 && (y[1] - p[1]).abs() < 1e-6, "t = {t}: {y:?}");
        }
    }
    assert_eq!(dop.counts.implicit_steps, 0);
    assert_eq!(ros.counts.implicit_steps, ros.counts.steps);
    assert!(auto.counts.implicit_steps > 0, "auto never switched: {:?}", auto.counts);
    assert!(
        10 * auto.counts.rhs_evaluations < dop.counts.rhs_evaluations,
        "auto {:?} against DOP853 {:?}",
        auto.counts,
        dop.counts
    );
}

/// RODAS4 with the closed loop's exact Jacobian agrees with DOP853 on the paper scenario
/// to 1e-6 m on every position sample over 3 s, at the scenario's tolerances.
#[test]
fn rodas4_agrees_with_dop853_on_the_paper_scenario() {
    let mut s = common::paper();
    s.sim.t_end = 3.0;
    let dop = sim::simulate(&s.system, &s.initial, &s.sim, |_| {});
    s.sim.method = sim::Method::Rodas4;
    let ros = sim::simulate(&s.system, &s.initial, &s.sim, |_| {});
    assert_eq!(dop.samples.len(), ros.samples.len());
    assert!(ros.counts.jacobians > 0 && ros.counts.implicit_steps == ros.counts.steps);
    let l = s.system.layout();
    let mut worst = 0.0f64;
    for (a, b) in dop.samples.iter().zip(&ros.samples) {
        for i in 0..l.n {
            let (p, q) = (a.point.x[l.pos(i)], b.point.x[l.pos(i)]);
            worst = worst.max((p[0] - q[0]).hypot(p[1] - q[1]));
        }
    }
    assert!(worst < 1e-6, "largest position difference {worst:e} m");
}

/// The closed loop's dual-number Jacobian (the one RODAS4 uses) matches central
/// differences of the right-hand side on the paper scenario and the vessel, to 1e-6
/// relative (the differences' own error at h = 1e-6).
#[test]
fn closed_loop_jacobian_matches_finite_differences() {
    for s in [common::paper(), common::vessel()] {
        let mut y = s.initial.to_state();
        for (i, v) in y.iter_mut().enumerate() {
            *v += 0.01 * (i as f64 * 1.7).sin();
        }
        let (n, t, h) = (y.len(), 0.3, 1e-6);
        let mut jm = nalgebra::DMatrix::zeros(n, n);
        let mut ft = vec![0.0; n];
        sim::jacobian(&s.system, t, &y, &mut jm, &mut ft);
        let (mut f1, mut f2) = (vec![0.0; n], vec![0.0; n]);
        for c in 0..=n {
            let (mut yp, mut ym) = (y.clone(), y.clone());
            let (tp, tm) = if c < n {
                yp[c] += h;
                ym[c] -= h;
                (t, t)
            } else {
                (t + h, t - h)
            };
            sim::rhs(&s.system, tp, &yp, &mut f1);
            sim::rhs(&s.system, tm, &ym, &mut f2);
            for r in 0..n {
                let fd = (f1[r] - f2[r]) / (2.0 * h);
                let ex = if c < n { jm[(r, c)] } else { ft[r] };
                assert!(
                    (fd - ex).abs() <= 1e-6 * (1.0 + ex.abs()),
                    "{}: J[{r}][{c}] = {ex}, differences {fd}",
                    corral::Dynamics::name(&s.system.model)
                );
            }
        }
    }
}

/// A right-hand side that turns NaN is reported, not integrated through.
#[test]
fn non_finite_state_stops_with_reason() {
    let f = |_t: f64, y: &[f64], dy: &mut [f64]| dy[0] = y[0] * y[0];
    let s = Settings { rtol: 1e-8, atol: 1e-8, h_max: 0.1, max_steps: 1_000_000, deadline: None, halt: None };
    let sol = integrator::integrate(f, 0.0, &[1.0], 2.0, 0.1, &s, |_, _, _| None::<()>, |_| {});
    // y = 1/(1 − t) blows up at t = 1
    match sol.stop {
        integrator::Stop::StepSizeCollapsed { t, .. }
        | integrator::Stop::NonFinite { t }
        | integrator::Stop::StepLimit { t, .. } => {
            assert!((t - 1.0).abs() < 1e-3, "{t}")
        }
        other => panic!("{other:?}"),
    }
    assert!(sol.y.iter().all(|y| y[0].is_finite()));
}

/// The paper scenario as shipped (exact controller, paper potentials): every agent inside
/// Ω well before t_end, no pair closer than 0.1 m, every neighbour pair closer than R.
#[test]
fn paper_scenario_reaches_region() {
    let s = common::paper();
    let run = sim::simulate(&s.system, &s.initial, &s.sim, |_| {});
    let sm = sim::summarize(&s.name, &s.system, &run);
    assert_eq!(sm.stop, Stop::ReachedEnd);
    let inside = sm.all_inside_time.expect("all agents end inside Ω");
    assert!(inside < 0.75 * s.sim.t_end, "inside at {inside}");
    assert!(sm.min_pair_distance > 0.1, "{}", sm.min_pair_distance);
    assert!(sm.max_neighbor_distance < s.system.pot.big_r);
}

/// With smooth potentials V_m does not increase (to integration accuracy), collision
/// pairs stay above the bound from V_m(0) and neighbour pairs below theirs.
#[test]
fn paper_scenario_smooth_potentials_decrease_v() {
    let s = common::shipped("paper", None, Some("smooth"), None);
    let run = sim::simulate(&s.system, &s.initial, &s.sim, |_| {});
    let sm = sim::summarize(&s.name, &s.system, &run);
    assert_eq!(sm.stop, Stop::ReachedEnd);
    // rtol = atol = 1e-9 on states of size ~10: a rise above 1e-6·V0 is not rounding
    assert!(sm.max_V_increase <= 1e-6 * sm.V0, "V rose by {}", sm.max_V_increase);
    assert!(sm.min_collision_pair_distance >= sm.min_separation_bound);
    assert!(sm.max_neighbor_distance <= sm.max_neighbor_distance_bound);
    assert!(sm.bounds_respected);
}

/// With the paper's potentials (C¹ only, order 3) V_m jumps: the run shows it.
#[test]
fn paper_potentials_show_a_rise_of_v() {
    let s = common::paper();
    let run = sim::simulate(&s.system, &s.initial, &s.sim, |_| {});
    let sm = sim::summarize(&s.name, &s.system, &run);
    assert!(sm.max_V_increase > 1e-3 * sm.V0, "a rise of V_m: {}", sm.max_V_increase);
}

/// The same run twice gives byte-identical output.
#[test]
fn simulation_is_deterministic() {
    let mut s = common::paper();
    s.sim.t_end = 3.0;
    let a = sim::simulate(&s.system, &s.initial, &s.sim, |_| {});
    let b = sim::simulate(&s.system, &s.initial, &s.sim, |_| {});
    assert_eq!(corral::io::csv::trajectory(&s.system, &a), corral::io::csv::trajectory(&s.system, &b));
    assert_eq!(a.counts, b.counts);
}

/// One agent of order 1 (q̇ = θ q + u), starting at the centre of a region moving as
/// q_0 = (t, 0), no neighbours: g = 0 inside Ω, so u = −θ̂ q + (1, 0), θ̂ stays θ̂(0) and
/// q(t) = (q_x(0) + 1/a) e^{a t} − (1/a, 0)·… with a = θ − θ̂(0).
#[test]
fn single_agent_closed_form() {
    use corral::region::Axis;
    use corral::scenario::{GammaSpec, ParamList};
    let mut raw = common::base();
    raw.dynamics.order = 1;
    raw.dynamics.theta = ParamList::Shared(vec![0.08]);
    raw.region.y = Axis::default();
    raw.agents.positions = vec![vec![0.3, -0.2]];
    raw.agents.theta_hat = Some(ParamList::Shared(vec![0.02]));
    raw.gains.kappa = ParamList::Shared(vec![0.5]);
    raw.gains.gamma = GammaSpec::Scalar(1.0);
    raw.simulation.t_end = 4.0;
    raw.simulation.output_dt = 0.5;
    let s = Scenario::from_schema(raw, &Overrides::default()).unwrap();
    let run = sim::simulate(&s.system, &s.initial, &s.sim, |_| {});
    let a: f64 = 0.08 - 0.02;
    for smp in &run.samples {
        let t = smp.point.t;
        let qx = (0.3 + 1.0 / a) * (a * t).exp() - 1.0 / a;
        let qy = -0.2 * (a * t).exp();
        let q = smp.point.x[0];
        assert!((q[0] - qx).abs() < 1e-8 && (q[1] - qy).abs() < 1e-8, "t = {t}: {q:?} vs ({qx}, {qy})");
        assert_eq!(smp.point.th[0], 0.02);
        assert!(smp.all_inside);
    }
}

fn corral(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_corral")).args(args).output().unwrap();
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn bad_out_paths_are_refused() {
    let file = std::env::temp_dir().join(format!("corral-out-file-{}", std::process::id()));
    std::fs::write(&file, "keep me").unwrap();
    let (code, err) = corral(&["simulate", "--scenario", "scenarios/paper.toml", "--out", file.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("--out") && err.contains("not a directory"), "{err}");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "keep me", "nothing overwritten");
    let _ = std::fs::remove_file(&file);
    let (code, err) =
        corral(&["figures", "--scenario", "scenarios/paper.toml", "--out", "/proc/corral-cannot-be-here"]);
    assert_eq!(code, 2);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("/proc/corral-cannot-be-here"), "{err}");
}

#[test]
fn unwritable_file_keeps_previous_output() {
    let dir = std::env::temp_dir().join(format!("corral-out-dir-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // a directory where summary.json should go: the run is refused before it moves a file,
    // so the old trajectory.csv stays as it was (all-or-nothing)
    std::fs::create_dir_all(dir.join("summary.json")).unwrap();
    std::fs::create_dir_all(dir.join("summary.json").join("x")).unwrap();
    std::fs::write(dir.join("trajectory.csv"), "old").unwrap();
    let (code, err) = corral(&["simulate", "--scenario", "scenarios/paper.toml", "--out", dir.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("summary.json") && err.contains("nothing was written"), "{err}");
    assert_eq!(std::fs::read_to_string(dir.join("trajectory.csv")).unwrap(), "old");
    assert!(!dir.join("manifest.json").exists());
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| {
            let n = e.file_name().to_string_lossy().into_owned();
            n.ends_with(".tmp") || n.starts_with('.')
        })
        .collect();
    assert!(leftovers.is_empty(), "no temporary file survives the error: {leftovers:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The committed figures/summary*.json are what the first README command writes today
/// (byte for byte), and every cell of README's summary table is copied from them.
#[test]
fn readme_summary_table_matches_the_committed_run() {
    let paper = common::paper();
    let smooth = common::shipped("paper", None, Some("smooth"), None);
    let mut committed = Vec::new();
    for (s, file) in [(&paper, "figures/summary.json"), (&smooth, "figures/summary_smooth_potentials.json")] {
        let run = sim::simulate(&s.system, &s.initial, &s.sim, |_| {});
        let summary = sim::Summary { wall_seconds: None, ..sim::summarize(&s.name, &s.system, &run) };
        let now = corral::io::to_json("summary", &summary).unwrap();
        let text = std::fs::read_to_string(file).unwrap();
        assert_eq!(text, now, "{file} is stale: run the first README command");
        committed.push(serde_json::from_str::<serde_json::Value>(&text).unwrap());
    }
    let readme = std::fs::read_to_string("README.md").unwrap();
    let rows: Vec<&str> = readme
        .lines()
        .skip_while(|l| !l.starts_with("| quantity (`summary.json` field)"))
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .collect();
    assert!(rows.len() >= 14, "the table is there: {} rows", rows.len());
    for row in rows {
        let cells: Vec<&str> = row.trim_matches('|').split('|').map(str::trim).collect();
        let field = cells[0].rsplit('`').nth(1).expect("a field name in backticks");
        for (cell, json) in cells[1..3].iter().zip(&committed) {
            let v = &json[field];
            let ok = match v {
                serde_json::Value::Number(n) => {
                    let x = n.as_f64().unwrap();
                    let y: f64 = cell.parse().unwrap_or(f64::NAN);
                    (x - y).abs() <= 5e-4 * x.abs().max(1e-300) || x == y
                }
                serde_json::Value::Null => cell.starts_with("null"),
                serde_json::Value::String(s) => cell == s,
                serde_json::Value::Array(a) => *cell == a.iter().map(|x| x.to_string()).collect::<Vec<_>>().join("–"),
                serde_json::Value::Object(o) => o.get("kind").is_some_and(|k| k.as_str() == Some(*cell)),
                _ => false,
            };
            assert!(ok, "README cell {cell:?} for `{field}` against {v}");
        }
    }
}

/// Every pair compared, in (i, j) order: what [`corral::graph::closest_pair`] must equal.
fn closest_by_every_pair(p: &[[f64; 2]]) -> Option<(f64, (usize, usize))> {
    let mut best: Option<(f64, (usize, usize))> = None;
    for i in 0..p.len() {
        for j in i + 1..p.len() {
            let d = corral::geometry::dist(p[i], p[j]);
            if best.is_none_or(|(b, _)| d < b) {
                best = Some((d, (i, j)));
            }
        }
    }
    best
}

proptest::proptest! {
    #![proptest_config(crate::common::cases(128))]
    /// The grid's closest pair is the one of comparing every pair, ties named alike: points
    /// on a coarse lattice (many equal distances, coincident points) and spread ones, from
    /// 2 to 300 points (the grid takes over above 32).
    #[test]
    fn closest_pair_is_the_pairwise_minimum(
        pts in proptest::collection::vec((0i32..40, 0i32..40, -1000.0f64..1000.0, -1000.0f64..1000.0), 2..300),
        lattice in proptest::bool::ANY,
        scale in 1e-3f64..1e3,
    ) {
        let p: Vec<[f64; 2]> = pts
            .iter()
            .map(|&(a, b, x, y)| if lattice { [a as f64 * 0.8 * scale, b as f64 * 0.8 * scale] } else { [x * scale, y * scale] })
            .collect();
        proptest::prop_assert_eq!(corral::graph::closest_pair(&p), closest_by_every_pair(&p));
    }
}

/// `System::distances` (grid and graph pairs) equals comparing every pair on the
/// 1024-agent lattice moved at random, for both collision-pair options.
#[test]
fn distances_equal_every_pair_compared_on_a_large_lattice() {
    use corral::certify::sampling::SplitMix;
    for sensed in [false, true] {
        let mut s = common::lattice(1024);
        if sensed {
            s.system.collision_pairs = corral::system::CollisionPairs::Sensed;
        }
        let sys = &s.system;
        let l = sys.layout();
        let mut rng = SplitMix::stream(7, 0xD1);
        let mut x = s.initial.x.clone();
        for i in 0..sys.n {
            let q = &mut x[l.pos(i)];
            q[0] += 0.6 * (rng.uniform() - 0.5);
            q[1] += 0.6 * (rng.uniform() - 0.5);
        }
        let d = sys.distances(&x);
        let pos: Vec<[f64; 2]> = (0..sys.n).map(|i| x[l.pos(i)]).collect();
        let (m, ij) = closest_by_every_pair(&pos).unwrap();
        assert_eq!((d.min_pair, d.min_pair_agents), (m, ij));
        let (mut cmin, mut cij, mut nmax, mut nij) = (f64::INFINITY, (0, 0), 0.0, (0, 0));
        for i in 0..sys.n {
            for j in i + 1..sys.n {
                let dist = corral::geometry::dist(pos[i], pos[j]);
                let nb = sys.is_neighbor(i, j);
                if (nb || sensed) && dist < cmin {
                    (cmin, cij) = (dist, (i, j));
                }
                if nb && dist > nmax {
                    (nmax, nij) = (dist, (i, j));
                }
            }
        }
        assert_eq!((d.min_collision_pair, d.min_collision_pair_agents), (cmin, cij));
        assert_eq!((d.max_neighbor, d.max_neighbor_agents), (nmax, nij));
    }
}

/// trajectory.csv's u columns are the input the plant received: at every tenth row, the
/// plant's field with that u is the closed loop's right-hand side; summary.json's effort is
/// the largest of their norms and the trapezoid of their squares.
#[test]
fn the_u_columns_are_what_the_plant_received() {
    let s = common::paper();
    let mut set = s.sim.clone();
    set.t_end = 2.0;
    let run = sim::simulate(&s.system, &s.initial, &set, |_| {});
    let csv = corral::io::csv::trajectory(&s.system, &run);
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap_or_else(|| panic!("no column {name}"));
    let n = s.system.n;
    let (ux, uy): (Vec<usize>, Vec<usize>) =
        (1..=n).map(|i| (col(&format!("u{i}_x")), col(&format!("u{i}_y")))).unzip();
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap_or(f64::NAN)).collect()).collect();
    assert_eq!(rows.len(), run.samples.len());
    let mut norms = vec![Vec::new(); n];
    for (k, (row, smp)) in rows.iter().zip(&run.samples).enumerate() {
        let u: Vec<[f64; 2]> = (0..n).map(|i| [row[ux[i]], row[uy[i]]]).collect();
        for i in 0..n {
            norms[i].push((u[i][0] * u[i][0] + u[i][1] * u[i][1]).sqrt());
        }
        if k % 10 != 0 {
            continue;
        }
        let y = smp.point.to_state();
        let mut dy = vec![0.0; y.len()];
        sim::rhs(&s.system, smp.point.t, &y, &mut dy);
        let xd = s.system.plant_field(&smp.point.x, &u);
        for (j, v) in xd.iter().enumerate() {
            for a in 0..2 {
                let scale = 1.0 + v[a].abs();
                assert!(
                    (dy[2 * j + a] - v[a]).abs() <= 1e-12 * scale,
                    "t = {}: {} against {}",
                    smp.point.t,
                    dy[2 * j + a],
                    v[a]
                );
            }
        }
    }
    let sm = sim::summarize(&s.name, &s.system, &run);
    let e = &sm.control_effort;
    let max = norms.iter().flatten().copied().fold(0.0, f64::max);
    assert_eq!(e.max_norm, max);
    let t: Vec<f64> = run.samples.iter().map(|x| x.point.t).collect();
    for i in 0..n {
        let trapz: f64 =
            (1..t.len()).map(|k| 0.5 * (t[k] - t[k - 1]) * (norms[i][k].powi(2) + norms[i][k - 1].powi(2))).sum();
        assert!(
            (e.integral_squared[i] - trapz).abs() <= 1e-9 * trapz,
            "{i}: {} against {trapz}",
            e.integral_squared[i]
        );
    }
    assert!(e.integral_squared.iter().all(|v| *v > 0.0));
}
