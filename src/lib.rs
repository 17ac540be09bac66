//! # corral
//!
//! Region tracking control for multi-agent systems with high-order dynamics: the
//! controllers of "Region Tracking Control for Multi-Agent Systems with High-Order
//! Dynamics", implemented exactly for any order m and any number of agents, with the
//! Lyapunov function and the claims of its proof as checkable quantities.
//!
//! The mathematics follows `../shared/design/math.md`; equation numbers "(n)" are the
//! paper's.
//!
//! ```
//! use corral::{lyapunov, scenario::{Overrides, Scenario}};
//! let s = Scenario::parse(include_str!("../scenarios/paper.toml"), &Overrides::default()).unwrap();
//! let ev = lyapunov::evaluate(&s.system, &s.initial);
//! // V̇ computed by differentiating V_m agrees with eq. (17)
//! assert!(ev.identity_residual() < 1e-8);
//! ```
#![warn(missing_docs)]

pub mod certify;
pub mod controller;
pub mod error;
pub mod field;
pub mod figures;
pub mod graph;
pub mod integrator;
mod integrator_coeffs;
pub mod lyapunov;
pub mod model;
pub mod models;
pub mod potential;
pub mod region;
pub mod sampling;
pub mod scalar;
pub mod scenario;
pub mod sim;
pub mod state;
pub mod system;

pub use error::{CorralError, Result};
pub use model::Dynamics;
pub use scalar::Scalar;
pub use system::{Point, System};
