//! Wald's sequential probability ratio test over a campaign's runs, in index order: the
//! campaign stops at the first run where the log-likelihood ratio leaves its bounds.

use super::margins::trajectory_margin;
use super::records::{Record, SequentialOutcome};
use crate::certify::property::Property;
use crate::certify::spec::{PropertySpec, Sequential};

/// Wald's test over the records in index order: the runs that decide the claim (a
/// violation, or t_end reached), up to the first where the log-likelihood ratio leaves
/// (ln(β/(1−α)), ln((1−β)/α)). `records` are sorted by index; the test stops reading at
/// the first index neither recorded nor `undrawn` (a run not simulated yet).
pub fn sequential(q: &Sequential, spec: &PropertySpec, records: &[Record], undrawn: &[usize]) -> SequentialOutcome {
    let claim = Property::from_name(&q.claim).unwrap_or(Property::CollisionAvoidance);
    let (lo, hi) = ((q.beta / (1.0 - q.alpha)).ln(), ((1.0 - q.beta) / q.alpha).ln());
    let (up, down) = ((q.p1 / q.p0).ln(), ((1.0 - q.p1) / (1.0 - q.p0)).ln());
    let (mut n, mut k, mut llr) = (0, 0, 0.0);
    let mut stop = None;
    let mut next = records.iter().filter(|r| r.index > 0).peekable();
    for index in 1.. {
        if undrawn.binary_search(&index).is_ok() {
            continue;
        }
        let Some(r) = next.next_if(|r| r.index == index) else { break };
        let m = trajectory_margin(&r.margins, claim, spec);
        let violated = m < 0.0;
        if !(violated || r.margins.complete) {
            continue;
        }
        n += 1;
        if violated {
            k += 1;
            llr += up;
        } else {
            llr += down;
        }
        if llr <= lo || llr >= hi {
            stop = Some(r.index);
            break;
        }
    }
    SequentialOutcome {
        test: q.clone(),
        decision: match stop {
            Some(_) if llr >= hi => "p >= p1".into(),
            Some(_) => "p <= p0".into(),
            None => "undecided".into(),
        },
        runs: n,
        violations: k,
        stopped_at: stop,
        llr,
        bounds: [lo, hi],
    }
}
