//! The rules every number of a scenario file meets, shared by the checks of its sections
//! ([`super::check`], [`super::implementation`]).

use super::schema::ParamList;
use crate::error::{CorralError, Result};

/// A finite number.
pub(super) fn finite(field: &str, v: f64) -> Result<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(CorralError::invalid(field, v, "must be a finite number"))
    }
}

/// A finite, positive number.
pub(super) fn positive(field: &str, v: f64) -> Result<f64> {
    finite(field, v)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(CorralError::invalid(field, v, "must be positive"))
    }
}

/// A finite number ≥ 0.
pub(super) fn nonnegative(field: &str, v: f64) -> Result<f64> {
    finite(field, v)?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(CorralError::invalid(field, v, "must be ≥ 0"))
    }
}

/// A list as a message shows it.
pub(super) fn fmt_list(v: &[f64]) -> String {
    format!("{v:?}")
}

/// Expand a one-for-all or per-agent parameter list to N·p numbers.
pub(super) fn params(field: &str, list: &ParamList, n: usize, p: usize) -> Result<Vec<f64>> {
    let check = |f: &str, v: &[f64]| -> Result<()> {
        if v.len() != p {
            return Err(CorralError::invalid(f, fmt_list(v), format!("must have p = {p} entries, one per parameter")));
        }
        for (l, &x) in v.iter().enumerate() {
            finite(&format!("{f}[{l}]"), x)?;
        }
        Ok(())
    };
    match list {
        ParamList::Shared(v) => {
            check(field, v)?;
            Ok((0..n).flat_map(|_| v.iter().copied()).collect())
        }
        ParamList::PerAgent(vs) => {
            if vs.len() != n {
                return Err(CorralError::invalid(
                    field,
                    format!("{} lists", vs.len()),
                    format!("needs one list for all agents or one per agent (N = {n})"),
                ));
            }
            for (i, v) in vs.iter().enumerate() {
                check(&format!("{field}[{i}]"), v)?;
            }
            Ok(vs.iter().flatten().copied().collect())
        }
    }
}
