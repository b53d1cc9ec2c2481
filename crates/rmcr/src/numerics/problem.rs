//! The traits between a problem and its solvers, in the shape of argmin's `CostFunction`,
//! `Gradient` and `Hessian`, but allocation-free: a problem evaluates into a scratch space it
//! owns, and the solver reads the gradient and Hessian back from it.

use crate::Error;

/// How much an evaluation computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Level {
    /// The value only.
    Value,
    /// The value and the gradient (the Hessian in the scratch space is left stale).
    Gradient,
    /// The value, the gradient and the Hessian.
    Hessian,
}

/// A Cholesky factor L (H + τI = L Lᵀ) of a [`SymmetricMatrix`].
pub trait Factor: Clone + Default + std::fmt::Debug + Send + Sync {
    /// Order of the factored matrix (0 before any factorisation).
    fn dim(&self) -> usize;

    /// Solves L Lᵀ x = b in place.
    fn solve_in_place(&self, b: &mut [f64]);
}

/// A symmetric matrix the solvers can factorise, multiply with and analyse.
pub trait SymmetricMatrix {
    /// Its Cholesky factor.
    type Factor: Factor;

    /// Order n.
    fn dim(&self) -> usize;

    /// max |H_ii| (the scale of the shift ladder).
    fn max_abs_diagonal(&self) -> f64;

    /// y = H x.
    fn mul_vec(&self, x: &[f64], y: &mut [f64]);

    /// Cholesky factor of H + shift·I into `factor`. `Err(δ)` when that is not positive
    /// definite, with δ ≥ 0 a lower bound on how much more shift is needed
    /// (λ_min(H + shift·I) ≤ −δ); δ = ∞ for a matrix with a NaN.
    fn cholesky(&self, shift: f64, factor: &mut Self::Factor) -> Result<(), f64>;

    /// Smallest eigenvalue and a unit eigenvector. Default: [`crate::numerics::eigen::smallest`]
    /// (Lanczos on the shift-inverted matrix).
    fn smallest_eigenpair(&self) -> (f64, Vec<f64>)
    where
        Self: Sized,
    {
        super::eigen::smallest(self)
    }
}

/// A minimisation problem: a scalar function of n unknowns with its gradient and Hessian.
///
/// The solver owns the iterate; the problem owns a scratch space that every evaluation fills
/// and that the solver reads through [`gradient`](Self::gradient) and
/// [`hessian`](Self::hessian).
pub trait Problem {
    /// The Hessian's representation.
    type Hessian: SymmetricMatrix;
    /// Buffers of one evaluation.
    type Scratch;

    /// Number of unknowns.
    fn dim(&self) -> usize;

    /// Value at `x`, with what `level` asks for into `ws`; `None` when `x` is infeasible
    /// (the solver then backtracks).
    fn evaluate(&self, x: &[f64], level: Level, ws: &mut Self::Scratch) -> Option<f64>;

    /// Gradient of the last evaluation at [`Level::Gradient`] or above.
    fn gradient<'w>(&self, ws: &'w Self::Scratch) -> &'w [f64];

    /// Hessian of the last evaluation at [`Level::Hessian`].
    fn hessian<'w>(&self, ws: &'w Self::Scratch) -> &'w Self::Hessian;

    /// Scale of the gradient: a point is converged when ‖∇‖∞ ≤ tolerance · scale.
    fn scale(&self) -> f64;

    /// The largest α ≤ 1 for which the solver may try `x ⊕ α·step`, where `ws` holds the
    /// evaluation at `x` (feasibility-preserving steps: no body may pass through another
    /// between two feasible points). Default 1.
    fn step_limit(&self, step: &[f64], ws: &Self::Scratch) -> f64 {
        let _ = (step, ws);
        1.0
    }

    /// The point `x ⊕ α·step` into `out`. Default `x + α·step`; a problem on a manifold
    /// (rotations) applies its retraction here.
    fn retract(&self, x: &[f64], step: &[f64], alpha: f64, out: &mut [f64]) {
        for ((o, a), d) in out.iter_mut().zip(x).zip(step) {
            *o = a + alpha * d;
        }
    }

    /// Distance between two points, in the unit of the per-unknown step limit.
    /// Default: max |a_i − b_i|.
    fn distance(&self, a: &[f64], b: &[f64]) -> f64 {
        a.iter().zip(b).fold(0.0, |m, (x, y)| m.max((x - y).abs()))
    }

    /// The error for an infeasible starting point.
    fn infeasible_start(&self, x: &[f64], ws: &mut Self::Scratch) -> Error {
        let _ = (x, ws);
        Error::Invalid { message: "the starting point is infeasible".into() }
    }
}

/// max |v_i|.
pub fn inf_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}
