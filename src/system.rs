//! A validated closed-loop system: plant, region, potentials, gains and sets, and the
//! state it acts on.

use crate::gains::PerAgent;
use crate::graph;
use crate::laws::Controller;
use crate::model::Dynamics;
use crate::point::Layout;
use crate::potential::Potentials;
use crate::region::Region;
use crate::scalar::{select, select2, v2, Branch, Scalar, P2};

pub use crate::point::Point;

/// Which pairs carry a collision potential (docs/maths.md §2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CollisionPairs {
    /// H_i ⊂ G_i, as the paper: neighbours closer than r.
    Neighbors,
    /// Every agent j ≠ i within r.
    Sensed,
}

impl CollisionPairs {
    /// The name in scenario files (`options.collision_pairs`).
    pub fn name(&self) -> &'static str {
        match self {
            CollisionPairs::Neighbors => "neighbors",
            CollisionPairs::Sensed => "sensed",
        }
    }
}

/// How the sparse Jacobian products of the exact controller are taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JacobianMode {
    /// One seed per colour of a distance colouring: cost per agent bounded by the
    /// neighbourhood.
    Colored,
    /// One seed per agent, footprints = all agents: the reference the colouring is
    /// tested against.
    Dense,
}

/// The estimates' update law (`[adaptation]`).
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Adaptation {
    /// Θ̂̇_i = Γ_i τ_{m,i}, eq. (14): the tuning-function law of the theorem.
    #[default]
    Tuning,
    /// Θ̂̇_i = Γ_i (τ_{m,i} − σ Θ̂_i): σ-modification (Ioannou & Kokotović).
    Sigma(f64),
    /// Γ_i τ_{m,i} with every component that would leave the box [lower, upper] at its
    /// face set to 0: the projection of Krstić, Kanellakopoulos & Kokotović (1995) for a box
    /// and a diagonal Γ_i (the only Γ it is accepted with). Bounds flattened as Θ̂.
    Projection {
        /// lower ends (N·p)
        lower: Vec<f64>,
        /// upper ends (N·p)
        upper: Vec<f64>,
    },
}

impl Adaptation {
    /// Its name in scenario files (`adaptation.law`).
    pub fn name(&self) -> &'static str {
        match self {
            Adaptation::Tuning => "tuning",
            Adaptation::Sigma(_) => "sigma",
            Adaptation::Projection { .. } => "projection",
        }
    }
}

/// How the loop departs from the theorem's (`[implementation]`, `[adaptation]`); the
/// default is the ideal loop of Theorem 1.
#[derive(Debug, Clone, PartialEq)]
pub struct Implementation {
    /// |u_i| ≤ saturation, by scaling u_i (Euclidean norm)
    pub saturation: Option<f64>,
    /// the controller evaluated every `sample_period` s, its outputs held between
    /// (zero-order hold; `crate::sim::sampled`)
    pub sample_period: Option<f64>,
    /// s: every other agent's state reaches a controller this late (`crate::sim::perceived`)
    pub delay: Option<f64>,
    /// the standard deviation of the noise on every measured plant coordinate, per sample
    pub noise: Option<f64>,
    /// the probability that, at a sample, an agent receives no update from another
    pub packet_loss: Option<f64>,
    /// the seed of the noise and loss draws (with the run's initial state)
    pub seed: u64,
    /// the update law of the estimates
    pub adaptation: Adaptation,
}

impl Default for Implementation {
    fn default() -> Self {
        Implementation {
            saturation: None,
            sample_period: None,
            delay: None,
            noise: None,
            packet_loss: None,
            seed: 1,
            adaptation: Adaptation::Tuning,
        }
    }
}

