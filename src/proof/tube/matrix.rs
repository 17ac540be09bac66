//! Dense interval linear algebra for the validated step: products of interval and float
//! matrices, a rigorous enclosure of a float matrix's inverse, and Lohner's choice of a
//! new basis (QR of the propagated one, columns ordered by the size of what they carry).

use crate::proof::field::IMatrix;
use crate::scalar::Interval;
use nalgebra::DMatrix;

/// The n × n identity.
pub fn identity(n: usize) -> IMatrix {
    let mut m = IMatrix::zeros(n);
    for i in 0..n {
        m.a[i * n + i] = Interval::ONE;
    }
    m
}

/// A · B, B given entry by entry (`b(k, j)`, an interval or an exact float).
fn product<T: Copy>(a: &IMatrix, b: impl Fn(usize, usize) -> T) -> IMatrix
where
    Interval: std::ops::Mul<T, Output = Interval>,
{
    let n = a.n;
    let mut c = IMatrix::zeros(n);
    for i in 0..n {
        for k in 0..n {
            let aik = a.a[i * n + k];
            if aik.lo == 0.0 && aik.hi == 0.0 {
                continue;
            }
            for j in 0..n {
                c.a[i * n + j] += aik * b(k, j);
            }
        }
    }
    c
}

/// A · B, both interval matrices.
pub fn mul(a: &IMatrix, b: &IMatrix) -> IMatrix {
    product(a, |k, j| b.a[k * b.n + j])
}

/// A · B, B a float matrix (its entries exact reals).
pub fn mul_float(a: &IMatrix, b: &DMatrix<f64>) -> IMatrix {
    product(a, |k, j| b[(k, j)])
}

/// A · v.
pub fn apply(a: &IMatrix, v: &[Interval]) -> Vec<Interval> {
    let n = a.n;
    (0..n).map(|i| (0..n).map(|k| a.a[i * n + k] * v[k]).sum()).collect()
}

/// A · v, A a float matrix.
pub fn apply_float(a: &DMatrix<f64>, v: &[Interval]) -> Vec<Interval> {
    let n = v.len();
    (0..n).map(|i| (0..n).map(|k| v[k] * a[(i, k)]).sum()).collect()
}

/// An interval matrix holding A⁻¹ for the float matrix A, from the approximate inverse S:
/// with E = I − S·A enclosed and ‖E‖∞ ≤ e < 1, A⁻¹ = (I − E)⁻¹S, so
/// |A⁻¹ − S| ≤ ‖E‖∞‖S‖∞/(1 − e) entrywise. `None` when e ≥ 1 for S = Aᵀ and for the
/// LU inverse.
pub fn inverse(a: &DMatrix<f64>) -> Option<IMatrix> {
    let n = a.nrows();
    let tries = [Some(a.transpose()), a.clone().try_inverse()];
    for s in tries.into_iter().flatten() {
        let mut e_norm = Interval::ZERO;
        let mut s_norm = Interval::ZERO;
        for i in 0..n {
            let mut row = Interval::ZERO;
            let mut srow = Interval::ZERO;
            for j in 0..n {
                let mut sa: Interval = (0..n).map(|k| Interval::point(s[(i, k)]) * a[(k, j)]).sum();
                sa = Interval::point(if i == j { 1.0 } else { 0.0 }) - sa;
                row += Interval::point(sa.mag());
                srow += Interval::point(s[(i, j)].abs());
            }
            e_norm = Interval::point(e_norm.hi.max(row.hi));
            s_norm = Interval::point(s_norm.hi.max(srow.hi));
        }
        if !(e_norm.hi < 1.0 && s_norm.is_finite()) {
            continue;
        }
        let delta = (e_norm * s_norm / (Interval::ONE - e_norm)).hi;
        let mut m = IMatrix::zeros(n);
        for i in 0..n {
            for j in 0..n {
                m.a[i * n + j] = Interval::around(s[(i, j)], delta);
            }
        }
        return Some(m);
    }
    None
}

/// The new basis of a Lohner step: Q of the QR factorisation of `mid` with its columns
/// ordered by |column|·width (what each carries, largest first), so that the largest
/// directions of the set are represented without wrapping.
pub fn basis(mid: &DMatrix<f64>, widths: &[f64]) -> DMatrix<f64> {
    let n = mid.nrows();
    let size: Vec<f64> = (0..n).map(|j| mid.column(j).norm() * widths[j]).collect();
    let mut order: Vec<usize> = (0..n).collect();
    // a stable order: equal sizes keep their index order
    order.sort_by(|&a, &b| size[b].total_cmp(&size[a]).then(a.cmp(&b)));
    let sorted = DMatrix::from_fn(n, n, |i, j| mid[(i, order[j])]);
    let q = sorted.qr().q();
    if q.iter().all(|x| x.is_finite()) {
        q
    } else {
        DMatrix::identity(n, n)
    }
}

/// Whether `a` lies in `b`, component by component.
pub fn within(a: &[Interval], b: &[Interval]) -> bool {
    a.iter().zip(b).all(|(x, y)| y.lo <= x.lo && x.hi <= y.hi)
}
