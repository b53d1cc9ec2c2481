//! Following an equilibrium along a path of controls: pseudo-arclength continuation of the
//! curve ∇E(θ, s) = 0 in the space of node angles θ and path parameter s.
//!
//! The equilibria along a path form curves in (θ, s); the arclength is measured in the
//! shape itself, |Δθ|² + Δs² (θ in rad). Each step moves a distance h along the tangent
//! and corrects by Newton on ∇E = 0 together with t·(Δθ, Δs) = h: the corrector stays on
//! the hyperplane normal to the tangent, so it neither jumps to another equilibrium nor
//! fails where the curve turns back. The scalar shooting unknown M_0 is a poor coordinate
//! for this: a change of M_0 is amplified by every strongly loaded magnet it passes, so
//! its roots crowd together for a wound-up robot (the old follower, which tested
//! continuity on M_0 within 5 % of the load scale, switched between them), and a predictor
//! in M_0 is off by far more than a step of the shape. In θ the Hessian is tridiagonal and
//! every step costs O(n).
//!
//! A step is accepted when the corrector converged, no node angle moved by more than
//! `max_turn`, the corrector moved the predicted point by less than [`MAX_CORRECTION`] of
//! the step (the curve did not bend sharply inside it), s advanced, and the state stayed
//! stable; otherwise h is halved. Along a stable branch the tangent points forward in s.
//! Stability ends where an eigenvalue of the Hessian crosses zero — at a fold (the curve
//! turns back in s) or where another branch crosses (a bifurcation): the step that crosses
//! it is bisected down to the last stable point, and the robot is released just past it
//! (the energy descent of [`descent`](super::descent)). A descent that moves some node by
//! more than [`SNAP_ANGLE`] is a snap; a supercritical bifurcation moves it by an amount
//! that vanishes with the step, and is not. The end state is polished on the shooting
//! equation (eq. 9), whose root must reproduce the followed shape.

use super::chain::Load;
use super::energy::{factor_tridiagonal, solve_tridiagonal};
use super::path::{Jump, PathResult, SNAP_ANGLE};
use super::{PccModel, PccRoot};
use crate::{Error, Result};
use nalgebra::{DMatrix, DVector, Vector2};

/// Controls at a path point: field (T), psi (rad), dead-moment factor.
pub(crate) type Point = (Vector2<f64>, Vec<f64>, f64);

/// Step in s of the finite difference giving the rate of the controls along the path.
const RATE_STEP: f64 = 1e-6;

/// How far past the last stable point the robot is released, as a path fraction.
const PAST_FOLD: f64 = 1e-7;

/// The arclength (rad of shape and path) to which the loss of stability is located: a step
/// that ends unstable is halved until it is this short.
const LOCATE: f64 = 1e-9;

/// Largest distance the corrector may move the predicted point, as a fraction of the step:
/// the predictor's error is κh²/2 for a curve of curvature κ, so this keeps the curve's
/// turn over one step, κh, below about 0.4 rad.
const MAX_CORRECTION: f64 = 0.2;

/// Corrector iterations.
const CORRECTOR_ITERATIONS: usize = 10;

/// Steps and snaps of one path before the follower gives up.
const MAX_STEPS: usize = 100_000;

fn load(p: &Point) -> Load<'_> {
    Load { b: p.0, psi: &p.1, dead: p.2 }
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    let d = a.iter().zip(b).fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
    if d.is_nan() { f64::INFINITY } else { d }
}

/// An equilibrium on the curve: node angles, path parameter, controls, stability.
#[derive(Debug, Clone)]
struct OnCurve {
    theta: Vec<f64>,
    s: f64,
    controls: Point,
    stable: bool,
    iterations: usize,
}

/// Derivatives of the energy at one point, and their factor.
struct Eval {
    grad: Vec<f64>,
    diag: Vec<f64>,
    off: Vec<f64>,
    rate: Vec<f64>,
    pivots: Vec<f64>,
    ratios: Vec<f64>,
}

impl Eval {
    fn new(n: usize) -> Self {
        let v = || vec![0.0; n];
        Eval { grad: v(), diag: v(), off: v(), rate: v(), pivots: v(), ratios: v() }
    }
}

/// The follower of one path.
struct Follower<'a, P: Fn(f64) -> Point> {
    model: &'a PccModel,
    path: P,
    /// Rate of the controls at the current point (d/ds of field, psi, dead factor).
    rate: Point,
    /// Gradient tolerance of the corrector, N·m.
    tol: f64,
    e: Eval,
}

