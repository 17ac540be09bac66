//! Scenarios: a file's [`schema`], its [`check`]s, and the validated [`Scenario`] with
//! typed options and builders, so that no caller goes back through text to change one.

pub mod check;
pub mod generate;
mod implementation;
mod rules;
pub mod schema;
pub mod validated;

pub use crate::sim::SimSettings;
pub use schema::{
    AgentGain, GammaSpec, PairGain, ParamList, RawAgents, RawDynamics, RawGains, RawOptions, RawRanges, RawRegion,
    RawScenario, RawSimulation,
};

pub use validated::{Options, Overrides, Scenario};

use crate::error::{CorralError, Result};
use crate::model::Model;
use crate::point::Point;
use crate::system::law::UserLaw;
use std::path::Path;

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
        check::validate_with(raw, model, None)
    }

    /// The same scenario closed by the user's control law `law` (a [`ControlLaw`] in a
    /// [`UserLaw`]): its name stands in `options.controller`, every check of the scenario
    /// runs again (u, Θ̂̇ and the law's states finite at t = 0), and what a registered law
    /// can do with the scenario — simulate, certify, compare, versus — this law can. The
    /// name must meet [`crate::controller::custom::check_name`].
    ///
    /// [`ControlLaw`]: crate::controller::ControlLaw
    pub fn with_law(&self, law: UserLaw<M>) -> Result<Scenario<M>> {
        crate::controller::custom::check_name(law.name())?;
        let mut raw = self.schema.clone();
        raw.options.controller = law.name().to_string();
        check::validate_with(raw, self.system.model.clone(), Some(law))
    }

    /// The scenario of `raw` (this one's schema, changed) with this one's model and, where
    /// `options.controller` still names it, this one's user law.
    pub fn revalidate(&self, raw: RawScenario) -> Result<Scenario<M>> {
        check::validate_with(raw, self.system.model.clone(), self.system.custom.clone())
    }

    /// The same scenario with other options (`--controller` naming a registered law
    /// replaces a user's law).
    pub fn with_options(&self, ov: &Overrides) -> Result<Scenario<M>> {
        let mut raw = self.schema.clone();
        ov.apply(&mut raw);
        self.revalidate(raw)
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
        self.revalidate(raw)
    }
}
