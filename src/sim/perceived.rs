//! What each agent's controller reads when the links are not ideal (`[implementation]`'s
//! `delay`, `noise`, `packet_loss`): its *view*, an integrator vector in which its own
//! block is its state now and every other agent's block is what reached it.
//!
//! An agent's block is its plant states (every level), its estimates θ̂_j and a user law's
//! states of agent j. In agent i's view:
//! - with `delay = d`, every other agent's block is its state at t − d (before the run's
//!   start, its initial state), read from the run's own history ([`History`]); agent i's
//!   block and the region's signals are undelayed;
//! - with `noise = σ`, every agent's plant states, as measured at a sample instant, carry
//!   Gaussian noise of standard deviation σ per coordinate: one measurement per agent and
//!   sample, read by itself and sent to every other agent (estimates and a law's states
//!   are not measured and carry none);
//! - with `packet_loss = p`, at each sample instant agent i receives agent j's measured
//!   block with probability 1 − p, independently per ordered pair, and keeps the last one
//!   received otherwise (at the first instant every block is received).
//!
//! The controller is then evaluated once per agent at its view and agent i takes its own
//! u_i, θ̂̇_i and law-state derivative from it; without delay and loss every view is one
//! vector and one evaluation serves all. The draws are reproducible: the noise and loss of
//! sample k come from stream k of a seed made of `implementation.seed` and the bits of the
//! run's initial state, so every run of a campaign draws its own and a witness replays its
//! draws from the scenario and its initial state.

use crate::controller::custom::LawFailure;
use crate::model::Dynamics;
use crate::point::Point;
use crate::rng::SplitMix;
use crate::system::System;
use std::collections::VecDeque;

/// What the controller output at the last sample instant, held until the next.
#[derive(Debug, Clone)]
pub struct Held {
    /// u_i
    pub u: Vec<[f64; 2]>,
    /// Θ̂̇
    pub theta_hat_dot: Vec<f64>,
    /// a user law's state derivative
    pub states_dot: Vec<f64>,
}

/// The controller's outputs at the state (t, y).
pub fn hold<M: Dynamics>(sys: &System<M>, t: f64, y: &[f64]) -> Result<Held, LawFailure> {
    let l = sys.layout();
    let pt = Point::from_state(l, t, y);
    match &sys.custom {
        None => {
            let c = crate::controller::control(sys, &sys.structure(&pt.x), &pt);
            Ok(Held { u: c.u, theta_hat_dot: c.theta_hat_dot, states_dot: vec![] })
        }
        Some(law) => {
            let mut o = law.control(sys, &pt, &y[l.state_len()..])?;
            sys.implementation.saturate(&mut o.u);
            Ok(Held { u: o.u, theta_hat_dot: o.theta_hat_dot, states_dot: o.states_dot })
        }
    }
}

/// One accepted point of a run: the state and the derivative on each side of it (they
/// differ where the held input or a delay's breakpoint switches the field).
#[derive(Debug, Clone)]
struct Knot {
    t: f64,
    y: Vec<f64>,
    left: Vec<f64>,
    right: Vec<f64>,
}

/// The run's past, as far back as a delay reads it: the accepted points with their
/// derivatives, interpolated by the cubic Hermite polynomial of each step (error O(h⁴) in
/// the step h, the dense output of the method of steps).
#[derive(Debug, Clone)]
pub struct History {
    t0: f64,
    y0: Vec<f64>,
    keep: f64,
    knots: VecDeque<Knot>,
}

