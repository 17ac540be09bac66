//! Planted bugs: controllers that are wrong on purpose, so that the checker can be tested
//! on a known answer (`certify` must falsify the Lyapunov identity (17) for each).
//!
//! To add one: a unit struct here that implements [`Law`] (usually the exact tower with one
//! term of [`Terms`] switched off), and one line in the registry, [`crate::laws`].

use super::exact::Terms;
use super::structure::Structure;
use super::tower::{Recursion, Tower};
use super::Law;
use crate::model::Dynamics;
use crate::point::Point;
use crate::scalar::Scalar;
use crate::system::System;

/// The exact controller with the −G_1ᵀ e_1 term of α_2 dropped (`controller = "mutant-alpha2"`).
#[derive(Debug, Clone, Copy, Default)]
pub struct MutantAlpha2;

impl Law for MutantAlpha2 {
    const NAME: &'static str = "mutant-alpha2";
    const ABOUT: &'static str = "a planted bug: the exact controller without the -G_1^T e_1 term of alpha_2";
    fn tower<M: Dynamics, D: Scalar>(sys: &System<M>, st: &Structure, pt: &Point<D>, rho: usize) -> Tower<D> {
        Terms { coupling_alpha2: false, ..Terms::ALL }.tower(sys, st, pt, rho)
    }
}

/// The exact controller without the tuning function's B_{ρ−1} Γ τ_ρ term
/// (`controller = "mutant-b-gamma-tau"`). It changes nothing where α_{ρ−1} does not depend
/// on Θ̂ (matched uncertainty, as the paper's example), and breaks (17) where it does (the
/// vessel).
#[derive(Debug, Clone, Copy, Default)]
pub struct MutantBGammaTau;

impl Law for MutantBGammaTau {
    const NAME: &'static str = "mutant-b-gamma-tau";
    const ABOUT: &'static str = "a planted bug: the exact controller without the B_{rho-1} Gamma tau_rho term";
    fn tower<M: Dynamics, D: Scalar>(sys: &System<M>, st: &Structure, pt: &Point<D>, rho: usize) -> Tower<D> {
        Terms { b_gamma_tau: false, ..Terms::ALL }.tower(sys, st, pt, rho)
    }
}
