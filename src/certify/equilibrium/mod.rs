//! `region_convergence`: every agent ends inside Ω. Checked on the trajectory claims' runs
//! at t_end, and by a search for spurious equilibria: configurations where every
//! g_i = ∂U/∂q_{i,1} vanishes while at least one agent is outside Ω.
//!
//! At such a configuration the closed loop has a trajectory on which nothing moves
//! relative to the region: positions q_0(t) + p_i, every z_ρ = 0 (the higher states are
//! the stabilising functions α_ρ, which then follow q_0's derivatives), Θ̂ = Θ. Then
//! V̇_m = −Σ κ_{i,1}|g_i|² = 0 and the agent outside stays outside for ever, whatever
//! Theorem 1 says. [`lm`] finds such configurations, [`classify`](mod@classify) says what they are.

pub mod classify;
pub mod lm;

pub use crate::certify::spec::EqSettings;
pub use classify::{
    classify, closed_loop_state, force_scale, gradient, hessian, stationarity, system_for, Equilibrium, Kind,
    Stationarity,
};
pub use lm::{search, Outcome};

use super::property::{Claim, Kind as ClaimKind, Property};
use super::report::{ClaimReport, Status};
use super::sampling::SplitMix;
use super::spec::PropertySpec;
use super::witness::{EquilibriumEvidence, Replay, View, Witness, WitnessPlot};
use super::{elapsed_over, trajectory, Context};
use crate::error::Result;
use crate::io::StateFile;
use crate::scenario::Scenario;
use rayon::prelude::*;
use std::time::Instant;

/// `region_convergence`.
pub struct RegionConvergence;

impl Claim for RegionConvergence {
    const KIND: ClaimKind = ClaimKind::Asymptotic;
    fn search(ctx: &Context) -> Result<ClaimReport> {
        let mut report = trajectory::claim_report(ctx, Property::RegionConvergence)?;
        search_equilibria(ctx, &mut report)?;
        // an asymptotic claim: runs outside at t_end bound no probability of it
        Ok(report.settle(0))
    }
    fn replay(s: &Scenario, w: &Witness) -> Result<Replay> {
        match &w.equilibrium {
            Some(ev) => replay_equilibrium(s, w, ev),
            None => trajectory::replay_run(s, w, Property::RegionConvergence),
        }
    }
}

fn replay_equilibrium(s: &Scenario, w: &Witness, ev: &EquilibriumEvidence) -> Result<Replay> {
    // the configuration is an equilibrium again, of the same kind, and the closed loop
    // re-simulated at tighter tolerances keeps an agent outside at t_end
    let sys = &s.system;
    w.expect_threshold(0.0, "claim (a margin against 0)")?;
    let pt = w.state.to_point(sys)?;
    let l = sys.layout();
    let c = sys.region.centre(pt.t);
    let p: Vec<[f64; 2]> = (0..sys.n).map(|i| [pt.x[l.pos(i)][0] - c[0], pt.x[l.pos(i)][1] - c[1]]).collect();
    let again = classify(sys, &p);
    let mut set = s.sim.clone();
    set.rtol *= 0.01;
    set.atol *= 0.01;
    let g = trajectory::margins(sys, &pt, &set, 0.0, None);
    let same = again.kind == ev.equilibrium.kind && again.relative_residual <= 1e-8;
    Ok(Replay { confirmed: same && g.region < 0.0, violation: -g.region, error: again.relative_residual })
}

/// Starting configurations (positions relative to q_0) for the equilibrium search: the
/// scenario's formation, then formations drawn as for the trajectory claims and
/// formations contracted towards q_0 with jitter.
pub fn starts(s: &Scenario, spec: &PropertySpec, seed: u64) -> Vec<Vec<[f64; 2]>> {
    let sys = &s.system;
    let l = sys.layout();
    let c0 = sys.region.centre(s.initial.t);
    let rel = |x: &[[f64; 2]]| -> Vec<[f64; 2]> {
        (0..sys.n).map(|i| [x[l.pos(i)][0] - c0[0], x[l.pos(i)][1] - c0[1]]).collect()
    };
    let dom = &spec.domain;
    let mut starts = vec![rel(&s.initial.x)];
    for k in 1..spec.equilibria.starts.max(1) {
        let mut rng = SplitMix::stream(seed ^ 0xE0, k as u64);
        if k % 2 == 1 {
            if let Some(p) = trajectory::draw_initial(sys, &s.initial, dom, &mut rng) {
                starts.push(rel(&p.x));
            }
        } else {
            let f = rng.range(0.5, 1.0);
            let p: Vec<[f64; 2]> = starts[0]
                .iter()
                .map(|q| [f * q[0] + rng.range(-dom.jitter, dom.jitter), f * q[1] + rng.range(-dom.jitter, dom.jitter)])
                .collect();
            starts.push(p);
        }
    }
    starts
}

