//! What a tube of a scenario may be asked for: the radius, the horizon and the tolerance
//! checked (one line naming the flag, the value and the rule), and the loops a tube does
//! not hold refused.

use super::run::Settings;
use crate::error::{CorralError, Result};
use crate::model::Model;
use crate::scenario::Scenario;

/// The smallest tolerance a tube may be asked for.
pub const MIN_TOL: f64 = 1e-15;

/// The most numbers tube.json may hold (segments × coordinates × 2).
pub const MAX_NUMBERS: f64 = 2e7;

/// The names the settings go by where they were given (`--radius` on the command line,
/// `radius` in Python).
#[derive(Debug, Clone, Copy)]
pub struct Names {
    /// the radius
    pub radius: &'static str,
    /// the horizon
    pub t_end: &'static str,
    /// the tolerance
    pub tol: &'static str,
}

impl Names {
    /// The command line's flags.
    pub const FLAGS: Names = Names { radius: "--radius", t_end: "--t-end", tol: "--tol" };
    /// The Python keywords.
    pub const KEYWORDS: Names = Names { radius: "radius", t_end: "t_end", tol: "tol" };
    /// The property spec's `[proof]` table.
    pub const SPEC: Names = Names { radius: "proof.radius", t_end: "proof.horizon", tol: "proof.tol" };
}

/// The rule of a box's radius, wherever it is given (`eval --radius`, `enclose --radius`,
/// `[proof] radius`, Python's `radius`): a finite number ≥ 0, or one line naming `name`.
pub fn radius(name: &str, radius: f64) -> Result<()> {
    if radius.is_finite() && radius >= 0.0 {
        Ok(())
    } else {
        Err(CorralError::invalid(name, radius, "must be a finite number ≥ 0 (metres, and units of each estimate)"))
    }
}

/// The settings of a tube of `s` from the box of `radius` over [0, t_end] (default: the
/// scenario's simulation.t_end, which bounds it), or why not.
pub fn settings<M: Model>(
    s: &Scenario<M>,
    radius: f64,
    t_end: Option<f64>,
    tol: Option<f64>,
    names: Names,
) -> Result<Settings> {
    self::radius(names.radius, radius)?;
    let horizon = s.sim.t_end;
    let t_end = t_end.unwrap_or(horizon);
    if !(t_end.is_finite() && t_end > 0.0 && t_end <= horizon) {
        return Err(CorralError::invalid(
            names.t_end,
            t_end,
            format!("must be a positive time at most the scenario's simulation.t_end = {horizon}"),
        ));
    }
    let mut set = Settings::new(radius, t_end);
    if let Some(tol) = tol {
        if !(tol.is_finite() && tol >= MIN_TOL) {
            return Err(CorralError::invalid(
                names.tol,
                tol,
                format!("must be a finite number ≥ {MIN_TOL:e}: below it the steps shrink for a width double precision cannot give"),
            ));
        }
        set.tol = tol;
    }
    let sys = &s.system;
    if sys.custom.is_some() {
        return Err(CorralError::invalid(
            "scenario",
            s.name.as_str(),
            format!("is closed by the user's law {}: a tube needs the scenario's own law (a user's law is evaluated at points only)", sys.law_name()),
        ));
    }
    let imp = &sys.implementation;
    if imp.sample_period.is_some() || imp.delay.is_some() || imp.noise.is_some() || imp.packet_loss.is_some() {
        return Err(CorralError::invalid(
            "implementation",
            s.name.as_str(),
            format!(
                "a tube holds the continuous closed loop; this one departs from it ({})",
                imp.departures().join(", ")
            ),
        ));
    }
    let numbers = (t_end / s.sim.output_dt).ceil() * 2.0 * sys.layout().state_len() as f64;
    if numbers > MAX_NUMBERS {
        return Err(CorralError::invalid(
            "simulation.output_dt",
            s.sim.output_dt,
            format!("gives {numbers:.3e} numbers in tube.json over T = {t_end}: at most {MAX_NUMBERS:e} (a larger output_dt, or a shorter horizon)"),
        ));
    }
    Ok(set)
}
