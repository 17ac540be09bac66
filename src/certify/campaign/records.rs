//! A campaign's runs as records: each run reduced to what the claims read ([`Record`]) as
//! soon as it is simulated, so that thousands of runs fit in memory; the runs of a
//! campaign or of one of its shards ([`Runs`], [`Shard`]), checked when read back.
//!
//! Run 0 is the scenario's own initial state; runs 1..=n are the sampled ones, and only
//! these enter the statistics.

use super::margins::{trajectory_margin, Encounter, Margins};
use crate::certify::property::Property;
use crate::certify::spec::{PropertySpec, Sequential};
use crate::error::{CorralError, Result};
use serde::{Deserialize, Serialize};

/// `--shard K/N`: the runs whose index k has k mod N = K − 1, and the claims not decided
/// by the runs whose position in the report (among those claims) has the same residue.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// K, from 1
    pub index: usize,
    /// N
    pub count: usize,
}

/// The largest shard count.
pub const MAX_SHARDS: usize = 100_000;

impl Shard {
    /// The whole campaign.
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// Read `K/N` (1 ≤ K ≤ N ≤ [`MAX_SHARDS`]).
    pub fn parse(text: &str) -> Result<Shard> {
        let bad = |why: &str| CorralError::invalid("--shard", format!("\"{text}\""), why.to_string());
        let (k, n) = text.split_once('/').ok_or_else(|| bad("must be K/N, e.g. 2/7"))?;
        let whole =
            |t: &str| !t.is_empty() && t.bytes().all(|b| b.is_ascii_digit()) && !(t.len() > 1 && t.starts_with('0'));
        let k: usize = k.parse().ok().filter(|_| whole(k)).ok_or_else(|| bad("K must be a whole number"))?;
        let n: usize = n.parse().ok().filter(|_| whole(n)).ok_or_else(|| bad("N must be a whole number"))?;
        if n == 0 || n > MAX_SHARDS {
            return Err(bad(&format!("N must be from 1 to {MAX_SHARDS}")));
        }
        if k == 0 || k > n {
            return Err(bad("K must be from 1 to N"));
        }
        Ok(Shard { index: k, count: n })
    }
    /// Whether item `k` (a run index, or a claim's position) is this shard's.
    pub fn owns(&self, k: usize) -> bool {
        k % self.count == self.index - 1
    }
    /// Whether this is the whole campaign.
    pub fn is_whole(&self) -> bool {
        self.count == 1
    }
}

/// The FNV-1a 64 checksum (hexadecimal) of runs as written: their records and undrawn
/// indices. A shard file or a checkpoint carries it, so that an edit that forgets to
/// update it is refused (an integrity check against accidents and hand edits, not an
/// authentication: the re-derivations of `verify` stand behind the runs as well).
pub fn records_checksum(runs: &Runs) -> String {
    let text = serde_json::to_string(&(&runs.records, &runs.undrawn)).unwrap_or_default();
    format!("{:016x}", crate::io::staging::fnv1a64(text.as_bytes()))
}

/// Refuse runs whose checksum is not `written`, naming `field`.
pub fn check_records_checksum(runs: &Runs, written: &str, field: &str) -> Result<()> {
    let now = records_checksum(runs);
    if now == written {
        Ok(())
    } else {
        Err(CorralError::invalid(
            field,
            format!("\"{written}\""),
            format!("is not the checksum of the runs the file holds (\"{now}\"): the file was altered"),
        ))
    }
}

