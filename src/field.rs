//! The total potential U of eq. (9) and its gradient g_i = ∂U/∂q_{i,1}.
//!
//! U = Σ_i P_{i,0} + Σ_i Σ_{j∈H_i} P_{i,j} + Σ_i Σ_{j∈G_i} Q_{i,j}, each unordered pair
//! counted twice, so g_i = ∇P_{i,0} + 2 Σ_{j∈H_i} ∇P_{i,j} + 2 Σ_{j∈G_i} ∇Q_{i,j}.

use crate::model::Dynamics;
use crate::scalar::{v2, Scalar, P2};
use crate::system::{Interactions, System};
use serde::{Deserialize, Serialize};

/// The parts of U at a state.
#[derive(Debug, Clone, Copy)]
pub struct PotentialParts<D> {
    /// Σ_i P_{i,0}
    pub target: D,
    /// Σ_i Σ_{j∈H_i} P_{i,j} (each unordered pair twice)
    pub collision: D,
    /// Σ_i Σ_{j∈G_i} Q_{i,j} (each unordered pair twice)
    pub barrier: D,
}

impl<D: Scalar> PotentialParts<D> {
    /// U, the sum of the parts.
    pub fn total(&self) -> D {
        self.target + self.collision + self.barrier
    }
}

/// The parts of U at positions `x` (agent-major plant states) and region centre `y0`.
pub fn potential<M: Dynamics, D: Scalar>(
    sys: &System<M>,
    inter: &Interactions,
    x: &[P2<D>],
    y0: P2<D>,
) -> PotentialParts<D> {
    let m = sys.m();
    let pos = |i: usize| x[i * m];
    let target = (0..sys.n).map(|i| sys.pot.target(i, v2::sub(pos(i), y0))).fold(D::zero(), |a, b| a + b);
    let two = D::c(2.0);
    let collision = inter
        .collision
        .iter()
        .map(|&(i, j)| sys.pot.collision(i, j, v2::sub(pos(i), pos(j))) * two)
        .fold(D::zero(), |a, b| a + b);
    let barrier = inter
        .barrier
        .iter()
        .map(|&(i, j)| sys.pot.barrier(i, j, v2::sub(pos(i), pos(j))) * two)
        .fold(D::zero(), |a, b| a + b);
    PotentialParts { target, collision, barrier }
}

/// g_i = ∂U/∂q_{i,1} for every agent.
pub fn gradient<M: Dynamics, D: Scalar>(sys: &System<M>, inter: &Interactions, x: &[P2<D>], y0: P2<D>) -> Vec<P2<D>> {
    let m = sys.m();
    let pos = |i: usize| x[i * m];
    let mut g: Vec<P2<D>> = (0..sys.n).map(|i| sys.pot.target_grad(i, v2::sub(pos(i), y0))).collect();
    let two = D::c(2.0);
    // ∇_{q_j} P(q_j − q_i) = −∇_{q_i} P(q_i − q_j): the pair terms cancel in Σ_i g_i, (20)–(21)
    for &(i, j) in &inter.collision {
        let d = v2::scale(two, sys.pot.collision_grad(i, j, v2::sub(pos(i), pos(j))));
        g[i] = v2::add(g[i], d);
        g[j] = v2::sub(g[j], d);
    }
    for &(i, j) in &inter.barrier {
        let d = v2::scale(two, sys.pot.barrier_grad(i, j, v2::sub(pos(i), pos(j))));
        g[i] = v2::add(g[i], d);
        g[j] = v2::sub(g[j], d);
    }
    g
}

/// What a critical point of U is, by the eigenvalues of U's Hessian there (in floating
/// point by `certify::search::classify`, proved by `proof::equilibrium`).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// every eigenvalue outside the named symmetries positive
    LocalMinimum,
    /// `index` negative eigenvalues
    Saddle {
        /// number of negative eigenvalues
        index: usize,
    },
    /// no negative eigenvalue, but zero modes no symmetry explains (higher-order terms decide)
    Degenerate {
        /// unexplained zero eigenvalues
        unexplained: usize,
    },
}
