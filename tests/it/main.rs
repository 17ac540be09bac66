//! The integration tests: one test crate whose modules are the suites, so the library is
//! linked once (the layout cargo and rust-analyzer use for their own tests). `common` is
//! the harness every suite draws from: the reference problems, scenario builders and the
//! library's own sampler.
//!
//! The default run (`cargo test --release`) is the fast suite; the slow end-to-end cases
//! are `#[ignore]`d with the reason in their attribute, and `.ci/run` runs them too
//! (`cargo test --release -- --ignored`).

mod common;

mod basin;
mod beyond;
mod campaign;
mod certify;
mod cli;
mod controller;
mod drift;
mod enclosures;
mod equilibrium;
mod faults;
mod fuzz;
mod geometry;
mod hostile;
mod laws;
mod layout;
mod legal;
mod links;
mod models;
mod naive;
mod paper_controller;
mod potentials;
mod proofs;
mod reference;
mod replay;
mod resume;
mod scenario;
mod simulation;
mod standalone;
mod tables;
mod tube;
mod tube_claims;
mod units;
