//! The validated scenario ([`Scenario`]), its typed [`Options`] and the command line's
//! [`Overrides`] of them; [`super::check`] builds it from a schema.

use super::schema::RawScenario;
use crate::controller::Controller;
use crate::error::{CorralError, Result};
use crate::model::Model;
use crate::models::BuiltinModel;
use crate::point::Point;
use crate::potential::Shape;
use crate::sim::SimSettings;
use crate::system::{CollisionPairs, System};

/// Command-line overrides of `[options]`.
#[derive(Debug, Clone, Default)]
pub struct Overrides {
    /// `--controller`
    pub controller: Option<String>,
    /// `--potentials`
    pub potentials: Option<String>,
    /// `--collision-pairs`
    pub collision_pairs: Option<String>,
}

impl Overrides {
    /// Apply to a schema's `[options]`.
    pub(crate) fn apply(&self, raw: &mut RawScenario) {
        if let Some(c) = &self.controller {
            raw.options.controller = c.clone();
        }
        if let Some(c) = &self.potentials {
            raw.options.potentials = c.clone();
        }
        if let Some(c) = &self.collision_pairs {
            raw.options.collision_pairs = c.clone();
        }
    }
}

/// The options of a scenario, typed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// the control law
    pub controller: Controller,
    /// the potentials' shape
    pub potentials: Shape,
    /// which pairs carry collision potentials
    pub collision_pairs: CollisionPairs,
}

/// A validated scenario. Its plant is a model a scenario file can name
/// ([`BuiltinModel`], the default), or any [`Model`] of the library's user
/// ([`Scenario::with_model`]): every check takes either.
#[derive(Debug, Clone)]
pub struct Scenario<M: Model = BuiltinModel> {
    /// name
    pub name: String,
    /// the closed loop
    pub system: System<M>,
    /// the initial state at t = 0
    pub initial: Point<f64>,
    /// integration settings
    pub sim: SimSettings,
    /// the options in force (after overrides)
    pub options: Options,
    /// warnings (printed on stderr by the CLI)
    pub warnings: Vec<String>,
    /// the schema it was validated from, overrides applied
    pub schema: RawScenario,
}

impl<M: Model> Scenario<M> {
    /// The scenario as TOML text (its schema serialised): what a witness stores.
    pub fn to_toml(&self) -> Result<String> {
        self.schema.to_toml()
    }
}

/// Refuse a scenario whose closed loop is not finite at t = 0 (values that overflow): V_m,
/// u and θ̂̇ must be finite numbers there, or no run of it means anything.
pub(super) fn finite_at_start<M: Model>(sys: &System<M>, pt: &Point<f64>) -> Result<()> {
    let st = sys.structure(&pt.x);
    let v = crate::lyapunov::lyapunov(sys, &st, pt);
    if !v.is_finite() {
        return Err(CorralError::invalid("V_m(0)", v, "must be finite: the scenario's values overflow at t = 0"));
    }
    let c = crate::controller::at_start(sys, &st, pt)?;
    if let Some(i) = c.u.iter().position(|u| !(u[0].is_finite() && u[1].is_finite())) {
        return Err(CorralError::invalid(
            format!("u_{}(0)", i + 1),
            format!("{:?}", c.u[i]),
            "must be finite: the scenario's values overflow at t = 0",
        ));
    }
    if let Some(k) = c.theta_hat_dot.iter().position(|x| !x.is_finite()) {
        return Err(CorralError::invalid(
            format!("theta_hat_dot(0)[{k}]"),
            c.theta_hat_dot[k],
            "must be finite: the scenario's values overflow at t = 0",
        ));
    }
    Ok(())
}
