//! One validated step of the tube (proofs/validated-integration.md): an a-priori
//! enclosure over the step, the centre's solution by a second-order Taylor polynomial with a
//! third-order Lagrange remainder, the rest of the set by the mean-value form with the
//! variational equation's enclosure, and Lohner's QR basis against the wrapping effect.

use super::flow::Field;
use super::matrix;
use crate::proof::field::IMatrix;
use crate::scalar::Interval;
use nalgebra::DMatrix;

/// A set of states at time t in Lohner's form: {centre + basis·r : r ∈ coeffs}, and a box
/// holding it.
#[derive(Debug, Clone, PartialEq)]
pub struct Set {
    /// the time (exact)
    pub t: f64,
    /// a point of the set's span, near its middle
    pub centre: Vec<f64>,
    /// the basis (float entries, exact reals)
    pub basis: DMatrix<f64>,
    /// the coefficients' box
    pub coeffs: Vec<Interval>,
    /// a box holding the set
    pub hull: Vec<Interval>,
}

impl Set {
    /// The box of states within `radius` of `centre` in every coordinate at time t.
    pub fn from_box(t: f64, centre: &[f64], radius: f64) -> Set {
        let n = centre.len();
        // radius 0 is the one state, exactly
        let around = |c: f64| if radius == 0.0 { Interval::point(c) } else { Interval::around(c, radius) };
        Set {
            t,
            centre: centre.to_vec(),
            basis: DMatrix::identity(n, n),
            coeffs: vec![around(0.0); n],
            hull: centre.iter().map(|&c| around(c)).collect(),
        }
    }
}

/// The outcome of a step: the set at its end and the box over the whole step.
#[derive(Debug, Clone)]
pub struct Advanced {
    /// the set at t + h
    pub set: Set,
    /// a box holding every state of every trajectory from the set over [t, t + h]
    pub segment: Vec<Interval>,
    /// the largest width of the centre's Taylor remainder (what the step size controls)
    pub remainder: f64,
}

/// Why a step of this size could not be validated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Failure {
    /// the field has no finite enclosure on the box
    Field,
    /// the Jacobian (or a higher derivative) has no finite enclosure on the step's box
    Derivative,
    /// no a-priori enclosure was verified at this step size
    APriori,
    /// the new basis could not be inverted rigorously
    Basis,
}

impl Failure {
    /// What it means, in words.
    pub fn describe(&self) -> &'static str {
        match self {
            Failure::Field => {
                "the field has no finite enclosure on the box: it reaches outside the potentials' domain (a neighbour pair at R, a collision pair at distance 0) or an enclosure overflowed"
            }
            Failure::Derivative => {
                "a derivative of the field has no finite enclosure on the step's box: the field is not differentiable there for every state in it (a distance crossing r or an agent crossing the region's boundary, where the potentials are C^k and the controller uses their k-th derivatives), or an enclosure overflowed"
            }
            Failure::APriori => "no a-priori enclosure was verified at the smallest step: the enclosure grows faster than such a step can follow",
            Failure::Basis => "the new basis could not be inverted rigorously",
        }
    }
}

fn finite(v: &[Interval]) -> bool {
    v.iter().all(Interval::is_finite)
}

/// b widened by half its width and a relative hair.
fn inflate(b: Interval) -> Interval {
    let d = 0.5 * b.width() + 1e-13 * b.mag() + 1e-300;
    Interval::new(b.lo - d, b.hi + d) + Interval::new(-f64::MIN_POSITIVE, f64::MIN_POSITIVE)
}

/// The next candidate box when `next` should lie in `g`: the components it leaves are
/// widened to hold it with room, the others kept.
fn widen(g: &[Interval], next: &[Interval]) -> Vec<Interval> {
    g.iter().zip(next).map(|(&p, &q)| if p.lo <= q.lo && q.hi <= p.hi { p } else { inflate(p.hull(q)) }).collect()
}

/// The centred form of f over T × b: f(T, c) + J·(b − c), c the midpoint of b, valid for
/// every b inside the box J encloses the Jacobian over (mean-value theorem along the
/// segment from c, which stays in the convex b).
fn centred<F: Field>(f: &F, tt: Interval, b: &[Interval], jm: &IMatrix) -> Vec<Interval> {
    let c: Vec<Interval> = b.iter().map(|x| Interval::point(x.mid())).collect();
    let fc = f.value(tt, &c);
    let d: Vec<Interval> = b.iter().zip(&c).map(|(&x, &m)| x - m).collect();
    matrix::apply(jm, &d).iter().zip(&fc).map(|(&a, &b)| a + b).collect()
}

