//! Measurements of the checker itself: the gradient searches against random sampling
//! ([`compare`]) and the identity (17) tabulated over sampled states ([`residuals`]).

pub mod compare;
pub mod residuals;