impl<P: Fn(f64) -> Point> Follower<'_, P> {
    fn n(&self) -> usize {
        self.model.chain.n_arcs
    }

    /// The rate of the controls at s: a central difference inside the path, one-sided at
    /// its ends (exact for the affine paths drivers use).
    fn update_rate(&mut self, s: f64) {
        let (a, b) = ((s - RATE_STEP).max(0.0), (s + RATE_STEP).min(1.0));
        let (ca, cb) = ((self.path)(a), (self.path)(b));
        let h = b - a;
        self.rate.0 = (cb.0 - ca.0) / h;
        self.rate.1.clear();
        self.rate.1.extend(cb.1.iter().zip(&ca.1).map(|(x, y)| (x - y) / h));
        self.rate.2 = (cb.2 - ca.2) / h;
    }

    /// Gradient, Hessian and s-rate of the gradient at (θ, controls) into `self.e`; the
    /// largest |∂E/∂θ_k|.
    fn evaluate(&mut self, theta: &[f64], controls: &Point) -> f64 {
        let l = load(controls);
        let e = &mut self.e;
        self.model.chain.energy_derivatives(theta, &l, &mut e.grad, &mut e.diag, &mut e.off);
        self.model.chain.gradient_rate(theta, &l, &load(&self.rate), &mut e.rate);
        let g = e.grad.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        if g.is_nan() { f64::INFINITY } else { g }
    }

    /// Whether the Hessian in `self.e` is positive definite (leaving its factor there).
    fn positive_definite(&mut self) -> bool {
        let e = &mut self.e;
        factor_tridiagonal(&e.diag, &e.off, 0.0, &mut e.pivots, &mut e.ratios)
    }

    /// The unit tangent (t_θ, t_s) at a stable point evaluated in `self.e`: H t_θ = −∂_s∇E t_s,
    /// t_s > 0.
    fn tangent(&mut self) -> Vec<f64> {
        let n = self.n();
        let mut t = vec![0.0; n + 1];
        t.iter_mut().zip(&self.e.rate).for_each(|(t, r)| *t = -r);
        solve_tridiagonal(&self.e.pivots, &self.e.ratios, &mut t[..n]);
        t[n] = 1.0;
        let norm = t.iter().map(|x| x * x).sum::<f64>().sqrt();
        t.iter_mut().for_each(|x| *x /= norm);
        t
    }

    /// The pseudo-arclength corrector from `from` along `t` by arclength `h`: Newton on
    /// ∇E(θ, s) = 0, t·((θ, s) − (θ₀, s₀)) = h, with the bordered Jacobian
    /// [[H, ∂_s∇E], [tᵀ]]. The new point and how far it moved from the predicted one.
    fn correct(&mut self, from: &OnCurve, t: &[f64], h: f64) -> Option<(OnCurve, f64)> {
        let n = self.n();
        let mut theta: Vec<f64> = from.theta.iter().zip(t).map(|(a, b)| a + h * b).collect();
        let mut s = from.s + h * t[n];
        let (theta_p, s_p) = (theta.clone(), s);
        for it in 0..CORRECTOR_ITERATIONS {
            if !(0.0..=1.0 + 1e-6).contains(&s) {
                return None;
            }
            let controls = (self.path)(s);
            if self.model.check_load(&load(&controls)).is_err() {
                return None;
            }
            let g = self.evaluate(&theta, &controls);
            let along: f64 =
                theta.iter().zip(&from.theta).zip(t).map(|((a, b), c)| (a - b) * c).sum::<f64>() + (s - from.s) * t[n];
            let c = along - h;
            let round_off =
                8.0 * f64::EPSILON * (1.0 + s + theta.iter().zip(t).map(|(a, b)| (a * b).abs()).sum::<f64>());
            if g <= self.tol && c.abs() <= 1e-9 * h + round_off {
                let moved = max_diff(&theta, &theta_p).hypot(s - s_p);
                let stable = self.positive_definite();
                return Some((OnCurve { theta, s, controls, stable, iterations: it }, moved));
            }
            if !g.is_finite() {
                return None;
            }
            // the bordered system, dense: (n + 1)² is small, and it stays regular at folds
            let e = &self.e;
            let mut a = DMatrix::<f64>::zeros(n + 1, n + 1);
            let mut rhs = DVector::<f64>::zeros(n + 1);
            for k in 0..n {
                a[(k, k)] = e.diag[k];
                if k + 1 < n {
                    a[(k, k + 1)] = e.off[k];
                    a[(k + 1, k)] = e.off[k];
                }
                a[(k, n)] = e.rate[k];
                a[(n, k)] = t[k];
                rhs[k] = -e.grad[k];
            }
            a[(n, n)] = t[n];
            rhs[n] = -c;
            let delta = a.lu().solve(&rhs)?;
            if !delta.iter().all(|d| d.is_finite()) {
                return None;
            }
            for k in 0..n {
                theta[k] += delta[k];
            }
            s += delta[n];
        }
        None
    }

    /// One corrected step with the continuity tests (see the module docs).
    fn step(&mut self, from: &OnCurve, t: &[f64], h: f64) -> Option<OnCurve> {
        let (p, moved) = self.correct(from, t, h)?;
        let turn = max_diff(&p.theta, &from.theta);
        (moved <= MAX_CORRECTION * h + 1e-12 && turn <= self.model.options.max_turn).then_some(p)
    }

    /// Newton on ∇E(θ, 1) = 0 from `p` (s ≈ 1) moved along its tangent to s = 1; the end
    /// state if it converges, stays stable and moves the shape little.
    fn finish(&mut self, p: &OnCurve) -> Option<OnCurve> {
        if p.s == 1.0 {
            return Some(p.clone());
        }
        let n = self.n();
        let controls = (self.path)(1.0);
        self.evaluate(&p.theta, &p.controls);
        if !self.positive_definite() {
            return None;
        }
        let t = self.tangent();
        let mut theta: Vec<f64> = p.theta.iter().zip(&t).map(|(a, b)| a + (1.0 - p.s) / t[n] * b).collect();
        for it in 0..CORRECTOR_ITERATIONS {
            let g = self.evaluate(&theta, &controls);
            let stable = self.positive_definite();
            if g <= self.tol {
                return (stable && max_diff(&theta, &p.theta) <= 1e-3).then_some(OnCurve {
                    theta,
                    s: 1.0,
                    controls,
                    stable,
                    iterations: p.iterations + it,
                });
            }
            if !stable || !g.is_finite() {
                return None;
            }
            let mut step: Vec<f64> = self.e.grad.iter().map(|g| -g).collect();
            solve_tridiagonal(&self.e.pivots, &self.e.ratios, &mut step);
            theta.iter_mut().zip(&step).for_each(|(a, d)| *a += d);
        }
        None
    }
}