/// Check that the shards `parts` (each its directory and its K/N, as its `file` in that
/// directory says) are the N parts of one split: N from 1 to [`MAX_SHARDS`] and the same
/// in every part, K from 1 to N, every K exactly once. Returns N.
pub fn check_parts(file: &str, parts: &[(&std::path::Path, Shard)]) -> Result<usize> {
    let Some(&(d0, first)) = parts.first() else {
        return Err(CorralError::invalid("merge", "no shard directories", "needs the N directories of a sharded run"));
    };
    let n = first.count;
    let here = |d: &std::path::Path, field: &str| format!("{}/{file} {field}", d.display());
    if n == 0 || n > MAX_SHARDS {
        return Err(CorralError::invalid(here(d0, "shard"), first, format!("N must be from 1 to {MAX_SHARDS}")));
    }
    for &(d, s) in parts {
        if s.count != n {
            return Err(CorralError::invalid(
                here(d, "shard count"),
                s.count,
                format!("differs from {}/{file}'s {n}: the shards are not parts of one run", d0.display()),
            ));
        }
        if s.index == 0 || s.index > n {
            return Err(CorralError::invalid(here(d, "shard"), s, format!("K must be from 1 to {n}")));
        }
    }
    for k in 1..=n {
        let with: Vec<&std::path::Path> = parts.iter().filter(|(_, s)| s.index == k).map(|(d, _)| *d).collect();
        match with.len() {
            1 => {}
            0 => {
                return Err(CorralError::invalid(
                    "merge",
                    format!("shard {k}/{n}"),
                    format!("is missing: merge needs all {n} shards"),
                ))
            }
            _ => {
                return Err(CorralError::invalid(
                    "merge",
                    format!("shard {k}/{n}"),
                    format!("is given twice ({} and {})", with[0].display(), with[1].display()),
                ))
            }
        }
    }
    Ok(n)
}

/// Refuse to continue the part of a run that `file` (in `--resume DIR`) records as shard
/// `was` of inputs `was_inputs` with shard `now` of inputs `now_inputs`: the one that
/// differs is named (a resumed run continues only the run it interrupted).
pub fn same_part(file: &str, was_inputs: &str, was: Shard, now_inputs: &str, now: Shard) -> Result<()> {
    if was != now {
        return Err(CorralError::invalid(
            format!("--resume: {file} shard"),
            was,
            format!("differs from this run's --shard {now}: resume a shard with its own K/N"),
        ));
    }
    if was_inputs != now_inputs {
        return Err(CorralError::invalid(
            format!("--resume: {file} inputs"),
            format!("\"{was_inputs}\""),
            format!(
                "differs from this run's \"{now_inputs}\": the scenario, spec, seed, budget or time limit changed; resume with the interrupted run's"
            ),
        ));
    }
    Ok(())
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// How a run ended with respect to Ω.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RegionOutcome {
    /// every agent inside Ω at t_end
    Inside,
    /// an agent outside at t_end, the configuration relative to q_0 still moving over the
    /// last fifth of the run
    OutsideMoving,
    /// an agent outside at t_end, the configuration relative to q_0 at rest over the last
    /// fifth of the run (no agent moved more than 1e-6·r_0 relative to q_0): near an
    /// equilibrium, or approaching ∂Ω too slowly to tell
    OutsideAtRest,
    /// the run ended before t_end (a breach, a blow-up, a collapsed step, the time limit)
    EndedEarly,
}

/// One simulated run, reduced to what the claims read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// the run's index (0: the scenario's own initial state)
    pub index: usize,
    /// V_m at its initial state: the c of its bounds (docs/maths.md §5)
    #[serde(with = "crate::io::nonfinite")]
    pub v0: f64,
    /// its margins
    pub margins: Margins,
    /// how it stopped, in words
    pub stop: String,
    /// when it became non-finite (s), if it did
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nonfinite_at: Option<f64>,
    /// the largest |θ̂| of its last quarter above that of the rest
    pub estimates_growing: bool,
    /// for a run violating collision_avoidance: how the closest pair met
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub encounter: Option<Encounter>,
    /// for a run violating collision_pair_avoidance: how the closest collision pair met
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pair_encounter: Option<Encounter>,
    /// how it ended with respect to Ω
    pub region: RegionOutcome,
    /// for a run that reached t_end with every agent inside Ω: the time from which every
    /// agent stayed inside (s)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub entered: Option<f64>,
}

