//! What the continuation needs of a model: the equilibrium equations g(x, u) = ∇ₓE = 0 of
//! its unknowns x at a value u of the one control that varies, their exact Jacobian in x
//! (the Hessian H, the model's own, contact barrier and interaction included) and their
//! derivative g_u in the control, and the tip of a state.

use nalgebra::{DMatrix, DVector};

/// The equations at one point (x, u), divided by the model's load scale S (N·m), so that
/// the tolerances are relative.
#[derive(Debug, Clone)]
pub(crate) struct Equations {
    /// g / S.
    pub g: DVector<f64>,
    /// H / S (symmetric, dense), when asked for ([`System::hessian`]).
    pub h: DMatrix<f64>,
    /// ∂g/∂u / S.
    pub gu: DVector<f64>,
}

impl Equations {
    pub fn new(n: usize) -> Self {
        Equations { g: DVector::zeros(n), h: DMatrix::zeros(n, n), gu: DVector::zeros(n) }
    }
}

/// A model seen along one control.
pub(crate) trait System {
    /// Number of unknowns.
    fn dim(&self) -> usize;

    /// The equations at (x, u) into `out` — g and g_u; the Hessian stays with the system
    /// until [`hessian`](Self::hessian) asks for it — `false` when the state is infeasible
    /// (bodies interpenetrate) or the control value cannot be taken.
    fn evaluate(&mut self, x: &[f64], u: f64, out: &mut Equations) -> bool;

    /// H / S of the last evaluation into `out.h`.
    fn hessian(&mut self, out: &mut Equations);

    /// Factorises H of the last evaluation by Cholesky (the model's own, structured where it
    /// has one); whether it is positive definite.
    fn definite(&mut self) -> bool;

    /// (H / S)⁻¹ b in place with the factor of [`definite`](Self::definite).
    fn solve(&self, b: &mut [f64]);

    /// The factor (≤ 1) that keeps a change `dx` from `x` from carrying a body through
    /// another (the rod's no-tunnelling rule); 1 for models without contact.
    fn step_limit(&mut self, x: &[f64], dx: &[f64]) -> f64;

    /// Tip angle (rad, unwrapped) and tip position (m) of state `x` at control `u`.
    fn tip(&mut self, x: &[f64], u: f64) -> (f64, [f64; 2]);
}
