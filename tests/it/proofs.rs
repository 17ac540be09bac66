//! Interval proofs (proofs/interval-arithmetic.md): the enclosures of g and of the Hessian
//! of U contain the values corral computes in floating point (the Hessian by num-dual) at
//! points and sampled over boxes; the ring's equilibria are proved (a saddle of index 9 with
//! the paper's potentials, a strict local minimum with the smooth ones), and agree with the
//! ring's closed form (a block-circulant Hessian diagonalised by a discrete Fourier
//! transform); the 48-agent ring's equilibrium is proved by `certify` and re-proved by
//! replay, which refuses a witness moved out of its box and a forged proof; Properties 1–3
//! are proved for both potential families.

use crate::common;

use crate::common::{claim, spec_only, tmp, witness};
use corral::certify::search::{classify as equilibrium, lm};
use corral::certify::spec::EqSettings;
use corral::certify::{self, Property, Status};
use corral::field::Kind;
use corral::proof::{self, potentials, Interval};
use corral::scalar::{I1, I2, L1, L2};
use corral::scenario::Scenario;
use std::f64::consts::PI;

fn ring_equilibrium(s: &Scenario) -> Vec<[f64; 2]> {
    let c0 = s.system.region.centre(0.0);
    let start: Vec<[f64; 2]> = s.initial.x.iter().step_by(3).map(|q| [q[0] - c0[0], q[1] - c0[1]]).collect();
    lm::search(&s.system, &start, &EqSettings::default()).found.expect("the ring").positions
}

/// Distance from x to the interval, relative to 1 + |x|.
fn outside_by(i: Interval, x: f64) -> f64 {
    let d = if x < i.lo {
        i.lo - x
    } else if x > i.hi {
        x - i.hi
    } else {
        0.0
    };
    d / (1.0 + x.abs())
}

fn boxed(p: &[[f64; 2]], r: f64) -> Vec<[Interval; 2]> {
    p.iter().map(|q| [Interval::around(q[0], r), Interval::around(q[1], r)]).collect()
}

/// The Hessian of `f` over the box `v` by the shared code: the potential itself over
/// second-order interval duals (as `corral eval --radius` evaluates it).
fn shared_hessian(f: impl Fn([I2; 2]) -> I2, v: [Interval; 2], scale: f64) -> [[Interval; 2]; 2] {
    let unit = |on: bool| if on { Interval::ONE } else { Interval::ZERO };
    let h = |a: usize, b: usize| {
        let x: [I2; 2] =
            std::array::from_fn(|k| I2::new(I1::new(v[k], unit(k == a)), I1::new(unit(k == b), Interval::ZERO)));
        f(x).eps.eps * Interval::point(scale)
    };
    let off = h(0, 1);
    [[h(0, 0), off], [off, h(1, 1)]]
}

