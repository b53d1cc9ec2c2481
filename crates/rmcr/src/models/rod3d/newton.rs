//! Newton's method on SO(3)ⁿ (docs/rod3d.md, "Solver"): the planar rod's modified Newton
//! (Cholesky with a shift ladder, Armijo backtracking that never accepts an interpenetrating
//! state, a step cap against tunnelling, chord steps from a carried factor, a final polish),
//! with every update a retraction Q_b ← Q_b exp(α Δω̂_b) and the unknowns re-anchored at
//! ω = 0 after each accepted step. Kept in one file so that it can move onto a generic Newton
//! with a retraction hook.

use super::Rod3dModel;
use super::chain_rule::Scratch;
use super::energy::Loads;
use super::rotation::{between, retract};
use crate::models::rod::newton::LOCATED_STEP;
use crate::numerics::dense::{cholesky, cholesky_solve};
use crate::numerics::inf_norm;
use crate::{Error, Result};
use nalgebra::{UnitQuaternion, Vector3};

/// Body rotations of one state.
pub(crate) type Rot = Vec<UnitQuaternion<f64>>;

/// Bounds of a continuation corrector.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Branch<'a> {
    pub anchor: &'a [UnitQuaternion<f64>],
    /// Largest rotation (rad) of a body from `anchor`.
    pub radius: f64,
    pub max_indefinite: usize,
    pub chord: Option<&'a [f64]>,
}

/// A converged minimisation.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Minimum {
    pub rot: Rot,
    pub iterations: usize,
    pub residual: f64,
    pub stable: bool,
}

fn no_convergence(residual: f64, iterations: usize, detail: &str) -> Error {
    Error::NoConvergence { solver: "rod3d Newton", residual, iterations, detail: detail.into() }
}

/// Armijo (c = 10⁻⁴), with tiny changes accepted at round-off level.
fn decreases(e: f64, energy: f64, descent: f64, scale: f64) -> bool {
    e <= energy + 1e-4 * descent || (e - energy).abs() <= 1e-13 * (energy.abs() + scale)
}

/// Whether the energy change a Newton step predicts, `slope` = ∇E·Δω, is below the
/// round-off level of the energy (the level [`decreases`] accepts as no change): no descent
/// can then resolve a better state, and a step that stays above 1e-7 rad only reflects a
/// (numerically) singular Hessian (a degenerate minimum, e.g. at a pitchfork where the
/// energy is quartic along the softest mode), along which the gradient's round-off moves
/// the state without changing the energy.
fn below_round_off(slope: f64, energy: f64, scale: f64) -> bool {
    slope.abs() <= 1e-13 * (energy.abs() + scale)
}

/// Largest rotation (rad) of any body between two states.
pub(crate) fn max_rotation(a: &[UnitQuaternion<f64>], b: &[UnitQuaternion<f64>]) -> f64 {
    a.iter().zip(b).fold(0.0, |m, (x, y)| m.max(between(x, y).norm()))
}

/// `out` = `rot` retracted along `alpha · step`.
pub(crate) fn retract_all(rot: &[UnitQuaternion<f64>], step: &[f64], alpha: f64, out: &mut Rot) {
    out.clear();
    out.extend(
        rot.iter()
            .enumerate()
            .map(|(b, q)| retract(q, &(Vector3::new(step[3 * b], step[3 * b + 1], step[3 * b + 2]) * alpha))),
    );
}

impl Rod3dModel {
    /// Load scale S in N·m: EI_max/L + Σ|m||B| (the planar rod's).
    pub(crate) fn moment_scale(&self, loads: &Loads) -> f64 {
        let l = &self.layout;
        l.ei_max / l.length + l.modules.iter().map(|m| m.moment).sum::<f64>() * loads.b.norm()
    }

    /// Minimises from `start` (feasible).
    pub(crate) fn minimise(&self, start: &[UnitQuaternion<f64>], loads: &Loads, ws: &mut Scratch) -> Result<Minimum> {
        self.minimise_within(start, loads, ws, self.options.max_iterations, None)
    }