/// What Wald's sequential test decided.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SequentialOutcome {
    /// the test as the spec states it
    pub test: Sequential,
    /// "p <= p0", "p >= p1" or "undecided"
    pub decision: String,
    /// the sampled runs that decide the claim, up to the stop
    pub runs: usize,
    /// of those, the violations
    pub violations: usize,
    /// the index of the run where the test decided (the campaign stopped there)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stopped_at: Option<usize>,
    /// the log-likelihood ratio ln L(p1)/L(p0) at the stop
    pub llr: f64,
    /// ln(β/(1−α)) and ln((1−β)/α): deciding H0 at or below the first, H1 at or above the
    /// second
    pub bounds: [f64; 2],
}

/// A campaign's runs: every record, by index.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Runs {
    /// the records, sorted by index
    pub records: Vec<Record>,
    /// sampled indices whose draw kept no admissible initial condition (no run)
    pub undrawn: Vec<usize>,
    /// the indices this campaign (or shard) was to run: 0..=n (those of its shard)
    pub planned: usize,
    /// whether the time limit (or a signal) stopped it before every planned run
    pub cut: bool,
    /// the sequential test, when the spec has one (set when the runs are complete)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sequential: Option<SequentialOutcome>,
    /// where a user's control law failed in a run: then no claim is decided on these runs
    /// and certify returns the failure (never written)
    #[serde(skip)]
    pub failure: Option<crate::controller::custom::LawFailure>,
}

impl Runs {
    /// Whether the time limit cut the runs: not all planned were simulated, or one was
    /// truncated.
    pub fn cut(&self) -> bool {
        self.cut || self.records.iter().any(|r| r.margins.truncated)
    }
    /// Check runs read back from a file (campaign.json, shard.json, a checkpoint), naming
    /// `field`: every index at most `n` and `shard`'s, records and undrawn indices each
    /// strictly increasing and disjoint, and — unless the runs were cut — every index of the
    /// shard present once.
    pub fn check(&self, field: &str, n: usize, shard: Shard) -> Result<()> {
        let idx: Vec<usize> = self.records.iter().map(|r| r.index).collect();
        for (what, list) in [("records", &idx), ("undrawn", &self.undrawn)] {
            if let Some(w) = list.windows(2).find(|w| w[1] <= w[0]) {
                return Err(CorralError::invalid(
                    format!("{field}.{what}"),
                    format!("run {} after run {}", w[1], w[0]),
                    "the runs must be listed once each, by increasing index",
                ));
            }
            if let Some(&k) = list.iter().find(|&&k| k > n) {
                return Err(CorralError::invalid(
                    format!("{field}.{what}"),
                    format!("run {k}"),
                    format!("is beyond the spec's {n} runs"),
                ));
            }
            if let Some(&k) = list.iter().find(|&&k| !shard.owns(k)) {
                return Err(CorralError::invalid(
                    format!("{field}.{what}"),
                    format!("run {k}"),
                    format!("is not shard {shard}'s (k mod {} = {})", shard.count, shard.index - 1),
                ));
            }
        }
        if let Some(k) = self.undrawn.iter().find(|k| idx.binary_search(k).is_ok()) {
            return Err(CorralError::invalid(
                format!("{field}.undrawn"),
                format!("run {k}"),
                "also has a record: a run is either drawn or not",
            ));
        }
        let owned = (0..=n).filter(|&k| shard.owns(k)).count();
        if !self.cut && self.sequential.is_none() && idx.len() + self.undrawn.len() != owned {
            return Err(CorralError::invalid(
                format!("{field}.records"),
                format!("{} runs", idx.len() + self.undrawn.len()),
                format!("the runs are not cut, so all {owned} of the shard's runs must be there"),
            ));
        }
        Ok(())
    }
    /// The margins of claim `p` on the sampled runs that decide it: every run that violated
    /// it, and every run that reached t_end without violating it (in index order).
    pub fn deciding(&self, p: Property, spec: &PropertySpec) -> Vec<f64> {
        self.sampled()
            .map(|r| (trajectory_margin(&r.margins, p, spec), r.margins.complete))
            .filter(|&(m, complete)| m < 0.0 || complete)
            .map(|(m, _)| m)
            .collect()
    }
    /// The sampled runs (the scenario's own left out).
    pub fn sampled(&self) -> impl Iterator<Item = &Record> {
        self.records.iter().filter(|r| r.index > 0)
    }
}
