//! Controllers: `$u_i$` and the update law `$\dot{\hat\theta}_i$` at one state (docs/maths.md
//! §3–4; step 4 of the teaching path, proofs/README.md §4).
//!
//! Adaptive backstepping with tuning functions on the stacked system. Step 1 (eqs. (10), (15)):
//!
//! ```math
//! e_1 = g, \qquad \alpha_1 = G_1^{-1}\big(-\Phi_1 \hat\Theta + \mathbf 1 \otimes y_1 - K_1 g\big), \qquad \tau_1 = \Phi_1^\top g .
//! ```
//!
//! Steps `$\rho = 2, \dots, m$`, with `$z_\rho = X_\rho - \alpha_{\rho-1}$`,
//! `$A_k = \partial\alpha_{\rho-1}/\partial X_k$`, `$B_l = \partial\alpha_l/\partial\hat\Theta$`,
//! `$C_j = \partial\alpha_{\rho-1}/\partial y_j$`:
//!
//! ```math
//! w_\rho = \Phi_\rho - \sum_{k<\rho} A_k \Phi_k, \qquad \tau_\rho = \tau_{\rho-1} + w_\rho^\top z_\rho,
//! ```
//! ```math
//! G_\rho \alpha_\rho = -K_\rho z_\rho - G_{\rho-1}^\top e_{\rho-1} - w_\rho \hat\Theta
//!  + \sum_{k<\rho} A_k G_k X_{k+1} + \sum_{j<\rho} C_j y_{j+1}
//!  + B_{\rho-1}\Gamma\tau_\rho + \sum_{k=2}^{\rho-1} w_\rho \Gamma B_{k-1}^\top z_k ,
//! ```
//!
//! then `$u = \alpha_m$` and `$\dot{\hat\Theta} = \Gamma\tau_m$` (14). The code never forms
//! `$A_k$`, `$B_l$`, `$C_j$`: each product is one directional derivative of `$\alpha_{\rho-1}$`
//! by a dual-number evaluation one level up ([`tower()`] and the [`exact`] module; the products
//! through `$\alpha_1$` in closed form, proofs/exact-controller.md §4.1). tests/it/naive.rs forms
//! them densely and agrees to `$10^{-12}$`.
//!
//! A control law is a [`Law`]: the backstepping tower it computes, over any scalar. The
//! laws a scenario can name are registered once, in [`crate::laws`]; to add one, write a
//! file here with a type that implements [`Law`] and add one line there. A law of the
//! library's user, evaluated in f64 and with states of its own if it needs them, is a
//! [`ControlLaw`] attached with [`crate::scenario::Scenario::with_law`] ([`custom`]).

/// A control law whose tower is `$recursion`'s (a [`tower::Recursion`]): the unit struct, its
/// name in a scenario file, its line for `--help`, and the [`Law`] flags it sets.
macro_rules! law {
    ($(#[$doc:meta])* $name:ident = $id:literal, $about:literal, $recursion:expr $(, $flag:ident)*) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, Default)]
        pub struct $name;

        impl $crate::controller::Law for $name {
            const NAME: &'static str = $id;
            const ABOUT: &'static str = $about;
            $(const $flag: bool = true;)*
            fn tower<M: Dynamics, D: Scalar>(sys: &System<M>, st: &Structure, pt: &Point<D>, rho: usize) -> Tower<D> {
                $recursion.tower(sys, st, pt, rho)
            }
        }
    };
}

pub mod custom;
pub mod exact;
pub mod mutants;
pub mod paper;
pub mod structure;
pub mod tower;

pub use custom::{ControlLaw, LawFailure, LawOutput, UserLaw};
pub use structure::Structure;
pub use tower::Tower;

use crate::model::Dynamics;
use crate::point::Point;
use crate::scalar::{Scalar, P2};
use crate::system::System;

/// A control law: the backstepping tower α_1..α_ρ, z, τ, β up to a level.
pub trait Law {
    /// The name a scenario file uses (`options.controller`).
    const NAME: &'static str;
    /// One line for `--help`.
    const ABOUT: &'static str;
    /// Whether the law takes Jacobian products at every level, so that colourings are
    /// needed even where the exact design's products vanish structurally.
    const PRODUCTS_AT_EVERY_LEVEL: bool = false;
    /// Whether the update law is Θ̂̇ = Γ⁻¹ τ_m instead of Γ τ_m (a planted bug).
    const UPDATE_WITH_GAMMA_INVERSE: bool = false;
    /// The tower up to level ρ (1 ≤ ρ ≤ m) at `pt`.
    fn tower<M: Dynamics, D: Scalar>(sys: &System<M>, st: &Structure, pt: &Point<D>, rho: usize) -> Tower<D>;
}

use crate::laws::with_law;
pub use crate::laws::Controller;

impl Controller {
    /// One line describing the law ([`Law::ABOUT`]).
    pub fn about(self) -> &'static str {
        with_law!(self, L => <L as Law>::ABOUT)
    }
    /// See [`Law::PRODUCTS_AT_EVERY_LEVEL`].
    pub fn products_at_every_level(self) -> bool {
        with_law!(self, L => <L as Law>::PRODUCTS_AT_EVERY_LEVEL)
    }
}

/// The backstepping tower of the selected controller up to level ρ.
pub fn tower<M: Dynamics, D: Scalar>(sys: &System<M>, st: &Structure, pt: &Point<D>, rho: usize) -> Tower<D> {
    with_law!(sys.controller, L => <L as Law>::tower(sys, st, pt, rho))
}

/// What a controller returns at one state.
#[derive(Debug, Clone)]
pub struct Control<D> {
    /// u_i = α_{i,m}, eq. (13) (saturated where `[implementation]` says so).
    pub u: Vec<P2<D>>,
    /// θ̂̇ = Γ τ_m, eq. (14), flattened per agent (by `[adaptation]`'s law).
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
    let mut u = t.alpha.pop().expect("tower has m levels");
    let imp = &sys.implementation;
    imp.saturate(&mut u);
    let inverse = with_law!(sys.controller, L => <L as Law>::UPDATE_WITH_GAMMA_INVERSE);
    let tau = imp.tau(&t.tau, &pt.th);
    let mut theta_hat_dot = if inverse { sys.gamma_inv_mul(&tau) } else { sys.gamma_mul(&tau) };
    imp.project(&pt.th, &mut theta_hat_dot);
    let mut e = t.e.into_iter();
    let g = e.next().expect("tower has e_1 = g");
    Control { u, theta_hat_dot, g, z: e.collect() }
}

/// u and Θ̂̇ at a scenario's initial state with the law in force (a user's law from its
/// initial states): what a scenario must have finite at t = 0.
pub fn at_start<M: Dynamics>(sys: &System<M>, st: &Structure, pt: &Point<f64>) -> crate::error::Result<LawOutput> {
    match &sys.custom {
        None => {
            let c = control(sys, st, pt);
            Ok(LawOutput { u: c.u, theta_hat_dot: c.theta_hat_dot, states_dot: vec![] })
        }
        Some(law) => {
            let s = law.initial_states(sys, pt)?;
            Ok(law.control(sys, pt, &s)?)
        }
    }
}
