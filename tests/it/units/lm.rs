//! `corral::certify::search::lm`, tested from outside the library (moved from its source file: the
//! library is compiled once for the tests).

use corral::certify::search::lm::*;
use nalgebra::DMatrix;

/// A symmetric, sparse H with the pattern of a ring's Hessian (2×2 blocks on the
/// diagonal and next to it), indefinite, 300 coordinates.
fn ring_like(n2: usize) -> DMatrix<f64> {
    let mut h = DMatrix::zeros(n2, n2);
    for r in 0..n2 {
        for c in 0..n2 {
            let (a, b) = (r / 2, c / 2);
            let near = a == b || a.abs_diff(b) == 1 || a.abs_diff(b) == n2 / 2 - 1;
            if near && r <= c {
                let v = ((r * 31 + c * 17) % 23) as f64 / 7.0 - 1.5;
                h[(r, c)] = v;
                h[(c, r)] = v;
            }
        }
    }
    h
}

#[test]
fn the_sparse_step_matrices_equal_the_dense_ones() {
    let h = ring_like(300);
    let mu = 0.37;
    let sp = SparseSym::from_dense(&h);
    let mut pm = &h * &h;
    for j in 0..300 {
        pm[(j, j)] += mu;
    }
    let (upper, amax) = sp.square_plus(mu);
    let mut back = DMatrix::zeros(300, 300);
    for &(r, c, v) in &upper {
        assert!(r <= c);
        back[(r, c)] = v;
        back[(c, r)] = v;
    }
    let scale = pm.amax();
    assert!((&back - &pm).amax() <= 1e-13 * scale, "{}", (&back - &pm).amax());
    assert!((amax - scale).abs() <= 1e-13 * scale);
    let v: Vec<f64> = (0..300).map(|k| (k as f64 * 0.7).sin()).collect();
    let dense = &h * nalgebra::DVector::from_column_slice(&v);
    let hv = sp.mul(&v);
    assert!(hv.iter().zip(dense.iter()).all(|(a, b)| (a - b).abs() <= 1e-13 * (1.0 + b.abs())));
    // the free step's length: CG against the Cholesky solve
    let x = pm.clone().cholesky().unwrap().solve(&nalgebra::DVector::from_column_slice(&v)).norm();
    let y = sp.solve_norm(mu, &v).unwrap();
    assert!((x - y).abs() <= 1e-6 * x, "{x} vs {y}");
}
