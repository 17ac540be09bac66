//! The exact controller against the Lyapunov identity (17), its information footprint,
//! the coloured Jacobian products against the dense reference, and its directional
//! derivatives against finite differences.

use crate::common;

use crate::common::{distance_to_switching, formation, generated, line, state};
use corral::certify::sampling::SplitMix;
use corral::lyapunov;
use corral::system::JacobianMode;
use corral::{Point, Scalar};
use proptest::prelude::*;

// The identity is checked as |V̇ − V̇_claimed| ≤ 1e-8 · (1 + Σ_terms), where Σ_terms is the
// sum of the magnitudes of the terms of (17), κ_1|g_i|² + Σ κ_ρ|z_{i,ρ}|². Why this scale:
// V̇ is computed as ∇V_m·f, a sum of products whose rounding errors are a few ulps of the
// largest of them; in backstepping these products are, up to the bounded gains, the very
// quantities g_iᵀ(…) and z_ρᵀ(…) whose squares make up (17) (the cross terms e_{ρ−1}ᵀG z_ρ
// cancel pairwise and are bounded by the same squares), so 1 + Σ_terms bounds them up to a
// constant, and the "1 +" covers states where every term vanishes. A controller with any
// term wrong fails by a margin of order one on this scale (see the planted-bug test).
//
// That argument fails where the products of ∇V_m · f cancel far beyond (17)'s terms: the
// vessel with per-agent gains at a random admissible state has u of order 1e10, products
// summing to 4.6e13 in magnitude and V̇ = −6.9e5, and its residual, 1.1e-8 of (17)'s scale,
// is 1.6e-16 of the products' (the seed 112381 case). So the check also accepts a residual
// within 1e-13 (about 450 ulps) of Σ_k |∂V_m/∂y_k · f_k| ([`lyapunov::v_dot_magnitude`]);
// a wrong term still fails by a margin of order one of (17)'s terms.
fn check_identity_at(sys: &corral::System<corral::models::BuiltinModel>, pt: &Point<f64>) -> Result<(), TestCaseError> {
    let ev = lyapunov::evaluate(sys, pt);
    prop_assert!(ev.v_dot.is_finite() && ev.v_dot_claimed.is_finite());
    if ev.identity_residual() <= 1e-8 {
        return Ok(());
    }
    let magnitude = lyapunov::v_dot_magnitude(sys, pt);
    prop_assert!(
        (ev.v_dot - ev.v_dot_claimed).abs() <= 1e-13 * magnitude,
        "V̇ = {}, (17) = {}, residual {:.3e} on scale {:.3e}, {:.3e} of the products' magnitude {:.3e}",
        ev.v_dot,
        ev.v_dot_claimed,
        ev.identity_residual(),
        ev.scale,
        (ev.v_dot - ev.v_dot_claimed).abs() / magnitude,
        magnitude
    );
    Ok(())
}

