//! The certificate checker: for each claim either a counterexample that replays, or an
//! exact statement of what was searched and found nothing.
//!
//! The rooms, from the bottom up (docs/architecture.md draws them with the rule of which
//! may import which):
//! - [`property`] names the claims, [`spec`] reads the property spec, [`progress`] holds
//!   what every search shares about its limits;
//! - [`search`]: the methods — sampling of admissible states, sequential convex
//!   programming with Clarabel subproblems, the switching surfaces, the equilibrium search
//!   (constrained Levenberg–Marquardt) and its classification;
//! - [`campaign`]: simulated runs and what is measured on them, statistics, Wald's
//!   sequential test, checkpoints, shards and their merge, gain sweeps;
//! - [`report`]: the verdict of a claim, report.json and report.md, and the witness file;
//! - [`context`] is what a search reads, [`claim`] the contract a claim implements, the
//!   files of [`claims`] implement it (search and replay), and [`registry`] maps each
//!   name to its file;
//! - [`run`] certifies from start to report and replays a witness; [`into_dir`] does it
//!   into an output directory, all or nothing; [`measure`] measures the searches
//!   themselves (against random sampling) and tabulates the identity (17).
//!
//! Every candidate is re-checked independently before it is reported; one that does not
//! survive is counted as spurious. certify draws no figure: it returns what to draw
//! ([`WitnessPlot`]) and the caller draws it (`corral::figures::witness`).

pub mod campaign;
pub mod claim;
pub mod claims;
pub mod context;
pub mod into_dir;
pub mod measure;
pub mod progress;
pub mod property;
pub mod registry;
pub mod report;
pub mod run;
pub mod search;
pub mod shard;
pub mod spec;
pub mod versus;

pub use claim::Claim;
pub use context::{inputs_checksum, Context, Plan, RunSettings};
pub use measure::compare::{compare, compare_trajectory, Budget, CompareRow};
pub use progress::Progress;
pub use property::{Group, Kind, Property};
pub use report::report::{Bounds, Report};
pub use report::verdict::{ClaimReport, DrawBound, Status};
pub use report::witness::{EquilibriumEvidence, Replay, View, Witness, WitnessPlot};
pub use run::{certify, certify_planned, replay, replay_like, replay_with, Certification, CAMPAIGN_FILE};
pub use search::sampling;
