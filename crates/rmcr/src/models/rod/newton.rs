//! Newton's method on the total potential energy with a modified-Newton shift and a
//! backtracking (Armijo) line search that never accepts an interpenetrating state.
//!
//! Convergence: ‖∇E‖∞ ≤ tol · S and a Newton step below 1e-7 rad, where S is the load
//! scale in N·m (EI_max/L plus Σ|m||B|; see [`RodModel::moment_scale`]). Stability: the
//! unshifted Hessian admits a Cholesky factorisation (all eigenvalues > 0).

use super::RodModel;
use super::energy::{Loads, Workspace};
use crate::{Error, Result};
use nalgebra::DMatrix;

/// The bounds of a continuation corrector, beyond which its result would be rejected.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Branch<'a> {
    /// The last state on the branch.
    pub anchor: &'a [f64],
    /// Largest distance (rad, per angle) of an iterate from `anchor`.
    pub radius: f64,
    /// Iterations with an indefinite Hessian allowed (the branch followed is stable, so a
    /// corrector that keeps meeting negative curvature has left it).
    pub max_indefinite: usize,
    /// Cholesky factor of the Hessian at `anchor`, for chord steps before Newton's.
    pub chord: Option<&'a [f64]>,
}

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

/// Dot product with four independent accumulators (a plain sum is latency-bound: float
/// addition is not reassociated by the compiler).
#[inline(always)]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    let tail: f64 = ra.iter().zip(rb).map(|(x, y)| x * y).sum();
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// Cholesky factor of `a + shift·I` into `l`, column-major (column j holds L_ij, i ≥ j).
/// Right-looking: each column update is an axpy on contiguous memory, which vectorises.
///
/// `Err(δ)` if not positive definite, with δ ≥ 0 a lower bound on how much more shift is
/// needed: when the pivot d ≤ 0 of row j is met, the vector x = (−A₁₁⁻¹a, 1) of the leading
/// (j+1)-block [[A₁₁, a], [aᵀ, α]] has xᵀAx = d, so λ_min(A) ≤ d/|x|², and
/// |x|² = 1 + |L₁₁⁻ᵀ y|² with y = (L_j0 … L_j,j−1) the row already factorised.
pub(crate) fn cholesky(a: &DMatrix<f64>, shift: f64, l: &mut [f64]) -> std::result::Result<(), f64> {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the running CPU has AVX2, the only feature `cholesky_avx2` is built with.
        return unsafe { cholesky_avx2(a, shift, l) };
    }
    cholesky_body(a, shift, l)
}

/// [`cholesky`] compiled for AVX2: 4-wide instead of 2-wide vectors for the same
/// element-wise operations (no fused multiply-add), so the result is bit-identical.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn cholesky_avx2(a: &DMatrix<f64>, shift: f64, l: &mut [f64]) -> std::result::Result<(), f64> {
    cholesky_body(a, shift, l)
}

#[inline(always)]
fn cholesky_body(a: &DMatrix<f64>, shift: f64, l: &mut [f64]) -> std::result::Result<(), f64> {
    let n = a.nrows();
    l.copy_from_slice(a.as_slice());
    for j in 0..n {
        l[j * n + j] += shift;
    }
    for j in 0..n {
        let (done, rest) = l.split_at_mut((j + 1) * n);
        let col_j = &mut done[j * n..];
        let d = col_j[j];
        if !(d > 0.0) {
            return Err(if d.is_nan() { f64::INFINITY } else { -d / (1.0 + schur_weight(done, n, j)) });
        }
        let d = d.sqrt();
        col_j[j] = d;
        let inv = 1.0 / d;
        for x in &mut col_j[j + 1..] {
            *x *= inv;
        }
        let col_j = &done[j * n..];
        for k in j + 1..n {
            let lkj = col_j[k];
            if lkj == 0.0 {
                continue;
            }
            let col_k = &mut rest[(k - j - 1) * n..(k - j) * n];
            for (x, y) in col_k[k..].iter_mut().zip(&col_j[k..]) {
                *x -= lkj * y;
            }
        }
    }
    Ok(())
}