proptest! {
    #![proptest_config(crate::common::cases(96))]

    /// (17) holds at random admissible states: integrator chains of order 1..4, the vessel,
    /// N = 1..6, both collision-pair options, smooth potentials.
    #[test]
    fn lyapunov_identity_smooth(seed in 0u64..1_000_000, m in 1usize..=4, n in 1usize..=6, vessel in any::<bool>(), sensed in any::<bool>()) {
        let (model, m) = if vessel { ("vessel", 3) } else { ("integrator-chain-lip", m) };
        let s = generated(model, m, &formation(seed, n, [0.0, 0.0], 0.02), "smooth", if sensed { "sensed" } else { "neighbors" });
        if let Some(pt) = state(&s, seed) {
            check_identity_at(&s.system, &pt)?;
        }
    }

    /// With the paper's potentials the identity holds away from the switching surfaces.
    #[test]
    fn lyapunov_identity_paper_potentials(seed in 0u64..1_000_000, m in 1usize..=4, n in 1usize..=6, vessel in any::<bool>(), sensed in any::<bool>()) {
        let (model, m) = if vessel { ("vessel", 3) } else { ("integrator-chain-lip", m) };
        let s = generated(model, m, &formation(seed, n, [0.0, 0.0], 0.02), "paper", if sensed { "sensed" } else { "neighbors" });
        if let Some(pt) = state(&s, seed) {
            if distance_to_switching(&s, &pt) > 1e-3 {
                check_identity_at(&s.system, &pt)?;
            }
        }
    }

    /// The directional derivative of u by dual numbers equals central finite differences.
    #[test]
    fn du_matches_finite_differences(seed in 0u64..1_000_000, vessel in any::<bool>()) {
        let (model, m) = if vessel { ("vessel", 3) } else { ("integrator-chain-lip", 3) };
        let s = generated(model, m, &formation(seed, 3, [0.0, 0.0], 0.02), "smooth", "neighbors");
        let sys = &s.system;
        let Some(pt) = state(&s, seed) else { return Ok(()) };
        if distance_to_switching(&s, &pt) < 1e-2 { return Ok(()); }
        let mut rng = SplitMix::stream(seed, 0xD1);
        let mut dir = Point::<f64>::zeros(sys.layout());
        dir.t = rng.range(-1.0, 1.0);
        for q in dir.x.iter_mut() { *q = [rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)]; }
        for t in dir.th.iter_mut() { *t = rng.range(-1.0, 1.0); }
        let st = sys.structure(&pt.x);
        let u_dual = corral::controller::control(sys, &st, &pt.seed(&dir)).u;
        let h = 1e-5;
        let shifted = |s: f64| Point { t: pt.t + s * dir.t, x: pt.x.iter().zip(&dir.x).map(|(a, b)| [a[0] + s * b[0], a[1] + s * b[1]]).collect(), th: pt.th.iter().zip(&dir.th).map(|(a, b)| a + s * b).collect() };
        let u_at = |s: f64| corral::controller::control(sys, &st, &shifted(s)).u;
        let (up, um, up2, um2) = (u_at(h), u_at(-h), u_at(h / 2.0), u_at(-h / 2.0));
        for i in 0..sys.n {
            for c in 0..2 {
                // central differences at h and h/2 and their Richardson extrapolation; the
                // truncation error O(h²·u''') is estimated by their difference (large near a
                // steep barrier), the rounding error is O(ε|u|/h)
                let fd = (up[i][c] - um[i][c]) / (2.0 * h);
                let fd2 = (up2[i][c] - um2[i][c]) / h;
                let rich = (4.0 * fd2 - fd) / 3.0;
                let (re, eps) = f64::split(u_dual[i][c]);
                prop_assert!((re - corral::controller::control(sys, &st, &pt).u[i][c]).abs() <= 1e-12 * (1.0 + re.abs()));
                let tol = 1e-5 * (1.0 + eps.abs() + re.abs()) + (fd - fd2).abs();
                prop_assert!((rich - eps).abs() <= tol, "agent {} comp {}: AD {} FD {} (h/2: {}, extrapolated {})", i, c, eps, fd, fd2, rich);
            }
        }
    }
}

/// Orders up to 6 (the compiled maximum) satisfy the identity too.
#[test]
fn identity_high_orders() {
    for m in 5..=6 {
        let s =
            generated("integrator-chain-lip", m, &formation(7 + m as u64, 3, [0.0, 0.0], 0.02), "smooth", "neighbors");
        let mut checked = 0;
        let mut seed = 0;
        while checked < 5 {
            seed += 1;
            if let Some(pt) = state(&s, seed) {
                let ev = lyapunov::evaluate(&s.system, &pt);
                assert!(ev.identity_residual() <= 1e-8, "m = {m}: residual {}", ev.identity_residual());
                checked += 1;
            }
        }
    }
}

/// With matched uncertainty u_i depends on agent i and its neighbours only: perturbing
/// an agent two hops away leaves u_i bit-for-bit unchanged, perturbing a neighbour does not.
#[test]
fn footprint_matched_is_one_hop() {
    let s = generated("integrator-chain-lip", 3, &line(6), "smooth", "neighbors");
    let sys = &s.system;
    let mut pt = s.initial.clone();
    pt.x[1] = [0.3, -0.2];
    let fp = sys.footprint(&pt.x, 0);
    assert_eq!(fp, vec![0, 1]);
    let u0 = lyapunov::evaluate(sys, &pt).control.u[0];
    for (agent, changes) in [(1usize, true), (2, false), (4, false)] {
        let mut q = pt.clone();
        q.x[agent * 3][0] += 0.01;
        q.x[agent * 3 + 1][1] += 0.3;
        q.th[agent * 3] += 0.2;
        let u = lyapunov::evaluate(sys, &q).control.u[0];
        assert_eq!(u != u0, changes, "agent {agent}");
    }
}

