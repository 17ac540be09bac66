//! Imperfect links (`implementation.delay`, `noise`, `packet_loss`): the delayed loop
//! against a fixed-step method of steps written here, the history's interpolation, noise and
//! loss reproducible from the seed and different across seeds, and their bad values.

use corral::controller;
use corral::scenario::{Overrides, Scenario};
use corral::sim::perceived::{gaussian, History};

fn with(name: &str, extra: &str) -> corral::Result<Scenario> {
    let text = std::fs::read_to_string(format!("scenarios/{name}.toml")).unwrap();
    Scenario::parse(&format!("{text}\n{extra}\n"), &Overrides::default())
}

/// The history's cubic Hermite interpolation is exact on a cubic, and before the start it
/// holds the initial state.
#[test]
fn the_history_interpolates_a_cubic_exactly_and_holds_the_start_before_it() {
    let (y, f) = (|t: f64| t * t * t - t, |t: f64| 3.0 * t * t - 1.0);
    let mut h = History::new(0.0, &[y(0.0)], &[f(0.0)], 10.0);
    for t in [0.3, 0.7, 1.5, 2.0] {
        h.push(t, &[y(t)], &[f(t)]);
    }
    let mut out = [0.0];
    for tau in [0.1, 0.5, 0.69, 1.0, 1.9] {
        h.at(tau, &mut out);
        approx::assert_abs_diff_eq!(out[0], y(tau), epsilon = 1e-14);
    }
    h.at(-1.0, &mut out);
    assert_eq!(out[0], y(0.0));
}

/// Mean 0 and variance 1 of 200 000 draws, within 5 standard errors (1/√n ≈ 0.0022 for the
/// mean, √(2/n) ≈ 0.0032 for the variance).
#[test]
fn gaussian_draws_have_unit_variance() {
    let mut rng = corral::rng::SplitMix(7);
    let n = 200_000;
    let xs: Vec<f64> = (0..n).map(|_| gaussian(&mut rng)).collect();
    let mean = xs.iter().sum::<f64>() / n as f64;
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
    assert!(mean.abs() < 0.011 && (var - 1.0).abs() < 0.016, "{mean} {var}");
}

