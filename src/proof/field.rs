//! U, its gradient g and its Hessian over a box of positions, in interval arithmetic
//! (proofs/interval-arithmetic.md §2). The closed forms are those of `crate::potential`,
//! written once more over [`Interval`]: for a pair at q̃ = p_i − p_j, d² = |q̃|², with each
//! unordered pair counted twice as in U,
//!
//! - collision, s = ln(r²/d²), a = −2/d²: ∇ = C φ'(s) a q̃, ∇² = C [φ'(s) a I + (φ''(s) + φ'(s)) a² q̃q̃ᵀ];
//! - barrier, b = 1/(R² − d²): ∇ = 2C' b q̃, ∇² = C' [2b I + 4b² q̃q̃ᵀ];
//! - target, f = |p_i|² − r_0²: ∇ = C φ'(f) p_i, ∇² = C [φ'(f) I + 2φ''(f) p_i p_iᵀ].
//!
//! A term whose switching variable (f, or s) can be on both sides of 0 in the box is the
//! hull of its formula and 0. With the smooth shapes (φ'' continuous, φ'(0) = φ''(0) = 0 for
//! m ≥ 2) that is an enclosure of a C² function; with the paper's shape (φ'' jumps from 2 to 0)
//! U is not C² there, and the evaluation names the term instead ([`Obstacle::NotTwiceDifferentiable`]).

use crate::potential::{Potentials, Shape};
use crate::scalar::Interval;

/// A square matrix of intervals, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct IMatrix {
    /// rows (= columns)
    pub n: usize,
    /// entries, row-major
    pub a: Vec<Interval>,
}

impl IMatrix {
    /// The n × n zero matrix.
    pub fn zeros(n: usize) -> IMatrix {
        IMatrix { n, a: vec![Interval::ZERO; n * n] }
    }
    /// Entry (i, j).
    #[inline]
    pub fn at(&self, i: usize, j: usize) -> Interval {
        self.a[i * self.n + j]
    }
    #[inline]
    pub(super) fn add_to(&mut self, i: usize, j: usize, v: Interval) {
        let k = i * self.n + j;
        self.a[k] += v;
    }
    /// The matrix with the rows and columns in `keep`, in that order.
    pub fn select(&self, keep: &[usize]) -> IMatrix {
        let n = keep.len();
        let mut a = Vec::with_capacity(n * n);
        for &i in keep {
            for &j in keep {
                a.push(self.at(i, j));
            }
        }
        IMatrix { n, a }
    }
    /// The midpoints, as a dense f64 matrix.
    pub fn mid(&self) -> nalgebra::DMatrix<f64> {
        nalgebra::DMatrix::from_fn(self.n, self.n, |i, j| self.at(i, j).mid())
    }
    /// The largest width of an entry.
    pub fn max_width(&self) -> f64 {
        self.a.iter().map(|x| x.width()).fold(0.0, f64::max)
    }
}

/// Why U's derivatives have no enclosure over a box (the proof then fails, naming it).
#[derive(Debug, Clone, PartialEq)]
pub enum Obstacle {
    /// a neighbour pair can reach R, where the barrier potential is undefined
    BarrierDomain(usize, usize),
    /// a collision pair can coincide, where the collision potential is undefined
    Coincident(usize, usize),
    /// the paper's shape and a switching surface inside the box: U is not C² there
    NotTwiceDifferentiable(String),
    /// an enclosure is not finite
    NotFinite,
}

impl std::fmt::Display for Obstacle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Obstacle::BarrierDomain(i, j) => write!(f, "agents {} and {} can reach R in the box", i + 1, j + 1),
            Obstacle::Coincident(i, j) => write!(f, "agents {} and {} can coincide in the box", i + 1, j + 1),
            Obstacle::NotTwiceDifferentiable(w) => {
                write!(f, "{w} crosses its switching surface in the box, where the paper's potentials are not C²")
            }
            Obstacle::NotFinite => write!(f, "an enclosure is not finite"),
        }
    }
}

/// U's terms as a function of the positions relative to q_0: the potentials, the graph G
/// (barrier pairs, i < j) and the pairs that may carry a collision potential.
#[derive(Debug, Clone)]
pub struct Landscape<'a> {
    /// the potentials
    pub pot: &'a Potentials,
    /// number of agents
    pub n: usize,
    /// pairs of G, i < j
    pub graph: Vec<(usize, usize)>,
    /// pairs that carry a collision potential when closer than r, i < j
    pub collision: Vec<(usize, usize)>,
}