/// With unmatched uncertainty (the vessel) the footprint spans several hops; agents
/// outside it do not affect u_i, and it is reported exactly in hops.
#[test]
fn footprint_unmatched_is_respected() {
    let s = generated("vessel", 3, &line(12), "smooth", "neighbors");
    let sys = &s.system;
    let pt = s.initial.clone();
    let fp = sys.footprint(&pt.x, 0);
    assert_eq!(fp, (0..10).collect::<Vec<_>>(), "h_α(3) = 9 hops");
    let u0 = lyapunov::evaluate(sys, &pt).control.u[0];
    let mut q = pt.clone();
    q.x[11 * 3][0] += 0.01;
    q.th[11 * 3] += 0.3;
    assert_eq!(lyapunov::evaluate(sys, &q).control.u[0], u0);
}

/// The coloured (compressed) Jacobian products agree with the dense reference.
#[test]
fn colored_matches_dense() {
    let mut s = generated("vessel", 3, &line(12), "smooth", "sensed");
    let mut rng = SplitMix(3);
    let mut pt = s.initial.clone();
    for (k, q) in pt.x.iter_mut().enumerate() {
        if k % 3 != 0 {
            *q = [rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)];
        }
    }
    for t in pt.th.iter_mut() {
        *t = rng.range(-1.0, 1.0);
    }
    let colored = lyapunov::evaluate(&s.system, &pt);
    let st = s.system.structure(&pt.x);
    let ncol = st.colorings[1].as_ref().unwrap().classes.len();
    assert!(ncol < 12, "the colouring compresses: {ncol} colours for 12 agents");
    s.system.jacobian = JacobianMode::Dense;
    let dense = lyapunov::evaluate(&s.system, &pt);
    for i in 0..12 {
        for c in 0..2 {
            let (a, b) = (colored.control.u[i][c], dense.control.u[i][c]);
            assert!((a - b).abs() <= 1e-11 * (1.0 + a.abs()), "u[{i}][{c}]: {a} vs {b}");
        }
    }
    for (a, b) in colored.control.theta_hat_dot.iter().zip(&dense.control.theta_hat_dot) {
        assert!((a - b).abs() <= 1e-11 * (1.0 + a.abs()));
    }
    assert!(colored.identity_residual() < 1e-8 && dense.identity_residual() < 1e-8);
}

/// The library's sampler behind the identity properties is not vacuous: most draws are
/// admissible, and with the paper's potentials most are away from the switching surfaces.
#[test]
fn sampler_yields_admissible_states() {
    let (mut ok, mut away) = (0, 0);
    for k in 0..200u64 {
        let s = generated(
            "integrator-chain-lip",
            3,
            &formation(k, 1 + k as usize % 6, [0.0, 0.0], 0.02),
            "paper",
            "neighbors",
        );
        if let Some(pt) = state(&s, k) {
            ok += 1;
            if distance_to_switching(&s, &pt) > 1e-3 {
                away += 1;
            }
        }
    }
    assert!(ok >= 120, "{ok} of 200 admissible");
    assert!(away >= 100, "{away} of 200 away from switching surfaces");
}