/// The delayed loop against an independent method of steps: classical RK4 with a fixed step
/// k = d/400 on the grid t_n = n·k, every other agent's state read at t − d from the grid
/// (the stage at t + k/2 reads the middle of the cubic through the four grid values around
/// t + k/2 − d), the initial state before t = 0; agent i's u_i and θ̂̇_i from
/// the controller at its view. Paper scenario with the smooth potentials (across the paper
/// potentials' switches a fixed-step RK4 loses its order), d = 0.05 s, 1 s: positions,
/// higher states and estimates agree to 1e-6 at every output time (4.8e-7 measured).
#[test]
fn the_delayed_loop_matches_a_fixed_step_method_of_steps() {
    let d = 0.05;
    let smooth = |extra: &str| {
        let text = std::fs::read_to_string("scenarios/paper.toml").unwrap();
        let text = text.replace("potentials = \"paper\"", "potentials = \"smooth\"");
        Scenario::parse(&format!("{text}\n{extra}\n"), &Overrides::default()).unwrap()
    };
    let s = smooth(&format!("[implementation]\ndelay = {d}"));
    let sys = &s.system;
    let l = sys.layout();
    let mut set = s.sim.clone();
    set.t_end = 1.0;
    set.output_dt = 0.05;
    set.rtol = 1e-10;
    set.atol = 1e-10;
    let run = corral::sim::simulate(sys, &s.initial, &set, |_| {});
    assert_eq!(run.stop, corral::sim::Stop::ReachedEnd, "{:?}", run.stop);
    let per = 400usize;
    let k = d / per as f64;
    let plant = 2 * l.m;
    let field = |t: f64, y: &[f64], past: &[f64]| -> Vec<f64> {
        let mut u = vec![[0.0; 2]; l.n];
        let mut th_dot = vec![0.0; l.n * l.p];
        for i in 0..l.n {
            let mut view = past.to_vec();
            view[i * plant..(i + 1) * plant].copy_from_slice(&y[i * plant..(i + 1) * plant]);
            let th = l.n * plant + i * l.p;
            view[th..th + l.p].copy_from_slice(&y[th..th + l.p]);
            let pt = corral::Point::from_state(l, t, &view);
            let c = controller::control(sys, &sys.structure(&pt.x), &pt);
            u[i] = c.u[i];
            th_dot[l.theta_range(i)].copy_from_slice(&c.theta_hat_dot[l.theta_range(i)]);
        }
        let pt = corral::Point::from_state(l, t, y);
        let mut dy: Vec<f64> = sys.plant_field(&pt.x, &u).iter().flat_map(|v| [v[0], v[1]]).collect();
        dy.extend(th_dot);
        dy
    };
    let y0 = s.initial.to_state();
    let mut grid = vec![y0.clone()];
    let past = |grid: &[Vec<f64>], n: isize| -> Vec<f64> { grid[n.max(0) as usize].clone() };
    // the cubic through the four grid values around t + k/2 − d, at its middle
    let mid = |g: &[Vec<f64>], n: isize| -> Vec<f64> {
        let (a, b, c, e) = (past(g, n - 1), past(g, n), past(g, n + 1), past(g, n + 2));
        (0..a.len()).map(|i| (9.0 * (b[i] + c[i]) - a[i] - e[i]) / 16.0).collect()
    };
    let axpy = |a: &[f64], b: &[f64], s: f64| a.iter().zip(b).map(|(x, d)| x + s * d).collect::<Vec<f64>>();
    let steps = (set.t_end / k).round() as usize;
    let mut y = y0;
    let mut worst = 0.0f64;
    for n in 0..steps {
        let lag = n as isize - per as isize;
        let (p0, p1) = (past(&grid, lag), past(&grid, lag + 1));
        let ph = mid(&grid, lag);
        let t = n as f64 * k;
        let k1 = field(t, &y, &p0);
        let k2 = field(t + k / 2.0, &axpy(&y, &k1, k / 2.0), &ph);
        let k3 = field(t + k / 2.0, &axpy(&y, &k2, k / 2.0), &ph);
        let k4 = field(t + k, &axpy(&y, &k3, k), &p1);
        for c in 0..y.len() {
            y[c] += k / 6.0 * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c]);
        }
        grid.push(y.clone());
        if (n + 1) % per == 0 {
            let sample = &run.samples[(n + 1) / per];
            assert!((sample.point.t - (n + 1) as f64 * k).abs() < 1e-9);
            let mine = sample.point.to_state();
            worst = worst.max(mine.iter().zip(&y).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max));
        }
    }
    eprintln!("delayed loop against the method of steps: {worst:e}");
    assert!(worst <= 1e-6, "the delayed run and the method of steps differ by {worst:e}");
    // the delay changes the run: the undelayed one differs by far more than the agreement
    let undelayed = smooth("");
    let free = corral::sim::simulate(&undelayed.system, &s.initial, &set, |_| {});
    let last = |r: &corral::sim::Run| r.samples.last().unwrap().point.to_state();
    let gap = last(&free).iter().zip(&last(&run)).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(gap > 1e-3, "a 50 ms delay moved the state at 1 s by only {gap:e}");
}

fn final_state(s: &Scenario, t_end: f64) -> Vec<f64> {
    let mut set = s.sim.clone();
    set.t_end = t_end;
    let run = corral::sim::simulate(&s.system, &s.initial, &set, |_| {});
    run.samples.last().unwrap().point.to_state()
}

/// Noise and loss: the same seed gives the same run bit for bit, another seed another run;
/// noise = 0 and packet_loss = 0 are the sampled loop without them, bit for bit.
#[test]
fn noise_and_loss_are_reproducible_from_the_seed_and_differ_across_seeds() {
    let base = "[implementation]\nsample_period = 0.005";
    let plain = final_state(&with("paper", base).unwrap(), 0.5);
    let zero = final_state(&with("paper", &format!("{base}\nnoise = 0.0\npacket_loss = 0.0")).unwrap(), 0.5);
    assert_eq!(plain, zero);
    for extra in ["noise = 0.001", "packet_loss = 0.3", "noise = 0.001\npacket_loss = 0.3\ndelay = 0.02"] {
        let run = |seed: u64| final_state(&with("paper", &format!("{base}\n{extra}\nseed = {seed}")).unwrap(), 0.5);
        let (a, b, c) = (run(1), run(1), run(2));
        assert_eq!(a, b, "{extra}: seed 1 twice");
        assert_ne!(a, c, "{extra}: seeds 1 and 2");
        assert_ne!(a, plain, "{extra}: against the ideal links");
    }
}

