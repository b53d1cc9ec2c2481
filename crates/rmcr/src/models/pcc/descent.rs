//! Where the robot goes when its branch ends: a descent of the total energy (see
//! [`energy`](super::energy)) from the last state on the branch, started along the softest
//! mode, as the rod model snaps.
//!
//! At a fold the Hessian's smallest eigenvalue vanishes and, just beyond it, the energy
//! falls along that eigenvector on one side; the robot moves that way until it comes to
//! rest at a minimum. So the state is pushed a little along ± the softest mode (the side of
//! lower energy), and the energy is minimised by Newton's method on the tridiagonal
//! Hessian, shifted until positive definite (so it descends at saddles too), with an
//! Armijo line search. The minimum found is then polished on the shooting equation, and
//! the shape of the polished root must be the minimiser's: a robot whose shooting is too
//! ill-conditioned to reproduce its own equilibrium is refused, not misreported.

use super::chain::Load;
use super::energy::{factor_tridiagonal, solve_tridiagonal};
use super::{PccModel, PccRoot};
use crate::{Error, Result};

/// Pushes along the softest mode tried, rad (largest node-angle change), in order.
const PUSHES: [f64; 3] = [0.05, 0.02, 0.005];

/// Newton iterations of one minimisation.
const MAX_ITERATIONS: usize = 500;

/// Largest change of any node angle in one Newton step, rad.
const MAX_STEP: f64 = 0.5;

/// Scratch of a minimisation.
struct Scratch {
    grad: Vec<f64>,
    diag: Vec<f64>,
    off: Vec<f64>,
    pivots: Vec<f64>,
    ratios: Vec<f64>,
    step: Vec<f64>,
    trial: Vec<f64>,
}

impl Scratch {
    fn new(n: usize) -> Self {
        let v = || vec![0.0; n];
        Scratch { grad: v(), diag: v(), off: v(), pivots: v(), ratios: v(), step: v(), trial: v() }
    }
}

impl PccModel {
    /// Gradient scale (N·m) of the minimiser's tolerance: the load scale plus the stiffest
    /// arc's EI/L (the moment that bends it by one radian).
    fn gradient_scale(&self, l: &Load) -> f64 {
        self.chain.load_scale(l) + self.chain.stiffest
    }

    /// Minimises the energy from node angles `theta` (in place) under `l`; returns the
    /// iterations. Converged when ‖∇E‖∞ ≤ 10⁻¹¹ of the gradient scale.
    fn minimise(&self, theta: &mut [f64], l: &Load, w: &mut Scratch) -> Result<usize> {
        let tol = 1e-11 * self.gradient_scale(l);
        let mut e = self.chain.energy_derivatives(theta, l, &mut w.grad, &mut w.diag, &mut w.off);
        for it in 0..MAX_ITERATIONS {
            let g = w.grad.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
            if !g.is_finite() {
                break;
            }
            if g <= tol {
                return Ok(it);
            }
            // shift the Hessian until positive definite (modified Newton)
            let top = w.diag.iter().fold(0.0_f64, |m, x| m.max(x.abs())).max(1e-300);
            let mut shift = 0.0;
            while !factor_tridiagonal(&w.diag, &w.off, shift, &mut w.pivots, &mut w.ratios) {
                shift = if shift == 0.0 { 1e-10 * top } else { shift * 10.0 };
                if shift > 1e6 * top {
                    break;
                }
            }
            w.step.iter_mut().zip(&w.grad).for_each(|(p, g)| *p = -g);
            solve_tridiagonal(&w.pivots, &w.ratios, &mut w.step);
            let longest = w.step.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
            let slope: f64 = w.step.iter().zip(&w.grad).map(|(p, g)| p * g).sum();
            if !(longest.is_finite() && slope < 0.0) {
                break;
            }
            let mut alpha = (MAX_STEP / longest).min(1.0);
            let mut accepted = false;
            for _ in 0..60 {
                for ((x, a), d) in w.trial.iter_mut().zip(theta.iter()).zip(&w.step) {
                    *x = a + alpha * d;
                }
                let et = self.chain.energy(&w.trial, l);
                let flat = (et - e).abs() <= 1e-15 * (e.abs() + self.gradient_scale(l));
                if et <= e + 1e-4 * alpha * slope || flat {
                    accepted = true;
                    break;
                }
                alpha *= 0.5;
            }
            if !accepted {
                break;
            }
            theta.copy_from_slice(&w.trial);
            e = self.chain.energy_derivatives(theta, l, &mut w.grad, &mut w.diag, &mut w.off);
            let _ = it;
        }
        let g = w.grad.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        Err(Error::NoConvergence {
            solver: "pcc energy descent",
            residual: g / self.gradient_scale(l),
            iterations: MAX_ITERATIONS,
            detail: "the energy minimisation after the branch ended did not converge".into(),
        })
    }