#[test]
fn the_closed_forms_and_the_shared_potentials_enclose_the_same_hessians() {
    // src/proof/field.rs writes each term's Hessian by hand; the potentials of
    // src/potential.rs run over interval duals too. Over random boxes of each term's
    // argument (radius 1e-4 and 1e-2, switching surfaces inside some) both enclosures hold
    // the f64 dual Hessian at sampled points, and so they overlap.
    let mut rng = corral::certify::sampling::SplitMix(29);
    for pot in ["smooth", "paper"] {
        let s = common::shipped("ring", None, Some(pot), Some("sensed"));
        let sys = &s.system;
        let land = proof::landscape(sys);
        let p = &sys.pot;
        let (ct, cc, cb) = (p.c_target.of(0)[0], p.c_collision.of(0, 1), p.c_barrier.of(0, 1));
        let mut compared = 0;
        for k in 0..300 {
            let radius = if k % 2 == 0 { 1e-4 } else { 1e-2 };
            // 0: target, 1: collision, 2: barrier; centres around their switches
            let kind = k % 3;
            let len = match kind {
                0 => p.r0 * rng.range(0.9, 1.3),
                1 => p.r * rng.range(0.5, 1.2),
                _ => p.big_r * rng.range(0.2, 0.9),
            };
            let ang = rng.range(0.0, 2.0 * PI);
            let c = [len * ang.cos(), len * ang.sin()];
            let v = [Interval::around(c[0], radius), Interval::around(c[1], radius)];
            let hand = match kind {
                0 => land.term_hessian(0, None, false, v),
                1 => land.term_hessian(0, Some(1), false, v),
                _ => land.term_hessian(0, Some(1), true, v),
            };
            let Ok(Some(hand)) = hand else { continue };
            let shared = match kind {
                0 => shared_hessian(|x| p.target_with(ct, x), v, 1.0),
                1 => shared_hessian(|x| p.collision_with(cc, x), v, 2.0),
                _ => shared_hessian(|x| p.barrier_with(cb, x), v, 2.0),
            };
            for _ in 0..5 {
                let q = [c[0] + rng.range(-radius, radius), c[1] + rng.range(-radius, radius)];
                let at = |a: usize, b: usize| {
                    let x: [L2; 2] = std::array::from_fn(|j| {
                        L2::new(
                            L1::new(q[j], if j == a { 1.0 } else { 0.0 }),
                            L1::new(if j == b { 1.0 } else { 0.0 }, 0.0),
                        )
                    });
                    let y = match kind {
                        0 => p.target_with(ct, x),
                        1 => p.collision_with(cc, x) * 2.0,
                        _ => p.barrier_with(cb, x) * 2.0,
                    };
                    y.eps.eps
                };
                for (a, b) in [(0, 0), (0, 1), (1, 1)] {
                    let v = at(a, b);
                    assert!(
                        outside_by(hand[a][b], v) < 1e-9,
                        "{pot}, term {kind}: H[{a}{b}] = {v} not in the closed form's {:?}",
                        hand[a][b]
                    );
                    assert!(
                        outside_by(shared[a][b], v) < 1e-9,
                        "{pot}, term {kind}: H[{a}{b}] = {v} not in the shared code's {:?}",
                        shared[a][b]
                    );
                }
            }
            compared += 1;
        }
        assert!(compared > 100, "{pot}: only {compared} boxes compared");
    }
}

#[test]
fn enclosures_contain_the_gradient_and_the_num_dual_hessian() {
    // the paper's potentials and the smooth ones, neighbour and sensed collision pairs,
    // on the ring (agents inside r of each other) and on the paper scenario
    let cases = [
        ("ring", "paper", "neighbors"),
        ("ring", "smooth", "sensed"),
        ("paper", "smooth", "neighbors"),
        ("paper", "smooth", "sensed"),
    ];
    let mut rng = corral::certify::sampling::SplitMix(11);
    for (name, pot, pairs) in cases {
        let s = common::shipped(name, None, Some(pot), Some(pairs));
        let c0 = s.system.region.centre(0.0);
        let m = s.system.m();
        let base: Vec<[f64; 2]> = s.initial.x.iter().step_by(m).map(|q| [q[0] - c0[0], q[1] - c0[1]]).collect();
        let sys = equilibrium::system_for(&s.system, &base);
        let land = proof::landscape(&sys);
        // a box of radius 1e-3 m around the formation: the float values at sampled points
        // lie in the enclosures over the box (up to their own rounding, 1e-12 relative)
        let radius = 1e-3;
        let g_box = land.gradient(&boxed(&base, radius)).expect("an enclosure");
        let h_box = land.hessian(&boxed(&base, radius)).expect("an enclosure");
        for _ in 0..20 {
            let p: Vec<[f64; 2]> =
                base.iter().map(|q| [q[0] + rng.range(-radius, radius), q[1] + rng.range(-radius, radius)]).collect();
            let g = equilibrium::gradient(&sys, &p);
            let h = equilibrium::hessian(&sys, &p);
            let at = land.gradient(&boxed(&p, 0.0)).unwrap();
            for k in 0..2 * sys.n {
                let gk = g[k / 2][k % 2];
                assert!(outside_by(at[k], gk) < 1e-12, "{name} {pot} {pairs}: g[{k}] = {gk} not in {:?}", at[k]);
                assert!(outside_by(g_box[k], gk) < 1e-12, "{name}: g[{k}] over the box");
                for l in 0..2 * sys.n {
                    let v = h[(k, l)];
                    assert!(
                        outside_by(h_box.at(k, l), v) < 1e-10,
                        "{name} {pot} {pairs}: H[{k},{l}] = {v} not in {:?}",
                        h_box.at(k, l)
                    );
                }
            }
            // and the point enclosures are tight: within 1e-9 relative of the float values
            for k in 0..2 * sys.n {
                assert!(at[k].width() <= 1e-9 * (1.0 + at[k].mag()), "{:?}", at[k]);
            }
        }
    }
}

