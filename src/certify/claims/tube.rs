//! The trajectory claims on a tube, when the property spec asks for one (`[proof]`): the
//! tube of [`crate::proof::tube`] (validated integration, proofs/validated-integration.md)
//! from every initial condition within `radius` of the scenario's initial state over
//! [0, horizon], and what its enclosures decide about `collision_avoidance`,
//! `collision_pair_avoidance` and `connectivity`:
//! - the margin's enclosure above 0 over a tube that reached the horizon: `proved`, on
//!   [0, T] for every initial condition of the box, unless a sampled run from outside that
//!   set falsified the claim with a witness that replays (a stronger word about a larger
//!   set);
//! - below 0 on the part reached: every trajectory of the box violates the claim, the
//!   scenario's own included, so the sampled verdict's witness is a proved one
//!   (`falsified (proved)`);
//! - else the tube decides nothing, and says so beside the sampled verdict.

use crate::certify::campaign::margins::threshold;
use crate::certify::context::Context;
use crate::certify::property::Property;
use crate::certify::report::verdict::{ClaimReport, ProofRecord, Status, TubeProof};
use crate::certify::spec::PropertySpec;
use crate::error::Result;
use crate::model::Model;
use crate::proof::tube::End;
use crate::scalar::Interval;
use crate::scenario::Scenario;

/// The name of the tube's file in a certification's output directory.
pub const TUBE_FILE: &str = "tube.json";

/// Whether a box of `radius` about the scenario's initial state holds every initial
/// condition the campaign's law draws: each position moves by at most offset + jitter per
/// coordinate (the formation's shift in a disc, each agent's in a square), the higher
/// states and estimates not at all; a few ulps of the largest coordinate are added for the
/// rounding of the draw.
fn covers_law<M: Model>(s: &Scenario<M>, spec: &PropertySpec, radius: f64) -> bool {
    let offset = spec.campaign.offset.unwrap_or(spec.domain.offset);
    let jitter = spec.campaign.jitter.unwrap_or(spec.domain.jitter);
    let big = s.initial.x.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
    let reach = (Interval::point(offset) + Interval::point(jitter)).hi;
    radius >= reach + 1e-14 * (big + reach)
}

/// `r`, the sampled verdict on claim `p`, with what the certification's tube says of it.
pub(crate) fn with_tube<M: Model>(ctx: &Context<M>, p: Property, mut r: ClaimReport) -> Result<ClaimReport> {
    if !crate::certify::campaign::tube::decides(p) {
        return Ok(r);
    }
    let Some(run) = ctx.tube() else { return Ok(r) };
    let s = ctx.scenario;
    let sys = &s.system;
    crate::io::write_json(&ctx.run.out.join(TUBE_FILE), &run.doc)?;
    let tb = &run.tube;
    let set = &tb.settings;
    let pr = &run.proves;
    let limit = Interval::point(threshold(sys, ctx.spec, p));
    let margin = match p {
        Property::CollisionAvoidance => pr.min_pair_distance - limit,
        Property::CollisionPairAvoidance => pr.min_collision_pair_distance - limit,
        _ => Interval::point(sys.pot.big_r) - pr.max_neighbor_distance,
    };
    let any = !tb.pieces.is_empty();
    let complete = tb.end == End::Reached;
    let t0 = s.initial.t;
    let reached = tb.reached();
    let covers = complete && set.t_end >= s.sim.t_end && covers_law(s, ctx.spec, set.radius);
    let record = TubeProof {
        t0,
        horizon: set.t_end,
        reached,
        radius: set.radius,
        steps: tb.pieces.len(),
        margin: (margin.lo.is_finite() && margin.hi.is_finite()).then_some([margin.lo, margin.hi]),
        covers_campaign: covers,
        file: TUBE_FILE.into(),
    };
    let span = format!(
        "on [{t0}, {reached}] s, for every initial condition within ρ = {:?} of the scenario's initial state in every coordinate (positions, higher states, estimates)",
        set.radius
    );
    r.method = format!(
        "{}; a tube from the box of ρ = {:?} over [{t0}, {}] s (validated integration)",
        r.method,
        set.radius,
        t0 + set.t_end
    );
    let enclosure = if margin.lo.is_finite() && margin.hi.is_finite() {
        format!("the tube encloses the margin in [{:.6e}, {:.6e}]", margin.lo, margin.hi)
    } else {
        "no pair is measured".to_string()
    };
    let stop = match &tb.end {
        End::Reached => String::new(),
        End::Interrupted => " (interrupted by a signal)".into(),
        End::TimeLimit => " (stopped by the time limit)".into(),
        End::Budget => " (stopped at the budget of intervals held in memory)".into(),
        End::Stuck(f) => format!(" (no step from there could be validated: {})", f.describe()),
    };
    let method = "a tube of validated integration (proofs/validated-integration.md): every operation in outward-rounded interval arithmetic, the existence and enclosure of each step by Schauder's theorem and the Taylor, mean-value and Grönwall bounds of the written proof";
    r.time_limit_cut |= tb.end == End::TimeLimit;
    let said = if any && margin.hi < 0.0 {
        if r.status == Status::Falsified {
            r.proved = true;
            r.proof = Some(ProofRecord {
                statement: format!(
                    "violated {span}: {enclosure}, below 0, so every trajectory from the box violates it, the scenario's own run included; by {method}"
                ),
                tube: Some(record),
                ..ProofRecord::default()
            });
            format!(
                "falsified (proved) by the tube {span}: {enclosure} (the proved counterexamples are the box's initial conditions, the scenario's own among them; the witness file is the worst sampled run that replays)"
            )
        } else {
            r.status = Status::Inconclusive;
            format!(
                "the tube proves a violation {span} ({enclosure}), but no run's violation replayed: inconclusive until a witness does"
            )
        }
    } else if any && complete && margin.lo > 0.0 {
        if r.status == Status::Falsified {
            format!(
                "proved by the tube {span} ({enclosure}); the witness starts outside that set or violates it later, and falsifies the claim as the campaign states it"
            )
        } else {
            r.status = Status::Proved;
            r.proved = true;
            let scope = if covers {
                "; the set holds every initial condition the campaign's law draws and the whole horizon".to_string()
            } else {
                "; beyond that set and horizon the claim rests on the sampled runs".to_string()
            };
            r.proof = Some(ProofRecord {
                statement: format!("holds {span}: {enclosure}, above 0; by {method}{scope}"),
                tube: Some(record),
                ..ProofRecord::default()
            });
            format!("proved by the tube {span}: {enclosure}{scope}")
        }
    } else {
        format!(
            "the tube (ρ = {:?}, horizon {} s) reached t = {reached} s{stop} and decides nothing: {enclosure}",
            set.radius, set.t_end
        )
    };
    r.note = Some(match r.note.take() {
        Some(n) => format!("{said}. {n}"),
        None => said,
    });
    Ok(r)
}
