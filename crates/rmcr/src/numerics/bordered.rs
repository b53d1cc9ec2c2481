//! Bordered systems with a stored factor: the linear algebra of sensitivities
//! (dx/dp = −H⁻¹ ∂²E/∂x∂p for many parameters p, one solve each with the same factor) and
//! of arc-length continuation (the Hessian bordered by the tangent and the load derivative).

use super::Factor;

/// Solves the bordered system
///
/// ```text
/// [ H   b ] [x]   [f]
/// [ cᵀ  d ] [y] = [g]
/// ```
///
/// by block elimination with the Cholesky factor of H: y = (g − cᵀH⁻¹f)/(d − cᵀH⁻¹b),
/// x = H⁻¹f − y H⁻¹b. `f` becomes x; returns y, or `None` when the Schur complement
/// d − cᵀH⁻¹b is zero (or not finite), i.e. the bordered matrix is singular. Two solves.
/// Block elimination needs H itself well conditioned: near a fold, where H becomes
/// singular and the bordered matrix does not, a deflated or fully pivoted solve is needed.
pub fn bordered_solve<F: Factor>(factor: &F, b: &[f64], c: &[f64], d: f64, f: &mut [f64], g: f64) -> Option<f64> {
    let mut hb = b.to_vec();
    factor.solve_in_place(&mut hb);
    factor.solve_in_place(f);
    let schur = d - c.iter().zip(&hb).map(|(x, y)| x * y).sum::<f64>();
    let y = (g - c.iter().zip(f.iter()).map(|(x, y)| x * y).sum::<f64>()) / schur;
    if !(schur != 0.0 && y.is_finite()) {
        return None;
    }
    for (xi, hbi) in f.iter_mut().zip(&hb) {
        *xi -= y * hbi;
    }
    Some(y)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::SymmetricMatrix;
    use crate::numerics::dense::{DenseCholesky, DenseSymmetric};
    use nalgebra::{DMatrix, DVector};

    #[test]
    fn bordered_solve_matches_the_dense_solve_of_the_whole_system() {
        let n = 5;
        let h = DMatrix::from_fn(n, n, |i, j| if i == j { 4.0 + i as f64 } else { 1.0 / (1.0 + (i + j) as f64) });
        let b: Vec<f64> = (0..n).map(|i| 0.3 * i as f64 - 0.5).collect();
        let c: Vec<f64> = (0..n).map(|i| 1.0 - 0.2 * i as f64).collect();
        let (d, g) = (0.7, -1.3);
        let f0: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
        let mut factor = DenseCholesky::default();
        DenseSymmetric(h.clone()).cholesky(0.0, &mut factor).unwrap();
        let mut x = f0.clone();
        let y = bordered_solve(&factor, &b, &c, d, &mut x, g).unwrap();
        let mut full = DMatrix::zeros(n + 1, n + 1);
        full.view_mut((0, 0), (n, n)).copy_from(&h);
        for i in 0..n {
            full[(i, n)] = b[i];
            full[(n, i)] = c[i];
        }
        full[(n, n)] = d;
        let rhs = DVector::from_iterator(n + 1, f0.iter().copied().chain([g]));
        let want = full.lu().solve(&rhs).unwrap();
        for i in 0..n {
            assert!((x[i] - want[i]).abs() < 1e-12, "x[{i}] {} vs {}", x[i], want[i]);
        }
        assert!((y - want[n]).abs() < 1e-12);
    }
}