/// The equilibrium search for region_convergence: every start searched, each equilibrium
/// found classified, simulated from its closed-loop state, and the first one that replays
/// written as `counterexamples/region_convergence_equilibrium.json`.
fn search_equilibria(ctx: &Context, report: &mut ClaimReport) -> Result<()> {
    let (s, spec, run, progress) = (ctx.scenario, ctx.spec, ctx.run, ctx.progress);
    let sys = &s.system;
    let start = Instant::now();
    let set = &spec.equilibria;
    let starts = starts(s, spec, run.seed);
    let mut outcomes: Vec<Outcome> = Vec::new();
    for chunk in starts.chunks(4) {
        if elapsed_over(&start, run.time_limit) {
            break;
        }
        outcomes.extend(chunk.par_iter().map(|p| search(sys, p, set)).collect::<Vec<_>>());
        progress("equilibria", outcomes.len(), starts.len());
    }
    report.time_limit_cut |= outcomes.len() < starts.len();
    let steps: usize = outcomes.iter().map(|o| o.steps).sum();
    for o in &outcomes {
        for (k, v) in &o.statuses {
            *report.clarabel_statuses.entry(k.clone()).or_insert(0) += v;
        }
    }
    let rejected = outcomes.iter().filter(|o| o.rejected.is_some()).count();
    let best = outcomes.iter().map(|o| o.best_relative_residual).fold(f64::INFINITY, f64::min);
    // distinct equilibria (by energy: rotations of one are the same)
    let mut found: Vec<Equilibrium> = Vec::new();
    for eq in outcomes.iter().filter_map(|o| o.found.clone()) {
        if !found.iter().any(|f| (f.energy - eq.energy).abs() <= 1e-9 * (1.0 + eq.energy.abs())) {
            found.push(eq);
        }
    }
    // local minima first: they are counterexamples on an open set
    found.sort_by_key(|f| !f.attracts_open_set());
    report.method.push_str(" + equilibrium search (constrained Levenberg–Marquardt, Clarabel QPs)");
    report.evaluations += steps;
    report.checked += outcomes.len();
    let mut lines = vec![format!(
        "equilibrium search: {} starts ({} rejected), {steps} LM steps, {} distinct equilibria with an agent outside Ω; smallest relative residual reached {best:.1e}",
        outcomes.len(),
        rejected,
        found.len()
    )];
    let mut eq_witness = None;
    for eq in found.iter().take(3) {
        let sys_eq = system_for(sys, &eq.positions);
        let pt = closed_loop_state(&sys_eq, &eq.positions, 0.0);
        let st = stationarity(&sys_eq, &eq.positions, &pt, &s.sim);
        lines.push(format!(
            "{}; from its closed-loop state (z = 0, Θ̂ = Θ) the agents stay within {:.1e} m of it over {} s ({})",
            eq.describe(),
            st.max_drift,
            st.horizon,
            st.stop
        ));
        if eq_witness.is_some() {
            continue;
        }
        let s_eq = s.with_initial(&pt)?;
        let margin = -eq.outside.iter().map(|o| o.1).fold(0.0, f64::max);
        let state = StateFile::from_point(&sys_eq, &pt);
        let mut w = Witness::new(Property::RegionConvergence, &s_eq, spec, state, -margin, 0.0, "equilibrium search")?;
        w.equilibrium = Some(EquilibriumEvidence { equilibrium: eq.clone(), stationarity: st });
        let again = RegionConvergence::replay(&s_eq, &w)?;
        if again.confirmed {
            w.recheck = [again.violation, 0.0];
            let stem = "region_convergence_equilibrium";
            eq_witness = Some(w.write(&run.out, stem)?);
            ctx.plot(WitnessPlot {
                stem: stem.into(),
                title: w.state_title(),
                system: sys_eq.clone(),
                view: View::State(pt),
            });
        } else {
            report.spurious += 1;
        }
    }
    if let Some(w) = eq_witness {
        lines.push(format!("equilibrium witness: [{w}]({w})"));
        if report.witness.is_none() {
            report.witness = Some(w);
            report.first_counterexample_at = Some(report.checked);
        }
        report.status = Status::Falsified;
    }
    let note = report.note.take().unwrap_or_default();
    report.note = Some(format!("{note}. {}", lines.join(". ")));
    Ok(())
}