    /// [`Rod3dModel::minimise`] with an iteration limit and a corrector's bounds.
    pub(crate) fn minimise_within(
        &self,
        start: &[UnitQuaternion<f64>],
        loads: &Loads,
        ws: &mut Scratch,
        max_iterations: usize,
        branch: Option<Branch>,
    ) -> Result<Minimum> {
        let n = self.layout.n_dof();
        let scale = self.moment_scale(loads);
        let mut rot = start.to_vec();
        let mut trial: Rot = Vec::with_capacity(rot.len());
        let (chords, evaluated) = match branch.as_ref().and_then(|b| b.chord) {
            Some(factor) => self.chord_steps(&mut rot, loads, ws, factor, scale)?,
            None => (0, false),
        };
        let mut energy = match evaluated {
            true => ws.energy,
            false => self
                .evaluate(&rot, loads, ws, true)
                .ok_or_else(|| Error::Invalid { message: "the starting state interpenetrates".into() })?,
        };
        let mut residual = inf_norm(&ws.grad) / scale;
        let mut indefinite = 0;
        for it in chords..max_iterations {
            if let Some(b) = &branch
                && max_rotation(&rot, b.anchor) > b.radius
            {
                return Err(no_convergence(residual, it, "the corrector left the neighbourhood of the branch"));
            }
            let diag = (0..n).fold(0.0_f64, |m, i| m.max(ws.hess[(i, i)].abs())).max(1e-300);
            let mut shift = 0.0;
            let mut pd_unshifted = true;
            while let Err(more) = cholesky(&ws.hess, shift, &mut ws.factor) {
                pd_unshifted = false;
                let bound = shift + more;
                shift = if shift == 0.0 { 1e-8 * diag } else { shift * 10.0 };
                while shift <= bound && shift <= 1e12 * diag {
                    shift *= 10.0;
                }
                if !shift.is_finite() || shift > 1e12 * diag {
                    return Err(no_convergence(residual, it, "the Hessian could not be made positive definite"));
                }
            }
            if !pd_unshifted {
                indefinite += 1;
                if let Some(b) = branch.as_ref().filter(|b| indefinite > b.max_indefinite) {
                    let detail = format!("the Hessian stayed indefinite for {} iterations", b.max_indefinite + 1);
                    return Err(no_convergence(residual, it, &detail));
                }
            }
            ws.step.iter_mut().zip(&ws.grad).for_each(|(p, g)| *p = -g);
            cholesky_solve(&ws.factor, &mut ws.step);
            let step_norm = inf_norm(&ws.step);
            let slope: f64 = ws.grad.iter().zip(&ws.step).map(|(g, p)| g * p).sum();
            // located: a positive definite Hessian and a Newton step of at most LOCATED_STEP
            // is converged whatever its residual (the planar rod's step floor)
            let located = pd_unshifted && step_norm <= LOCATED_STEP;
            if located
                || residual <= self.options.tolerance
                    && (step_norm <= 1e-7 || residual == 0.0 || below_round_off(slope, energy, scale))
            {
                if pd_unshifted && let Some(r) = self.polish(&mut rot, loads, ws, scale, residual) {
                    residual = r;
                }
                let stable = pd_unshifted || self.degenerate_minimum(&rot, loads, ws, energy, scale, diag);
                return Ok(Minimum { rot, iterations: it, residual, stable });
            }
            let gap = ws.min_gap;
            let first = self.first_step_length(ws, step_norm);
            let mut alpha = first;
            let mut accepted = None;
            let mut with_derivatives = true;
            for _ in 0..60 {
                retract_all(&rot, &ws.step, alpha, &mut trial);
                let e = self.evaluate(&trial, loads, ws, with_derivatives);
                if let Some(e) = e.filter(|e| decreases(*e, energy, alpha * slope, scale)) {
                    std::mem::swap(&mut rot, &mut trial);
                    accepted = Some(e);
                    break;
                }
                with_derivatives = false;
                alpha *= 0.5;
            }
            let Some(e) = accepted else {
                return Err(no_convergence(residual, it, "the line search found no decrease of the energy"));
            };
            if !pd_unshifted && alpha == 1.0 && self.expand_step(&mut rot, &trial, e, loads, ws, step_norm, gap) {
                with_derivatives = false;
            }
            energy = if with_derivatives {
                ws.energy
            } else {
                self.evaluate(&rot, loads, ws, true).ok_or_else(|| {
                    no_convergence(residual, it, "an accepted state turned infeasible on re-evaluation")
                })?
            };
            residual = inf_norm(&ws.grad) / scale;
        }
        Err(no_convergence(residual, max_iterations, "iteration limit reached"))
    }