    /// The unit-∞-norm eigenvector of the smallest eigenvalue of the Hessian in `w`.
    fn softest_mode(w: &Scratch) -> Vec<f64> {
        let n = w.diag.len();
        let h = nalgebra::DMatrix::from_fn(n, n, |i, k| {
            if i == k {
                w.diag[i]
            } else if k == i + 1 {
                w.off[i]
            } else if i == k + 1 {
                w.off[k]
            } else {
                0.0
            }
        });
        let eig = nalgebra::SymmetricEigen::new(h);
        let i = eig.eigenvalues.iter().enumerate().min_by(|a, b| a.1.total_cmp(b.1)).map_or(0, |(i, _)| i);
        let v: Vec<f64> = eig.eigenvectors.column(i).iter().copied().collect();
        let top = v.iter().fold(0.0_f64, |m, x| m.max(x.abs())).max(1e-300);
        v.into_iter().map(|x| x / top).collect()
    }

    /// The stable state the robot reaches under `to` when released from the shape with
    /// node angles `from` (its last state on an ended branch): pushed along the softest
    /// mode, minimised, polished on the shooting equation; repeated from saddles.
    pub(crate) fn snap(&self, from: &[f64], to: &Load) -> Result<PccRoot> {
        self.check_load(to)?;
        let n = self.chain.n_arcs;
        if n == 0 || self.chain.load_scale(to) == 0.0 {
            // no unknown angle, or no load at all: one equilibrium
            return self.newton_load(to, self.chain.base_moment_of(from, to));
        }
        let mut theta = from.to_vec();
        let mut w = Scratch::new(n);
        let mut last: Option<PccRoot> = None;
        for _ in 0..6 {
            self.chain.energy_derivatives(&theta, to, &mut w.grad, &mut w.diag, &mut w.off);
            let v = Self::softest_mode(&w);
            let mut best: Option<(f64, Vec<f64>)> = None;
            for eps in PUSHES {
                for sign in [1.0, -1.0] {
                    let t: Vec<f64> = theta.iter().zip(&v).map(|(a, b)| a + sign * eps * b).collect();
                    let e = self.chain.energy(&t, to);
                    if e.is_finite() && best.as_ref().is_none_or(|(be, _)| e < *be) {
                        best = Some((e, t));
                    }
                }
                if best.is_some() {
                    break;
                }
            }
            let Some((_, mut start)) = best else { break };
            let iterations = self.minimise(&mut start, to, &mut w)?;
            let root = self.polish(&start, to, iterations)?;
            if root.stable {
                return Ok(root);
            }
            last = Some(root);
            theta = start;
        }
        Err(Error::NoConvergence {
            solver: "pcc snap",
            residual: last.map_or(0.0, |r| r.residual),
            iterations: last.map_or(0, |r| r.iterations),
            detail: "no stable state found after the branch ended: every descent stopped at a saddle".into(),
        })
    }

    /// The shooting root of the minimiser's node angles `theta`: Newton from their base
    /// moment, whose shape must reproduce `theta` (else the shooting is too ill-conditioned
    /// for this robot and the answer would be another equilibrium's).
    pub(crate) fn polish(&self, theta: &[f64], l: &Load, iterations: usize) -> Result<PccRoot> {
        let m0 = self.chain.base_moment_of(theta, l);
        let mut root = self.newton_load(l, m0)?;
        root.iterations += iterations;
        let mut shape = vec![0.0; theta.len()];
        self.chain.node_angles(root.base_moment, l, &mut shape);
        let off = shape.iter().zip(theta).fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
        if !(off <= 1e-3) {
            return Err(self.ill_conditioned(&root, l, off));
        }
        Ok(root)
    }

    /// The error for a robot whose shooting cannot resolve its shape (`root`: the shooting
    /// root whose shape is `off` rad from the energy minimum's).
    pub(crate) fn ill_conditioned(&self, root: &PccRoot, l: &Load, off: f64) -> Error {
        let m0 = root.base_moment;
        let a = self.chain.sensitivity(m0, l);
        Error::NoConvergence {
            solver: "pcc shooting",
            residual: root.residual,
            iterations: root.iterations,
            detail: format!(
                "the shooting equation is too ill-conditioned for this robot in this field: a change of one part in 10¹⁶ of the base moment turns the shape by {:.1e} rad, and the root's shape is {off:.1e} rad off the energy minimum (strongly loaded magnets in series); use the rod model",
                a * m0.abs().max(self.chain.load_scale(l)) * f64::EPSILON
            ),
        }
    }
}
