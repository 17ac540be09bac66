//! Planted bugs: controllers that are wrong on purpose, so that the checker can be tested
//! on a known answer (`certify` must falsify the Lyapunov identity (17) for each).
//!
//! To add one: a `law!` here (usually the exact tower with one term of [`Terms`] switched
//! off), and one line in the registry, [`crate::laws`].

use super::exact::Terms;
use super::structure::Structure;
use super::tower::{Recursion, Tower};
use crate::model::Dynamics;
use crate::point::Point;
use crate::scalar::Scalar;
use crate::system::System;

law!(
    /// The exact controller with the −G_1ᵀ e_1 term of α_2 dropped (`controller = "mutant-alpha2"`).
    MutantAlpha2 = "mutant-alpha2",
    "a planted bug: the exact controller without the -G_1^T e_1 term of alpha_2",
    Terms { coupling_alpha2: false, ..Terms::ALL }
);

law!(
    /// The exact controller without the tuning function's B_{ρ−1} Γ τ_ρ term
    /// (`controller = "mutant-b-gamma-tau"`). It changes nothing where α_{ρ−1} does not
    /// depend on Θ̂ (matched uncertainty, as the paper's example), and breaks (17) where it
    /// does (the vessel).
    MutantBGammaTau = "mutant-b-gamma-tau",
    "a planted bug: the exact controller without the B_{rho-1} Gamma tau_rho term",
    Terms { b_gamma_tau: false, ..Terms::ALL }
);

law!(
    /// The exact controller with a sign error in the tuning function:
    /// τ_ρ = τ_{ρ−1} − w_ρᵀ z_ρ for ρ ≥ 2 (`controller = "mutant-tau-sign"`). The Θ̃ terms
    /// of V̇ that τ_ρ was built to cancel then no longer cancel (and α's B Γ τ terms follow
    /// the wrong τ): (17) fails wherever Θ̂ ≠ Θ and some w_ρᵀ z_ρ ≠ 0.
    MutantTauSign = "mutant-tau-sign",
    "a planted bug: the exact controller with tau_rho = tau_{rho-1} - w_rho^T z_rho",
    Terms { tau_sign: false, ..Terms::ALL }
);

law!(
    /// The exact controller with the cross-agent sums of the tuning functions dropped
    /// (`controller = "mutant-own-agent"`): in w_ρᵀ z_ρ and B_{ρ−1}ᵀ z_ρ each agent keeps only
    /// its own term, Σ_j z_{ρ,j}ᵀ ∂α_{ρ−1,j}/∂q_i cut to j = i, as if τ_i could be formed from
    /// agent i's errors alone. Where Φ_k = 0 for k < m (the paper's matched example) these
    /// sums do not occur and the law is the exact one; with uncertainty below the input (the
    /// vessel) the Θ̃ terms of V̇ that the other agents' errors carry stay uncancelled.
    MutantOwnAgent = "mutant-own-agent",
    "a planted bug: the exact controller with the tuning functions' sums over other agents dropped",
    Terms { cross_agent_sums: false, level1_closed_form: false, ..Terms::ALL }
);

law!(
    /// The exact controller with the update law Θ̂̇ = Γ⁻¹ τ_m instead of Γ τ_m
    /// (`controller = "mutant-gamma-inverse"`). V_m holds ½ Θ̃ᵀ Γ⁻¹ Θ̃, so V̇ gains
    /// Θ̃ᵀ (Γ⁻² − I) τ_m: zero only for Γ = I (the paper scenario has Γ = 5 I).
    MutantGammaInverse = "mutant-gamma-inverse",
    "a planted bug: the exact controller with the update law Gamma^-1 tau_m",
    Terms::ALL,
    UPDATE_WITH_GAMMA_INVERSE
);
