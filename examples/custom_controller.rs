//! Bringing your own control law: adaptive dynamic surface control (DSC; Swaroop, Hedrick,
//! Yip & Gerdes, IEEE TAC 45(10), 2000) on the paper's scenario, a law corral does not ship.
//!
//! Backstepping differentiates each virtual control α_{k−1} analytically, which is what
//! makes the exact controller's tower grow with the order. DSC passes α_{k−1} through a
//! first-order filter instead, τ ξ̇_k = α_{k−1} − ξ_k (ξ_k(0) = α_{k−1}(0)), and uses ξ̇_k
//! where backstepping has α̇_{k−1}:
//!
//!   z_1 = g (∂U/∂q_1),  α_1 = the paper's step 1 (eq. (15)),
//!   z_k = q_k − ξ_k,    α_k = G_k⁻¹ (−κ_k z_k − G_{k−1}ᵀ z_{k−1} − Φ_k θ̂ + ξ̇_k),  k = 2..m,
//!   u = α_m,            θ̂̇ = Γ (Φ_1ᵀ g + Σ_{k≥2} Φ_kᵀ z_k).
//!
//! Its guarantee is weaker than Theorem 1's (the filter errors α_{k−1} − ξ_k perturb the
//! Lyapunov function: ultimate boundedness for τ small enough), so the law states no
//! Lyapunov function: certify checks the trajectory claims on its runs and says
//! `not_applicable`, with the reason, where a claim is a step of the exact design's proof.
//!
//! Run with `cargo run --release --example custom_controller` (tests/it/laws.rs runs it
//! too). It simulates the law beside the exact controller, certifies it with the same spec
//! and seed as the command line would, replays every witness with the law
//! (`certify::replay_like`), and puts both controllers side by side (`versus_into`).

use corral::certify::{self, spec::PropertySpec, RunSettings, Witness};
use corral::controller::{self, ControlLaw, LawOutput, UserLaw};
use corral::scenario::{Overrides, Scenario};
use corral::{Dynamics, Point, System};
use std::path::Path;

/// Adaptive DSC with filter time constant `tau` (s).
#[derive(Debug, Clone)]
pub struct Dsc {
    /// the filters' time constant (s)
    pub tau: f64,
}

/// x = G⁻¹ b for a 2×2 G stored by rows.
fn solve(g: [[f64; 2]; 2], b: [f64; 2]) -> Result<[f64; 2], String> {
    let det = g[0][0] * g[1][1] - g[0][1] * g[1][0];
    if det == 0.0 || !det.is_finite() {
        return Err(format!("G = {g:?} is singular"));
    }
    Ok([(g[1][1] * b[0] - g[0][1] * b[1]) / det, (g[0][0] * b[1] - g[1][0] * b[0]) / det])
}

impl Dsc {
    /// u, θ̂̇ and ξ̇ at `pt` from the filter states `xi` (agent i's ξ_2..ξ_m at
    /// `xi[2(i(m−1) + k−2)..]`); with `xi = None`, the filters start on the virtual
    /// controls (ξ_k = α_{k−1}, ξ̇_k = 0) and the states are returned in `states_dot`'s place.
    fn recursion<M: Dynamics>(
        &self,
        sys: &System<M>,
        pt: &Point<f64>,
        xi: Option<&[f64]>,
    ) -> Result<LawOutput, String> {
        let (n, m, p) = (sys.n, sys.m(), sys.p());
        let st = sys.structure(&pt.x);
        // the paper's first step: α_1 (with the region's velocity fed forward), g, Φ_1ᵀ g
        let step1 = controller::tower(sys, &st, pt, 1);
        let g = &step1.e[0];
        let mut tau = step1.tau.clone();
        let mut u = vec![[0.0; 2]; n];
        let mut out_xi = vec![0.0; 2 * n * (m - 1)];
        for i in 0..n {
            let th = &pt.th[i * p..(i + 1) * p];
            let (mut alpha, mut e_prev) = (step1.alpha[0][i], g[i]);
            for k in 2..=m {
                let at = 2 * (i * (m - 1) + k - 2);
                let xi_k = match xi {
                    Some(x) => [x[at], x[at + 1]],
                    None => alpha,
                };
                let xi_dot = [(alpha[0] - xi_k[0]) / self.tau, (alpha[1] - xi_k[1]) / self.tau];
                let q = pt.x[i * m + k - 1];
                let z = [q[0] - xi_k[0], q[1] - xi_k[1]];
                let kappa = sys.kappa(i, k);
                let g_prev = sys.model.gain(k - 1, sys.qbar(&pt.x, i, k - 1));
                let phi = sys.model.phi_mul(k, sys.qbar(&pt.x, i, k), th);
                let b = [0, 1].map(|c| {
                    -kappa * z[c] - (g_prev[0][c] * e_prev[0] + g_prev[1][c] * e_prev[1]) - phi[c] + xi_dot[c]
                });
                sys.model.phi_tr_mul(k, sys.qbar(&pt.x, i, k), z, &mut tau[i * p..(i + 1) * p]);
                let next = solve(sys.model.gain(k, sys.qbar(&pt.x, i, k)), b)?;
                let d = if xi.is_some() { xi_dot } else { xi_k };
                out_xi[at..at + 2].copy_from_slice(&d);
                (alpha, e_prev) = (next, z);
            }
            u[i] = alpha;
        }
        Ok(LawOutput { u, theta_hat_dot: sys.gamma_mul(&tau), states_dot: out_xi })
    }
}

