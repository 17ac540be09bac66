//! The claims, one file each with its search and its replay ([`super::claim::Claim`]):
//! the potentials as functions ([`potentials`]), the pointwise proof steps
//! ([`pointwise`]), continuity across the switching surfaces ([`continuity`]), the
//! trajectory claims on the campaign's runs ([`trajectory`]) and on a tube ([`tube`]), and
//! region convergence ([`region`]).

pub mod continuity;
pub mod pointwise;
pub mod potentials;
pub mod region;
pub mod trajectory;
pub mod tube;