#[test]
fn the_second_derivative_of_the_shapes_is_the_derivative_of_the_first() {
    // φ'' (written by hand for the interval Hessian) against num-dual's derivative of φ'
    // (the controller's own), and φ' against φ
    for shape in [
        corral::potential::Shape::Paper,
        corral::potential::Shape::Smooth { m: 2 },
        corral::potential::Shape::Smooth { m: 3 },
        corral::potential::Shape::Smooth { m: 5 },
    ] {
        for k in 0..200 {
            let s = 0.013 + k as f64 * 0.07;
            let (d1, d2) = proof::field::phi_derivatives(shape, Interval::point(s));
            let ad1 = shape.phi(L1::new(s, 1.0)).eps;
            let ad2 = shape.dphi(L1::new(s, 1.0)).eps;
            assert!(
                outside_by(d1, ad1) < 1e-13 && outside_by(d2, ad2) < 1e-13,
                "{shape:?} at {s}: {d1:?} {ad1}, {d2:?} {ad2}"
            );
        }
    }
}

/// The ring's Hessian in closed form: the blocks of agent 0 in the polar frame (radial,
/// tangential) of each agent, and the 2N eigenvalues of the block-circulant matrix from the
/// discrete Fourier transform: for each j, those of A + B ω^j + Bᵀ ω^{−j}, ω = e^{2πi/N}.
fn ring_eigenvalues(s: &Scenario, rho: f64) -> Vec<f64> {
    let pot = &s.system.pot;
    let n = s.system.n;
    let (c, cij, cb) = (pot.c_target.of(0)[0], pot.c_collision.of(0, 1), pot.c_barrier.of(0, 1));
    let dphi = |x: f64| pot.shape.dphi(x);
    let ddphi = |x: f64| pot.shape.dphi(L1::new(x, 1.0)).eps;
    let delta = 2.0 * PI / n as f64;
    // agent 0 at (ρ, 0), agent 1 at ρ(cos Δ, sin Δ); q̃ = p_0 − p_1
    let q = [rho * (1.0 - delta.cos()), -rho * delta.sin()];
    let d2 = q[0] * q[0] + q[1] * q[1];
    let (mut beta, mut gamma) = (0.0, 0.0);
    if d2 < pot.r * pot.r {
        let sv = (pot.r * pot.r / d2).ln();
        let a = -2.0 / d2;
        beta += cij * dphi(sv) * a;
        gamma += cij * (ddphi(sv) + dphi(sv)) * a * a;
    }
    let b = 1.0 / (pot.big_r * pot.big_r - d2);
    beta += 2.0 * cb * b;
    gamma += 4.0 * cb * b * b;
    let k = |i: usize, j: usize| if i == j { beta } else { 0.0 } + gamma * q[i] * q[j];
    let f = rho * rho - pot.r0 * pot.r0;
    // global blocks at agent 0 (its frame is the global one): H_00 = target + K(q̃) + K(−q̃) (the same), H_01 = −K
    // (the pair (N−1, 0) has p_0 − p_{N−1} = q̃ mirrored in the x-axis: its K has the
    // off-diagonal of K(q̃) with the sign flipped, so the sum's off-diagonal cancels)
    let a = [[c * dphi(f) + 2.0 * c * ddphi(f) * rho * rho + 2.0 * k(0, 0), 0.0], [0.0, c * dphi(f) + 2.0 * k(1, 1)]];
    // B = T_0ᵀ (−K) T_1 with T_1 the rotation by Δ
    let (cd, sd) = (delta.cos(), delta.sin());
    let mk = [[-k(0, 0), -k(0, 1)], [-k(1, 0), -k(1, 1)]];
    let bm = [
        [mk[0][0] * cd + mk[0][1] * sd, -mk[0][0] * sd + mk[0][1] * cd],
        [mk[1][0] * cd + mk[1][1] * sd, -mk[1][0] * sd + mk[1][1] * cd],
    ];
    let mut out = Vec::new();
    for j in 0..n {
        let w = 2.0 * PI * j as f64 / n as f64;
        let (cw, sw) = (w.cos(), w.sin());
        // M = A + B e^{iw} + Bᵀ e^{−iw}: real part A + (B + Bᵀ) cos w, imaginary (B − Bᵀ) sin w
        let re = |r: usize, c: usize| a[r][c] + (bm[r][c] + bm[c][r]) * cw;
        let im = |r: usize, c: usize| (bm[r][c] - bm[c][r]) * sw;
        let (p, d) = (re(0, 0), re(1, 1));
        let off2 = re(0, 1).powi(2) + im(0, 1).powi(2);
        let root = (((p - d) / 2.0).powi(2) + off2).sqrt();
        out.push((p + d) / 2.0 - root);
        out.push((p + d) / 2.0 + root);
    }
    out.sort_by(f64::total_cmp);
    out
}