    /// Whether an equilibrium whose Hessian needed a shift is a degenerate minimum rather
    /// than a saddle: its smallest eigenvalue is zero to the Hessian's round-off (within
    /// 10⁻¹⁰ of the largest diagonal entry), and the energy rises, or stays within round-off,
    /// on both sides along that softest mode (probes turning the most-turned body by 10⁻³
    /// and 10⁻² rad). At a pitchfork the energy is quartic along that mode, so the
    /// second-order test cannot tell; the energy can. Leaves `ws.hess` and `ws.grad` alone.
    fn degenerate_minimum(
        &self,
        rot: &[UnitQuaternion<f64>],
        loads: &Loads,
        ws: &mut Scratch,
        energy: f64,
        scale: f64,
        diag: f64,
    ) -> bool {
        let (lambda, v) = Self::softest_mode(ws);
        if !(lambda >= -1e-10 * diag) {
            return false;
        }
        let vmax = v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        if !(vmax > 0.0) {
            return false;
        }
        let floor = energy - 1e-13 * (energy.abs() + scale);
        let mut trial = Vec::with_capacity(rot.len());
        for eps in [1e-3, 1e-2] {
            for sign in [1.0, -1.0] {
                retract_all(rot, &v, sign * eps / vmax, &mut trial);
                if self.evaluate(&trial, loads, ws, false).is_some_and(|e| e < floor) {
                    return false;
                }
            }
        }
        true
    }

    /// Along a flat or slightly concave direction the shifted Hessian (its shift ≥ 10⁻⁸ of
    /// the diagonal) makes the full step far shorter than the way to the next minimum (near
    /// a pitchfork the energy is quartic along the softest mode), and the descent would
    /// crawl. After a full shifted step is accepted, the step from `origin` is doubled while
    /// the energy keeps falling, within the step cap and the no-tunnelling travel bound of
    /// `origin` (gap `gap`). Returns whether `rot` moved on (then `ws` holds no derivatives
    /// of it).
    #[allow(clippy::too_many_arguments)]
    fn expand_step(
        &self,
        rot: &mut Rot,
        origin: &[UnitQuaternion<f64>],
        mut energy: f64,
        loads: &Loads,
        ws: &mut Scratch,
        step_norm: f64,
        gap: f64,
    ) -> bool {
        let limit = self.travel_ratio(&ws.step, gap);
        let mut alpha = 1.0;
        let mut moved = false;
        let mut trial = Vec::with_capacity(rot.len());
        for _ in 0..40 {
            alpha *= 2.0;
            if alpha * step_norm > self.options.max_newton_step || alpha > limit {
                break;
            }
            retract_all(origin, &ws.step, alpha, &mut trial);
            match self.evaluate(&trial, loads, ws, false) {
                Some(e) if e < energy => {
                    std::mem::swap(rot, &mut trial);
                    energy = e;
                    moved = true;
                }
                _ => break,
            }
        }
        moved
    }