impl History {
    /// The history of a run starting at (t0, y0) with derivative f0, kept `keep` s back.
    pub fn new(t0: f64, y0: &[f64], f0: &[f64], keep: f64) -> Self {
        let knot = Knot { t: t0, y: y0.to_vec(), left: f0.to_vec(), right: f0.to_vec() };
        History { t0, y0: y0.to_vec(), keep, knots: VecDeque::from([knot]) }
    }
    /// The latest point's derivative to its right: where a segment starts with a new field.
    pub fn restart(&mut self, f: &[f64]) {
        if let Some(k) = self.knots.back_mut() {
            k.right.copy_from_slice(f);
        }
    }
    /// An accepted step's end (t, y) with the derivative f there.
    pub fn push(&mut self, t: f64, y: &[f64], f: &[f64]) {
        if self.knots.back().is_some_and(|k| t <= k.t) {
            return;
        }
        self.knots.push_back(Knot { t, y: y.to_vec(), left: f.to_vec(), right: f.to_vec() });
        while self.knots.len() > 2 && self.knots[1].t < t - self.keep {
            self.knots.pop_front();
        }
    }
    /// The state at time τ (the initial state before the start; the latest point past it).
    pub fn at(&self, tau: f64, out: &mut [f64]) {
        if tau <= self.t0 {
            out.copy_from_slice(&self.y0);
            return;
        }
        let last = self.knots.back().expect("a history has its start");
        if tau >= last.t {
            out.copy_from_slice(&last.y);
            return;
        }
        let b = self.knots.partition_point(|k| k.t <= tau).max(1);
        let (ka, kb) = (&self.knots[b - 1], &self.knots[b]);
        let h = kb.t - ka.t;
        let s = ((tau - ka.t) / h).clamp(0.0, 1.0);
        let (s2, s3) = (s * s, s * s * s);
        let (h00, h10, h01, h11) = (2.0 * s3 - 3.0 * s2 + 1.0, s3 - 2.0 * s2 + s, 3.0 * s2 - 2.0 * s3, s3 - s2);
        for (c, o) in out.iter_mut().enumerate() {
            *o = h00 * ka.y[c] + h10 * h * ka.right[c] + h01 * kb.y[c] + h11 * h * kb.left[c];
        }
    }
}

/// Where agent j's block sits in an integrator vector.
#[derive(Debug, Clone, Copy)]
struct Blocks {
    n: usize,
    plant: usize,
    p: usize,
    base: usize,
    s: usize,
}

impl Blocks {
    fn copy(&self, dst: &mut [f64], src: &[f64], j: usize) {
        let r = j * self.plant..(j + 1) * self.plant;
        dst[r.clone()].copy_from_slice(&src[r]);
        let th = self.n * self.plant + j * self.p;
        dst[th..th + self.p].copy_from_slice(&src[th..th + self.p]);
        let ls = self.base + j * self.s;
        dst[ls..ls + self.s].copy_from_slice(&src[ls..ls + self.s]);
    }
}

/// The links of one run: its history (with a delay), the blocks last received (with loss)
/// and the seed of its draws.
#[derive(Debug, Clone)]
pub struct Perception {
    delay: Option<f64>,
    noise: Option<f64>,
    loss: Option<f64>,
    seed: u64,
    blocks: Blocks,
    /// the run's past (with a delay)
    pub history: Option<History>,
    /// per ordered pair (i, j), i's last received copy of agent j's vector (with loss)
    received: Vec<Vec<f64>>,
    sample: u64,
}

impl Perception {
    /// The links of a run from (t0, y0).
    pub fn new<M: Dynamics>(sys: &System<M>, t0: f64, y0: &[f64]) -> Self {
        let imp = &sys.implementation;
        let l = sys.layout();
        let base = l.state_len();
        let blocks = Blocks { n: sys.n, plant: 2 * l.m, p: l.p, base, s: (y0.len() - base) / sys.n.max(1) };
        let mut seed = SplitMix(imp.seed ^ t0.to_bits()).next_u64();
        for v in y0 {
            seed = SplitMix(seed ^ v.to_bits()).next_u64();
        }
        Perception {
            delay: imp.delay,
            noise: imp.noise,
            loss: imp.packet_loss,
            seed,
            blocks,
            // the first point's derivative to the right is set where the first segment
            // starts (`History::restart`); the one to its left is never read
            history: imp.delay.map(|d| History::new(t0, y0, &vec![0.0; y0.len()], d)),
            received: Vec::new(),
            sample: 0,
        }
    }

