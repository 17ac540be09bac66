//! The witness file: everything `corral replay` needs to re-check a counterexample, and
//! what a replay found. No plotting here: a witness's figure is described by a
//! [`WitnessPlot`] and drawn at the edge (`corral::figures::witness`).

use crate::certify::campaign::decay::DecayFit;
use crate::certify::campaign::margins::Encounter;
use crate::certify::property::Property;
use crate::certify::search::classify::{Equilibrium, Stationarity};
use crate::certify::search::functions::FunctionPoint;
use crate::certify::search::surfaces::Crossing;
use crate::certify::spec::PropertySpec;
use crate::error::{CorralError, Result};
use crate::io::StateFile;
use crate::model::Model;
use crate::models::BuiltinModel;
use crate::point::Point;
use crate::scenario::{Overrides, Scenario};
use crate::sim::Run;
use crate::system::System;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// A counterexample file: everything `corral replay` needs.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Witness {
    /// property name
    pub property: String,
    /// corral version that found it
    pub corral_version: String,
    /// the scenario file's text
    pub scenario_source: String,
    /// controller, potentials, collision pairs
    pub options: BTreeMap<String, String>,
    /// the property spec the witness was found under, in full: replay takes every number
    /// that decides the verdict (tolerances, safety distance, gaps, margins) from it
    pub spec: PropertySpec,
    /// the state (pointwise claims) or the state on the surface (continuity)
    pub state: StateFile,
    /// the margin found, negative = violated (the report's `worst` for this claim: the
    /// witness is the worst candidate that survived the re-check)
    pub margin: f64,
    /// the number the claim's measured quantity is compared with, as the spec implies it
    /// (replay recomputes it and refuses a witness that disagrees)
    pub threshold: f64,
    /// the method that found it
    pub method: String,
    /// the crossing, for continuity
    pub crossing: Option<Crossing>,
    /// the independent re-check's margin and its error bound
    #[serde(deserialize_with = "crate::io::exact")]
    pub recheck: [f64; 2],
    /// for a spurious equilibrium: the configuration, its classification and the
    /// simulated check that it is a trajectory of the closed loop
    #[serde(default)]
    pub equilibrium: Option<EquilibriumEvidence>,
    /// for a collision witness: whether the pair converges to one point or passes close
    /// once (recomputed by replay, never read)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub encounter: Option<Encounter>,
    /// for potential_properties: the argument at which a property of the potentials fails
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub function_point: Option<FunctionPoint>,
    /// for a proved equilibrium: the box, the slice and the enclosures; replay proves it
    /// again from the box and the slice alone (proofs/interval-arithmetic.md)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub proof: Option<crate::proof::EquilibriumProof>,
}

/// What an equilibrium witness carries beyond its state.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct EquilibriumEvidence {
    /// the configuration and its classification
    pub equilibrium: Equilibrium,
    /// the closed loop simulated from it
    pub stationarity: Stationarity,
}

/// What a replay found.
#[derive(Debug, Clone, PartialEq)]
pub struct Replay {
    /// the violation is confirmed: the margin measured again is negative beyond its error
    pub confirmed: bool,
    /// the margin measured again, negative = violated
    pub margin: f64,
    /// its error bound (for an equilibrium, the relative residual of g = 0)
    pub error: f64,
    /// what else the replay found (a collision pair's encounter)
    pub detail: Option<String>,
    /// the re-simulation was stopped by its deadline before it could decide
    pub cut: bool,
    /// the witness's proof was proved again (interval arithmetic)
    pub proved: bool,
}

impl Replay {
    /// A replay whose margin is confirmed negative when it is below −error.
    pub fn of(margin: f64, error: f64) -> Self {
        Replay { confirmed: margin + error < 0.0, margin, error, detail: None, cut: false, proved: false }
    }
}

impl Witness {
    /// A witness of `property` at `state` for scenario `s` under `spec`, found by `method`.
    pub fn new<M: Model>(
        property: Property,
        s: &Scenario<M>,
        spec: &PropertySpec,
        state: StateFile,
        margin: f64,
        threshold: f64,
        method: &str,
    ) -> Result<Self> {
        Ok(Witness {
            property: property.name().into(),
            corral_version: env!("CARGO_PKG_VERSION").into(),
            scenario_source: s.to_toml()?,
            options: options(s),
            spec: spec.clone(),
            state,
            margin,
            threshold,
            method: method.into(),
            crossing: None,
            recheck: [0.0, 0.0],
            equilibrium: None,
            encounter: None,
            function_point: None,
            proof: None,
        })
    }

    /// The title of a figure of the witness state.
    pub fn state_title(&self) -> String {
        format!("{} counterexample: margin {:.3e} (threshold {:.1e})", self.property, self.margin, self.threshold)
    }

    /// The title of a figure of a witness run, worst at `at` with the pair `mark`.
    pub fn run_title(&self, at: f64, mark: Option<(usize, usize)>) -> String {
        let pair = mark.map(|(i, j)| format!(", agents {} and {} (red)", i + 1, j + 1)).unwrap_or_default();
        format!("{}: margin {:.3e}, worst at t = {at:.2} s{pair}", self.property, self.margin)
    }

    /// Refuse a witness whose threshold is not the one its spec implies (`rule` names the
    /// spec's field): replay never takes a deciding number from the witness itself.
    pub fn expect_threshold(&self, expected: f64, rule: &str) -> Result<()> {
        if self.threshold == expected {
            Ok(())
        } else {
            Err(CorralError::invalid(
                "witness.threshold",
                self.threshold,
                format!("must be {expected}, as the embedded spec's {rule} implies"),
            ))
        }
    }