impl PccModel {
    /// Follows the equilibrium `start` (at `path(0)`) to `path(1)`, the path giving the
    /// field, psi and dead-moment factor at every s ∈ [0, 1] (see the module docs).
    pub(crate) fn follow_load(&self, start: PccRoot, path: impl Fn(f64) -> Point) -> Result<PathResult> {
        let opts = self.options;
        let (c0, c1, cm) = (path(0.0), path(1.0), path(0.5));
        self.check_load(&load(&c0))?;
        self.check_load(&load(&c1))?;
        let scale_of = |c: &Point| self.chain.load_scale(&load(c));
        let s_ref = scale_of(&c0).max(scale_of(&c1)).max(scale_of(&cm));
        if s_ref == 0.0 || self.chain.n_arcs == 0 {
            // no load anywhere on the path, or no arc to bend: one equilibrium
            let root = self.newton_load(&load(&c1), start.base_moment)?;
            return Ok(PathResult { end: root, steps: 0, jumps: Vec::new() });
        }
        let n = self.chain.n_arcs;
        let mut f = Follower {
            model: self,
            path,
            rate: (Vector2::zeros(), Vec::new(), 0.0),
            tol: 1e-12 * (s_ref + self.chain.stiffest),
            e: Eval::new(n),
        };
        let mut jumps = Vec::new();
        f.update_rate(0.0);
        let mut cur = self.settle(&mut f, start, c0, &mut jumps)?;
        let mut h = 4.0 * opts.max_turn;
        let mut steps = 0;
        loop {
            steps += 1;
            if steps > MAX_STEPS {
                return Err(self.stalled(&cur, steps, "too many continuation steps"));
            }
            f.evaluate(&cur.theta, &cur.controls);
            f.positive_definite();
            let t = f.tangent();
            // Caps: Δs ≤ max_step, h ≤ 4 max_turn, and the step ends at s = 1 at the latest.
            h = h.min(opts.max_step / t[n]).min(4.0 * opts.max_turn);
            let last = cur.s + h * t[n] >= 1.0;
            if last {
                h = (1.0 - cur.s) / t[n];
            }
            let trial = f.step(&cur, &t, h);
            let last_stable_step = trial.as_ref().is_some_and(|p| !p.stable);
            match trial {
                Some(p) if !p.stable && h > LOCATE => {
                    // Stability ends within this step, or the step jumped onto another
                    // (unstable) piece of curve: shorten it until a step stays stable or the
                    // loss is located to within LOCATE.
                }
                Some(_) if last_stable_step => {
                    // Stability is lost within LOCATE of the current point: release the robot
                    // just past it.
                    let s_after = (cur.s + PAST_FOLD).min(1.0);
                    let controls = (f.path)(s_after);
                    let after = self.snap(&cur.theta, &load(&controls))?;
                    let mut theta = vec![0.0; n];
                    self.chain.node_angles(after.base_moment, &load(&controls), &mut theta);
                    if max_diff(&theta, &cur.theta) > SNAP_ANGLE {
                        let before = self.root_of(&cur.theta, &cur.controls);
                        jumps.push(Jump { s_before: cur.s, before, s_after, after });
                    }
                    if s_after >= 1.0 {
                        return Ok(PathResult { end: after, steps, jumps });
                    }
                    cur = OnCurve { theta, s: s_after, controls, stable: true, iterations: after.iterations };
                    f.update_rate(s_after);
                    h = 4.0 * opts.max_turn;
                    continue;
                }
                Some(p) if p.s >= cur.s => {
                    if last || p.s >= 1.0 {
                        if let Some(end) = f.finish(&p) {
                            let root = self.polish(&end.theta, &load(&end.controls), end.iterations)?;
                            return Ok(PathResult { end: root, steps, jumps });
                        }
                    } else {
                        if p.iterations <= 3 {
                            h *= 2.0;
                        }
                        f.update_rate(p.s);
                        cur = p;
                        continue;
                    }
                }
                _ => {}
            }
            h *= 0.5;
            if h < opts.min_step {
                return Err(self.stalled(&cur, steps, "no step stays on the branch"));
            }
        }
    }

