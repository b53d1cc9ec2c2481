//! Minimisation by Newton's method with a modified-Newton shift, chord steps from a stored
//! factor, and a backtracking Armijo line search that never accepts an infeasible point.
//!
//! Each iteration factorises H + τI with τ on the ladder 0, 10⁻⁸·max|H_ii|·10ᵏ, taking the
//! first rung that is positive definite, so every step is a descent direction, also at
//! saddles; a failed factorisation bounds λ_min from above and the rungs below that bound
//! are skipped unfactorised. The step d = −(H + τI)⁻¹∇ is capped at `max_step` per unknown
//! and by the problem's [`Problem::step_limit`], then halved until the energy decreases
//! (Armijo, c = 10⁻⁴; at round-off level, |ΔE| ≤ 10⁻¹³(|E| + S), a step is accepted when
//! the energy cannot decide). Converged: ‖∇‖∞ ≤ tol·S and a Newton step below
//! `step_tolerance`, S = [`Problem::scale`]; or, for a gradient whose round-off keeps it
//! above tol·S, a positive definite Hessian and a Newton step below `step_floor` (the
//! minimum located to that accuracy). The converged point is polished with its last
//! unshifted Newton step when that lowers the residual. Stable: the unshifted Hessian
//! factorised.

use super::{Factor, Level, Problem, SymmetricMatrix, inf_norm};
use crate::{Error, Result};

/// The factor type of a problem's Hessian.
pub type FactorOf<P> = <<P as Problem>::Hessian as SymmetricMatrix>::Factor;

/// Solver settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Relative tolerance on ‖∇‖∞ / scale.
    pub tolerance: f64,
    /// Iteration limit (chord steps count).
    pub max_iterations: usize,
    /// Largest change of one unknown per step.
    pub max_step: f64,
    /// A converged point's Newton step must be below this (per unknown).
    pub step_tolerance: f64,
    /// A point with a positive definite Hessian whose Newton step is at most this (per
    /// unknown) is converged whatever its residual: the minimum is located to that
    /// accuracy, and a gradient whose round-off exceeds `tolerance · scale` (large forces
    /// that cancel, as in a stiff contact) cannot get lower. 0 turns the test off.
    pub step_floor: f64,
    /// Name in errors ("rod Newton").
    pub solver: &'static str,
}

/// The bounds of a continuation corrector, beyond which its result would be rejected, and
/// the factor for its chord steps.
#[derive(Debug, Clone, Copy)]
pub struct Corrector<'a, F> {
    /// The last point on the branch.
    pub anchor: &'a [f64],
    /// Largest [`Problem::distance`] of an iterate from `anchor`.
    pub radius: f64,
    /// Iterations with an indefinite Hessian allowed (a stable branch's corrector that keeps
    /// meeting negative curvature has left it).
    pub max_indefinite: usize,
    /// Cholesky factor of a nearby positive definite Hessian (the anchor's), for up to
    /// three chord steps before Newton's.
    pub chord: Option<&'a F>,
}

/// A converged minimisation.
#[derive(Debug, Clone, PartialEq)]
pub struct Minimum {
    /// The minimiser.
    pub x: Vec<f64>,
    /// Iterations (chord steps included).
    pub iterations: usize,
    /// ‖∇‖∞ / scale.
    pub residual: f64,
    /// Whether the unshifted Hessian was positive definite.
    pub stable: bool,
    /// Value at `x`.
    pub energy: f64,
}

/// The solver's reused buffers; after a converged solve, `factor` holds the Cholesky factor
/// of the last Hessian (unshifted when the minimum is stable).
#[derive(Debug, Clone, Default)]
pub struct Buffers<F> {
    /// The last Newton (or chord) step.
    pub step: Vec<f64>,
    trial: Vec<f64>,
    /// The last factor.
    pub factor: F,
}

impl<F> Buffers<F> {
    fn resize(&mut self, n: usize) {
        self.step.resize(n, 0.0);
        self.trial.resize(n, 0.0);
    }
}

