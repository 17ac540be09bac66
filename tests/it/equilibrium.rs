//! The trajectory claims and the equilibrium search (claims 4–6 of docs/maths.md §6): a
//! two-agent collision constructed by hand is found; a connectivity claim that the proof
//! does establish (smooth potentials, exact controller) holds; a spurious equilibrium that
//! can be solved by hand (a ring of sixteen agents around the region) is found, classified
//! by an independent Hessian, shown to be a trajectory of the closed loop, and replays.

use crate::common;

use crate::common::{claim, ring, spec_only, tmp, witness};
use corral::certify::search::{classify as equilibrium, lm};
use corral::certify::spec::EqSettings;
use corral::certify::{self, spec::PropertySpec, Property, Report, Status};
use corral::field::Kind;
use corral::scenario::Scenario;
use std::f64::consts::PI;

/// A spec that searches only the named trajectory claims, with few simulations.
fn trajectory_spec(keep: &[Property], trajectories: usize, starts: usize) -> PropertySpec {
    let mut sp = spec_only(keep);
    sp.trajectories = trajectories;
    sp.equilibria.starts = starts;
    sp
}

fn run(s: &Scenario, sp: &PropertySpec, seed: u64, out: &std::path::Path) -> Report {
    common::certify(s, sp, seed, 10, out).report
}

// ---- the hand-built collision -------------------------------------------------------
// (the pair reference problem of the harness: two first-order neighbours whose closest
// approach d* solves C' d²/(R² − d²) = 2 C_ij ln(r²/d²), inside the safety distance
// 0.1·r = 0.05 m although no potential is ever infinite)

fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    assert!(f(lo) * f(hi) < 0.0, "no sign change");
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if (f(mid) > 0.0) == (f(hi) > 0.0) {
            hi = mid
        } else {
            lo = mid
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn hand_built_two_agent_collision_is_found() {
    let (cb, cij, big_r, r) = (1.0, 1e-4, 1.0, 0.5);
    let d_star = bisect(|d| cb * d * d / (big_r * big_r - d * d) - 2.0 * cij * (r * r / (d * d)).ln(), 1e-4, 0.4);
    let s = common::pair();
    let out = tmp("pair");
    let r = run(&s, &trajectory_spec(&[Property::CollisionAvoidance], 1, 1), 1, &out);
    let c = claim(&r, Property::CollisionAvoidance);
    assert_eq!(c.status, Status::Falsified);
    assert_eq!(c.first_counterexample_at, Some(1), "the scenario's own initial state is the first trajectory");
    // the margin is the closest approach minus the safety distance: d* − 0.05 by hand
    let worst = c.worst.unwrap();
    assert!((worst - (d_star - 0.05)).abs() < 1e-3, "margin {worst}, by hand {}", d_star - 0.05);
    let again = certify::replay(&witness(&out, c)).unwrap();
    assert!(again.confirmed && (again.margin - (d_star - 0.05)).abs() < 1e-3, "replay: {again:?}");
    assert!(out.join("counterexamples/collision_avoidance.png").exists());
}

#[test]
fn connectivity_holds_with_smooth_potentials_and_the_exact_controller() {
    // V_m never increases there, so every Q_ij stays below V_m(0): the proof's argument
    let s = common::shipped("paper", None, Some("smooth"), None);
    let out = tmp("conn");
    let r = run(&s, &trajectory_spec(&[Property::Connectivity], 3, 1), 2, &out);
    let c = claim(&r, Property::Connectivity);
    assert_eq!(c.status, Status::Holds);
    assert_eq!(c.checked, 3);
    // a margin, not a vacuous pass: the closest approach to R is measured and positive
    let worst = c.worst.unwrap();
    assert!(worst > 0.0 && worst < 1.0, "R − max neighbour distance = {worst}");
}

// ---- the ring -----------------------------------------------------------------------

/// The radial component of g_i on a regular ring of N agents of radius ρ about q_0, by
/// hand (paper shape φ(s) = s²): adjacent agents at d = 2ρ sin(π/N) are neighbours and
/// collision pairs, the next ones are farther than R (checked below).
fn radial_force(rho: f64, n: usize) -> f64 {
    let (c, cij, cb, r0, r, big_r) = (0.05, 0.3, 0.01, 1.1, 0.5, 0.9);
    let delta = 2.0 * PI / n as f64;
    let d = 2.0 * rho * (delta / 2.0).sin();
    let radial = rho * (1.0 - delta.cos());
    let s = if d < r { (r * r / (d * d)).ln() } else { 0.0 };
    2.0 * c * rho * (rho * rho - r0 * r0) - 8.0 * cij * s * radial / (d * d)
        + 4.0 * cb * radial / (big_r * big_r - d * d)
}

/// U of the ring scenario written out by hand: target, collision and barrier terms with
/// each unordered pair counted twice (eq. (9)), G = the adjacent pairs.
fn ring_energy(p: &[[f64; 2]]) -> f64 {
    let (c, cij, cb, r0, r, big_r) = (0.05, 0.3, 0.01, 1.1, 0.5, 0.9);
    let n = p.len();
    let mut u = 0.0;
    for q in p {
        let f = q[0] * q[0] + q[1] * q[1] - r0 * r0;
        if f > 0.0 {
            u += 0.5 * c * f * f;
        }
    }
    for i in 0..n {
        let j = (i + 1) % n;
        let d2 = (p[i][0] - p[j][0]).powi(2) + (p[i][1] - p[j][1]).powi(2);
        if d2 < r * r {
            u += 2.0 * 0.5 * cij * (r * r / d2).ln().powi(2);
        }
        u += 2.0 * 0.5 * cb * (big_r * big_r / (big_r * big_r - d2)).ln();
    }
    u
}

/// Sixteen agents on a regular ring of radius ρ about q_0.
fn ring_positions(rho: f64) -> Vec<[f64; 2]> {
    (0..16).map(|k| [rho * (2.0 * PI * k as f64 / 16.0).cos(), rho * (2.0 * PI * k as f64 / 16.0).sin()]).collect()
}

fn ring_radius() -> f64 {
    // between ∂Ω and the radius at which adjacent agents reach r
    bisect(|rho| radial_force(rho, 16), 1.1 + 1e-9, 0.5 / (2.0 * (PI / 16.0).sin()) - 1e-9)
}

#[test]
fn ring_equilibrium_is_found_where_the_hand_solution_puts_it() {
    let s = ring();
    let sys = &s.system;
    let rho = ring_radius();
    assert!(2.0 * rho * (2.0 * PI / 16.0).sin() > 0.9, "next-but-one agents are not neighbours");
    let c0 = sys.region.centre(0.0);
    let start: Vec<[f64; 2]> = s.initial.x.iter().step_by(3).map(|q| [q[0] - c0[0], q[1] - c0[1]]).collect();
    let out = lm::search(sys, &start, &EqSettings::default());
    assert!(out.statuses.keys().all(|k| k == "Solved" || k == "AlmostSolved"), "{:?}", out.statuses);
    let e = out.found.expect("the ring equilibrium");
    assert_eq!(e.outside.len(), 16, "every agent outside Ω");
    for q in &e.positions {
        let r = (q[0] * q[0] + q[1] * q[1]).sqrt();
        assert!((r - rho).abs() < 1e-9, "radius {r} against {rho} by hand");
    }
    assert!(e.relative_residual < 1e-11);
}

/// The ring at its equilibrium (solved by hand): the scenario, the positions relative to
/// q_0 and the system whose graph is theirs.
fn ring_at_equilibrium() -> (corral::scenario::Scenario, Vec<[f64; 2]>, corral::System<corral::models::BuiltinModel>) {
    let s = ring();
    let p = ring_positions(ring_radius());
    let sys = equilibrium::system_for(&s.system, &p);
    (s, p, sys)
}

#[test]
fn ring_equilibrium_is_classified_by_an_independent_hessian() {
    let (_, p, sys) = ring_at_equilibrium();
    let e = equilibrium::classify(&sys, &p);
    // the Hessian by central differences of the hand-written U (step 1e-4: error ~1e-8·U'''')
    let n2 = 32;
    let h = 1e-4;
    let at = |v: &[f64]| ring_energy(&v.chunks(2).map(|c| [c[0], c[1]]).collect::<Vec<_>>());
    let x0: Vec<f64> = p.iter().flat_map(|q| [q[0], q[1]]).collect();
    let mut fd = nalgebra::DMatrix::zeros(n2, n2);
    for a in 0..n2 {
        for b in 0..n2 {
            let mut v = x0.clone();
            let mut val = |da: f64, db: f64| {
                v.copy_from_slice(&x0);
                v[a] += da;
                v[b] += db;
                at(&v)
            };
            fd[(a, b)] = (val(h, h) - val(h, -h) - val(-h, h) + val(-h, -h)) / (4.0 * h * h);
        }
    }
    let ad = equilibrium::hessian(&sys, &p);
    let scale = ad.amax();
    assert!((&ad - &fd).amax() < 1e-5 * scale, "AD and FD Hessians differ by {}", (&ad - &fd).amax());
    let mut lam: Vec<f64> = nalgebra::SymmetricEigen::new(fd).eigenvalues.iter().copied().collect();
    lam.sort_by(f64::total_cmp);
    let negative = lam.iter().filter(|&&l| l < -1e-4 * scale).count();
    assert!(negative > 0);
    assert_eq!(e.kind, Kind::Saddle { index: negative });
    for (a, b) in lam.iter().zip(&e.eigenvalues) {
        assert!((a - b).abs() < 1e-4 * scale, "eigenvalue {b} against {a} by differences");
    }
    // exactly one zero mode, the rotation about q_0
    assert_eq!(e.zero_modes, vec!["rotation of the swarm about q_0".to_string()]);
    assert_eq!(e.eigenvalues.iter().filter(|l| l.abs() <= e.zero_tolerance).count(), 1);
    // and U does go down along the most negative direction: it is not a minimum
    let ev = nalgebra::SymmetricEigen::new(ad);
    let k = (0..n2).min_by(|&a, &b| ev.eigenvalues[a].total_cmp(&ev.eigenvalues[b])).unwrap();
    let dir = ev.eigenvectors.column(k);
    let moved: Vec<f64> = x0.iter().zip(dir.iter()).map(|(a, d)| a + 1e-2 * d).collect();
    assert!(at(&moved) < at(&x0));
}

#[test]
fn ring_equilibrium_is_a_trajectory_of_the_closed_loop() {
    let (s, p, sys) = ring_at_equilibrium();
    let pt = equilibrium::closed_loop_state(&sys, &p, 0.0);
    // every z_ρ vanishes there and the estimates are exact
    let ev = corral::lyapunov::evaluate(&sys, &pt);
    assert!(ev.control.z.iter().flatten().all(|z| z[0].abs() + z[1].abs() < 1e-12));
    assert!(ev.control.theta_hat_dot.iter().all(|v| v.abs() < 1e-12));
    // the higher states follow q_0's derivatives: q_{i,2} = ẏ_0 for the integrator chain
    let y1 = sys.region.derivative(0.0, 1);
    assert!((pt.x[1][0] - y1[0]).abs() < 1e-12 && (pt.x[1][1] - y1[1]).abs() < 1e-12);
    let mut set = s.sim.clone();
    set.t_end = 5.0;
    let st = equilibrium::stationarity(&sys, &p, &pt, &set);
    assert!(st.max_drift < 1e-8, "drift {} m", st.max_drift);
    assert!(st.max_estimate_change < 1e-8);
}

#[test]
fn certify_reports_the_ring_equilibrium_with_a_witness_that_replays() {
    let s = ring();
    let out = tmp("ring");
    let r = run(&s, &trajectory_spec(&[Property::RegionConvergence], 1, 2), 1, &out);
    let c = claim(&r, Property::RegionConvergence);
    assert_eq!(c.status, Status::Falsified);
    let path = out.join("counterexamples/region_convergence_equilibrium.json");
    assert!(c.note.as_ref().unwrap().contains("saddle"), "{:?}", c.note);
    let w: certify::Witness = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let ev = w.equilibrium.as_ref().unwrap();
    assert_eq!(ev.equilibrium.outside.len(), 16);
    let again = certify::replay(&w).unwrap();
    assert!(again.confirmed && again.margin < -0.1 && again.error < 1e-11, "replay: {again:?}");
    // a planted change: the same configuration pulled 5 cm inwards is no equilibrium;
    // it has left the box of the witness's proof (refused as bad input), and without the
    // proof it does not replay
    let mut bad = w.clone();
    for q in &mut bad.state.q {
        let c = s.system.region.centre(0.0);
        q[0] = vec![c[0] + 0.96 * (q[0][0] - c[0]), c[1] + 0.96 * (q[0][1] - c[1])];
    }
    assert!(w.proof.is_some() && again.proved, "the saddle is proved and re-proved");
    let e = certify::replay(&bad).unwrap_err().to_string();
    assert!(e.contains("outside the proof's box"), "{e}");
    bad.proof = None;
    let again = certify::replay(&bad).unwrap();
    assert!(!again.confirmed && again.error > 1e-6, "a non-equilibrium must not replay ({again:?})");
}

/// The radial component of g_i on the ring with the smooth shape φ(s) = s⁴/(1 + s)² of
/// order m = 3 (docs/maths.md §2), by hand: φ'(s) = s³(4 + 2s)/(1 + s)³.
fn radial_force_smooth(rho: f64) -> f64 {
    let (c, cij, cb, r0, r, big_r) = (0.05, 0.3, 0.01, 1.1, 0.5, 0.9);
    let dphi = |s: f64| s.powi(3) * (4.0 + 2.0 * s) / (1.0 + s).powi(3);
    let delta = 2.0 * PI / 16.0;
    let d = 2.0 * rho * (delta / 2.0).sin();
    let radial = rho * (1.0 - delta.cos());
    let f = rho * rho - r0 * r0;
    let s = if d < r { (r * r / (d * d)).ln() } else { 0.0 };
    c * dphi(f) * rho - 4.0 * cij * dphi(s) * radial / (d * d) + 4.0 * cb * radial / (big_r * big_r - d * d)
}

#[test]
fn smooth_ring_is_a_local_minimum_that_traps_an_open_set() {
    let s = common::shipped("ring", None, Some("smooth"), None);
    let rho = bisect(radial_force_smooth, 1.1 + 1e-9, 1.28);
    // next-but-one agents just beyond R: not neighbours, no potential between them
    assert!(2.0 * rho * (2.0 * PI / 16.0).sin() > 0.9);
    let c0 = s.system.region.centre(0.0);
    let start: Vec<[f64; 2]> = s.initial.x.iter().step_by(3).map(|q| [q[0] - c0[0], q[1] - c0[1]]).collect();
    let e = lm::search(&s.system, &start, &EqSettings::default()).found.expect("the smooth ring");
    for q in &e.positions {
        let r = (q[0] * q[0] + q[1] * q[1]).sqrt();
        assert!((r - rho).abs() < 1e-9, "radius {r} against {rho} by hand");
    }
    assert_eq!(e.kind, Kind::LocalMinimum);
    assert_eq!(e.zero_modes, vec!["rotation of the swarm about q_0".to_string()]);
    let smallest = e.eigenvalues.iter().copied().filter(|&l| l > e.zero_tolerance).fold(f64::INFINITY, f64::min);
    assert!(smallest > 1e3 * e.zero_tolerance, "a clear gap above zero: {smallest}");
    // an open set: every agent moved up to 1 cm, the closed loop still ends with all
    // sixteen outside Ω
    let sys = equilibrium::system_for(&s.system, &e.positions);
    let mut rng = corral::certify::sampling::SplitMix(7);
    let moved: Vec<[f64; 2]> =
        e.positions.iter().map(|q| [q[0] + rng.range(-0.01, 0.01), q[1] + rng.range(-0.01, 0.01)]).collect();
    let pt = equilibrium::closed_loop_state(&sys, &moved, 0.0);
    let run = corral::sim::simulate(&sys, &pt, &s.sim, |_| {});
    let last = &run.samples.last().unwrap().point;
    let c = sys.region.centre(last.t);
    let inside = (0..16).filter(|i| {
        let q = last.x[3 * i];
        ((q[0] - c[0]).powi(2) + (q[1] - c[1]).powi(2)).sqrt() <= 1.1
    });
    assert_eq!(inside.count(), 0, "t = {}", last.t);
}

#[test]
fn trajectory_comparison_counts_simulations() {
    // every admissible start of the hand-built pair ends inside the safety distance, so
    // both methods find a counterexample with their first simulation, on every seed
    let s = common::pair();
    let sp = common::spec();
    let compare = |property: &str, seeds: u64, budget: usize| {
        certify::compare_trajectory(&s, &sp, property, &certify::Budget { seeds, budget, time_limit: 600.0 })
    };
    let rows = compare("collision_avoidance", 3, 4).unwrap();
    assert_eq!(rows.len(), 2);
    for r in &rows {
        assert_eq!((r.falsified, r.seeds, r.median_evaluations), (3, 3, Some(1.0)), "{}", r.method);
    }
    // connectivity cannot fail there (one pair, V_m non-increasing keeps it within R):
    // nothing is found and no median is reported
    let rows = compare("connectivity", 2, 3).unwrap();
    assert!(rows.iter().all(|r| r.falsified == 0 && r.median_evaluations.is_none()));
    assert!(compare("lyapunov_identity", 1, 1).is_err());
}

/// The paper scenario's runs end a hair outside Ω at t_end = 20 s: an asymptotic claim not
/// yet reached is `inconclusive`, never `falsified`, and the note carries the distance's
/// fitted decay law with the entry time it predicts, drawn on a log scale.
#[test]
fn region_convergence_outside_at_t_end_is_inconclusive_with_a_decay_fit() {
    let s = common::paper();
    let out = tmp("region-inconclusive");
    let r = run(&s, &trajectory_spec(&[Property::RegionConvergence], 3, 1), 1, &out);
    let c = claim(&r, Property::RegionConvergence);
    assert_eq!(c.status, Status::Inconclusive, "{:?}", c.note);
    assert!(c.witness.is_none());
    let note = c.note.as_deref().unwrap();
    // some run is outside at t_end (a negative margin) and the law fitted to its approach
    assert!(c.worst.unwrap() < 0.0, "{note}");
    assert!(note.contains("R² = "), "{note}");
    // an entry time only as an extrapolation past t_end from a good fit; else what the fit
    // shows, without a time
    assert!(
        note.contains("extrapolated (not simulated)")
            || note.contains("no prediction")
            || note.contains("converging to"),
        "{note}"
    );
    assert!(!note.contains("predicts entry"), "{note}");
    assert_eq!(c.figures, vec!["region_convergence_decay.png".to_string()]);
    assert!(out.join("region_convergence_decay.png").exists());
    // the fit on that run, recomputed here from a fresh simulation of the scenario's own run
    let run0 = corral::sim::simulate(&s.system, &s.initial, &s.sim, |_| {});
    let d = corral::certify::claims::region::distance_to_region(&s.system, &run0);
    if d.last().unwrap().1 > 0.0 {
        let f = corral::certify::claims::region::fit_tail(&d, s.sim.atol).unwrap();
        assert!(f.r2 > 0.9 && f.rate > 0.0, "{f:?}");
        assert!(f.entry.is_none_or(|t| t > s.sim.t_end && f.r2 >= 0.99), "{f:?}");
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// Above 128 agents the Hessian is taken per colour of a distance-2 colouring: it must
/// equal the dense one (one dual evaluation per coordinate) entry for entry, on a ring of
/// 150 agents moved off its circle (the lattice's four-neighbour pattern and a second ring
/// of interactions would do as well; the ring keeps it cheap).
#[test]
fn the_coloured_hessian_equals_the_dense_one() {
    use corral::certify::search::classify::{hessian, hessian_dense};
    let (s, mut p) = common::ring_of(150);
    for (k, q) in p.iter_mut().enumerate() {
        let f = 1.0 + 0.01 * ((k * 7 % 11) as f64 - 5.0) / 5.0;
        *q = [q[0] * f, q[1] * f];
    }
    let a = hessian(&s.system, &p);
    let b = hessian_dense(&s.system, &p);
    assert_eq!(a.shape(), (300, 300));
    let scale = b.amax();
    assert!(scale > 0.0);
    assert!((&a - &b).amax() <= 1e-14 * scale, "{} of {scale}", (&a - &b).amax());
    // and it is not diagonal: the products reached the neighbours
    assert!(a[(0, 2)].abs() > 1e-6 * scale);
}
