//! Controllers: u_i and the update law θ̂̇_i at one state.

pub mod exact;
pub mod paper;

use crate::model::Dynamics;
use crate::scalar::{Scalar, P2};
use crate::system::{ControllerKind, Point, Structure, System};

/// The backstepping tower of the selected controller up to level ρ.
pub fn tower<M: Dynamics, D: Scalar>(sys: &System<M>, st: &Structure, pt: &Point<D>, rho: usize) -> exact::Tower<D> {
    match sys.controller {
        ControllerKind::Exact | ControllerKind::MutantAlpha2 => exact::tower(sys, st, pt, rho),
        ControllerKind::Paper => paper::tower(sys, st, pt, rho),
    }
}

/// What a controller returns at one state.
#[derive(Debug, Clone)]
pub struct Control<D> {
    /// u_i = α_{i,m}, eq. (13).
    pub u: Vec<P2<D>>,
    /// θ̂̇ = Γ τ_m, eq. (14), flattened per agent.
    pub theta_hat_dot: Vec<D>,
    /// g_i = ∂U/∂q_{i,1}.
    pub g: Vec<P2<D>>,
    /// z_ρ for ρ = 2..m (index ρ−2), per agent.
    pub z: Vec<Vec<P2<D>>>,
}

/// The controller's output at `pt` (structure `st` computed at the same state).
pub fn control<M: Dynamics, D: Scalar>(sys: &System<M>, st: &Structure, pt: &Point<D>) -> Control<D> {
    let m = sys.m();
    let mut t = tower(sys, st, pt, m);
    let u = t.alpha.pop().expect("tower has m levels");
    let theta_hat_dot = sys.gamma_mul(&t.tau);
    let mut e = t.e.into_iter();
    let g = e.next().expect("tower has e_1 = g");
    Control { u, theta_hat_dot, g, z: e.collect() }
}