impl Implementation {
    /// Whether this is the ideal loop.
    pub fn is_ideal(&self) -> bool {
        Implementation { seed: 1, ..self.clone() } == Implementation::default()
    }
    /// Whether the input at a time is a function of the state then (no sampling, no
    /// delay): what the proof's steps taken at a state need.
    pub fn is_state_feedback(&self) -> bool {
        self.sample_period.is_none() && self.delay.is_none()
    }
    /// Whether the run is integrated in segments (`crate::sim::sampled`).
    pub fn segmented(&self) -> bool {
        !self.is_state_feedback()
    }
    /// What of the theorem's loop this one changes, for notes (empty for the ideal loop).
    pub fn departures(&self) -> Vec<String> {
        let mut out = Vec::new();
        if let Some(h) = self.sample_period {
            out.push(format!("the controller sampled every {h} s, its outputs held between samples"));
        }
        if let Some(d) = self.delay {
            out.push(format!("every other agent's state read {d} s late"));
        }
        if let Some(n) = self.noise {
            out.push(format!("measurements with Gaussian noise of standard deviation {n} (seed {})", self.seed));
        }
        if let Some(p) = self.packet_loss {
            out.push(format!("each update lost with probability {p} (seed {})", self.seed));
        }
        if let Some(s) = self.saturation {
            out.push(format!("inputs saturated at |u_i| ≤ {s}"));
        }
        match &self.adaptation {
            Adaptation::Tuning => {}
            Adaptation::Sigma(s) => out.push(format!("σ-modification (σ = {s}) in place of the tuning-function law")),
            Adaptation::Projection { .. } => {
                out.push("projection onto a box in place of the tuning-function law".into())
            }
        }
        out
    }
    /// u_i ← u_i · min(1, s/|u_i|), every agent.
    pub fn saturate<D: Scalar>(&self, u: &mut [P2<D>]) {
        if let Some(s) = self.saturation {
            for ui in u.iter_mut() {
                let norm = v2::norm2(*ui).sqrt();
                let u = *ui;
                // continuous across |u| = s, not differentiable there
                *ui = select2(norm.is_le(s), 0, || u, || v2::scale(D::c(s) / norm, u));
            }
        }
    }
    /// τ as the update law uses it: τ − σ Θ̂ with σ-modification, τ otherwise.
    pub fn tau<'a, D: Scalar>(&self, tau: &'a [D], th: &[D]) -> std::borrow::Cow<'a, [D]> {
        match self.adaptation {
            Adaptation::Sigma(s) => tau.iter().zip(th).map(|(&t, &h)| t - h * D::c(s)).collect(),
            _ => std::borrow::Cow::Borrowed(tau),
        }
    }
    /// With projection, zero every component of Θ̂̇ that points out of the box at its face.
    pub fn project<D: Scalar>(&self, th: &[D], th_dot: &mut [D]) {
        if let Adaptation::Projection { lower, upper } = &self.adaptation {
            for (k, d) in th_dot.iter_mut().enumerate() {
                // (θ̂ ≥ upper and θ̂̇ > 0) or (θ̂ ≤ lower and θ̂̇ < 0): a jump, values only
                // (x ≥ a written −x ≤ −a: false at NaN, as the comparison is)
                let (x, v) = (th[k], *d);
                let out = (-x).is_le(-upper[k]).and((-v).is_lt(0.0)).or(x.is_le(lower[k]).and(v.is_lt(0.0)));
                *d = select(out, 0, D::zero, || v);
            }
        }
    }
}

/// Everything the controller and the plant need, validated.
#[derive(Debug, Clone)]
pub struct System<M: Dynamics> {
    /// The plant model.
    pub model: M,
    /// Number of agents N.
    pub n: usize,
    /// True θ_i, flattened (agent i at `i*p..(i+1)*p`); unknown to the controller.
    pub theta: Vec<f64>,
    /// The moving region.
    pub region: Region,
    /// Potentials and ranges.
    pub pot: Potentials,
    /// κ_{i,1..m}: m numbers per agent (or one list for all)
    pub kappa: PerAgent,
    /// Γ_i (p×p, row-major, symmetric positive definite) per agent (or one for all)
    pub gamma: PerAgent,
    /// Γ_i⁻¹ (p×p, row-major), as `gamma`
    pub gamma_inv: PerAgent,
    /// G_i of eq. (3), fixed from the initial positions.
    pub neighbors: Vec<Vec<usize>>,
    /// Collision-pair option.
    pub collision_pairs: CollisionPairs,
    /// The registered control law; with a law of the library's user in `custom`, the
    /// design whose V_m the samples report (the exact one).
    pub controller: Controller,
    /// A control law of the library's user in place of the registered one
    /// ([`crate::scenario::Scenario::with_law`]).
    pub custom: Option<law::UserLaw<M>>,
    /// Jacobian products: coloured (default) or dense.
    pub jacobian: JacobianMode,
    /// How the loop departs from the theorem's (saturation, the adaptation law).
    pub implementation: Implementation,
}