/// (φ'(s), φ''(s)) over s ∩ [0, ∞).
pub fn phi_derivatives(shape: Shape, s: Interval) -> (Interval, Interval) {
    let s = Interval::new(s.lo.max(0.0), s.hi.max(0.0));
    match shape {
        Shape::Paper => (s * 2.0, Interval::point(2.0)),
        Shape::Smooth { m } => {
            // t = s/(1+s); φ' = tᵐ (2s + m + 1); φ'' = t^{m−1} [m (2s + m + 1)/(1+s)² + 2t]
            let one_s = s + 1.0;
            let t = s / one_s;
            let mf = m as f64;
            let lin = s * 2.0 + (mf + 1.0);
            let d1 = t.powi(m as u32) * lin;
            let d2 = t.powi(m as u32 - 1) * (lin * mf / one_s.sqr() + t * 2.0);
            // s ≥ 0 and t ∈ [0, 1): both are ≥ 0 (clip what the enclosure adds below)
            (Interval::new(d1.lo.max(0.0), d1.hi), Interval::new(d2.lo.max(0.0), d2.hi))
        }
    }
}

/// φ‴(s) over s ∩ [0, ∞) (0 for the paper's s², whose φ‴ is 0 for s > 0): for the smooth
/// shape, with u = 1 + s and t = s/u, φ″ = t^{m−1} A with A = m(2s + m + 1)/u² + 2t, so
/// φ‴ = (m − 1) t^{m−2} A/u² + t^{m−1} A′, A′ = (2m + 2)/u² − 2m(2s + m + 1)/u³.
pub fn phi_third(shape: Shape, s: Interval) -> Interval {
    let s = Interval::new(s.lo.max(0.0), s.hi.max(0.0));
    match shape {
        Shape::Paper => Interval::ZERO,
        Shape::Smooth { m } => {
            let mf = m as f64;
            let u = s + 1.0;
            let t = s / u;
            let lin = s * 2.0 + (mf + 1.0);
            let a = lin * mf / u.sqr() + t * 2.0;
            let da = Interval::point(2.0 * mf + 2.0) / u.sqr() - lin * (2.0 * mf) / (u.sqr() * u);
            let first = if m >= 2 { t.powi(m as u32 - 2) * a * (mf - 1.0) / u.sqr() } else { Interval::ZERO };
            first + t.powi(m as u32 - 1) * da
        }
    }
}

/// ∇ and ∇² of one term in its 2-vector argument v: c·(α v, β I + γ v vᵀ) for the
/// scalars (α, β, γ) the term gives.
struct Term {
    grad: [Interval; 2],
    hess: [[Interval; 2]; 2],
}

fn term(v: [Interval; 2], alpha: Interval, beta: Interval, gamma: Interval) -> Term {
    let g = [alpha * v[0], alpha * v[1]];
    let off = gamma * v[0] * v[1];
    Term { grad: g, hess: [[beta + gamma * v[0].sqr(), off], [off, beta + gamma * v[1].sqr()]] }
}

fn hull0(t: Term) -> Term {
    let z = |x: Interval| x.hull(Interval::ZERO);
    Term {
        grad: [z(t.grad[0]), z(t.grad[1])],
        hess: [[z(t.hess[0][0]), z(t.hess[0][1])], [z(t.hess[1][0]), z(t.hess[1][1])]],
    }
}

impl<'a> Landscape<'a> {
    fn target(&self, i: usize, p: [Interval; 2]) -> Result<Option<Term>, Obstacle> {
        let pot = self.pot;
        let f = p[0].sqr() + p[1].sqr() - Interval::point(pot.r0).sqr();
        if f.hi <= 0.0 {
            return Ok(None);
        }
        let c = Interval::point(pot.c_target.of(i)[0]);
        let (d1, d2) = phi_derivatives(pot.shape, f);
        let t = term(p, c * d1, c * d1, c * d2 * 2.0);
        if f.lo <= 0.0 {
            if pot.shape == Shape::Paper {
                return Err(Obstacle::NotTwiceDifferentiable(format!("agent {}'s target potential", i + 1)));
            }
            return Ok(Some(hull0(t)));
        }
        Ok(Some(t))
    }