/// The Picard map x + [0, h]·F(b) with the centred form F: a box holding every solution
/// from x over T whenever b does.
fn picard<F: Field>(f: &F, tt: Interval, x: &[Interval], b: &[Interval], jm: &IMatrix, h: Interval) -> Vec<Interval> {
    let hs = Interval::new(0.0, h.hi);
    centred(f, tt, b, jm).iter().zip(x).map(|(&fi, &xi)| xi + hs * fi).collect()
}

/// An a-priori box over T: a box B (with the Jacobian's enclosure J over it) such that
/// every solution from x stays in B over T. Verified by x + [0, h]·F(B) ⊆ B, F the
/// centred form of f over B (Picard–Lindelöf: the Picard operator then maps the continuous
/// functions into B to themselves), then tightened by the same map, which keeps holding the
/// solutions.
pub fn a_priori<F: Field>(
    f: &F,
    tt: Interval,
    x: &[Interval],
    h: Interval,
) -> Result<(Vec<Interval>, IMatrix), Failure> {
    let n = x.len();
    let hs = Interval::new(0.0, h.hi);
    let xm: Vec<Interval> = x.iter().map(|v| Interval::point(v.mid())).collect();
    let f0 = f.value(tt, &xm);
    if !finite(&f0) {
        return Err(Failure::Field);
    }
    let mut guess: Vec<Interval> = x.iter().zip(&f0).map(|(&xi, &fi)| inflate(xi + hs * fi)).collect();
    // a candidate from the natural extension, cheap (one evaluation each), so that the
    // chain of integrators' coordinates reach their size before the Jacobian is taken
    for _ in 0..4 {
        let fb = f.value(tt, &guess);
        if !finite(&fb) {
            break;
        }
        let next: Vec<Interval> = x.iter().zip(&fb).map(|(&xi, &fi)| xi + hs * fi).collect();
        guess = widen(&guess, &next);
    }
    for _ in 0..4 {
        if !finite(&f.value(tt, &guess)) {
            return Err(Failure::Field);
        }
        let jm = IMatrix { n, a: f.jacobian(tt, &guess) };
        if !finite(&jm.a) {
            return Err(Failure::Derivative);
        }
        let next = picard(f, tt, x, &guess, &jm, h);
        if matrix::within(&next, &guess) {
            let mut b = next;
            for _ in 0..2 {
                let again = picard(f, tt, x, &b, &jm, h);
                b = b.iter().zip(&again).map(|(&p, &q)| p.intersect(q).unwrap_or(p)).collect();
            }
            return Ok((b, jm));
        }
        guess = widen(&guess, &next);
    }
    Err(Failure::APriori)
}

/// An enclosure V of Dφ_s (the flow's derivative) for s ∈ [0, h] over the step's box,
/// J the Jacobian's enclosure there: by Grönwall's inequality ‖Dφ_s − I‖∞ ≤ e^{hL} − 1 with
/// L ≥ ‖J‖∞, so V₀ = I + [−β, β] entrywise holds it for any h; every image under
/// V ↦ I + [0, h]·J·V of an enclosure is one too (the variational equation's Picard map),
/// and three are intersected in.
fn variational(jm: &IMatrix, h: Interval) -> Result<IMatrix, Failure> {
    let n = jm.n;
    let hs = Interval::new(0.0, h.hi);
    let id = matrix::identity(n);
    let lip =
        (0..n).map(|i| (0..n).map(|j| Interval::point(jm.a[i * n + j].mag())).sum::<Interval>().hi).fold(0.0, f64::max);
    let beta = ((h * lip).exp() - 1.0).hi;
    if !beta.is_finite() {
        return Err(Failure::APriori);
    }
    let mut v = IMatrix { n, a: id.a.iter().map(|&e| e + Interval::new(-beta, beta)).collect() };
    for _ in 0..3 {
        let mut next = matrix::mul(jm, &v);
        for (k, e) in next.a.iter_mut().enumerate() {
            *e = id.a[k] + hs * *e;
        }
        for (p, q) in v.a.iter_mut().zip(&next.a) {
            *p = p.intersect(*q).unwrap_or(*p);
        }
    }
    Ok(v)
}

