//! # corral
//!
//! Region tracking control for multi-agent systems with high-order dynamics: the
//! controllers of "Region Tracking Control for Multi-Agent Systems with High-Order
//! Dynamics", implemented exactly for any order m and any number of agents, with the
//! Lyapunov function and the claims of its proof as checkable quantities.
//!
//! The mathematics is written out in `proofs/` (the exact controller, the paper's
//! controller, region convergence); equation numbers "(n)" are the paper's.
//!
//! The way from a scenario to a report runs downwards: [`scenario`] reads and checks a
//! file into a [`system::System`] (plant [`model`], [`region`], [`potential`]s, [`graph`]);
//! [`controller`] computes u and θ̂̇ on it; [`lyapunov`] gives V_m and its derivative;
//! [`sim`] integrates the closed loop; [`certify`] searches the claims; [`io`] and
//! [`figures`] write the results.
//!
//! ```
//! use corral::lyapunov;
//! use corral::scenario::{Overrides, Scenario};
//! let s = Scenario::parse(include_str!("../scenarios/paper.toml"), &Overrides::default()).unwrap();
//! let ev = lyapunov::evaluate(&s.system, &s.initial);
//! // V̇ computed by differentiating V_m agrees with eq. (17)
//! assert!(ev.identity_residual() < 1e-8);
//! ```
#![warn(missing_docs)]

pub mod alloc;
pub mod certify;
pub mod controller;
pub mod error;
pub mod field;
pub mod figures;
pub mod gains;
pub mod geometry;
pub mod graph;
pub mod interrupt;
pub mod io;
pub mod laws;
pub mod lyapunov;
pub mod model;
pub mod models;
pub mod numfmt;
pub mod point;
pub mod potential;
pub mod proof;
pub mod region;
pub mod rng;
pub mod scalar;
pub mod scenario;
pub mod sim;
pub mod system;

pub use error::{CorralError, Result};
pub use model::Dynamics;
pub use point::{Layout, Point};
pub use scalar::Scalar;
pub use system::System;
