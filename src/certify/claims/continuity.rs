//! Continuity across the switching surfaces |q − q_0| = r_0 and |q̃_ij| = r: states on
//! both sides are found by root-finding along sampled directions, and the jump of u and
//! of V_m is measured against the gap between them. A jump that does not shrink with the
//! gap is a discontinuity.

use crate::certify::claim::Claim;
use crate::certify::context::Context;
use crate::certify::progress::elapsed_over;
use crate::certify::property::Property;
use crate::certify::report::verdict::{refuted_words, undefined_words, ClaimReport};
use crate::certify::report::witness::{Replay, View, Witness, WitnessPlot};
use crate::certify::search::sampling::SplitMix;
use crate::certify::search::surfaces::{draw, measure, on_surface, Crossing};
use crate::error::{CorralError, Result};
use crate::model::Model;
use crate::scenario::Scenario;
use rayon::prelude::*;
use std::time::Instant;

/// `continuity`: u and V_m do not jump across the switching surfaces.
pub struct Continuity;

impl Claim for Continuity {
    fn search<M: Model>(ctx: &Context<M>) -> Result<ClaimReport> {
        search_continuity(ctx)
    }
    fn replay<M: Model>(s: &Scenario<M>, w: &Witness) -> Result<Replay> {
        let sys = &s.system;
        let spec = &w.spec;
        w.expect_threshold(spec.tolerances.continuity, "tolerances.continuity")?;
        let c = w
            .crossing
            .as_ref()
            .ok_or_else(|| CorralError::invalid("crossing", "null", "a continuity witness needs its crossing"))?;
        if c.gaps != spec.continuity.gaps {
            return Err(CorralError::invalid(
                "crossing.gaps",
                format!("{:?}", c.gaps),
                format!("must be the embedded spec's continuity.gaps = {:?}", spec.continuity.gaps),
            ));
        }
        let pt = w.point(sys)?;
        on_surface(sys, &pt, c, spec)?;
        let mut gaps = c.gaps.clone();
        let last = *gaps.last().unwrap_or(&1e-6);
        gaps.push(last / 10.0);
        let again = measure(sys, &pt, c.agent, c.partner, c.dir, &gaps);
        Ok(Replay::of(again.margin(spec.tolerances.continuity), 0.0))
    }
}

/// The continuity claim: crossings drawn in chunks; the discontinuities of a chunk are
/// re-checked worst first at a gap ten times smaller, and the first that survives is the
/// witness (the search stops there). A crossing whose jumps are not finite is counted
/// apart, never as a check; one the re-check refutes leaves the worst margin.
fn search_continuity<M: Model>(ctx: &Context<M>) -> Result<ClaimReport> {
    let (s, spec, run, progress) = (ctx.scenario, ctx.spec, ctx.run, ctx.progress);
    let sys = &s.system;
    let start = Instant::now();
    let dom = &spec.domain;
    let gaps = &spec.continuity.gaps;
    let cost = 2 * gaps.len();
    let draws = (run.budget / cost).max(1);
    let tol = spec.tolerances.continuity;
    let mut checked = 0;
    let mut undefined = 0;
    let mut worst = f64::INFINITY;
    let mut k0 = 0;
    let mut first_hit = None;
    let mut spurious = 0;
    let mut witness = None;
    while k0 < draws && witness.is_none() && !elapsed_over(&start, run.time_limit) {
        let k1 = (k0 + 32).min(draws);
        let got: Vec<Option<Crossing>> = (k0..k1)
            .into_par_iter()
            .map(|k| {
                let mut rng = SplitMix::stream(run.seed ^ 0xC0A7, k as u64);
                draw(sys, &s.initial, dom, gaps, &mut rng)
            })
            .collect();
        let mut found: Vec<(usize, Crossing)> = Vec::new();
        for (k, c) in (k0..k1).zip(got) {
            let Some(c) = c else { continue };
            let m = c.margin(tol);
            if !m.is_finite() {
                undefined += 1;
                continue;
            }
            checked += 1;
            if c.discontinuous(tol) {
                found.push((k, c));
            } else {
                worst = worst.min(m);
            }
        }
        progress("continuity", k1 * cost, run.budget);
        k0 = k1;
        // the discontinuities of the chunk, worst first, re-checked
        found.sort_by(|a, b| a.1.margin(tol).total_cmp(&b.1.margin(tol)).then(a.0.cmp(&b.0)));
        for (k, c) in found {
            let pt = c.state.to_point(sys)?;
            let mut w = Witness::new(
                Property::Continuity,
                s,
                spec,
                c.state.clone(),
                c.margin(tol),
                tol,
                "switching-surface root finding",
            )?;
            w.crossing = Some(c.clone());
            let r = Continuity::replay(s, &w)?;
            if r.confirmed {
                w.recheck = [r.margin, r.error];
                witness = Some(w.write(&run.out, "continuity")?);
                worst = worst.min(c.margin(tol));
                first_hit = Some((k + 1) * cost);
                ctx.plot(WitnessPlot {
                    file: "counterexamples/continuity".into(),
                    title: w.state_title(),
                    system: sys.clone(),
                    view: View::State(pt),
                });
                break;
            }
            spurious += 1;
        }
    }
    // the search ends early only on a discontinuity confirmed, or when time is up
    let time_limit_cut = k0 < draws && witness.is_none();
    let note = Some(match sys.pot.shape {
        crate::potential::Shape::Paper if sys.m() >= 2 => {
            "the paper's potentials are C¹ only: u needs their m-th derivatives".to_string()
        }
        _ => format!("jump of u and V_m across ∂Ω and |q̃_ij| = r at gaps {gaps:?}"),
    } + "; margin = the smaller of (tolerance − relative jump at the smallest gap) and (a tenth of the jump at the largest gap − the jump at the smallest), over u and V_m; the witness is the worst discontinuity among those of the batch where the search stopped at the first that the re-check at a gap ten times smaller confirms");
    let mut note = note;
    if let Some(n) = note.as_mut() {
        n.push_str(&undefined_words(undefined, undefined + checked, "crossings", "a jump not finite there"));
        if witness.is_none() {
            n.push_str(&refuted_words(
                spurious,
                "crossings that looked discontinuous",
                "the re-check at a gap ten times smaller",
            ));
        }
    }
    Ok(ClaimReport {
        status: ClaimReport::status_from_witness(&witness),
        checked,
        worst: worst.is_finite().then_some(worst),
        threshold: Some(tol),
        witness,
        evaluations: k0 * cost,
        first_counterexample_at: first_hit,
        spurious,
        note,
        time_limit_cut,
        ..ClaimReport::new(Property::Continuity, "switching-surface root finding")
    }
    .settle(checked))
}
