//! What certify reports: the verdict and evidence per claim ([`verdict`]), the whole
//! report ([`report`], report.json), its Markdown rendering ([`markdown`], report.md)
//! and the witness file ([`witness`]).

pub mod markdown;
#[allow(clippy::module_inception)]
pub mod report;
pub mod verdict;
pub mod versus;
pub mod witness;
