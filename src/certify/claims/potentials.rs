//! `potential_properties`: Properties 1–3 of the paper for the target, collision and
//! barrier potentials, and the continuity of their gradients at the switching surfaces,
//! sampled over their arguments. The claim is about functions: a witness names the check
//! and the arguments ([`FunctionPoint`]) and replay evaluates the scenario's potentials
//! there again.

use crate::certify::claim::Claim;
use crate::certify::context::Context;
use crate::certify::property::Property;
use crate::certify::report::verdict::{ClaimReport, ProofRecord, Status};
use crate::certify::report::witness::{Replay, Witness};
use crate::certify::search::functions::{draws, Check, FunctionPoint, GRADIENT_TOLERANCE};
use crate::certify::search::sampling::SplitMix;
use crate::error::{CorralError, Result};
use crate::io::StateFile;
use crate::model::Model;
use crate::scenario::Scenario;

/// `potential_properties`.
pub struct PotentialProperties;

impl Claim for PotentialProperties {
    fn search<M: Model>(ctx: &Context<M>) -> Result<ClaimReport> {
        search_potentials(ctx)
    }
    fn replay<M: Model>(s: &Scenario<M>, w: &Witness) -> Result<Replay> {
        w.expect_threshold(0.0, "claim (a margin against 0)")?;
        let f = w.function_point.as_ref().ok_or_else(|| {
            CorralError::invalid("function_point", "null", "a potential_properties witness needs its function point")
        })?;
        let pot = &s.system.pot;
        f.applies(pot).map_err(|rule| CorralError::invalid("function_point", f.describe(), rule))?;
        Ok(Replay::of(f.margin(pot), 0.0))
    }
}

/// Properties 1–3 of the potentials, sampled over their arguments, and (iii) at the
/// switching surfaces; the worst check that fails is the witness.
fn search_potentials<M: Model>(ctx: &Context<M>) -> Result<ClaimReport> {
    let (s, run) = (ctx.scenario, ctx.run);
    let pot = &s.system.pot;
    let mut rng = SplitMix::stream(run.seed, 0x9071);
    let n = run.budget.max(10);
    let start = std::time::Instant::now();
    let mut done = 0;
    let mut bad = 0;
    let mut worst: Option<(f64, FunctionPoint)> = None;
    let mut first = None;
    let mut consider = |f: FunctionPoint, count: usize, bad: &mut usize| {
        let m = f.margin(pot);
        if m < 0.0 {
            *bad += 1;
            first.get_or_insert(count);
        }
        if worst.is_none_or(|(w, _)| m < w) {
            worst = Some((m, f));
        }
    };
    for dir_check in [Check::TargetGradient, Check::CollisionGradient] {
        let d = if dir_check == Check::TargetGradient { pot.r0 * (1.0 + 1e-9) } else { pot.r * (1.0 - 1e-9) };
        consider(FunctionPoint { check: dir_check, dir: [1.0, 0.0], d, d2: d }, 0, &mut bad);
    }
    for k in 0..n {
        if k % 1024 == 0 && crate::certify::progress::elapsed_over(&start, run.time_limit) {
            break;
        }
        done += 1;
        for f in draws(pot, &mut rng) {
            consider(f, 3 * k, &mut bad);
        }
    }
    let checked = 3 * done + 2;
    let mut report = ClaimReport {
        checked,
        worst: worst.map(|w| w.0),
        threshold: Some(0.0),
        evaluations: checked,
        time_limit_cut: done < n,
        note: Some(format!(
            "{bad} of {checked} checks fail. The margin is the smallest of: P_0 (and its increase) outside Ω, −|P_0| inside, \
             P (and its increase as the distance falls) below r, −|P| beyond, Q and its increase on [0, R), and \
             {GRADIENT_TOLERANCE:e} − |∇P| a relative 1e-9 outside the switching surfaces, relative to |∇P| at twice r_0 (target) or half r (collision). Property 2 (i) as printed \
             (|q̃| ≤ r ⇒ P > 0) fails at |q̃| = r exactly, where ln(r²/|q̃|²) = 0; it is checked as |q̃| < r ⇒ P > 0"
        )),
        ..ClaimReport::new(Property::PotentialProperties, "sampling")
    };
    let falsified = worst.is_some_and(|w| w.0 < 0.0);
    if !falsified {
        // sampling found nothing: the proof over the whole domains (interval branch and bound)
        let proved = crate::proof::potentials::prove_potentials(pot);
        let note = report.note.take().unwrap_or_default();
        report.note = Some(match proved {
            Ok(pp) => {
                let boxes: usize = pp.obligations.iter().map(|o| o.boxes).sum();
                let line = format!(
                    "Proved over {}. Machine-proved (interval branch and bound, {boxes} boxes): {} inequalities — {}. Argued in writing from the closed forms, not machine-checked: {}",
                    pp.over,
                    pp.obligations.len(),
                    pp.obligations.iter().map(|o| format!("{} on [{}, {}]", o.statement, o.range[0], o.range[1])).collect::<Vec<_>>().join("; "),
                    pp.argued.join("; ")
                );
                report.status = Status::Proved;
                report.proved = true;
                report.proof = Some(ProofRecord {
                    statement: format!("Properties 1–3 of the {} potentials over {}", pp.shape, pp.over),
                    potentials: Some(pp),
                    ..ProofRecord::default()
                });
                format!("{note}. {line}")
            }
            Err(e) => format!("{note}. Not proved in interval arithmetic: {e}"),
        });
    }
    if let Some((m, f)) = worst.filter(|w| w.0 < 0.0) {
        let state = StateFile::from_point(&s.system, &s.initial);
        let mut w = Witness::new(Property::PotentialProperties, s, ctx.spec, state, m, 0.0, "sampling")?;
        w.function_point = Some(f);
        let again = PotentialProperties::replay(s, &w)?;
        if again.confirmed {
            w.recheck = [again.margin, again.error];
            report.witness = Some(w.write(&run.out, Property::PotentialProperties.name())?);
            report.status = Status::Falsified;
            report.first_counterexample_at = first.map(|k| k + 1);
        } else {
            report.spurious += 1;
        }
    }
    Ok(report.settle(3 * done))
}
