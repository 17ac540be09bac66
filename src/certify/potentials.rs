//! `potential_properties`: Properties 1–3 of the paper for the target, collision and
//! barrier potentials, and the continuity of their gradients at the switching surfaces,
//! sampled over their arguments. The claim is about functions, so there is no witness
//! state to replay: a violation is reported with its count in the note.

use super::property::{Claim, Kind, Property};
use super::report::{ClaimReport, Status};
use super::sampling::SplitMix;
use super::witness::{Replay, Witness};
use super::{Context, RunSettings};
use crate::error::{CorralError, Result};
use crate::potential::Potentials;
use crate::scenario::Scenario;

/// `potential_properties`.
pub struct PotentialProperties;

impl Claim for PotentialProperties {
    const KIND: Kind = Kind::Function;
    fn search(ctx: &Context) -> Result<ClaimReport> {
        let r = search_potentials(&ctx.scenario.system.pot, ctx.run);
        let draws = r.checked / 3;
        Ok(r.settle(draws))
    }
    fn replay(_s: &Scenario, _w: &Witness) -> Result<Replay> {
        Err(CorralError::invalid("property", "\"potential_properties\"", "has no witnesses to replay"))
    }
}

/// Properties 1–3 of the potentials, sampled over their arguments.
fn search_potentials(pot: &Potentials, run: &RunSettings) -> ClaimReport {
    let mut rng = SplitMix::stream(run.seed, 0x9071);
    let mut bad = 0;
    let n = run.budget.max(10);
    let mut worst = 0.0_f64;
    let start = std::time::Instant::now();
    let mut done = 0;
    for k in 0..n {
        if k % 1024 == 0 && super::elapsed_over(&start, run.time_limit) {
            break;
        }
        done += 1;
        let a = rng.range(0.0, std::f64::consts::TAU);
        let u = [a.cos(), a.sin()];
        let at = |d: f64| [d * u[0], d * u[1]];
        // Property 1: zero inside Ω, positive outside, increasing outside
        let d = rng.range(0.0, 3.0 * pot.r0);
        let p = pot.target(at(d));
        let more = pot.target(at(d + rng.range(1e-3, 1.0)));
        if (d <= pot.r0 && p != 0.0) || (d > pot.r0 && (p <= 0.0 || more <= p)) {
            bad += 1;
        }
        // Property 2: zero beyond r, positive below, increasing as d falls
        let d = rng.range(1e-6, 2.0 * pot.r);
        let p = pot.collision(at(d));
        let closer = pot.collision(at(d * rng.range(0.01, 0.999)));
        if (d >= pot.r && p != 0.0) || (d < pot.r && (p <= 0.0 || closer <= p)) {
            bad += 1;
        }
        // Property 3: Q(0) = 0, increasing on [0, R)
        let d = rng.range(0.0, pot.big_r * 0.999);
        let q = pot.barrier(at(d));
        let farther = pot.barrier(at(d + (pot.big_r - d) * rng.range(0.001, 0.999)));
        if q < 0.0 || farther <= q {
            bad += 1;
        }
        // (iii): gradients continuous at the switching surfaces (vanish from outside)
        let g = pot.target_grad(at(pot.r0 * (1.0 + 1e-9)));
        let h = pot.collision_grad(at(pot.r * (1.0 - 1e-9)));
        worst = worst.max(g[0].abs() + g[1].abs()).max(h[0].abs() + h[1].abs());
    }
    let zero = pot.barrier([0.0, 0.0]) == 0.0;
    let status = if bad == 0 && zero && worst < 1e-6 { Status::Holds } else { Status::Falsified };
    ClaimReport {
        status,
        checked: 3 * done,
        worst: Some(worst),
        threshold: Some(1e-6),
        evaluations: 3 * done,
        time_limit_cut: done < n,
        note: Some(format!(
            "{bad} violations of Properties 1–3 (i)–(ii); worst = largest |∇P| a relative 1e-9 outside the switching surfaces. \
             Property 2 (i) as printed (|q̃| ≤ r ⇒ P > 0) fails at |q̃| = r exactly, where ln(r²/|q̃|²) = 0; it is checked as |q̃| < r ⇒ P > 0"
        )),
        ..ClaimReport::new(Property::PotentialProperties, "sampling")
    }
}