/// |L₁₁⁻ᵀ y|² for the row y = L[j, 0..j] of a partial factor (see [`cholesky`]).
fn schur_weight(l: &[f64], n: usize, j: usize) -> f64 {
    let mut z: Vec<f64> = (0..j).map(|k| l[k * n + j]).collect();
    for i in (0..j).rev() {
        let col = &l[i * n..(i + 1) * n];
        let s: f64 = (i + 1..j).map(|k| col[k] * z[k]).sum();
        z[i] = (z[i] - s) / col[i];
    }
    z.iter().map(|v| v * v).sum()
}

/// Solves L Lᵀ x = b in place (L column-major lower triangular from [`cholesky`]).
pub(crate) fn cholesky_solve(l: &[f64], x: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the running CPU has AVX2, the only feature `solve_avx2` is built with.
        return unsafe { solve_avx2(l, x) };
    }
    solve_body(l, x)
}

/// [`cholesky_solve`] compiled for AVX2 (bit-identical, as [`cholesky_avx2`]).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn solve_avx2(l: &[f64], x: &mut [f64]) {
    solve_body(l, x)
}

#[inline(always)]
fn solve_body(l: &[f64], x: &mut [f64]) {
    let n = x.len();
    for j in 0..n {
        let col = &l[j * n..(j + 1) * n];
        x[j] /= col[j];
        let xj = x[j];
        for (xi, lij) in x[j + 1..].iter_mut().zip(&col[j + 1..]) {
            *xi -= lij * xj;
        }
    }
    for i in (0..n).rev() {
        let col = &l[i * n..(i + 1) * n];
        let s = dot(&col[i + 1..], &x[i + 1..]);
        x[i] = (x[i] - s) / col[i];
    }
}

/// The Armijo test (c = 10⁻⁴) of a trial energy `e` against `energy`, `descent` being
/// α∇E·p; at round-off level the energy cannot decide and tiny changes are accepted.
fn decreases(e: f64, energy: f64, descent: f64, scale: f64) -> bool {
    e <= energy + 1e-4 * descent || (e - energy).abs() <= 1e-13 * (energy.abs() + scale)
}

pub(crate) fn inf_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

impl RodModel {
    /// Load scale S in N·m: EI_max/L + Σ|m|(|B| + |B_background(base)|).
    pub(crate) fn moment_scale(&self, loads: &Loads) -> f64 {
        let l = &self.layout;
        let m: f64 = l.modules.iter().map(|m| m.moment).sum();
        l.ei_max / l.length + m * loads.b.norm()
    }

    /// Minimises the energy from `start` (which must be feasible); Newton with a shift that
    /// makes the Hessian positive definite, so the iteration descends even at saddles.
    pub(crate) fn minimise(&self, start: &[f64], loads: &Loads, ws: &mut Workspace) -> Result<Minimum> {
        self.minimise_within(start, loads, ws, self.options.max_iterations, None)
    }