/// Bad values of the links' keys are refused in one line naming the key.
#[test]
fn bad_link_values_are_refused_naming_the_key() {
    let cases = [
        ("delay = -0.01", "implementation.delay = -0.01: must be ≥ 0"),
        ("delay = nan", "implementation.delay = NaN: must be a finite number"),
        ("delay = 25.0", "implementation.delay = 25: must be shorter than the horizon simulation.t_end = 20"),
        ("delay = 1e-7", "implementation.delay = 0.0000001: gives more than 10⁷ steps"),
        ("noise = 0.01", "implementation.noise = 0.01: needs implementation.sample_period"),
        ("noise = -0.01\nsample_period = 0.01", "implementation.noise = -0.01: must be ≥ 0"),
        ("packet_loss = 0.1", "implementation.packet_loss = 0.1: needs implementation.sample_period"),
        ("packet_loss = 1.0\nsample_period = 0.01", "implementation.packet_loss = 1: must be a probability below 1"),
        ("seed = -1", "implementation.seed"),
    ];
    for (extra, want) in cases {
        let e = with("paper", &format!("[implementation]\n{extra}")).unwrap_err().to_string();
        assert!(e.contains(want), "{extra}: {e}");
        assert!(!e.contains('\n'), "{e}");
    }
    // at zero the keys are the ideal loop
    let s = with("paper", "[implementation]\ndelay = 0.0\nnoise = 0.0").unwrap();
    assert!(s.system.implementation.is_ideal());
}

mod margin {
    use corral::certify::campaign::failure_margin::{check, parse_vary, search, Finding, MarginSettings};
    use corral::certify::campaign::stats::clopper_pearson;
    use corral::certify::spec::PropertySpec;
    use corral::scenario::Overrides;

    fn settings(vary: &str, claim: &str, p_max: f64, steps: usize) -> MarginSettings {
        MarginSettings {
            vary: parse_vary(vary).unwrap(),
            claim: claim.into(),
            p_max,
            confidence: 0.95,
            steps,
            seed: 1,
            time_limit: 600.0,
        }
    }

    /// Bad settings are refused naming the flag.
    #[test]
    fn bad_margin_settings_are_refused_naming_the_flag() {
        for (vary, want) in [
            ("implementation.delay=0..0.2:5", "--vary = \"implementation.delay=0..0.2:5\": must be KEY=LO..HI"),
            ("implementation.delay=0..nan", "LO must be"),
        ] {
            let e = parse_vary(vary).unwrap_err().to_string();
            assert!(e.contains(want) || e.contains("HI must be"), "{vary}: {e}");
        }
        let ok = settings("implementation.delay=0..0.2", "connectivity", 0.3, 3);
        assert!(check(&ok).is_ok());
        let cases: [(MarginSettings, &str); 6] = [
            (MarginSettings { p_max: 0.0, ..ok.clone() }, "--p-max = 0: must be a probability"),
            (MarginSettings { p_max: f64::NAN, ..ok.clone() }, "--p-max = NaN: must be a probability"),
            (MarginSettings { confidence: 1.0, ..ok.clone() }, "--confidence = 1: must be in [0.5, 1)"),
            (MarginSettings { steps: 31, ..ok.clone() }, "--steps = 31: must be at most 30"),
            (MarginSettings { claim: "region_convergence".into(), ..ok.clone() }, "--claim = \"region_convergence\""),
            (
                MarginSettings { vary: parse_vary("implementation.delay=0.2..0.1").unwrap(), ..ok.clone() },
                "must be KEY=LO..HI with LO < HI",
            ),
        ];
        for (set, want) in cases {
            let e = check(&set).unwrap_err().to_string();
            assert!(e.contains(want), "{e}");
        }
    }

