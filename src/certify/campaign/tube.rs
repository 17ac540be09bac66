//! The tube of a property spec's `[proof]` table (validated integration, computed once
//! for the trajectory claims that read it, as the campaign's runs are): its settings
//! checked against the scenario, and the tube with its enclosures and tube.json.

use crate::certify::property::Property;
use crate::certify::spec::PropertySpec;
use crate::error::Result;
use crate::model::Model;
use crate::proof::tube::{self, request, Proves, Settings, Tube};
use crate::scenario::Scenario;

/// Whether a tube decides claim `p`.
pub fn decides(p: Property) -> bool {
    matches!(p, Property::CollisionAvoidance | Property::CollisionPairAvoidance | Property::Connectivity)
}

/// Whether a resumed run searches claim `p` again rather than carry its finished report
/// over: a claim a tube decides, when the spec asks for one, since its verdict rests on
/// the tube and an interrupted run's tube.json is not evidence until recomputed (the runs
/// it also reads are re-derived in part before they are continued).
pub fn searched_again(spec: &PropertySpec, p: Property) -> bool {
    spec.proof.is_some() && decides(p)
}

/// The tube's settings for the spec's `[proof]` on `s` (None without one), or why `s`
/// cannot have that tube: one line naming the field (`proof.horizon` beyond the
/// scenario's horizon, a loop a tube does not hold).
pub fn settings_of<M: Model>(s: &Scenario<M>, spec: &PropertySpec) -> Result<Option<Settings>> {
    let Some(p) = &spec.proof else { return Ok(None) };
    request::settings(s, p.radius, Some(p.horizon), p.tol, request::Names::SPEC).map(Some)
}

/// A certification's tube, computed once for the claims that read it.
#[derive(Debug, Clone)]
pub struct TubeRun {
    /// the tube
    pub tube: Tube,
    /// its enclosures of the distances
    pub proves: Proves,
    /// tube.json
    pub doc: serde_json::Value,
}

/// The tube of `s` under `set`, stopped by the wall-clock limit `time_limit` (s).
pub(crate) fn compute<M: Model>(s: &Scenario<M>, set: Settings, time_limit: f64) -> Option<TubeRun> {
    let set =
        Settings { deadline: Some(std::time::Instant::now() + std::time::Duration::from_secs_f64(time_limit)), ..set };
    let tb = tube::enclose(&s.system, &s.initial, &set, |_| {})?;
    let proves = tube::proves(&s.system, &tb);
    // (the scenario's text is written from a validated schema: it does not fail)
    let doc = tube::document(s, &tb)
        .unwrap_or_else(|_| tube::tube_json(&s.name, &s.system, &s.initial, &tb, s.sim.output_dt));
    Some(TubeRun { tube: tb, proves, doc })
}
