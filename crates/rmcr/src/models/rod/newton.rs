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
#[inline]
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

/// Cholesky factor of `a + shift·I` into `l`, column-major (column j holds L_ij, i ≥ j);
/// false if not positive definite. Right-looking: each column update is an axpy on
/// contiguous memory, which vectorises.
pub(crate) fn cholesky(a: &DMatrix<f64>, shift: f64, l: &mut [f64]) -> bool {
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
            return false;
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
    true
}

/// Solves L Lᵀ x = b in place (L column-major lower triangular from [`cholesky`]).
pub(crate) fn cholesky_solve(l: &[f64], x: &mut [f64]) {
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

fn inf_norm(v: &[f64]) -> f64 {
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
    /// when an iterate strays more than `anchor.1` rad from `anchor.0` — a continuation
    /// corrector that does so would be rejected anyway.
    pub(crate) fn minimise_within(
        &self,
        start: &[f64],
        loads: &Loads,
        ws: &mut Workspace,
        max_iterations: usize,
        anchor: Option<(&[f64], f64)>,
    ) -> Result<Minimum> {
        let n = self.layout.n_dof;
        let opts = &self.options;
        let scale = self.moment_scale(loads);
        let mut theta = start.to_vec();
        let Some(mut energy) = self.evaluate(&theta, loads, ws, true) else {
            return Err(Error::Invalid { message: "the starting state interpenetrates".into() });
        };
        let mut residual = inf_norm(&ws.grad) / scale;
        for it in 0..max_iterations {
            if let Some((a, limit)) = anchor
                && theta.iter().zip(a).any(|(x, y)| (x - y).abs() > limit)
            {
                return Err(Error::NoConvergence {
                    solver: "rod Newton",
                    residual,
                    iterations: it,
                    detail: "the corrector left the neighbourhood of the branch".into(),
                });
            }
            // Modified Newton: shift until positive definite.
            let diag = (0..n).fold(0.0_f64, |m, i| m.max(ws.hess[(i, i)].abs())).max(1e-300);
            let mut shift = 0.0;
            let mut pd_unshifted = true;
            while !cholesky(&ws.hess, shift, &mut ws.factor) {
                pd_unshifted = false;
                shift = if shift == 0.0 { 1e-8 * diag } else { shift * 10.0 };
                if !shift.is_finite() || shift > 1e12 * diag {
                    return Err(Error::NoConvergence {
                        solver: "rod Newton",
                        residual,
                        iterations: it,
                        detail: "the Hessian could not be made positive definite".into(),
                    });
                }
            }
            for i in 0..n {
                ws.step[i] = -ws.grad[i];
            }
            cholesky_solve(&ws.factor, &mut ws.step);
            let step_norm = inf_norm(&ws.step);
            if residual <= opts.tolerance && (step_norm <= 1e-7 || residual == 0.0) {
                return Ok(Minimum { theta, iterations: it, residual, stable: pd_unshifted, energy });
            }
            // Cap the step: at most `max_newton_step` rad per unknown, and a total node
            // travel (Σ l|Δθ|) under half the smallest gap plus the thinnest radius, so no
            // body can pass through another between two feasible states.
            let mut alpha = (opts.max_newton_step / step_norm).min(1.0);
            if opts.contact && !self.pairs.is_empty() {
                let travel: f64 =
                    self.layout.elements.iter().filter_map(|e| e.dof.map(|d| e.length * ws.step[d].abs())).sum();
                let gap = ws.min_gap;
                let limit = 0.5 * gap + self.thinnest_radius;
                if alpha * travel > limit {
                    alpha = limit / travel;
                }
            }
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
                if let Some(e) = e {
                    let armijo = e <= energy + 1e-4 * alpha * slope;
                    // At round-off level the energy cannot decide; accept tiny changes.
                    let flat = (e - energy).abs() <= 1e-13 * (energy.abs() + scale);
                    if armijo || flat {
                        std::mem::swap(&mut theta, &mut ws.trial);
                        accepted = true;
                        break;
                    }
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