    /// Searches on the paper scenario (3 runs per value, 2 bisection steps, p_max = 0.75: a
    /// value passes with no violation of 3). Every evaluated value's verdict is its
    /// Clopper–Pearson upper bound against p_max, recomputed here; LO = 0 (no delay) passes
    /// and HI = 0.2 s does not, so LO is the safe end and the bisection's values are the
    /// midpoints of the bracket. For connectivity the values agree with monotonicity; for
    /// collision_pair_avoidance 0.1 s has 2 violations and 0.2 s one: the search says so.
    #[test]
    fn the_margin_bisects_from_the_safe_end_and_reports_what_contradicts_monotonicity() {
        let text = std::fs::read_to_string("scenarios/paper.toml").unwrap();
        let mut spec = PropertySpec::load(std::path::Path::new("properties/paper.toml")).unwrap();
        spec.campaign.runs = Some(3);
        let run = |claim: &str| {
            let set = settings("implementation.delay=0..0.2", claim, 0.75, 2);
            search(&text, &Overrides::default(), &spec, &set, &|_, _, _| {}).unwrap()
        };
        let m = run("connectivity");
        assert_eq!(m.evaluated.len(), 4, "{m:?}");
        for e in &m.evaluated {
            let iv = clopper_pearson(e.violations, e.runs, 0.95);
            assert_eq!(e.interval, iv);
            assert_eq!(e.passes, iv.is_some_and(|i| i[1] <= 0.75), "{e:?}");
            assert!(e.runs > 0 && !e.cut);
        }
        assert!(m.evaluated[0].passes && !m.evaluated[1].passes, "{m:?}");
        assert_eq!(m.evaluated[2].value, 0.1);
        let third = &m.evaluated[2];
        let next = if third.passes { 0.5 * (0.1 + 0.2) } else { 0.5 * (0.0 + 0.1) };
        assert_eq!(m.evaluated[3].value, next);
        let passing: Vec<f64> = m.evaluated.iter().filter(|e| e.passes).map(|e| e.value).collect();
        let failing: Vec<f64> = m.evaluated.iter().filter(|e| !e.passes).map(|e| e.value).collect();
        match &m.finding {
            Finding::Bracketed { margin, failing: f, direction } => {
                assert_eq!(direction, "increasing");
                assert_eq!(*margin, passing.iter().copied().fold(f64::NEG_INFINITY, f64::max));
                assert_eq!(*f, failing.iter().copied().fold(f64::INFINITY, f64::min));
                assert!(margin < f);
            }
            f => panic!("{f:?}"),
        }
        assert!(m.non_monotone.is_empty(), "{:?}", m.non_monotone);
        assert!(m.assumption.contains("connectivity fails more often as implementation.delay grows"));
        let md = corral::certify::campaign::failure_margin::markdown(&m);
        assert!(md.contains("**Margin of `implementation.delay` for connectivity: "), "{md}");
        // against monotonicity: reported, and said in margin.md
        let c = run("collision_pair_avoidance");
        let at = |v: f64| c.evaluated.iter().find(|e| e.value == v).map(|e| e.violations);
        assert!(at(0.1) > at(0.2), "{c:?}");
        assert!(c.non_monotone.iter().any(|o| o.contains("at 0.1") && o.contains("at 0.2")), "{:?}", c.non_monotone);
        let md = corral::certify::campaign::failure_margin::markdown(&c);
        assert!(md.contains("**Observed against it**"), "{md}");
    }
}

/// `corral margin` refuses bad flags in one line with exit 2 and writes nothing.
#[test]
fn margin_refuses_bad_flags_with_exit_2_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m");
    for (args, want) in [
        (vec!["--vary", "implementation.delay=0..0.2:3", "--p-max", "0.3"], "no :K"),
        (
            vec!["--vary", "implementation.delay=0..0.2", "--p-max", "0.3", "--runs", "0"],
            "--runs = 0: must be at least 1",
        ),
        (vec!["--vary", "implementation.noise=0..0.1", "--p-max", "0.3"], "needs implementation.sample_period"),
        (vec!["--vary", "implementation.delay=0..0.2", "--p-max", "1.5"], "--p-max = 1.5"),
    ] {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_corral"))
            .args(["margin", "--scenario", "scenarios/paper.toml", "--claim", "connectivity", "--out"])
            .arg(&out)
            .args(&args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(want) && err.trim_end().lines().count() == 1, "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
}

/// A delay or packet loss on a swarm above 256 agents is refused (one controller evaluation
/// per agent and view: N² work), naming the key.
#[test]
fn views_are_refused_above_256_agents() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("lattice.toml");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_corral"))
        .args(["generate", "lattice", "--n", "300", "--out"])
        .arg(&f)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&f).unwrap();
    let e = Scenario::parse(&format!("{text}\n[implementation]\ndelay = 0.01\n"), &Overrides::default())
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("implementation.delay = 0.01: is simulated with one controller evaluation per agent"), "{e}");
    assert!(e.contains("at most 256 agents (this scenario has 300)"), "{e}");
}
