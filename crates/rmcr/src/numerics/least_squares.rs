//! The damped Gauss–Newton (Levenberg–Marquardt) step shared by inverse kinematics and
//! calibration.
//!
//! For residuals r(z) with Jacobian J, the step δ minimises |J δ + r|² + λ |D δ|² with
//! D² = diag(JᵀJ) + ε (Marquardt's scaling, ε keeping columns of zero sensitivity finite):
//!
//! ```text
//! (JᵀJ + λ D²) δ = −Jᵀ r
//! ```
//!
//! λ → 0 is the Gauss–Newton step, λ → ∞ a short step along the scaled steepest descent; the
//! callers raise λ when a step does not lower the cost (a trust region in the D norm).

use nalgebra::{DMatrix, DVector};

/// The damped step for Jacobian `j` (residuals × unknowns), residuals `r` and damping
/// `lambda` ≥ 0; `None` when the damped normal matrix cannot be factorised or the step is
/// not finite (entries not finite; with `lambda` = 0 a rank-deficient J may also give a huge
/// step instead, so callers damp).
pub fn damped_step(j: &DMatrix<f64>, r: &DVector<f64>, lambda: f64) -> Option<DVector<f64>> {
    let jtj = j.transpose() * j;
    let scale = jtj.diagonal().iter().fold(0.0f64, |m, v| m.max(*v));
    let eps = 1e-12 * scale.max(f64::MIN_POSITIVE);
    let mut a = jtj.clone();
    for i in 0..a.nrows() {
        a[(i, i)] += lambda * (jtj[(i, i)] + eps);
    }
    let g = j.transpose() * r;
    let chol = a.cholesky()?;
    let step = -chol.solve(&g);
    step.iter().all(|v| v.is_finite()).then_some(step)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Without damping the step solves the linear least-squares problem exactly; with
    /// damping it is shorter and turns toward −Jᵀr.
    #[test]
    fn the_undamped_step_is_the_least_squares_solution() {
        let j = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.0, 2.0, 1.0, 1.0]);
        let z = DVector::from_vec(vec![0.3, -0.7]);
        let r = -(&j * &z);
        let d = damped_step(&j, &r, 0.0).unwrap();
        assert!((d - &z).norm() < 1e-12);
        let damped = damped_step(&j, &r, 10.0).unwrap();
        assert!(damped.norm() < z.norm());
        let g = j.transpose() * &r;
        assert!(damped.dot(&g) < 0.0, "a descent direction");
        let singular = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1.0, 1.0]);
        // a rank-deficient J with damping: the step of (JᵀJ + λ diag JᵀJ) δ = −Jᵀr, here
        // δ₁ = δ₂ = −1/(2 + λ) (to the ε of the scaling)
        let d = damped_step(&singular, &DVector::from_vec(vec![1.0, 1.0]), 1e-3).unwrap();
        for v in d.iter() {
            assert!((v + 1.0 / 2.001).abs() < 1e-9, "{d}");
        }
        assert!(damped_step(&j, &DVector::from_vec(vec![f64::NAN, 0.0, 0.0]), 1.0).is_none());
    }
}
