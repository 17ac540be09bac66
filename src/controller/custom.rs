//! Control laws of the library's user: the [`ControlLaw`] extension point, as
//! [`crate::model::Model`] is for plants.
//!
//! A registered law ([`super::Law`]) is a backstepping tower over any scalar, so corral can
//! differentiate it: the identity (17), V̇_m ≤ 0 and the exact Jacobian of the closed loop
//! rest on that. A [`ControlLaw`] is evaluated in `f64` only, and may carry states of its
//! own (the filters of dynamic surface control or command-filtered backstepping), so it is
//! enough to write `u`, `$\dot{\hat\Theta}$` and the derivative of those states at one state
//! of the closed loop. What corral then checks of it:
//!
//! - the trajectory claims (collision avoidance, connectivity, region convergence, bounded
//!   estimates) on runs of the closed loop with the law, as for any law;
//! - `lyapunov_along_runs` with the law's own V, when it states one
//!   ([`ControlLaw::lyapunov`]); `not_applicable` otherwise;
//! - the pointwise claims and continuity are steps of the exact design's proof (they
//!   differentiate its tower): `not_applicable` for a law of the user's, with that reason.
//!
//! Attach a law with [`crate::scenario::Scenario::with_law`]; its name then stands in
//! `options.controller` (reports, witnesses, `versus`), and a witness of it replays with
//! [`crate::certify::replay_like`].

pub use crate::system::law::{ControlLaw, LawOutput, UserLaw};

use crate::model::Dynamics;
use crate::point::Point;
use crate::system::System;
use std::sync::Arc;

impl<M: Dynamics> UserLaw<M> {
    /// Wrap a law.
    pub fn new(law: impl ControlLaw<M> + 'static) -> Self {
        UserLaw(Arc::new(law))
    }
    /// Its name.
    pub fn name(&self) -> &str {
        self.0.name()
    }
    /// How many states of its own it carries per agent in `sys`.
    pub fn states_per_agent(&self, sys: &System<M>) -> usize {
        self.0.states_per_agent(sys)
    }
    /// Whether the law states a Lyapunov function (it returns one at `pt`).
    pub fn states_lyapunov(&self, sys: &System<M>, pt: &Point<f64>) -> bool {
        self.initial_states(sys, pt).is_ok_and(|s| self.0.lyapunov(sys, pt, &s).is_some())
    }
    /// [`ControlLaw::initial_states`], checked: N·s finite numbers, N·s at most
    /// [`MAX_LAW_STATES`] (asked before the law is).
    pub fn initial_states(&self, sys: &System<M>, pt: &Point<f64>) -> Result<Vec<f64>, LawFailure> {
        let s = self.0.states_per_agent(sys);
        let want = sys.n.checked_mul(s).filter(|&w| w <= MAX_LAW_STATES).ok_or_else(|| {
            self.failure(
                pt.t,
                format!("states_per_agent = {s} for N = {}: at most {MAX_LAW_STATES} states in all", sys.n),
            )
        })?;
        let s = self.0.initial_states(sys, pt).map_err(|m| self.failure(pt.t, m))?;
        if s.len() != want {
            return Err(self.failure(pt.t, format!("initial_states returned {} numbers, not N·s = {want}", s.len())));
        }
        if let Some(k) = s.iter().position(|x| !x.is_finite()) {
            return Err(self.failure(pt.t, format!("initial_states[{k}] = {} is not finite", s[k])));
        }
        Ok(s)
    }
    /// [`ControlLaw::control`], checked: the sizes the closed loop needs and finite numbers.
    pub fn control(&self, sys: &System<M>, pt: &Point<f64>, states: &[f64]) -> Result<LawOutput, LawFailure> {
        let o = self.0.control(sys, pt, states).map_err(|m| self.failure(pt.t, m))?;
        let sizes = [
            ("u", o.u.len(), sys.n, "N"),
            ("theta_hat_dot", o.theta_hat_dot.len(), sys.n * sys.p(), "N·p"),
            ("states_dot", o.states_dot.len(), sys.n.saturating_mul(self.0.states_per_agent(sys)), "N·s"),
        ];
        for (what, got, want, rule) in sizes {
            if got != want {
                return Err(self.failure(pt.t, format!("returned {got} entries of {what}, not {rule} = {want}")));
            }
        }
        if let Some(i) = o.u.iter().position(|u| !(u[0].is_finite() && u[1].is_finite())) {
            return Err(self.failure(pt.t, format!("returned u_{} = {:?}, not finite", i + 1, o.u[i])));
        }
        for (what, v) in [("theta_hat_dot", &o.theta_hat_dot), ("states_dot", &o.states_dot)] {
            if let Some(k) = v.iter().position(|x| !x.is_finite()) {
                return Err(self.failure(pt.t, format!("returned {what}[{k}] = {}, not finite", v[k])));
            }
        }
        Ok(o)
    }
    fn failure(&self, t: f64, message: String) -> LawFailure {
        LawFailure { law: self.name().to_string(), t, message }
    }
}

/// The most states of its own a user's law may carry, over all agents (N·s).
pub const MAX_LAW_STATES: usize = 10_000_000;

/// A law that failed at a state: which, when, and what it said.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LawFailure {
    /// the law's name
    pub law: String,
    /// the time of the state (s)
    pub t: f64,
    /// what went wrong
    pub message: String,
}

impl std::fmt::Display for LawFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "the control law {} failed at t = {} s: {}", self.law, self.t, self.message)
    }
}

impl From<LawFailure> for crate::error::CorralError {
    fn from(f: LawFailure) -> Self {
        crate::error::CorralError::Law { law: f.law, t: f.t, message: f.message }
    }
}

/// The rule a user law's name meets: what `versus` lists and witnesses name.
pub fn check_name(name: &str) -> crate::error::Result<()> {
    let ok =
        !name.is_empty() && name.len() <= 64 && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
    if !ok {
        return Err(crate::error::CorralError::invalid(
            "law name",
            format!("{name:?}"),
            "must be 1 to 64 letters, digits, '-' or '_'",
        ));
    }
    if crate::laws::Controller::from_name(name).is_some() {
        return Err(crate::error::CorralError::invalid(
            "law name",
            format!("{name:?}"),
            "is a registered controller's name: give the law a name of its own",
        ));
    }
    Ok(())
}