    /// The start as node angles, an equilibrium at path(0) and stable: as given when it is
    /// one; else released there (a recorded jump if that moves it).
    fn settle<P: Fn(f64) -> Point>(
        &self,
        f: &mut Follower<'_, P>,
        start: PccRoot,
        c0: Point,
        jumps: &mut Vec<Jump>,
    ) -> Result<OnCurve> {
        let l0 = load(&c0);
        let mut theta = vec![0.0; self.chain.n_arcs];
        self.chain.node_angles(start.base_moment, &l0, &mut theta);
        let g = f.evaluate(&theta, &c0);
        if g <= f.tol && f.positive_definite() {
            return Ok(OnCurve { theta, s: 0.0, controls: c0, stable: true, iterations: start.iterations });
        }
        let after = self.snap(&theta, &l0)?;
        let mut settled = vec![0.0; theta.len()];
        self.chain.node_angles(after.base_moment, &l0, &mut settled);
        if max_diff(&settled, &theta) > SNAP_ANGLE {
            jumps.push(Jump { s_before: 0.0, before: start, s_after: 0.0, after });
        }
        Ok(OnCurve { theta: settled, s: 0.0, controls: c0, stable: true, iterations: after.iterations })
    }

    /// The root report of node angles `theta` (no polish: for the state before a jump).
    fn root_of(&self, theta: &[f64], controls: &Point) -> PccRoot {
        let l = load(controls);
        self.root(self.chain.base_moment_of(theta, &l), 0, &l)
    }

    fn stalled(&self, at: &OnCurve, steps: usize, why: &str) -> Error {
        Error::NoConvergence {
            solver: "pcc continuation",
            // the shooting residual of the last point reached
            residual: self.root_of(&at.theta, &at.controls).residual,
            iterations: steps,
            detail: format!(
                "{why} at {:.6} of the path (base moment {:.3e} N·m)",
                at.s,
                self.chain.base_moment_of(&at.theta, &load(&at.controls))
            ),
        }
    }
}