/// The pairs that carry potentials at one state (i < j), and the interaction graph.
#[derive(Debug, Clone)]
pub struct Interactions {
    /// Pairs of G (barrier potentials).
    pub barrier: Vec<(usize, usize)>,
    /// Pairs closer than r that carry a collision potential.
    pub collision: Vec<(usize, usize)>,
    /// Adjacency of the union of both, built when first asked for ([`Interactions::adj`]).
    adj: std::sync::OnceLock<Vec<Vec<usize>>>,
    n: usize,
}

impl Interactions {
    /// The pair sets of `n` agents.
    pub fn new(n: usize, barrier: Vec<(usize, usize)>, collision: Vec<(usize, usize)>) -> Interactions {
        Interactions { barrier, collision, adj: std::sync::OnceLock::new(), n }
    }
    /// Adjacency of the union of both pair sets, sorted: whose position enters whose g. Built
    /// on first use: a right-hand side of a matched plant never asks for it (it is for the
    /// colourings of the products and the footprints), and building it took 8 % of a
    /// 1024-agent run.
    pub fn adj(&self) -> &[Vec<usize>] {
        self.adj.get_or_init(|| {
            let mut all = self.barrier.clone();
            all.extend_from_slice(&self.collision);
            graph::adjacency(self.n, &all)
        })
    }
}

impl<M: Dynamics> System<M> {
    /// The name of the law in force: the user's law, or the registered one.
    pub fn law_name(&self) -> &str {
        self.custom.as_ref().map_or(self.controller.name(), |l| l.name())
    }
    /// Whether the law in force is the registered `c` (never true with a user's law).
    pub fn runs(&self, c: Controller) -> bool {
        self.custom.is_none() && self.controller == c
    }
    /// Order m.
    pub fn m(&self) -> usize {
        self.model.order()
    }
    /// Parameters per agent p.
    pub fn p(&self) -> usize {
        self.model.n_params()
    }
    /// The state layout (N, m, p).
    pub fn layout(&self) -> Layout {
        Layout { n: self.n, m: self.m(), p: self.p() }
    }
    /// κ_{i,k} (agent i 0-based, order k from 1).
    #[inline]
    pub fn kappa(&self, i: usize, k: usize) -> f64 {
        self.kappa.of(i)[k - 1]
    }
    /// j ∈ G_i.
    #[inline]
    pub fn is_neighbor(&self, i: usize, j: usize) -> bool {
        crate::geometry::is_neighbor(&self.neighbors, i, j)
    }

    /// Γ v for the stacked Γ = diag(Γ_i).
    pub fn gamma_mul<D: Scalar>(&self, v: &[D]) -> Vec<D> {
        self.block_mul(&self.gamma, v)
    }
    /// Γ⁻¹ v for the stacked Γ.
    pub fn gamma_inv_mul<D: Scalar>(&self, v: &[D]) -> Vec<D> {
        self.block_mul(&self.gamma_inv, v)
    }
    fn block_mul<D: Scalar>(&self, blocks: &PerAgent, v: &[D]) -> Vec<D> {
        let p = self.p();
        let mut out = vec![D::zero(); v.len()];
        for (i, (o, vi)) in out.chunks_mut(p).zip(v.chunks(p)).enumerate() {
            let mat = blocks.of(i);
            for (a, oa) in o.iter_mut().enumerate() {
                // a zero entry adds nothing (a diagonal Γ is the common case)
                for (b, &vb) in vi.iter().enumerate().filter(|&(b, _)| mat[a * p + b] != 0.0) {
                    *oa += vb * mat[a * p + b];
                }
            }
        }
        out
    }