/// The scenario with gains drawn per agent and per pair from `seed`: θ_i, κ_{i,ρ}, Γ_i
/// (tridiagonal, diagonally dominant), C_i, and symmetric tables C_ij, C'_ij.
fn per_agent(s: &corral::scenario::Scenario, seed: u64) -> corral::scenario::Scenario {
    use corral::scenario::{AgentGain, GammaSpec, PairGain, ParamList};
    let mut rng = SplitMix::stream(seed, 0x6A);
    let mut raw = s.schema.clone();
    let (n, m, p) = (s.system.n, s.system.m(), s.system.p());
    let mut draw = |lo: f64, hi: f64| rng.range(lo, hi);
    raw.dynamics.theta = ParamList::PerAgent((0..n).map(|_| (0..p).map(|_| draw(-1.0, 1.0)).collect()).collect());
    // κ_{i,k} within a factor 1.6 of the generated problems' κ_k = 0.5 + k: the identity's
    // rounding scale 1 + Σ|terms| assumes gains of one order (with κ drawn over 0.2–5 the
    // rounding of V̇ reaches 1e-8 of it for a shared κ too)
    raw.gains.kappa =
        ParamList::PerAgent((0..n).map(|_| (0..m).map(|k| (0.5 + k as f64) * draw(0.6, 1.6)).collect()).collect());
    raw.gains.gamma = GammaSpec::PerAgentMatrix(
        (0..n)
            .map(|_| {
                let d: Vec<f64> = (0..p).map(|_| draw(0.5, 2.0)).collect();
                let off: Vec<f64> = (0..p).map(|_| draw(-0.2, 0.2)).collect();
                (0..p)
                    .map(|a| {
                        (0..p)
                            .map(|b| {
                                if a == b {
                                    d[a]
                                } else if a.abs_diff(b) == 1 {
                                    off[a.min(b)]
                                } else {
                                    0.0
                                }
                            })
                            .collect()
                    })
                    .collect()
            })
            .collect(),
    );
    raw.gains.target = AgentGain::PerAgent((0..n).map(|_| draw(0.01, 0.2)).collect());
    let mut table = |lo: f64, hi: f64| {
        let mut t = vec![vec![1.0; n]; n];
        for i in 0..n {
            for j in (i + 1)..n {
                t[i][j] = draw(lo, hi);
                t[j][i] = t[i][j];
            }
        }
        PairGain::Table(t)
    };
    raw.gains.collision = table(0.05, 1.0);
    raw.gains.barrier = table(0.005, 0.05);
    corral::scenario::Scenario::from_schema(raw, &Default::default()).unwrap()
}

proptest! {
    #![proptest_config(crate::common::cases(96))]

    /// (17) holds to rounding with every gain given per agent or per pair (θ_i, κ_{i,ρ},
    /// Γ_i, C_i, C_ij = C_ji, C'_ij = C'_ji): chains of order 1..4 and the vessel, both
    /// collision-pair options, smooth potentials.
    #[test]
    fn identity_with_gains_per_agent_and_pair(seed in 0u64..1_000_000, m in 1usize..=4, n in 2usize..=6, vessel in any::<bool>(), sensed in any::<bool>()) {
        let (model, m) = if vessel { ("vessel", 3) } else { ("integrator-chain-lip", m) };
        let s = per_agent(&generated(model, m, &formation(seed, n, [0.0, 0.0], 0.02), "smooth", if sensed { "sensed" } else { "neighbors" }), seed);
        let pt = state(&s, seed).ok_or_else(|| TestCaseError::reject("no admissible state"))?;
        check_identity_at(&s.system, &pt)?;
    }
}

/// Per-agent gains are read per agent: the same values written as a shared number and as
/// a table of copies give the same controller bit for bit, and changing one agent's gain
/// changes that agent's input.
#[test]
fn per_agent_gains_are_read_per_agent() {
    use corral::scenario::{AgentGain, PairGain, ParamList};
    let s = common::paper();
    let n = s.system.n;
    let pt = s.initial.clone();
    let ev = |raw: corral::scenario::RawScenario| {
        let s = corral::scenario::Scenario::from_schema(raw, &Default::default()).unwrap();
        lyapunov::evaluate(&s.system, &pt)
    };
    let base = ev(s.schema.clone());
    let mut copies = s.schema.clone();
    copies.gains.target = AgentGain::PerAgent(vec![0.05; n]);
    copies.gains.collision = PairGain::Table(vec![vec![0.3; n]; n]);
    copies.gains.barrier = PairGain::Table(vec![vec![0.01; n]; n]);
    copies.gains.kappa = ParamList::PerAgent(vec![vec![0.5, 4.0, 4.0]; n]);
    assert_eq!(copies.gains.gamma, corral::scenario::GammaSpec::Scalar(5.0), "scenarios/paper.toml's Γ");
    copies.gains.gamma = corral::scenario::GammaSpec::PerAgentScalar(vec![5.0; n]);
    let same = ev(copies.clone());
    assert_eq!(base.control.u, same.control.u);
    assert_eq!(base.control.theta_hat_dot, same.control.theta_hat_dot);
    assert_eq!((base.v, base.v_dot), (same.v, same.v_dot));
    // agent 3's κ_3 alone: only u_3 changes (κ_{i,3} enters α_{i,3} = u_i only)
    let mut one = copies;
    if let ParamList::PerAgent(k) = &mut one.gains.kappa {
        k[2][2] = 8.0;
    }
    let other = ev(one);
    for i in 0..n {
        assert_eq!(base.control.u[i] == other.control.u[i], i != 2, "agent {}", i + 1);
    }
}