/// The Armijo test (c = 10⁻⁴) of a trial value `e` against `energy`, `descent` being
/// α∇E·p; at round-off level the energy cannot decide and tiny changes are accepted.
fn decreases(e: f64, energy: f64, descent: f64, scale: f64) -> bool {
    e <= energy + 1e-4 * descent || (e - energy).abs() <= 1e-13 * (energy.abs() + scale)
}

fn no_convergence(opts: &Options, residual: f64, iterations: usize, detail: impl Into<String>) -> Error {
    Error::NoConvergence { solver: opts.solver, residual, iterations, detail: detail.into() }
}

/// The first trial length α along `step` (∞-norm `step_norm`): at most `max_step` per
/// unknown and the problem's [`Problem::step_limit`].
fn first_step_length<P: Problem>(p: &P, ws: &P::Scratch, step: &[f64], step_norm: f64, opts: &Options) -> f64 {
    (opts.max_step / step_norm).min(1.0).min(p.step_limit(step, ws))
}

/// Minimises `problem` from `start` (which must be feasible). With a `corrector`, gives up
/// early (as not converged) when its bounds are broken, and starts with chord steps when it
/// carries a factor.
pub fn minimise<P: Problem>(
    problem: &P,
    start: &[f64],
    ws: &mut P::Scratch,
    buf: &mut Buffers<FactorOf<P>>,
    opts: &Options,
    corrector: Option<&Corrector<FactorOf<P>>>,
) -> Result<Minimum> {
    let n = problem.dim();
    buf.resize(n);
    let scale = problem.scale();
    let mut x = start.to_vec();
    let (chords, evaluated) = match corrector.and_then(|c| c.chord) {
        Some(factor) => chord_steps(problem, &mut x, ws, buf, factor, scale, opts)?,
        None => (0, None),
    };
    let mut energy = match evaluated {
        Some(e) => e,
        None => match problem.evaluate(&x, Level::Hessian, ws) {
            Some(e) => e,
            None => return Err(problem.infeasible_start(&x, ws)),
        },
    };
    let mut residual = inf_norm(problem.gradient(ws)) / scale;
    let mut indefinite = 0;
    for it in chords..opts.max_iterations {
        if let Some(c) = corrector
            && problem.distance(&x, c.anchor) > c.radius
        {
            return Err(no_convergence(opts, residual, it, "the corrector left the neighbourhood of the branch"));
        }
        let pd_unshifted = shifted_factor(problem.hessian(ws), &mut buf.factor)
            .ok_or_else(|| no_convergence(opts, residual, it, "the Hessian could not be made positive definite"))?;
        if !pd_unshifted {
            indefinite += 1;
            if let Some(c) = corrector.filter(|c| indefinite > c.max_indefinite) {
                let detail = format!("the Hessian stayed indefinite for {} iterations", c.max_indefinite + 1);
                return Err(no_convergence(opts, residual, it, detail));
            }
        }
        for (s, g) in buf.step.iter_mut().zip(problem.gradient(ws)) {
            *s = -g;
        }
        buf.factor.solve_in_place(&mut buf.step);
        let step_norm = inf_norm(&buf.step);
        let located = pd_unshifted && step_norm <= opts.step_floor;
        if located || residual <= opts.tolerance && (step_norm <= opts.step_tolerance || residual == 0.0) {
            if pd_unshifted && let Some((r, e)) = polish(problem, &mut x, ws, buf, scale, residual) {
                (residual, energy) = (r, e);
            }
            return Ok(Minimum { x, iterations: it, residual, stable: pd_unshifted, energy });
        }
        let mut alpha = first_step_length(problem, ws, &buf.step, step_norm, opts);
        let slope: f64 = problem.gradient(ws).iter().zip(&buf.step).map(|(g, p)| g * p).sum();
        // The first trial is evaluated with derivatives: it is usually accepted, and then
        // the next iteration needs no second evaluation.
        let mut accepted = None;
        let mut level = Level::Hessian;
        for _ in 0..60 {
            problem.retract(&x, &buf.step, alpha, &mut buf.trial);
            let e = problem.evaluate(&buf.trial, level, ws);
            if let Some(e) = e.filter(|e| decreases(*e, energy, alpha * slope, scale)) {
                std::mem::swap(&mut x, &mut buf.trial);
                accepted = Some(e);
                break;
            }
            level = Level::Value;
            alpha *= 0.5;
        }
        let Some(e) = accepted else {
            return Err(no_convergence(opts, residual, it, "the line search found no decrease of the energy"));
        };
        if level == Level::Hessian {
            energy = e;
        } else {
            let Some(e) = problem.evaluate(&x, Level::Hessian, ws) else {
                return Err(no_convergence(opts, residual, it, "an accepted state turned infeasible on re-evaluation"));
            };
            energy = e;
        }
        residual = inf_norm(problem.gradient(ws)) / scale;
    }
    Err(no_convergence(opts, residual, opts.max_iterations, "iteration limit reached"))
}