    /// q̄_{i,k} = (q_{i,1}, …, q_{i,k}).
    #[inline]
    pub fn qbar<'a, D>(&self, x: &'a [P2<D>], i: usize, k: usize) -> &'a [P2<D>] {
        let m = self.m();
        &x[i * m..i * m + k]
    }

    /// Positions q_{i,1} (real parts).
    pub fn positions<D: Scalar>(&self, x: &[P2<D>]) -> Vec<[f64; 2]> {
        let l = self.layout();
        (0..self.n).map(|i| v2::val(x[l.pos(i)])).collect()
    }

    /// The potential-carrying pairs at a state.
    pub fn interactions<D: Scalar>(&self, x: &[P2<D>]) -> Interactions {
        let pos = self.positions(x);
        let barrier = crate::geometry::graph_pairs(&self.neighbors);
        let r2 = self.pot.r * self.pot.r;
        // over a box of states (intervals), every pair that can be closer than r somewhere in
        // it: a pair beyond r contributes exactly 0, so a superset changes no value
        let m = self.m();
        let spread = (0..self.n).flat_map(|i| x[i * m]).map(|c| c.half_width()).fold(0.0_f64, f64::max);
        let close = |&(i, j): &(usize, usize)| {
            if spread == 0.0 {
                let (a, b) = (pos[i], pos[j]);
                (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) < r2
            } else {
                v2::norm2(v2::sub(x[i * m], x[j * m])).is_lt(r2) != Branch::No
            }
        };
        let collision: Vec<(usize, usize)> = match self.collision_pairs {
            CollisionPairs::Neighbors => barrier.iter().copied().filter(close).collect(),
            CollisionPairs::Sensed if spread == 0.0 => graph::pairs_within(&pos, self.pot.r, false),
            CollisionPairs::Sensed => {
                graph::pairs_within(&pos, self.pot.r + 3.0 * spread, false).into_iter().filter(close).collect()
            }
        };
        Interactions::new(self.n, barrier, collision)
    }

    /// True when α_ρ does not depend on Θ̂ (Φ_1 … Φ_ρ all vanish); ρ = 0 is always true.
    pub fn theta_free(&self, rho: usize) -> bool {
        (1..=rho).all(|k| self.model.phi_vanishes(k))
    }
    /// True when some Φ_k, k < ρ, is not identically zero (then w_ρ has Jacobian terms).
    pub fn unmatched_below(&self, rho: usize) -> bool {
        !(1..rho).all(|k| self.model.phi_vanishes(k))
    }

    /// The true closed-loop plant field Ẋ for input u (true θ), eq. (1).
    pub fn plant_field<D: Scalar>(&self, x: &[P2<D>], u: &[P2<D>]) -> Vec<P2<D>> {
        let m = self.m();
        let p = self.p();
        let theta: Vec<D> = self.theta.iter().map(|&a| D::c(a)).collect();
        let mut out = vec![v2::zero(); x.len()];
        for i in 0..self.n {
            let th = &theta[i * p..(i + 1) * p];
            for k in 1..=m {
                let qb = self.qbar(x, i, k);
                let next = if k < m { x[i * m + k] } else { u[i] };
                out[i * m + k - 1] = v2::add(self.model.phi_mul(k, qb, th), self.model.gain_mul(k, qb, next));
            }
        }
        out
    }
}

/// Distances that the claims are about, at one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Distances {
    /// min over all pairs (∞ for N = 1)
    pub min_pair: f64,
    /// the pair (0-based) attaining it
    pub min_pair_agents: (usize, usize),
    /// min over the pairs that carry a collision potential (neighbours, or all with "sensed")
    pub min_collision_pair: f64,
    /// the collision pair attaining it
    pub min_collision_pair_agents: (usize, usize),
    /// max over neighbour pairs (0 when there are none)
    pub max_neighbor: f64,
    /// the neighbour pair attaining it
    pub max_neighbor_agents: (usize, usize),
}