    fn collision(&self, i: usize, j: usize, q: [Interval; 2]) -> Result<Option<Term>, Obstacle> {
        let pot = self.pot;
        let d2 = q[0].sqr() + q[1].sqr();
        let r2 = Interval::point(pot.r).sqr();
        if d2.lo >= r2.hi {
            return Ok(None);
        }
        if d2.lo <= 0.0 {
            return Err(Obstacle::Coincident(i, j));
        }
        let s = (r2 / d2).ln();
        let c = Interval::point(pot.c_collision.of(i, j));
        let (d1, dd) = phi_derivatives(pot.shape, s);
        let a = Interval::point(-2.0) / d2;
        let t = term(q, c * d1 * a, c * d1 * a, c * (dd + d1) * a.sqr());
        if s.lo <= 0.0 {
            if pot.shape == Shape::Paper {
                return Err(Obstacle::NotTwiceDifferentiable(format!(
                    "the collision potential of agents {} and {}",
                    i + 1,
                    j + 1
                )));
            }
            return Ok(Some(hull0(t)));
        }
        Ok(Some(t))
    }

    fn barrier(&self, i: usize, j: usize, q: [Interval; 2]) -> Result<Term, Obstacle> {
        let pot = self.pot;
        let d2 = q[0].sqr() + q[1].sqr();
        let big = Interval::point(pot.big_r).sqr();
        if d2.hi >= big.lo {
            return Err(Obstacle::BarrierDomain(i, j));
        }
        let c = Interval::point(pot.c_barrier.of(i, j));
        let b = Interval::ONE / (big - d2);
        Ok(term(q, c * b * 2.0, c * b * 2.0, c * b.sqr() * 4.0))
    }

    /// The Hessian (in its own 2-vector argument) of one term of U over the box `arg` of
    /// that argument: p_i for agent i's target term (`j = None`), q̃_ij = p_i − p_j for the
    /// pair (i, j)'s collision (`barrier = false`) or barrier term. `None` where the term
    /// vanishes on the whole box.
    pub fn term_hessian(
        &self,
        i: usize,
        j: Option<usize>,
        barrier: bool,
        arg: [Interval; 2],
    ) -> Result<Option<[[Interval; 2]; 2]>, Obstacle> {
        let t = match (j, barrier) {
            (None, _) => self.target(i, arg)?,
            (Some(j), false) => self.collision(i, j, arg)?,
            (Some(j), true) => Some(self.barrier(i, j, arg)?),
        };
        Ok(t.map(|t| t.hess))
    }

    /// Every term of U is F(x) of the squared length x of its argument (x = |p_i|² for a
    /// target term, |q̃_ij|² for a pair's). Enclosures over `x` of F″, and of F‴ when F″ is
    /// Lipschitz on `x` (sup |F‴| is then its constant), for proofs/interval-arithmetic.md
    /// §4's basin; the same constants as the Hessians above (∇²U_t = 2F′I + 4F″vvᵀ):
    ///
    /// - target, F = (C/2) φ(x − r_0²): F″ = (C/2) φ″, F‴ = (C/2) φ‴ at x − r_0²;
    /// - collision, F = C φ(s), s = ln(r²/x): F″ = C (φ″ + φ′)/x², F‴ = −C (φ‴ + 3φ″ + 2φ′)/x³;
    /// - barrier, F = −C′ ln(R² − x): F″ = C′/(R² − x)², F‴ = 2C′/(R² − x)³.
    ///
    /// Each is 0 where the switching variable is below 0, the hull with 0 where it can be on
    /// both sides: F′ is Lipschitz for every shape, which is all the integral form of
    /// Taylor's remainder asks of F″; F‴ is `None` there when φ″ jumps at 0 (the paper's
    /// shape, the smooth one with m = 1).
    pub fn term_curvatures(
        &self,
        i: usize,
        j: Option<usize>,
        barrier: bool,
        x: Interval,
    ) -> Result<(Interval, Option<Interval>), Obstacle> {
        let pot = self.pot;
        let jumps = matches!(pot.shape, Shape::Paper | Shape::Smooth { m: 1 });
        let with_zero = |(v2, v3): (Interval, Interval), switch: Interval| {
            if switch.hi <= 0.0 {
                (Interval::ZERO, Some(Interval::ZERO))
            } else if switch.lo <= 0.0 {
                (v2.hull(Interval::ZERO), (!jumps).then(|| v3.hull(Interval::ZERO)))
            } else {
                (v2, Some(v3))
            }
        };
        let (v2, v3) = match (j, barrier) {
            (None, _) => {
                let f = x - Interval::point(pot.r0).sqr();
                let (_, d2) = phi_derivatives(pot.shape, f);
                let half = Interval::point(pot.c_target.of(i)[0]) * 0.5;
                with_zero((half * d2, half * phi_third(pot.shape, f)), f)
            }
            (Some(j), false) => {
                if x.lo <= 0.0 {
                    return Err(Obstacle::Coincident(i, j));
                }
                let s = (Interval::point(pot.r).sqr() / x).ln();
                let (d1, d2) = phi_derivatives(pot.shape, s);
                let d3 = phi_third(pot.shape, s);
                let c = Interval::point(pot.c_collision.of(i, j));
                let x2 = x.sqr();
                with_zero((c * (d2 + d1) / x2, -(c * (d3 + d2 * 3.0 + d1 * 2.0) / (x2 * x))), s)
            }
            (Some(j), true) => {
                let gap = Interval::point(pot.big_r).sqr() - x;
                if gap.lo <= 0.0 {
                    return Err(Obstacle::BarrierDomain(i, j));
                }
                let c = Interval::point(pot.c_barrier.of(i, j));
                (c / gap.sqr(), Some(c * 2.0 / (gap.sqr() * gap)))
            }
        };
        if v2.is_finite() && v3.is_none_or(|v| v.is_finite()) {
            Ok((v2, v3))
        } else {
            Err(Obstacle::NotFinite)
        }
    }

