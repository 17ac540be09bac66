//! Scenarios: a file's [`schema`], its [`check`]s, and the validated [`Scenario`] with
//! typed options and builders, so that no caller goes back through text to change one.

pub mod check;
pub mod generate;
pub mod schema;

pub use crate::sim::SimSettings;
pub use schema::{
    AgentGain, GammaSpec, PairGain, ParamList, RawAgents, RawDynamics, RawGains, RawOptions, RawRanges, RawRegion,
    RawScenario, RawSimulation,
};

use crate::controller::Controller;
use crate::error::{CorralError, Result};
use crate::model::Model;
use crate::models::BuiltinModel;
use crate::point::Point;
use crate::potential::Shape;
use crate::system::{CollisionPairs, System};
use std::path::Path;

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
    fn apply(&self, raw: &mut RawScenario) {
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

impl Scenario {
    /// Read and validate a scenario file.
    pub fn load(path: &Path, ov: &Overrides) -> Result<Scenario> {
        let src = crate::io::read_text(path)?;
        Self::parse(&src, ov).map_err(|e| match e {
            CorralError::Parse { message, .. } => CorralError::Parse { path: path.display().to_string(), message },
            other => other,
        })
    }

    /// Parse and validate scenario text.
    pub fn parse(src: &str, ov: &Overrides) -> Result<Scenario> {
        Self::from_schema(RawScenario::parse(src)?, ov)
    }

    /// Apply overrides to a parsed scenario and validate it.
    pub fn from_schema(mut raw: RawScenario, ov: &Overrides) -> Result<Scenario> {
        ov.apply(&mut raw);
        check::validate(raw)
    }
}

impl<M: Model> Scenario<M> {
    /// Validate a parsed scenario with the plant `model` in place of the one
    /// `dynamics.model` names: every rule of the format holds as for a file, the name is
    /// kept for reports, and `dynamics.order` and the parameter lists must fit the model.
    /// A scenario of a model written in Rust reaches every check this way.
    pub fn with_model(mut raw: RawScenario, model: M, ov: &Overrides) -> Result<Scenario<M>> {
        ov.apply(&mut raw);
        raw.dynamics.model = model.name().to_string();
        check::validate_with(raw, model)
    }

    /// The same scenario with other options.
    pub fn with_options(&self, ov: &Overrides) -> Result<Scenario<M>> {
        let mut raw = self.schema.clone();
        ov.apply(&mut raw);
        check::validate_with(raw, self.system.model.clone())
    }

    /// The same scenario started from `pt` (positions, higher states and estimates at
    /// t = 0): its neighbour graph is that of `pt`'s positions.
    pub fn with_initial(&self, pt: &Point<f64>) -> Result<Scenario<M>> {
        let l = self.system.layout();
        let mut raw = self.schema.clone();
        raw.agents.positions = (0..l.n).map(|i| pt.x[l.pos(i)].to_vec()).collect();
        raw.agents.higher_states =
            (l.m > 1).then(|| (0..l.n).map(|i| (2..=l.m).map(|k| pt.x[l.q(i, k)].to_vec()).collect()).collect());
        raw.agents.theta_hat = Some(ParamList::PerAgent((0..l.n).map(|i| pt.th[l.theta_range(i)].to_vec()).collect()));
        check::validate_with(raw, self.system.model.clone())
    }

    /// The scenario as TOML text (its schema serialised): what a witness stores.
    pub fn to_toml(&self) -> Result<String> {
        self.schema.to_toml()
    }
}
