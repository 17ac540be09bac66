//! The campaign machinery of the trajectory claims: what one run measures ([`margins`]),
//! a campaign's records and its shards ([`records`]), the runs themselves ([`runs`]) and
//! their [`checkpoint`], statistics ([`stats`]), Wald's [`sequential`] test, outcome
//! classes ([`outcomes`]), decay fits ([`decay`]), gain sweeps ([`sweep`],
//! [`sweep_files`]), margins to failure ([`failure_margin`]) and the adaptation laws' drift
//! ([`drift`]), and the tube of a `[proof]` table ([`tube`]). A certification's shards and their merge, which split the claims as
//! well as the runs, are [`super::shard`]'s.

pub mod checkpoint;
pub mod decay;
pub mod drift;
pub mod failure_margin;
pub mod margins;
pub mod outcomes;
pub mod records;
pub mod runs;
pub mod sequential;
pub mod stats;
pub mod sweep;
pub mod sweep_files;
pub mod tube;
