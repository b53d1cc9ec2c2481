//! The rod's energy as a [`Problem`] of the numerics module, and the rod's settings of its
//! Newton solver (`numerics::newton`: shift ladder, chord steps, Armijo line search,
//! polish).
//!
//! Convergence: ‖∇E‖∞ ≤ tol · S and a Newton step below 1e-7 rad, where S is the load
//! scale in N·m (EI_max/L plus Σ|m||B|; see [`RodModel::moment_scale`]), or — where the
//! gradient's round-off keeps it above tol · S — a positive definite Hessian and a Newton
//! step below [`LOCATED_STEP`]. Stability: the
//! unshifted Hessian admits a Cholesky factorisation (all eigenvalues > 0). Feasibility:
//! every step is capped so that no body can pass through another
//! ([`RodModel::travel_scale`]), and the line search rejects interpenetrating states.

use super::RodModel;
use super::energy::{Loads, Scratch};
use crate::numerics::structured::ChainHessian;
use crate::numerics::{ChainFactor, Factor, Level, Problem, SymmetricMatrix, newton};
use crate::{Error, Result};

/// A stable point whose Newton step is at most this (rad per unknown) is converged
/// whatever its residual: it is then located a thousand times more closely than the
/// residual test's own step bound (1e-7 rad) asks. Strong contacts need it: a contact
/// force F presses two bodies to the barrier gap κĝ²/F (nanometres for newtons), where
/// the round-off of the positions, ε·(|x_base| + L), is a relative error of 10⁻⁹–10⁻⁷ of
/// the gap and so of the force F, whose moment F·L can be 10⁴ times the load scale S: the
/// gradient cannot get below about 10⁻⁸ S, while the Newton steps are 10⁻¹⁶–10⁻¹¹ rad.
pub(crate) const LOCATED_STEP: f64 = 1e-10;

/// The bounds of a continuation corrector (see [`newton::Corrector`]).
pub(crate) type Branch<'a> = newton::Corrector<'a, ChainFactor>;

/// A converged minimisation.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Minimum {
    pub theta: Vec<f64>,
    pub iterations: usize,
    /// ‖∇E‖∞ / S.
    pub residual: f64,
    pub stable: bool,
    pub energy: f64,
}

/// The rod's energy at given loads.
pub(crate) struct RodProblem<'a> {
    pub model: &'a RodModel,
    pub loads: &'a Loads<'a>,
}

impl Problem for RodProblem<'_> {
    type Hessian = ChainHessian;
    type Scratch = Scratch;

    fn dim(&self) -> usize {
        self.model.layout.n_dof
    }

    fn evaluate(&self, x: &[f64], level: Level, ws: &mut Scratch) -> Option<f64> {
        self.model.evaluate_at(x, self.loads, ws, level)
    }

    fn gradient<'w>(&self, ws: &'w Scratch) -> &'w [f64] {
        &ws.grad
    }

    fn hessian<'w>(&self, ws: &'w Scratch) -> &'w ChainHessian {
        &ws.hess
    }

    fn scale(&self) -> f64 {
        self.model.moment_scale(self.loads)
    }

    fn step_limit(&self, step: &[f64], ws: &Scratch) -> f64 {
        self.model.travel_scale(step, ws.min_gap)
    }

    fn infeasible_start(&self, x: &[f64], _ws: &mut Scratch) -> Error {
        self.model.interpenetration("the starting state", x)
    }
}

pub(crate) use crate::numerics::inf_norm;

impl RodModel {
    /// Load scale S in N·m: EI_max/L + Σ|m|·|B|.
    pub(crate) fn moment_scale(&self, loads: &Loads) -> f64 {
        let l = &self.layout;
        let m: f64 = l.modules.iter().map(|m| m.moment).sum();
        l.ei_max / l.length + m * loads.b.norm()
    }

    fn newton_options(&self, max_iterations: usize) -> newton::Options {
        newton::Options {
            tolerance: self.options.tolerance,
            max_iterations,
            max_step: self.options.max_newton_step,
            step_tolerance: 1e-7,
            step_floor: LOCATED_STEP,
            solver: "rod Newton",
        }
    }

    /// Minimises the energy from `start` (which must be feasible); Newton with a shift that
    /// makes the Hessian positive definite, so the iteration descends even at saddles.
    pub(crate) fn minimise(&self, start: &[f64], loads: &Loads, ws: &mut Scratch) -> Result<Minimum> {
        self.minimise_within(start, loads, ws, self.options.max_iterations, None)
    }

    /// [`RodModel::minimise`] with an iteration limit, giving up early (as not converged)
    /// when a corrector's [`Branch`] bound is broken — its result would be rejected anyway.
    pub(crate) fn minimise_within(
        &self,
        start: &[f64],
        loads: &Loads,
        ws: &mut Scratch,
        max_iterations: usize,
        branch: Option<Branch>,
    ) -> Result<Minimum> {
        let problem = RodProblem { model: self, loads };
        let mut solver = std::mem::take(&mut ws.solver);
        let opts = self.newton_options(max_iterations);
        let m = newton::minimise(&problem, start, ws, &mut solver, &opts, branch.as_ref());
        ws.solver = solver;
        match &m {
            Ok(m) => (ws.work, ws.last_residual) = (ws.work + m.iterations, m.residual),
            Err(Error::NoConvergence { iterations, residual, .. }) => {
                (ws.work, ws.last_residual) = (ws.work + iterations, *residual)
            }
            Err(_) => {}
        }
        let m = m?;
        Ok(Minimum { theta: m.x, iterations: m.iterations, residual: m.residual, stable: m.stable, energy: m.energy })
    }

    /// The factor (≤ 1) that keeps the total node travel Σ l|Δθ| of a change `delta` under
    /// half the smallest gap `gap` plus the thinnest body radius, so that no body can pass
    /// through another between two feasible states; 1 without contact.
    pub(crate) fn travel_scale(&self, delta: &[f64], gap: f64) -> f64 {
        if !self.options.contact || self.pairs.is_empty() {
            return 1.0;
        }
        let travel: f64 = self.layout.elements.iter().filter_map(|e| e.dof.map(|d| e.length * delta[d].abs())).sum();
        let limit = 0.5 * gap + self.thinnest_radius;
        if travel > limit { limit / travel } else { 1.0 }
    }

    /// Whether a state with relative residual `residual` and the Hessian last assembled in
    /// `ws` meets the convergence test (module docs): the residual test, or a positive
    /// definite Hessian with a Newton step of at most [`LOCATED_STEP`].
    pub(crate) fn converged_at(&self, residual: f64, ws: &Scratch) -> bool {
        if residual <= self.options.tolerance {
            return true;
        }
        let mut factor = ChainFactor::default();
        if ws.hess.cholesky(0.0, &mut factor).is_err() {
            return false;
        }
        let mut step = ws.grad.clone();
        factor.solve_in_place(&mut step);
        inf_norm(&step) <= LOCATED_STEP
    }

    /// Smallest eigenvalue (N·m/rad²) of the Hessian last assembled in `ws`.
    pub(crate) fn smallest_eigenvalue(ws: &Scratch) -> f64 {
        ws.hess.smallest_eigenpair().0
    }

    /// Smallest eigenvalue (N·m/rad²) and its eigenvector of the Hessian last assembled in `ws`.
    pub(crate) fn softest_mode(ws: &Scratch) -> (f64, Vec<f64>) {
        ws.hess.smallest_eigenpair()
    }
}