#[test]
fn ring_equilibria_are_proved_and_agree_with_the_closed_form() {
    for (pot, kind) in [("smooth", Kind::LocalMinimum), ("paper", Kind::Saddle { index: 9 })] {
        let s = common::shipped("ring", None, Some(pot), None);
        let p = ring_equilibrium(&s);
        let sys = equilibrium::system_for(&s.system, &p);
        let land = proof::landscape(&sys);
        let t = std::time::Instant::now();
        let pr = proof::prove(&land, &p).unwrap_or_else(|e| panic!("{pot}: {e}"));
        eprintln!(
            "{pot}: {:?}, radius {:.2e} m, contraction {:.3}, {:?}",
            pr.kind,
            pr.radius,
            pr.contraction,
            t.elapsed()
        );
        assert_eq!(pr.kind, kind);
        assert!(pr.radius <= 1e-9 && pr.contraction < 1.0);
        assert_eq!(pr.outside.len(), 16);
        assert_eq!(pr.dimension, 31);
        // the closed form: the full Hessian's eigenvalues λ_1 ≤ … ≤ λ_32 (one of them the
        // rotation's 0), and the reduced ones enclosed by the proof interlace with them
        // (Cauchy: λ_k ≤ μ_k ≤ λ_{k+1})
        let rho = p.iter().map(|q| (q[0] * q[0] + q[1] * q[1]).sqrt()).sum::<f64>() / 16.0;
        let lam = ring_eigenvalues(&s, rho);
        let scale = lam.iter().fold(0.0_f64, |a, b| a.max(b.abs()));
        let zero = lam.iter().filter(|l| l.abs() < 1e-9 * scale).count();
        assert_eq!(zero, 1, "{pot}: the rotation only: {lam:?}");
        let negative = lam.iter().filter(|&&l| l < -1e-9 * scale).count();
        let expected = match kind {
            Kind::Saddle { index } => index,
            _ => 0,
        };
        assert_eq!(negative, expected, "{pot}: negative eigenvalues of the closed form");
        let tol = 1e-9 * scale;
        for (k, e) in pr.eigenvalues.iter().enumerate() {
            assert!(
                e[1] >= lam[k] - tol && e[0] <= lam[k + 1] + tol,
                "{pot}: enclosure {k} {e:?} against [{}, {}]",
                lam[k],
                lam[k + 1]
            );
        }
        // and the num-dual Hessian's eigenvalues are the closed form's
        let h = equilibrium::hessian(&sys, &p);
        let mut ev: Vec<f64> = nalgebra::SymmetricEigen::new(h).eigenvalues.iter().copied().collect();
        ev.sort_by(f64::total_cmp);
        for (a, b) in ev.iter().zip(&lam) {
            assert!((a - b).abs() <= 1e-9 * scale, "{pot}: {a} against the closed form's {b}");
        }
    }
}

