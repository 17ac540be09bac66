//! Validated integration: tubes that provably hold every trajectory of the closed loop
//! from a box of initial states over a finite horizon (proofs/validated-integration.md).
//!
//! [`flow`] writes the field once over any scalar and takes its enclosures and its
//! derivatives' over boxes; [`step`] is one step of Lohner's method (a-priori enclosure,
//! Taylor polynomial of the centre with a Lagrange remainder, mean-value form of the rest
//! with the variational equation, QR basis); [`run`] steps over the horizon and reads off
//! what the boxes prove; [`request`] checks what a tube is asked for; [`report`] writes
//! tube.json; [`matrix`] is the interval linear
//! algebra.

pub mod flow;
pub mod matrix;
pub mod replay;
pub mod report;
pub mod request;
pub mod run;
pub mod step;

pub use flow::{ClosedLoop, Field};
pub use replay::{document, TubeReplay};
pub use report::tube_json;
pub use run::{enclose, enclose_field, proves, verify_field, End, Piece, Proves, Settings, Tube};
pub use step::{Failure, Set};