/// Factorises H + τI on the shift ladder 0, 10⁻⁸·max|H_ii|·10ᵏ (k ≤ 20): `Some(true)` when
/// the unshifted H is positive definite, `Some(false)` when a shift was needed, `None` when
/// no rung up to 10¹²·max|H_ii| factorises. A failed factorisation bounds the smallest
/// eigenvalue from above; every rung below that bound would fail too and is skipped
/// without factorising.
pub fn shifted_factor<H: SymmetricMatrix>(h: &H, factor: &mut H::Factor) -> Option<bool> {
    let mut shift = 0.0;
    let mut diag = None;
    let mut pd_unshifted = true;
    while let Err(more) = h.cholesky(shift, factor) {
        pd_unshifted = false;
        let diag = *diag.get_or_insert_with(|| h.max_abs_diagonal().max(1e-300));
        let bound = shift + more;
        shift = if shift == 0.0 { 1e-8 * diag } else { shift * 10.0 };
        while shift <= bound && shift <= 1e12 * diag {
            shift *= 10.0;
        }
        if !shift.is_finite() || shift > 1e12 * diag {
            return None;
        }
    }
    Some(pd_unshifted)
}

/// Chord iterations x ← x − α H₀⁻¹∇(x) with the factor of a nearby positive definite
/// Hessian H₀ (the last point's on a continuation path): no assembly or factorisation but
/// for the last trial, which Newton then continues from. H₀ positive definite makes every
/// step a descent direction, checked by the same Armijo line search as Newton's. The first
/// step from a converged point is the tangent predictor. Returns the number of steps taken
/// and, when `ws` holds the full evaluation (with Hessian) at the final x, its value.
fn chord_steps<P: Problem>(
    problem: &P,
    x: &mut Vec<f64>,
    ws: &mut P::Scratch,
    buf: &mut Buffers<FactorOf<P>>,
    factor: &FactorOf<P>,
    scale: f64,
    opts: &Options,
) -> Result<(usize, Option<f64>)> {
    const STEPS: usize = 3;
    let Some(mut energy) = problem.evaluate(x, Level::Gradient, ws) else {
        return Err(problem.infeasible_start(x, ws));
    };
    let mut residual = inf_norm(problem.gradient(ws)) / scale;
    let mut steps = 0;
    while residual > opts.tolerance && steps < STEPS {
        let last = steps + 1 == STEPS;
        for (s, g) in buf.step.iter_mut().zip(problem.gradient(ws)) {
            *s = -g;
        }
        factor.solve_in_place(&mut buf.step);
        let slope: f64 = problem.gradient(ws).iter().zip(&buf.step).map(|(g, p)| g * p).sum();
        let step_norm = inf_norm(&buf.step);
        let mut alpha = first_step_length(problem, ws, &buf.step, step_norm, opts);
        let mut accepted = None;
        let level = if last { Level::Hessian } else { Level::Gradient };
        for _ in 0..4 {
            problem.retract(x, &buf.step, alpha, &mut buf.trial);
            let e = problem.evaluate(&buf.trial, level, ws).filter(|e| decreases(*e, energy, alpha * slope, scale));
            if e.is_some() {
                std::mem::swap(x, &mut buf.trial);
                accepted = e;
                break;
            }
            alpha *= 0.5;
        }
        let Some(e) = accepted else {
            // x stays; its gradient is no longer in `ws`, Newton re-evaluates.
            return Ok((steps, None));
        };
        energy = e;
        steps += 1;
        residual = inf_norm(problem.gradient(ws)) / scale;
        if last {
            return Ok((steps, Some(energy)));
        }
    }
    Ok((steps, None))
}

