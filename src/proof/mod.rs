//! Computer-assisted proofs in outward-rounded interval arithmetic
//! (proofs/interval-arithmetic.md): [`Interval`] (`crate::scalar::interval`) is the arithmetic, [`field`] encloses U's
//! gradient and Hessian over a box of positions, [`equilibrium`] proves equilibria of U
//! and their type, [`basin`] proves the basin of a strict local minimum, [`midrad`] encloses
//! matrix products in floating point, [`potentials`] proves Properties 1–3 of the
//! potentials over their whole domains, [`tube`] encloses trajectories.

pub mod basin;
pub mod equilibrium;
pub mod field;
pub mod midrad;
pub mod potentials;
pub mod tube;

/// The interval arithmetic the proofs use (it lives with the other scalars).
pub use crate::scalar::Interval;
pub use basin::{prove_basin, verify_basin, Basin};
pub use equilibrium::{prove, verify, EquilibriumProof, Held, Symmetry};
pub use field::{IMatrix, Landscape, Obstacle};

use crate::model::Dynamics;
use crate::system::{CollisionPairs, System};

/// U's landscape for a system whose G is the configuration's graph.
pub fn landscape<M: Dynamics>(sys: &System<M>) -> Landscape<'_> {
    let graph = crate::geometry::graph_pairs(&sys.neighbors);
    let collision = match sys.collision_pairs {
        CollisionPairs::Neighbors => graph.clone(),
        CollisionPairs::Sensed => (0..sys.n).flat_map(|i| (i + 1..sys.n).map(move |j| (i, j))).collect(),
    };
    Landscape { pot: &sys.pot, n: sys.n, graph, collision }
}