    /// The witness's state in the scenario's system; an error names `state.…`.
    pub fn point<M: crate::model::Dynamics>(&self, sys: &System<M>) -> Result<Point<f64>> {
        self.state.to_point(sys).map_err(|e| match e {
            CorralError::Invalid { field, value, rule } if !field.starts_with("state") => {
                CorralError::Invalid { field: format!("state.{field}"), value, rule }
            }
            other => other,
        })
    }

    /// The claim it is a witness of.
    pub fn claim(&self) -> Result<Property> {
        Property::from_name(&self.property).ok_or_else(|| {
            CorralError::invalid(
                "property",
                format!("\"{}\"", self.property),
                format!("must be one of {}", Property::names().join(", ")),
            )
        })
    }

    fn overrides(&self) -> Overrides {
        Overrides {
            controller: self.options.get("controller").cloned(),
            potentials: self.options.get("potentials").cloned(),
            collision_pairs: self.options.get("collision_pairs").cloned(),
        }
    }

    /// Rebuild the witness's scenario from the text and options it carries. A witness of a
    /// control law of the library's user cannot be rebuilt from text alone: that is said,
    /// with the way to replay it ([`Witness::scenario_like`]).
    pub fn scenario(&self) -> Result<Scenario> {
        if let Some(c) = self.options.get("controller") {
            if crate::laws::Controller::from_name(c).is_none() {
                return Err(CorralError::invalid(
                    "witness.options.controller",
                    format!("\"{c}\""),
                    "is not a registered law: a witness of a control law of the library's user replays with corral::certify::replay_like, given the scenario closed by that law",
                ));
            }
        }
        Scenario::parse(&self.scenario_source, &self.overrides())
    }

    /// Rebuild the witness's scenario with the model and the user's control law of `like`
    /// (a scenario closed by the law the witness names, [`Scenario::with_law`]): the text and
    /// options are the witness's own, every check runs again, and nothing of `like` but its
    /// model and its law is used.
    pub fn scenario_like<M: Model>(&self, like: &Scenario<M>) -> Result<Scenario<M>> {
        let mut raw = crate::scenario::RawScenario::parse(&self.scenario_source)?;
        self.overrides().apply(&mut raw);
        let model = like.system.model.name();
        if raw.dynamics.model != model {
            return Err(CorralError::invalid(
                "scenario.dynamics.model",
                format!("\"{}\"", raw.dynamics.model),
                format!("the witness is of model \"{}\", not \"{model}\"", raw.dynamics.model),
            ));
        }
        let law = like.system.law_name();
        if raw.options.controller != law {
            return Err(CorralError::invalid(
                "witness.options.controller",
                format!("\"{}\"", raw.options.controller),
                format!("the witness is of the law \"{}\", not \"{law}\"", raw.options.controller),
            ));
        }
        like.revalidate(raw)
    }

    /// Rebuild the witness's scenario with the plant `model` (a model written in Rust,
    /// whose scenario text names it but cannot build it): [`Scenario::with_model`].
    pub fn scenario_with<M: Model>(&self, model: M) -> Result<Scenario<M>> {
        let raw = crate::scenario::RawScenario::parse(&self.scenario_source)?;
        if raw.dynamics.model != model.name() {
            return Err(CorralError::invalid(
                "scenario.dynamics.model",
                format!("\"{}\"", raw.dynamics.model),
                format!("the witness is of model \"{}\", not \"{}\"", raw.dynamics.model, model.name()),
            ));
        }
        Scenario::with_model(raw, model, &self.overrides())
    }

    /// Write as `DIR/counterexamples/{stem}.json` (atomically); returns the path relative
    /// to DIR.
    pub fn write(&self, out: &Path, stem: &str) -> Result<String> {
        let dir = out.join("counterexamples");
        crate::io::ensure_dir(&dir)?;
        let name = format!("{stem}.json");
        crate::io::write_json(&dir.join(&name), self)?;
        Ok(format!("counterexamples/{name}"))
    }
}

/// The options of a scenario as a witness stores them.
pub fn options<M: Model>(s: &Scenario<M>) -> BTreeMap<String, String> {
    BTreeMap::from([
        ("controller".to_string(), s.system.law_name().to_string()),
        ("potentials".to_string(), s.options.potentials.name().to_string()),
        ("collision_pairs".to_string(), s.options.collision_pairs.name().to_string()),
    ])
}

/// What a witness's figure shows.
#[derive(Debug, Clone)]
pub enum View {
    /// the witness state
    State(Point<f64>),
    /// a simulated run, the worst time and the pair (0-based) to mark
    Run {
        /// the run
        run: Box<Run>,
        /// the worst time (s)
        at: f64,
        /// the pair to mark
        mark: Option<(usize, usize)>,
    },
    /// the distance to Ω of a run's farthest agent over time, and the decay law fitted
    Decay {
        /// (t, signed distance to Ω (m)) samples
        distance: Vec<(f64, f64)>,
        /// the law fitted to the second half
        fit: Option<DecayFit>,
    },
    /// a histogram of a claim's margins over a campaign's runs, zero marked
    Histogram {
        /// the margins
        margins: Vec<f64>,
        /// the x axis's label
        unit: String,
    },
}

/// What draws the witness figures of an output directory: the caller's, never certify's
/// (`corral::figures::witness::draw_all` draws every [`View`]).
pub type Draw<'a, M> = &'a dyn Fn(&Path, &[WitnessPlot<M>]) -> Result<()>;

/// A figure to draw: `DIR/{file}.png`.
#[derive(Debug, Clone)]
pub struct WitnessPlot<M: Model = BuiltinModel> {
    /// the file, relative to the output directory, without extension
    pub file: String,
    /// title
    pub title: String,
    /// the system the witness lives in (its graph may be the witness's own)
    pub system: System<M>,
    /// what to show
    pub view: View,
}
