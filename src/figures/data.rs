//! What the figures of a run are drawn from.

use crate::model::Dynamics;
use crate::potential::Shape;
use crate::sim::{Run, Summary};
use crate::system::System;

/// Everything the figures are drawn from.
pub struct FigureData<'a, M: Dynamics> {
    /// the system
    pub sys: &'a System<M>,
    /// the run of the scenario as given
    pub run: &'a Run,
    /// its summary
    pub summary: &'a Summary,
    /// the same scenario with the other potentials (for the V_m comparison)
    pub other: &'a Run,
    /// which potentials the main run used
    pub shape: Shape,
}