/// Applies the last (unshifted) Newton step `buf.step` of a converged point when that
/// lowers the residual (it usually drops from O(step) to O(step²)): the minimum found then
/// does not depend on how the iteration reached the tolerance (chord or Newton steps),
/// noise that couplings which difference minima would see. Returns the new residual and
/// value, or `None` (x unchanged). The stability stays that of the point, a step of at
/// most `step_tolerance` away.
fn polish<P: Problem>(
    problem: &P,
    x: &mut [f64],
    ws: &mut P::Scratch,
    buf: &mut Buffers<FactorOf<P>>,
    scale: f64,
    residual: f64,
) -> Option<(f64, f64)> {
    let alpha = problem.step_limit(&buf.step, ws);
    problem.retract(x, &buf.step, alpha, &mut buf.trial);
    let e = problem.evaluate(&buf.trial, Level::Gradient, ws);
    let better = e.map(|e| (inf_norm(problem.gradient(ws)) / scale, e)).filter(|(r, _)| *r <= residual);
    if better.is_some() {
        x.copy_from_slice(&buf.trial);
    }
    better
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::dense::DenseSymmetric;
    use nalgebra::DMatrix;

    /// f(x, y) = (x² − 1)² + 2(y − x/2)², minima at (±1, ±1/2), a saddle at 0; infeasible
    /// for x > `wall` (the solver must never evaluate an accepted point there). `noise` is
    /// added to |∂f/∂x| (with its sign): a gradient whose round-off floor lies above the
    /// tolerance, ‖∇‖ ≥ noise everywhere.
    struct DoubleWell {
        wall: f64,
        noise: f64,
    }

    struct Ws {
        g: Vec<f64>,
        h: DenseSymmetric,
        accepted_beyond_wall: bool,
    }

    impl Problem for DoubleWell {
        type Hessian = DenseSymmetric;
        type Scratch = Ws;
        fn dim(&self) -> usize {
            2
        }
        fn evaluate(&self, v: &[f64], level: Level, ws: &mut Ws) -> Option<f64> {
            let (x, y) = (v[0], v[1]);
            if x > self.wall {
                return None;
            }
            if level >= Level::Gradient {
                let gx = 4.0 * x * (x * x - 1.0) - 2.0 * (y - x / 2.0);
                ws.g = vec![gx + self.noise.copysign(gx), 4.0 * (y - x / 2.0)];
            }
            if level == Level::Hessian {
                ws.h = DenseSymmetric(DMatrix::from_row_slice(2, 2, &[12.0 * x * x - 4.0 + 1.0, -2.0, -2.0, 4.0]));
            }
            Some((x * x - 1.0).powi(2) + 2.0 * (y - x / 2.0).powi(2))
        }
        fn gradient<'w>(&self, ws: &'w Ws) -> &'w [f64] {
            &ws.g
        }
        fn hessian<'w>(&self, ws: &'w Ws) -> &'w DenseSymmetric {
            &ws.h
        }
        fn scale(&self) -> f64 {
            1.0
        }
    }

    fn solve(p: &DoubleWell, start: [f64; 2]) -> (Result<Minimum>, Ws) {
        solve_with_floor(p, start, 0.0)
    }

    fn solve_with_floor(p: &DoubleWell, start: [f64; 2], step_floor: f64) -> (Result<Minimum>, Ws) {
        let mut ws = Ws { g: vec![0.0; 2], h: DenseSymmetric(DMatrix::zeros(2, 2)), accepted_beyond_wall: false };
        let mut buf = Buffers::default();
        let opts = Options {
            tolerance: 1e-12,
            max_iterations: 100,
            max_step: 0.5,
            step_tolerance: 1e-9,
            step_floor,
            solver: "test",
        };
        let m = minimise(p, &start, &mut ws, &mut buf, &opts, None);
        if let Ok(m) = &m {
            ws.accepted_beyond_wall = m.x[0] > p.wall;
        }
        (m, ws)
    }

    #[test]
    fn newton_descends_from_near_a_saddle_to_a_stable_minimum() {
        let (m, _) = solve(&DoubleWell { wall: f64::INFINITY, noise: 0.0 }, [0.05, 0.0]);
        let m = m.unwrap();
        assert!(m.stable && (m.x[0] - 1.0).abs() < 1e-10 && (m.x[1] - 0.5).abs() < 1e-10, "{m:?}");
        // the Hessian at the start is indefinite: the shift ladder made the step a descent
        assert!(m.iterations > 1);
    }

    #[test]
    fn line_search_backtracks_from_infeasible_points() {
        // From (1.19, 2) Newton's first step (up to 0.5 per unknown) crosses the wall at x = 1.2.
        let p = DoubleWell { wall: 1.2, noise: 0.0 };
        let (m, ws) = solve(&p, [1.19, 2.0]);
        let m = m.unwrap();
        assert!(!ws.accepted_beyond_wall && (m.x[0] - 1.0).abs() < 1e-10, "{m:?}");
        // an infeasible start is refused
        assert!(matches!(solve(&p, [1.5, 0.0]).0, Err(Error::Invalid { .. })));
    }

    #[test]
    fn a_gradient_noise_floor_above_the_tolerance_converges_by_the_step_floor() {
        // |∂f/∂x| carries +1e-9 (tolerance 1e-12): the residual never meets the tolerance,
        // but the Newton steps fall to about noise / f'' ≈ 1e-10.
        let p = DoubleWell { wall: f64::INFINITY, noise: 1e-9 };
        let (without, _) = solve(&p, [0.9, 0.3]);
        assert!(matches!(without, Err(Error::NoConvergence { .. })), "{without:?}");
        let m = solve_with_floor(&p, [0.9, 0.3], 1e-8).0.unwrap();
        assert!(m.stable && m.residual > 1e-12 && m.residual < 1e-8, "{m:?}");
        // located to the noise: |Δx| ≈ 1e-9 / f''(1) = 1.25e-10 at most, and within the floor
        assert!((m.x[0] - 1.0).abs() < 1e-8 && (m.x[1] - 0.5).abs() < 1e-8, "{m:?}");
        // a floor below the noise's steps changes nothing
        assert!(matches!(solve_with_floor(&p, [0.9, 0.3], 1e-14).0, Err(Error::NoConvergence { .. })));
    }

    #[test]
    fn shift_ladder_skips_rungs_below_the_failure_bound() {
        // H = diag(−3, 5): the rungs are 5·10⁻⁸·10ᵏ; the failure bounds the shift needed by
        // 3, so the rungs up to 0.5 are skipped and τ = 5 is the first rung that works.
        let h = DenseSymmetric(DMatrix::from_row_slice(2, 2, &[-3.0, 0.0, 0.0, 5.0]));
        let mut f = Default::default();
        assert_eq!(shifted_factor(&h, &mut f), Some(false));
        let mut x = vec![1.0, 0.0];
        f.solve_in_place(&mut x);
        // (−3 + τ) x = 1 with τ ≈ 5
        assert!((x[0] - 0.5).abs() < 1e-9, "{x:?}");
    }
}