impl<M: Dynamics> ControlLaw<M> for Dsc {
    fn name(&self) -> &str {
        "dsc"
    }
    fn about(&self) -> String {
        format!("adaptive dynamic surface control (Swaroop et al. 2000), filters τ = {} s", self.tau)
    }
    fn states_per_agent(&self, sys: &System<M>) -> usize {
        // ξ_2..ξ_m, two coordinates each
        2 * (sys.m() - 1)
    }
    fn initial_states(&self, sys: &System<M>, pt: &Point<f64>) -> Result<Vec<f64>, String> {
        Ok(self.recursion(sys, pt, None)?.states_dot)
    }
    fn control(&self, sys: &System<M>, pt: &Point<f64>, states: &[f64]) -> Result<LawOutput, String> {
        self.recursion(sys, pt, Some(states))
    }
}

/// Run the example.
pub fn main() {
    let paper = Scenario::load(Path::new("scenarios/paper.toml"), &Overrides::default()).expect("scenarios/paper.toml");
    let s = paper.with_law(UserLaw::new(Dsc { tau: 0.005 })).expect("the law closes the loop");

    // the same 20 s run under both laws
    for sc in [&paper, &s] {
        let run = corral::sim::simulate(&sc.system, &sc.initial, &sc.sim, |_| {});
        let sum = corral::sim::summarize(&sc.name, &sc.system, &run);
        println!(
            "{:<6} stop {:?}, min pair distance {:.4} m, all inside Ω at the end: {}, max |u| {:.3}, {} steps",
            sc.system.law_name(),
            run.stop,
            run.extremes.min_pair.0,
            run.samples.last().is_some_and(|x| x.all_inside),
            sum.control_effort.max_norm,
            run.counts.steps,
        );
    }

    // certify the law as the command line certifies a registered one
    let mut spec = PropertySpec::load(Path::new("properties/paper.toml")).expect("properties/paper.toml");
    spec.budget = 200;
    spec.campaign.runs = Some(8);
    let out = std::env::temp_dir().join(format!("corral-custom-controller-{}", std::process::id()));
    let run = RunSettings { seed: 1, budget: spec.budget, time_limit: 120.0, out: out.join("dsc") };
    let c = certify::certify(&s, &spec, &run, &|_, _, _| {}).expect("certify runs");
    println!("\ncertify on paper with dsc (seed 1, budget {}, 8 sampled runs):", spec.budget);
    for p in &c.report.properties {
        println!("  {:<26} {:<14} {:>6} checked", p.name.name(), p.status.name(), p.checked);
        if let Some(file) = &p.witness {
            let text = corral::io::read_text(&run.out.join(file)).expect("the witness reads back");
            let w: Witness = corral::io::from_json(&text, file).expect("a witness");
            // replayed with the law: the witness's own scenario text, closed by `s`'s law
            let r = certify::replay_like(&w, &s).expect("the witness replays");
            println!("  {:<26} replayed with dsc: {}", "", if r.confirmed { "confirmed" } else { "NOT confirmed" });
            assert!(r.confirmed);
        }
    }
    assert_eq!(c.report.controller, "dsc");

    // side by side with the exact controller: the same seed, budget and sampled runs
    let both = [paper.clone(), s.clone()];
    let v = certify::versus::versus_into(
        &both,
        &spec,
        &Default::default(),
        &out.join("versus"),
        &|_, _, _, _| {},
        &|_, _| Ok(()),
    )
    .expect("versus runs")
    .expect("not interrupted");
    println!("\n{}", certify::report::versus::markdown(&v.versus));
    if std::env::var_os("CORRAL_KEEP").is_none() {
        let _ = std::fs::remove_dir_all(&out);
    } else {
        println!("kept {}", out.display());
    }
}
