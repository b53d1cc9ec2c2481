//! Solvers apart from the physics they solve: a problem states its energy, gradient and
//! Hessian ([`Problem`]); the solvers take it.
//!
//! - [`newton`]: minimisation by Newton's method with a modified-Newton shift ladder, chord
//!   steps from a stored factor, a backtracking Armijo line search that never accepts an
//!   infeasible point, and a final polish. A problem may cap each step (feasibility) and
//!   replace `x + α·d` by its own update (a retraction, e.g. rotations on SO(3)).
//! - [`SymmetricMatrix`] / [`Factor`]: what a Hessian offers the solvers — a Cholesky
//!   factorisation of `H + τI` that says how far τ must at least go when it fails, solves
//!   with the factor (any number of right-hand sides), products, and the smallest
//!   eigenpair. Two implementations: [`dense::DenseSymmetric`] (any small problem) and
//!   [`structured::ChainHessian`] (a chain of rigid elements: tridiagonal plus a low-rank
//!   part whose columns are prefix sums, factorised in O(n + r³)).
//! - [`eigen`]: the smallest eigenpair by Lanczos on the shift-inverted matrix, using only
//!   the factorisation and products (stability reports, the softest mode of a fold).
//! - [`bordered`]: solves of a factored matrix bordered by one row and column (the
//!   systems of sensitivities and arc-length continuation).
//! - [`least_squares`]: the damped Gauss–Newton (Levenberg–Marquardt) step of inverse
//!   kinematics and calibration.
//! - `path_step`: the step-size control of the rod path followers (growth bounded by the
//!   angle change a step made).
//! - [`scalar`]: safeguarded root finding for one scalar equation f(x) = 0 (damped Newton,
//!   Newton safeguarded by bisection in a bracket, a bracketing scan): the pcc shooting.
//!
//! The algorithms are described in `docs/rod-model.md` ("Solver").

pub mod bordered;
pub mod dense;
pub mod eigen;
pub mod least_squares;
pub mod newton;
pub(crate) mod path_step;
mod problem;
pub mod scalar;
pub mod structured;
mod structured_factor;
#[cfg(test)]
mod structured_tests;

pub use problem::{Factor, Level, Problem, SymmetricMatrix, inf_norm};
pub use structured_factor::ChainFactor;