#[test]
fn a_box_without_a_zero_is_not_proved() {
    let s = common::shipped("ring", None, Some("smooth"), None);
    let p = ring_equilibrium(&s);
    let sys = equilibrium::system_for(&s.system, &p);
    let land = proof::landscape(&sys);
    let pr = proof::prove(&land, &p).unwrap();
    assert!(proof::verify(&land, &pr.center, pr.radius, &pr.held).is_ok());
    // the ring pulled 1e-6 m inwards: no zero within 1e-9 of it
    let moved: Vec<[f64; 2]> = p.iter().map(|q| [q[0] * (1.0 - 1e-6), q[1] * (1.0 - 1e-6)]).collect();
    let mut held = pr.held.clone();
    for h in &mut held {
        h.value = moved[h.agent][h.axis];
    }
    let e = proof::verify(&land, &moved, 1e-9, &held).unwrap_err();
    assert!(e.contains("Krawczyk"), "{e}");
    // no slice: the rotation makes the zero non-isolated and the proof names the slice
    assert!(proof::verify(&land, &pr.center, pr.radius, &[]).unwrap_err().contains("rotation"));
}

#[test]
fn certify_proves_the_48_agent_ring_and_replay_proves_it_again() {
    let s = common::shipped("ring48", None, None, None);
    let out = tmp("ring48-proof");
    let c =
        common::certify(&s, &spec_only(&[Property::RegionConvergence, Property::PotentialProperties]), 1, 3000, &out);
    let rc = claim(&c.report, Property::RegionConvergence);
    assert_eq!(rc.status, Status::Falsified);
    assert!(rc.proved, "{:?}", rc.note);
    assert_eq!(rc.verdict(), "falsified (proved)");
    let rec = rc.proof.as_ref().unwrap();
    let pr = rec.equilibrium.as_ref().unwrap();
    assert_eq!(pr.kind, Kind::LocalMinimum);
    assert_eq!((pr.dimension, pr.outside.len()), (95, 48));
    assert!(rec.statement.contains("proved basin") && pr.basin.is_some(), "{}", rec.statement);
    let pp = claim(&c.report, Property::PotentialProperties);
    assert_eq!(pp.status, Status::Proved);
    // the witness carries the proof; replay proves it again
    let w = witness(&out, rc);
    assert!(w.proof.is_some());
    let r = certify::replay(&w).unwrap();
    assert!(r.confirmed && r.proved, "{r:?}");
    // a witness moved out of its box is refused (bad input, naming the box)
    let mut moved = w.clone();
    moved.state.q[0][0][0] += 1e-6;
    let e = certify::replay(&moved).unwrap_err().to_string();
    assert!(e.contains("state.q[0][0][0]") && e.contains("outside the proof's box"), "{e}");
    // a forged proof does not replay: a box too small for the Krawczyk test, a wrong kind
    let mut tiny = w.clone();
    tiny.proof.as_mut().unwrap().radius = 1e-300;
    let r = certify::replay(&tiny).unwrap();
    assert!(!r.confirmed && !r.proved, "{r:?}");
    let mut kind = w.clone();
    kind.proof.as_mut().unwrap().kind = Kind::Saddle { index: 1 };
    assert!(!certify::replay(&kind).unwrap().confirmed);
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn properties_1_to_3_are_proved_for_both_families() {
    for pot in ["paper", "smooth"] {
        let s = common::shipped("paper", None, Some(pot), None);
        let pr = potentials::prove_potentials(&s.system.pot).unwrap();
        assert_eq!(pr.obligations.len(), 3);
        assert!(pr.obligations.iter().all(|o| o.boxes >= 1 && o.least > 0.0));
        let out = tmp(&format!("potentials-proof-{pot}"));
        let c = common::certify(&s, &spec_only(&[Property::PotentialProperties]), 1, 1000, &out);
        let pp = claim(&c.report, Property::PotentialProperties);
        assert_eq!(pp.status, Status::Proved, "{:?}", pp.note);
        assert!(pp.proved && pp.proof.as_ref().unwrap().potentials.is_some());
        let _ = std::fs::remove_dir_all(&out);
    }
    // every smooth order the controller accepts
    let s = common::shipped("paper", None, Some("smooth"), None);
    for m in 1..=corral::scalar::MAX_ORDER {
        let mut pot = s.system.pot.clone();
        pot.shape = corral::potential::Shape::Smooth { m };
        potentials::prove_potentials(&pot).unwrap_or_else(|e| panic!("m = {m}: {e}"));
    }
    // gains at which the floating-point potentials underflow are refused, naming the gain
    let text = std::fs::read_to_string("scenarios/paper.toml").unwrap().replace("target = 0.05", "target = 1e-310");
    let tiny =
        Scenario::parse(&text, &corral::scenario::Overrides::default()).expect("a positive, finite gain is legal");
    let e = potentials::prove_potentials(&tiny.system.pot).unwrap_err();
    assert!(e.contains("underflows") && e.contains("C_i = 1e-310"), "{e}");
    let out = tmp("potentials-underflow");
    let c = common::certify(&tiny, &spec_only(&[Property::PotentialProperties]), 1, 200, &out);
    let pp = claim(&c.report, Property::PotentialProperties);
    assert!(pp.status != Status::Proved && !pp.proved, "{:?} {:?}", pp.status, pp.note);
    let _ = std::fs::remove_dir_all(&out);
    // branch and bound fails where the function is not positive, naming the box
    let e = potentials::positive_on(&|x: Interval| x - Interval::point(0.5), 0.0, 1.0, 1000).unwrap_err();
    assert!(e.contains("not positive"), "{e}");
    // and proves a positive function that needs bisection (x² − x + 0.26 > 0, minimum 0.01)
    let (boxes, least) =
        potentials::positive_on(&|x: Interval| x.sqr() - x + Interval::point(0.26), 0.0, 1.0, 1 << 16).unwrap();
    assert!(boxes > 1 && least > 0.0);
}

#[test]
fn the_folded_four_cycle_lies_on_a_hinge_of_minima_and_cannot_be_proved_strict() {
    // scenarios/paper.toml: G = {1–2, 1–3, 2–4, 3–4}; agents 1 and 4 coincide at P, 2 and 3 at
    // the pair potential's minimum distance d* from P (W'(d*) = 0), at an angle α apart
    let s = common::paper();
    let pot = &s.system.pot;
    let (c, cb, r, big) = (pot.c_collision.of(0, 1), pot.c_barrier.of(0, 1), pot.r, pot.big_r);
    let w1 = |d: f64| -4.0 * c * (r * r / (d * d)).ln() / d + 2.0 * cb * d / (big * big - d * d);
    let (mut lo, mut hi) = (0.05, r * (1.0 - 1e-12));
    assert!(w1(lo) < 0.0 && w1(hi) > 0.0);
    for _ in 0..200 {
        let m = 0.5 * (lo + hi);
        if w1(m) < 0.0 {
            lo = m
        } else {
            hi = m
        }
    }
    let d = 0.5 * (lo + hi);
    assert!(d + 1e-3 < pot.r0, "inside Ω around P = q_0");
    let folded = |a: f64| vec![[0.0, 0.0], [d, 0.0], [d * a.cos(), d * a.sin()], [0.0, 0.0]];
    let sys = &s.system;
    let energy = |p: &[[f64; 2]]| {
        let x: Vec<[f64; 2]> = p.iter().flat_map(|q| [*q, [0.0, 0.0], [0.0, 0.0]]).collect();
        let inter = sys.interactions(&x);
        corral::field::potential(sys, &inter, &x, [0.0, 0.0]).total()
    };
    // a curve of critical points with one energy: the hinge
    let u0 = energy(&folded(1.2));
    for a in [0.6, 0.9, 1.2, 1.8, 2.4] {
        let g = equilibrium::gradient(sys, &folded(a));
        assert!(g.iter().flatten().all(|v| v.abs() < 1e-12), "{g:?}");
        assert!((energy(&folded(a)) - u0).abs() <= 1e-14 * (1.0 + u0.abs()));
    }
    // the Hessian: four zero eigenvalues (two translations and the rotation, which act
    // because every agent is inside Ω, and the hinge), the other four positive
    let h = equilibrium::hessian(sys, &folded(1.2));
    let mut ev: Vec<f64> = nalgebra::SymmetricEigen::new(h).eigenvalues.iter().copied().collect();
    ev.sort_by(f64::total_cmp);
    let scale = ev.iter().fold(0.0_f64, |a, b| a.max(b.abs()));
    assert_eq!(ev.iter().filter(|l| l.abs() < 1e-9 * scale).count(), 4, "{ev:?}");
    assert!(ev.iter().all(|&l| l > -1e-9 * scale));
    // removing the rigid motions (hold agent 2's x and y, agent 3's y: translations and
    // the rotation) leaves the hinge: the reduced enclosure over a box has an eigenvalue
    // enclosure containing 0, so no sign pattern is proved
    let land = proof::Landscape {
        pot,
        n: 4,
        graph: corral::geometry::graph_pairs(&sys.neighbors),
        collision: corral::geometry::graph_pairs(&sys.neighbors),
    };
    let hx = land.hessian(&boxed(&folded(1.2), 1e-9)).unwrap();
    let free: Vec<usize> = (0..8).filter(|k| ![2, 3, 5].contains(k)).collect();
    let (kind, discs) = proof::equilibrium::inertia(&hx.select(&free));
    assert_eq!(kind, None, "{discs:?}");
    assert!(discs.iter().any(|e| e[0] <= 0.0 && 0.0 <= e[1]), "{discs:?}");
    // and the proof says precisely why it does not apply: the hinge, a near-null direction
    let held: Vec<proof::Held> = [(1, 0), (1, 1), (2, 1)]
        .iter()
        .map(|&(agent, axis)| proof::Held {
            agent,
            axis,
            value: folded(1.2)[agent][axis],
            symmetry: proof::Symmetry::Rotation,
        })
        .collect();
    let why = proof::equilibrium::near_null(&land, &folded(1.2), &held).expect("the hinge is a near-null direction");
    assert!(why.contains("near-null direction") && why.contains("Morse–Bott"), "{why}");
    // a strict minimum has none: the smooth ring
    let s = common::shipped("ring", None, Some("smooth"), None);
    let p = ring_equilibrium(&s);
    let sys = equilibrium::system_for(&s.system, &p);
    let land = proof::landscape(&sys);
    let pr = proof::prove(&land, &p).unwrap();
    assert_eq!(proof::equilibrium::near_null(&land, &p, &pr.held), None);
}

/// U at positions `p` relative to q_0 (the higher states zero), in floating point.
fn u_at<M: corral::model::Dynamics>(sys: &corral::system::System<M>, p: &[[f64; 2]]) -> f64 {
    let m = sys.m();
    let mut x = vec![[0.0, 0.0]; sys.n * m];
    for (i, q) in p.iter().enumerate() {
        x[i * m] = *q;
    }
    corral::field::potential(sys, &sys.interactions(&x), &x, [0.0, 0.0]).total()
}

/// The proved basin of the smooth rings (proofs/interval-arithmetic.md §4): at least 1 cm
/// about the orbit on both, certify states it in report.json and in words, replay proves
/// it again from its radius alone, a forged one does not replay, and 20 runs started inside
/// it (positions within the radius of the equilibrium, z = 0, Θ̂ = Θ, U below U(q*) + ½E)
/// keep every agent outside Ω at every sample.
#[test]
fn runs_started_in_the_proved_basin_never_enter_the_region() {
    for (name, pot) in [("ring", Some("smooth")), ("ring48", None)] {
        let s = common::shipped(name, None, pot, None);
        let out = tmp(&format!("{name}-basin"));
        let c = common::certify(&s, &spec_only(&[Property::RegionConvergence]), 1, 3000, &out);
        let rc = claim(&c.report, Property::RegionConvergence);
        let rec = rc.proof.as_ref().unwrap_or_else(|| panic!("{name}: {:?}", rc.note));
        let pr = rec.equilibrium.as_ref().unwrap();
        let b = pr.basin.as_ref().unwrap_or_else(|| panic!("{name}: {:?}", pr.basin_unproved));
        // a centimetre about the orbit (issue 30's target), with every agent outside on all of W
        assert!(b.radius >= 1e-2 && b.energy > 0.0, "{name}: {b:?}");
        assert_eq!(b.outside.len(), s.system.n, "{name}");
        assert!(
            rec.statement.contains("proved basin") && rec.statement.contains(&format!("{:.3e} m", b.radius)),
            "{}",
            rec.statement
        );
        let w = witness(&out, rc);
        let r = certify::replay(&w).unwrap();
        assert!(r.confirmed && r.proved, "{name}: {r:?}");
        // a basin forged larger, or with more energy than proved, does not replay
        let mut big = w.clone();
        big.proof.as_mut().unwrap().basin.as_mut().unwrap().radius *= 100.0;
        assert!(!certify::replay(&big).unwrap().proved, "{name}: a radius 100× the proved one replayed");
        let mut rich = w.clone();
        rich.proof.as_mut().unwrap().basin.as_mut().unwrap().energy *= 2.0;
        assert!(!certify::replay(&rich).unwrap().proved, "{name}: twice the proved energy replayed");
        // runs from inside the basin
        let sys = equilibrium::system_for(&s.system, &pr.center);
        let u_star = u_at(&sys, &pr.center);
        let mut rng = corral::certify::sampling::SplitMix(11);
        let r0 = sys.pot.r0;
        for k in 0..20 {
            let dir: Vec<[f64; 2]> = (0..sys.n).map(|_| [rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)]).collect();
            let norm = dir.iter().map(|d| d[0] * d[0] + d[1] * d[1]).sum::<f64>().sqrt();
            let mut scale = 0.9 * b.radius / norm;
            let moved = |sc: f64| -> Vec<[f64; 2]> {
                pr.center.iter().zip(&dir).map(|(c, d)| [c[0] + sc * d[0], c[1] + sc * d[1]]).collect()
            };
            while u_at(&sys, &moved(scale)) - u_star >= 0.5 * b.energy {
                scale *= 0.5;
            }
            let p0 = moved(scale);
            let pt = equilibrium::closed_loop_state(&sys, &p0, 0.0);
            let run = corral::sim::simulate(&sys, &pt, &s.sim, |_| {});
            assert!(run.samples.last().unwrap().point.t >= s.sim.t_end - 1e-9, "{name} start {k}: {:?}", run.stop);
            for smp in &run.samples {
                let c = sys.region.centre(smp.point.t);
                for i in 0..sys.n {
                    let q = smp.point.x[sys.layout().pos(i)];
                    let d = ((q[0] - c[0]).powi(2) + (q[1] - c[1]).powi(2)).sqrt();
                    assert!(
                        d > r0,
                        "{name} start {k} (|δ| = {:.2e} m): agent {} inside Ω at t = {}",
                        scale * norm,
                        i + 1,
                        smp.point.t
                    );
                }
            }
        }
        let _ = std::fs::remove_dir_all(&out);
    }
}