    /// [`RodModel::minimise`] with an iteration limit, giving up early (as not converged)
    /// when a corrector's [`Branch`] bound is broken — its result would be rejected anyway.
    pub(crate) fn minimise_within(
        &self,
        start: &[f64],
        loads: &Loads,
        ws: &mut Workspace,
        max_iterations: usize,
        branch: Option<Branch>,
    ) -> Result<Minimum> {
        let n = self.layout.n_dof;
        let opts = &self.options;
        let scale = self.moment_scale(loads);
        let mut theta = start.to_vec();
        let (chords, evaluated) = match branch.as_ref().and_then(|b| b.chord) {
            Some(factor) => self.chord_steps(&mut theta, loads, ws, factor, scale)?,
            None => (0, false),
        };
        let mut energy = match evaluated {
            true => ws.energy,
            false => match self.evaluate(&theta, loads, ws, true) {
                Some(e) => e,
                None => return Err(self.interpenetration("the starting state", &theta)),
            },
        };
        let mut residual = inf_norm(&ws.grad) / scale;
        let mut indefinite = 0;
        for it in chords..max_iterations {
            if let Some(b) = &branch
                && theta.iter().zip(b.anchor).any(|(x, y)| (x - y).abs() > b.radius)
            {
                return Err(Error::NoConvergence {
                    solver: "rod Newton",
                    residual,
                    iterations: it,
                    detail: "the corrector left the neighbourhood of the branch".into(),
                });
            }
            // Modified Newton: shift until positive definite, on the ladder 1e-8·max|H_ii|·10^k.
            // A failed factorisation bounds the smallest eigenvalue from above; every rung below
            // that bound would fail too and is skipped without factorising.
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
                    return Err(Error::NoConvergence {
                        solver: "rod Newton",
                        residual,
                        iterations: it,
                        detail: "the Hessian could not be made positive definite".into(),
                    });
                }
            }
            if !pd_unshifted {
                indefinite += 1;
                if let Some(b) = branch.as_ref().filter(|b| indefinite > b.max_indefinite) {
                    return Err(Error::NoConvergence {
                        solver: "rod Newton",
                        residual,
                        iterations: it,
                        detail: format!("the Hessian stayed indefinite for {} iterations", b.max_indefinite + 1),
                    });
                }
            }
            for i in 0..n {
                ws.step[i] = -ws.grad[i];
            }
            cholesky_solve(&ws.factor, &mut ws.step);
            let step_norm = inf_norm(&ws.step);
            if residual <= opts.tolerance && (step_norm <= 1e-7 || residual == 0.0) {
                if pd_unshifted && let Some((r, e)) = self.polish(&mut theta, loads, ws, scale, residual) {
                    (residual, energy) = (r, e);
                }
                return Ok(Minimum { theta, iterations: it, residual, stable: pd_unshifted, energy });
            }
            let mut alpha = self.first_step_length(ws, step_norm);
            let slope: f64 = ws.grad.iter().zip(&ws.step).map(|(g, p)| g * p).sum();
            // The first trial is evaluated with derivatives: it is usually accepted, and
            // then the next iteration needs no second evaluation.
            let mut accepted = false;
            let mut with_derivatives = true;
            for _ in 0..60 {
                for ((t, x), p) in ws.trial.iter_mut().zip(&theta).zip(&ws.step) {
                    *t = x + alpha * p;
                }
                let trial = std::mem::take(&mut ws.trial);
                let e = self.evaluate(&trial, loads, ws, with_derivatives);
                ws.trial = trial;
                if e.is_some_and(|e| decreases(e, energy, alpha * slope, scale)) {
                    std::mem::swap(&mut theta, &mut ws.trial);
                    accepted = true;
                    break;
                }
                with_derivatives = false;
                alpha *= 0.5;
            }
            if !accepted {
                return Err(Error::NoConvergence {
                    solver: "rod Newton",
                    residual,
                    iterations: it,
                    detail: "the line search found no decrease of the energy".into(),
                });
            }
            if with_derivatives {
                energy = ws.energy;
            } else {
                let Some(e) = self.evaluate(&theta, loads, ws, true) else {
                    return Err(Error::NoConvergence {
                        solver: "rod Newton",
                        residual,
                        iterations: it,
                        detail: "an accepted state turned infeasible on re-evaluation".into(),
                    });
                };
                energy = e;
            }
            residual = inf_norm(&ws.grad) / scale;
        }
        Err(Error::NoConvergence {
            solver: "rod Newton",
            residual,
            iterations: max_iterations,
            detail: "iteration limit reached".into(),
        })
    }

    /// Chord iterations θ ← θ − α H₀⁻¹∇E(θ) with the Cholesky factor `factor` of a nearby
    /// positive definite Hessian H₀ (the last state's on a continuation path): no assembly
    /// or factorisation but for the last trial, which Newton then continues from. H₀
    /// positive definite makes every step a descent direction, checked by the same Armijo
    /// line search as Newton's. The first step from a converged state is the tangent
    /// predictor. Returns the number of steps taken and whether `ws` holds the full
    /// evaluation (with Hessian) at the final θ.
    fn chord_steps(
        &self,
        theta: &mut Vec<f64>,
        loads: &Loads,
        ws: &mut Workspace,
        factor: &[f64],
        scale: f64,
    ) -> Result<(usize, bool)> {
        const STEPS: usize = 3;
        let Some(mut energy) = self.evaluate_gradient(theta, loads, ws) else {
            return Err(self.interpenetration("the starting state", theta));
        };
        let mut residual = inf_norm(&ws.grad) / scale;
        let mut steps = 0;
        while residual > self.options.tolerance && steps < STEPS {
            let last = steps + 1 == STEPS;
            ws.step.iter_mut().zip(&ws.grad).for_each(|(p, g)| *p = -g);
            cholesky_solve(factor, &mut ws.step);
            let slope: f64 = ws.grad.iter().zip(&ws.step).map(|(g, p)| g * p).sum();
            let step_norm = inf_norm(&ws.step);
            let mut alpha = self.first_step_length(ws, step_norm);
            let mut accepted = None;
            for _ in 0..4 {
                let mut trial = std::mem::take(&mut ws.trial);
                for ((t, x), p) in trial.iter_mut().zip(theta.iter()).zip(&ws.step) {
                    *t = x + alpha * p;
                }
                let e = if last {
                    self.evaluate(&trial, loads, ws, true)
                } else {
                    self.evaluate_gradient(&trial, loads, ws)
                };
                let ok = e.filter(|e| decreases(*e, energy, alpha * slope, scale));
                if ok.is_some() {
                    std::mem::swap(theta, &mut trial);
                }
                ws.trial = trial;
                if ok.is_some() {
                    accepted = ok;
                    break;
                }
                alpha *= 0.5;
            }
            let Some(e) = accepted else {
                // θ stays; its gradient is no longer in `ws`, Newton re-evaluates.
                return Ok((steps, false));
            };
            energy = e;
            steps += 1;
            residual = inf_norm(&ws.grad) / scale;
            if last {
                return Ok((steps, true));
            }
        }
        Ok((steps, false))
    }

    /// Applies the last (unshifted) Newton step `ws.step` of a converged iterate when that
    /// lowers the residual (it usually drops from O(step) to O(step²)): the equilibrium
    /// found then does not depend on how the iteration reached the tolerance (chord or
    /// Newton steps), noise that couplings which difference equilibria, as the heat steps
    /// do, would see. Returns the new residual and energy, or `None` (θ unchanged). The
    /// stability stays that of the iterate, a step of at most 1e-7 rad away.
    fn polish(
        &self,
        theta: &mut [f64],
        loads: &Loads,
        ws: &mut Workspace,
        scale: f64,
        residual: f64,
    ) -> Option<(f64, f64)> {
        let alpha = self.travel_scale(&ws.step, ws.min_gap);
        let mut trial = std::mem::take(&mut ws.trial);
        for ((t, x), p) in trial.iter_mut().zip(theta.iter()).zip(&ws.step) {
            *t = x + alpha * p;
        }
        let e = self.evaluate_gradient(&trial, loads, ws);
        let better = e.map(|e| (inf_norm(&ws.grad) / scale, e)).filter(|(r, _)| *r <= residual);
        if better.is_some() {
            theta.copy_from_slice(&trial);
        }
        ws.trial = trial;
        better
    }

    /// The first trial length α of a line search along `ws.step` (∞-norm `step_norm`): at
    /// most `max_newton_step` rad per unknown, and a total node travel (Σ l|Δθ|) under half
    /// the smallest gap plus the thinnest radius, so no body can pass through another
    /// between two feasible states.
    fn first_step_length(&self, ws: &Workspace, step_norm: f64) -> f64 {
        (self.options.max_newton_step / step_norm).min(1.0).min(self.travel_scale(&ws.step, ws.min_gap))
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

    /// Smallest eigenvalue (N·m/rad²) of the Hessian last assembled in `ws`; cheaper than
    /// [`RodModel::softest_mode`], which also forms the eigenvectors.
    pub(crate) fn smallest_eigenvalue(ws: &Workspace) -> f64 {
        ws.hess.clone().symmetric_eigenvalues().iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// Smallest eigenvalue (N·m/rad²) and its eigenvector of the Hessian last assembled in `ws`.
    pub(crate) fn softest_mode(ws: &Workspace) -> (f64, Vec<f64>) {
        let eig = nalgebra::SymmetricEigen::new(ws.hess.clone());
        let (i, &lam) = eig.eigenvalues.iter().enumerate().min_by(|a, b| a.1.total_cmp(b.1)).unwrap_or((0, &0.0));
        (lam, eig.eigenvectors.column(i).iter().copied().collect())
    }
}