    /// Every term of U over the box `p` (positions relative to q_0), with the agents it acts on.
    fn terms(&self, p: &[[Interval; 2]]) -> Result<Vec<(usize, Option<usize>, Term)>, Obstacle> {
        let mut out = Vec::new();
        for (i, pi) in p.iter().enumerate() {
            if let Some(t) = self.target(i, *pi)? {
                out.push((i, None, t));
            }
        }
        let diff = |i: usize, j: usize| [p[i][0] - p[j][0], p[i][1] - p[j][1]];
        for &(i, j) in &self.collision {
            if let Some(t) = self.collision(i, j, diff(i, j))? {
                out.push((i, Some(j), t));
            }
        }
        for &(i, j) in &self.graph {
            out.push((i, Some(j), self.barrier(i, j, diff(i, j))?));
        }
        Ok(out)
    }

    /// An enclosure of g = ∇U over the box (2N entries, agent-major).
    pub fn gradient(&self, p: &[[Interval; 2]]) -> Result<Vec<Interval>, Obstacle> {
        let mut g = vec![Interval::ZERO; 2 * self.n];
        for (i, j, t) in self.terms(p)? {
            for c in 0..2 {
                g[2 * i + c] += t.grad[c];
                if let Some(j) = j {
                    g[2 * j + c] -= t.grad[c];
                }
            }
        }
        if g.iter().all(Interval::is_finite) {
            Ok(g)
        } else {
            Err(Obstacle::NotFinite)
        }
    }

    /// An enclosure of the Hessian of U over the box (2N × 2N).
    pub fn hessian(&self, p: &[[Interval; 2]]) -> Result<IMatrix, Obstacle> {
        let mut h = IMatrix::zeros(2 * self.n);
        for (i, j, t) in self.terms(p)? {
            for a in 0..2 {
                for b in 0..2 {
                    let k = t.hess[a][b];
                    h.add_to(2 * i + a, 2 * i + b, k);
                    if let Some(j) = j {
                        h.add_to(2 * j + a, 2 * j + b, k);
                        h.add_to(2 * i + a, 2 * j + b, -k);
                        h.add_to(2 * j + a, 2 * i + b, -k);
                    }
                }
            }
        }
        if h.a.iter().all(Interval::is_finite) {
            Ok(h)
        } else {
            Err(Obstacle::NotFinite)
        }
    }

    /// Whether agent i's terms, other than its pair with `partner`, vanish on the whole box
    /// (its target potential and every collision potential but that pair's), so that U
    /// does not change when i swings about `partner`.
    pub fn bound_only_to(&self, p: &[[Interval; 2]], i: usize, partner: usize) -> bool {
        let pot = self.pot;
        let f = p[i][0].sqr() + p[i][1].sqr() - Interval::point(pot.r0).sqr();
        if f.hi > 0.0 {
            return false;
        }
        let r2 = Interval::point(pot.r).sqr();
        let far = |j: usize| {
            let d2 = (p[i][0] - p[j][0]).sqr() + (p[i][1] - p[j][1]).sqr();
            d2.lo >= r2.hi
        };
        let others_collision =
            self.collision.iter().filter(|&&(a, b)| (a == i || b == i) && a != partner && b != partner);
        let no_collision = others_collision.clone().all(|&(a, b)| far(if a == i { b } else { a }));
        let graph_ok =
            self.graph.iter().filter(|&&(a, b)| a == i || b == i).all(|&(a, b)| a == partner || b == partner);
        no_collision && graph_ok
    }
}