    /// Up to three chord steps with the factor of a nearby positive definite Hessian (the
    /// first from a converged state is the tangent predictor); the last is evaluated with
    /// the Hessian. Returns the steps taken and whether `ws` holds the full evaluation.
    fn chord_steps(
        &self,
        rot: &mut Rot,
        loads: &Loads,
        ws: &mut Scratch,
        factor: &[f64],
        scale: f64,
    ) -> Result<(usize, bool)> {
        const STEPS: usize = 3;
        let mut energy = self
            .evaluate_gradient(rot, loads, ws)
            .ok_or_else(|| Error::Invalid { message: "the starting state interpenetrates".into() })?;
        let mut residual = inf_norm(&ws.grad) / scale;
        let mut trial: Rot = Vec::with_capacity(rot.len());
        let mut steps = 0;
        while residual > self.options.tolerance && steps < STEPS {
            let last = steps + 1 == STEPS;
            ws.step.iter_mut().zip(&ws.grad).for_each(|(p, g)| *p = -g);
            cholesky_solve(factor, &mut ws.step);
            let slope: f64 = ws.grad.iter().zip(&ws.step).map(|(g, p)| g * p).sum();
            let mut alpha = self.first_step_length(ws, inf_norm(&ws.step));
            let mut accepted = None;
            for _ in 0..4 {
                retract_all(rot, &ws.step, alpha, &mut trial);
                let e = if last {
                    self.evaluate(&trial, loads, ws, true)
                } else {
                    self.evaluate_gradient(&trial, loads, ws)
                };
                if let Some(e) = e.filter(|e| decreases(*e, energy, alpha * slope, scale)) {
                    std::mem::swap(rot, &mut trial);
                    accepted = Some(e);
                    break;
                }
                alpha *= 0.5;
            }
            let Some(e) = accepted else { return Ok((steps, false)) };
            energy = e;
            steps += 1;
            residual = inf_norm(&ws.grad) / scale;
            if last {
                return Ok((steps, true));
            }
        }
        Ok((steps, false))
    }

    /// Applies the last unshifted Newton step of a converged iterate when that lowers the
    /// residual, so the equilibrium found does not depend on how the tolerance was reached.
    fn polish(&self, rot: &mut Rot, loads: &Loads, ws: &mut Scratch, scale: f64, residual: f64) -> Option<f64> {
        let alpha = self.travel_scale(&ws.step, ws.min_gap);
        let mut trial = Vec::with_capacity(rot.len());
        retract_all(rot, &ws.step, alpha, &mut trial);
        self.evaluate_gradient(&trial, loads, ws)?;
        let r = inf_norm(&ws.grad) / scale;
        (r <= residual).then(|| {
            *rot = trial;
            r
        })
    }

    /// First trial length: at most `max_newton_step` rad per body and the no-tunnelling
    /// travel bound.
    fn first_step_length(&self, ws: &Scratch, step_norm: f64) -> f64 {
        (self.options.max_newton_step / step_norm).min(1.0).min(self.travel_scale(&ws.step, ws.min_gap))
    }

    /// The factor (≤ 1) keeping the total node travel Σ_elements l|Δω| of a change under
    /// half the smallest gap plus the thinnest radius (a bound on any point's motion, since
    /// |Q exp(δ̂)v − Qv| ≤ |δ||v|), so no body passes through another or an obstacle between
    /// two feasible states; 1 without contact.
    pub(crate) fn travel_scale(&self, delta: &[f64], gap: f64) -> f64 {
        self.travel_ratio(delta, gap).min(1.0)
    }

    /// The largest factor of `delta` within the travel bound of
    /// [`travel_scale`](Self::travel_scale); infinite without contact.
    fn travel_ratio(&self, delta: &[f64], gap: f64) -> f64 {
        if !self.has_contact() {
            return f64::INFINITY;
        }
        let travel: f64 = self
            .layout
            .elements
            .iter()
            .filter_map(|e| {
                e.body.map(|b| e.length * Vector3::new(delta[3 * b], delta[3 * b + 1], delta[3 * b + 2]).norm())
            })
            .sum();
        let limit = 0.5 * gap + self.thinnest_radius;
        if travel > 0.0 { limit / travel } else { f64::INFINITY }
    }

    /// Smallest eigenvalue and its eigenvector of the Hessian last assembled in `ws`.
    pub(crate) fn softest_mode(ws: &Scratch) -> (f64, Vec<f64>) {
        let eig = nalgebra::SymmetricEigen::new(ws.hess.clone());
        let (i, &lam) = eig.eigenvalues.iter().enumerate().min_by(|a, b| a.1.total_cmp(b.1)).unwrap_or((0, &0.0));
        (lam, eig.eigenvectors.column(i).iter().copied().collect())
    }
}