impl<M: Dynamics> System<M> {
    /// Pair distances at positions `x` (agent-major plant states): the closest pair from
    /// a uniform grid, the neighbour extremes from G's pairs, so O(N + |G|) for a spread
    /// swarm. Among equal distances the first pair in (i, j) order is named.
    pub fn distances(&self, x: &[[f64; 2]]) -> Distances {
        let l = self.layout();
        let pos: Vec<[f64; 2]> = (0..self.n).map(|i| x[l.pos(i)]).collect();
        let (min_pair, min_pair_agents) = graph::closest_pair(&pos).unwrap_or((f64::INFINITY, (0, 0)));
        let mut d = Distances {
            min_pair,
            min_pair_agents,
            min_collision_pair: f64::INFINITY,
            min_collision_pair_agents: (0, 0),
            max_neighbor: 0.0,
            max_neighbor_agents: (0, 0),
        };
        // G's pairs in (i, j) order (the lists are sorted), as comparing every pair meets them
        let pairs = self
            .neighbors
            .iter()
            .enumerate()
            .flat_map(|(i, g)| g.iter().filter(move |&&j| j > i).map(move |&j| (i, j)));
        for (i, j) in pairs {
            let dist = crate::geometry::dist(pos[i], pos[j]);
            if self.collision_pairs == CollisionPairs::Neighbors && dist < d.min_collision_pair {
                d.min_collision_pair = dist;
                d.min_collision_pair_agents = (i, j);
            }
            if dist > d.max_neighbor {
                d.max_neighbor = dist;
                d.max_neighbor_agents = (i, j);
            }
        }
        if self.collision_pairs == CollisionPairs::Sensed {
            d.min_collision_pair = d.min_pair;
            d.min_collision_pair_agents = d.min_pair_agents;
        }
        d
    }
}

/// Control laws of the library's user (`crate::controller::custom` checks and runs them).
pub mod law {
    use super::System;
    use crate::model::Dynamics;
    use crate::point::Point;
    use std::sync::Arc;

    /// What a control law computes at one state.
    #[derive(Debug, Clone, PartialEq)]
    pub struct LawOutput {
        /// u_i, per agent (N)
        pub u: Vec<[f64; 2]>,
        /// `$\dot{\hat\theta}_i$`, flattened per agent (N·p)
        pub theta_hat_dot: Vec<f64>,
        /// the derivative of the law's own states, flattened per agent (N·s)
        pub states_dot: Vec<f64>,
    }

    /// A control law of the library's user, evaluated in `f64`.
    ///
    /// `control` sees the whole closed loop's description (`sys`: its pair sets by
    /// `sys.structure(&pt.x)`, the plant model with its
    /// regressors and gains, the region's signals, the potentials and their gradient
    /// `crate::field`, the gains κ and Γ, the neighbour graph), the state `pt` (t, X, Θ̂; the
    /// true θ in `sys.theta` is the plant's and must not be read by a controller) and the law's
    /// own states. An `Err` stops the run there: the simulation reports it, `certify` returns
    /// it as an error and never as a verdict.
    pub trait ControlLaw<M: Dynamics>: Send + Sync {
        /// The name in reports and witnesses (`options.controller`): letters, digits, `-` and
        /// `_`, and none of the registered laws' names.
        fn name(&self) -> &str;
        /// One line on what the law is.
        fn about(&self) -> String {
            format!("the control law {} of the library's user", self.name())
        }
        /// How many states of its own the law carries per agent (filters) in the closed
        /// loop `sys`; 0 by default.
        fn states_per_agent(&self, _sys: &System<M>) -> usize {
            0
        }
        /// The law's states at the start of a run at `pt` (N·s numbers, agent-major); zeros
        /// by default.
        fn initial_states(&self, sys: &System<M>, _pt: &Point<f64>) -> Result<Vec<f64>, String> {
            Ok(vec![0.0; sys.n * self.states_per_agent(sys)])
        }
        /// u, Θ̂̇ and the derivative of the law's states at `pt`.
        fn control(&self, sys: &System<M>, pt: &Point<f64>, states: &[f64]) -> Result<LawOutput, String>;
        /// The law's own Lyapunov function at `pt`, if it states one: then
        /// `lyapunov_along_runs` checks that it does not rise along runs.
        fn lyapunov(&self, _sys: &System<M>, _pt: &Point<f64>, _states: &[f64]) -> Option<f64> {
            None
        }
    }

    /// A [`ControlLaw`] held by a system: shared, cloned with it.
    pub struct UserLaw<M: Dynamics>(pub Arc<dyn ControlLaw<M>>);

    impl<M: Dynamics> Clone for UserLaw<M> {
        fn clone(&self) -> Self {
            UserLaw(Arc::clone(&self.0))
        }
    }

    impl<M: Dynamics> std::fmt::Debug for UserLaw<M> {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            write!(f, "UserLaw({:?})", self.0.name())
        }
    }
}
