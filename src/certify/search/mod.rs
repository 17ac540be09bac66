//! The search methods the claims use: random admissible states ([`sampling`]),
//! sequential convex programming with Clarabel subproblems ([`scp`]), the pointwise
//! claims as functions of a state with their independent re-check ([`pointwise`]),
//! crossings of the switching surfaces ([`surfaces`]), the checks of Properties 1–3 at
//! a point ([`functions`]), and spurious equilibria: constrained Levenberg–Marquardt
//! ([`lm`]) and what an equilibrium is ([`classify`]).

pub mod classify;
pub mod functions;
pub mod lm;
pub mod pointwise;
pub mod sampling;
pub mod scp;
pub mod surfaces;