    /// Whether every agent reads the same vector (no delay, no loss).
    fn shared(&self) -> bool {
        self.delay.is_none() && self.loss.is_none()
    }

    /// The vector every agent's measurements come from at t: the state now, or with a
    /// delay the state at t − d for the other agents (`own` is then read from `y`).
    fn source(&self, t: f64, y: &[f64]) -> Vec<f64> {
        match (&self.history, self.delay) {
            (Some(h), Some(d)) => {
                let mut past = vec![0.0; y.len()];
                h.at(t - d, &mut past);
                past
            }
            _ => y.to_vec(),
        }
    }

    /// The controller's outputs at a sample instant (t, y): noise and loss drawn for this
    /// sample, each agent's outputs from its view.
    pub fn sample<M: Dynamics>(&mut self, sys: &System<M>, t: f64, y: &[f64]) -> Result<Held, LawFailure> {
        let k = self.sample;
        self.sample += 1;
        if self.noise.is_none() && self.shared() {
            // ideal links: every agent reads the state itself
            return hold(sys, t, y);
        }
        let b = self.blocks;
        let mut others = self.source(t, y);
        let mut own = y.to_vec();
        if let Some(sigma) = self.noise {
            let mut rng = SplitMix::stream(self.seed, 2 * k);
            for j in 0..b.n {
                for c in j * b.plant..(j + 1) * b.plant {
                    let e = sigma * gaussian(&mut rng);
                    own[c] += e;
                    if self.delay.is_none() {
                        others[c] = own[c];
                    } else {
                        others[c] += e;
                    }
                }
            }
        }
        if self.shared() {
            return hold(sys, t, &own);
        }
        if let Some(p) = self.loss {
            let mut rng = SplitMix::stream(self.seed, 2 * k + 1);
            if self.received.is_empty() {
                self.received = vec![others.clone(); b.n];
            } else {
                for i in 0..b.n {
                    for j in 0..b.n {
                        if j != i && rng.uniform() >= p {
                            b.copy(&mut self.received[i], &others, j);
                        }
                    }
                }
            }
            let views = &self.received;
            return self.combine(sys, t, &own, |i| views[i].clone());
        }
        self.combine(sys, t, &own, |_| others.clone())
    }

    /// The controller's outputs in a continuous loop with a delay, at (t, y).
    pub fn field<M: Dynamics>(&self, sys: &System<M>, t: f64, y: &[f64]) -> Result<Held, LawFailure> {
        let others = self.source(t, y);
        self.combine(sys, t, y, |_| others.clone())
    }

    /// Agent i's outputs from its view: `others(i)` with i's own block from `own`.
    fn combine<M: Dynamics>(
        &self,
        sys: &System<M>,
        t: f64,
        own: &[f64],
        others: impl Fn(usize) -> Vec<f64>,
    ) -> Result<Held, LawFailure> {
        let b = self.blocks;
        let l = sys.layout();
        let mut out =
            Held { u: vec![[0.0; 2]; b.n], theta_hat_dot: vec![0.0; b.n * b.p], states_dot: vec![0.0; b.n * b.s] };
        for i in 0..b.n {
            let mut view = others(i);
            b.copy(&mut view, own, i);
            let h = hold(sys, t, &view)?;
            out.u[i] = h.u[i];
            let r = l.theta_range(i);
            out.theta_hat_dot[r.clone()].copy_from_slice(&h.theta_hat_dot[r]);
            let r = i * b.s..(i + 1) * b.s;
            out.states_dot[r.clone()].copy_from_slice(&h.states_dot[r]);
        }
        Ok(out)
    }
}

/// A standard normal draw (Box–Muller, one of the pair).
pub fn gaussian(rng: &mut SplitMix) -> f64 {
    let u1 = 1.0 - rng.uniform();
    let u2 = rng.uniform();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}