/// One step from the set `s` at its time t0 to the time t1 > t0 (both doubles, exact; the
/// step h = t1 − t0 enclosed).
pub fn step<F: Field>(f: &F, s: &Set, t1: f64) -> Result<Advanced, Failure> {
    let n = f.dim();
    let t0 = s.t;
    if !(t1 > t0 && t1.is_finite()) {
        return Err(Failure::APriori);
    }
    let tt = Interval::new(t0, t1);
    let hi = Interval::point(t1) - Interval::point(t0);
    // 1. every trajectory from the set stays in `segment` over [t0, t1]; `jm` encloses
    //    the Jacobian there
    let (segment, jm) = a_priori(f, tt, &s.hull, hi)?;
    // 2. the centre's solution: y + h f + h²/2 f⁽²⁾ at (t0, centre) plus h³/6 f⁽³⁾ over
    //    the centre's own a-priori box, f⁽²⁾ = Df·(1, f), f⁽³⁾ = D²f[v, v] + Df·(0, f⁽²⁾);
    //    the centre lies in the set's box, so `segment` holds its trajectory, and so does
    //    every image of it under the centre's Picard map
    let xc: Vec<Interval> = s.centre.iter().map(|&c| Interval::point(c)).collect();
    let mut bc = segment.clone();
    for _ in 0..3 {
        let again = picard(f, tt, &xc, &bc, &jm, hi);
        bc = bc.iter().zip(&again).map(|(&p, &q)| p.intersect(q).unwrap_or(p)).collect();
    }
    let t0i = Interval::point(t0);
    let (f0, f2) = f.along(t0i, &xc, Interval::ONE, &f.value(t0i, &xc));
    let fb = f.value(tt, &bc);
    let [_, f2b, d2] = f.along2(tt, &bc, Interval::ONE, &fb);
    let (_, df2) = f.along(tt, &bc, Interval::ZERO, &f2b);
    let h2 = hi * hi * 0.5;
    let h3 = hi * hi * hi / 6.0;
    let rem: Vec<Interval> = d2.iter().zip(&df2).map(|(&a, &b)| h3 * (a + b)).collect();
    if !(finite(&f0) && finite(&f2) && finite(&rem)) {
        return Err(Failure::Derivative);
    }
    let p: Vec<Interval> = (0..n).map(|i| xc[i] + hi * f0[i] + h2 * f2[i] + rem[i]).collect();
    let remainder = rem.iter().map(|r| r.width()).fold(0.0, f64::max);
    // 3. the rest of the set: φ_h(x) − φ_h(centre) ∈ Dφ_h·(x − centre), with
    //    Dφ_h ∈ I + h·J·V, J over a box holding `segment`
    let v = variational(&jm, hi)?;
    let mut dphi = matrix::mul(&jm, &v);
    for (k, e) in dphi.a.iter_mut().enumerate() {
        *e = hi * *e + if k % (n + 1) == 0 { Interval::ONE } else { Interval::ZERO };
    }
    let m = matrix::mul_float(&dphi, &s.basis);
    // 4. the new set in Lohner's form
    let moved = matrix::apply(&m, &s.coeffs);
    let image: Vec<Interval> = p.iter().zip(&moved).map(|(&a, &b)| a + b).collect();
    let centre: Vec<f64> = p.iter().map(Interval::mid).collect();
    let widths: Vec<f64> = s.coeffs.iter().map(Interval::width).collect();
    let basis = matrix::basis(&m.mid(), &widths);
    let inv = matrix::inverse(&basis).ok_or(Failure::Basis)?;
    let offset: Vec<Interval> = p.iter().zip(&centre).map(|(&a, &c)| a - c).collect();
    let cm = matrix::mul(&inv, &m);
    let coeffs: Vec<Interval> =
        matrix::apply(&cm, &s.coeffs).iter().zip(matrix::apply(&inv, &offset)).map(|(&a, b)| a + b).collect();
    let spanned = matrix::apply_float(&basis, &coeffs);
    let hull: Vec<Interval> = (0..n)
        .map(|i| {
            let other = spanned[i] + centre[i];
            image[i].intersect(other).unwrap_or(image[i])
        })
        .collect();
    if !(finite(&hull) && finite(&coeffs)) {
        return Err(Failure::Derivative);
    }
    Ok(Advanced { set: Set { t: t1, centre, basis, coeffs, hull }, segment, remainder })
}
