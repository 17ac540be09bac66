//! The validated scenario ([`Scenario`]), its typed [`Options`] and the command line's
//! [`Overrides`] of them; [`super::check`] builds it from a schema.

use super::schema::RawScenario;
use crate::controller::Controller;
use crate::error::Result;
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
