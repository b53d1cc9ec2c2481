//! Safeguarded root finding for one scalar equation f(x) = 0.
//!
//! The problem is a small trait, kept apart from the solver (as argmin keeps its
//! `CostFunction`/`Gradient` apart from its solvers): [`ScalarProblem`] gives the value and
//! the derivative at a point, and optionally an interval known to hold every root. Three
//! routines work on it:
//!
//! - [`ScalarSolver::newton`]: damped Newton from a guess. Steps are capped at
//!   `max_step` and halved until |f| decreases; it stops (without a root) when no
//!   halving decreases |f|, which happens next to a minimum of |f| that is not a root —
//!   near a fold of a parametrised family, or between two roots that have merged.
//! - [`ScalarSolver::bracketed`]: Newton safeguarded by bisection inside an interval
//!   [a, b] where f changes sign ("rtsafe"): every step keeps a sign-changing bracket, so it
//!   converges to a root in the bracket, at Newton's rate near it.
//! - [`ScalarSolver::scan`]: samples the problem's interval outward from a guess and
//!   returns the sign-changing brackets in order of distance from the guess.
//!
//! Convergence: |f(x)| ≤ `tolerance`, or — when f is so steep that round-off in x alone
//! leaves |f| above that — a Newton step |f/f'| ≤ `x_tolerance` (x is then known to that
//! precision). Both are absolute (callers scale them to their problem).

use crate::{Error, Result};

/// A scalar function with its derivative.
pub trait ScalarProblem {
    /// The value f(x) and the derivative f'(x).
    fn value_and_derivative(&self, x: f64) -> (f64, f64);

    /// The value f(x) alone (default: from [`value_and_derivative`](Self::value_and_derivative)).
    fn value(&self, x: f64) -> f64 {
        self.value_and_derivative(x).0
    }

    /// A closed interval [lo, hi] holding every root, when one is known; iterates are kept
    /// inside it.
    fn bracket(&self) -> Option<(f64, f64)> {
        None
    }
}

/// A root found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScalarRoot {
    /// Where f vanishes (to the tolerance).
    pub x: f64,
    /// f there.
    pub value: f64,
    /// f' there.
    pub derivative: f64,
    /// Iterations used (one function evaluation each, plus those of rejected halvings).
    pub iterations: usize,
}

/// Why an iteration stopped without a root.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stall {
    /// No halving of the Newton step decreased |f| (a minimum of |f| that is not a root).
    NoDecrease,
    /// The derivative vanished or was not finite.
    FlatDerivative,
    /// The iteration limit was reached.
    IterationLimit,
}

impl Stall {
    /// A sentence for error messages.
    pub fn describe(self) -> &'static str {
        match self {
            Stall::NoDecrease => {
                "the residual stopped decreasing (a minimum of |f| that is not a root, as near a fold)"
            }
            Stall::FlatDerivative => "the derivative vanished",
            Stall::IterationLimit => "the iteration limit was reached",
        }
    }
}

/// Where an iteration stopped without a root: the best point and the reason.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stalled {
    /// The last iterate, with its value and derivative.
    pub at: ScalarRoot,
    /// Why it stopped.
    pub reason: Stall,
}

/// Settings of the scalar solvers, validated when set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScalarSolver {
    tolerance: f64,
    x_tolerance: f64,
    max_iterations: usize,
    max_step: f64,
}

impl ScalarSolver {
    /// A solver converging when |f(x)| ≤ `tolerance` (finite, > 0), with at most 60
    /// iterations, unlimited steps and no step tolerance.
    pub fn new(tolerance: f64) -> Result<Self> {
        if !(tolerance > 0.0 && tolerance.is_finite()) {
            return Err(Error::out_of_range("scalar root tolerance", tolerance, "finite and > 0"));
        }
        Ok(ScalarSolver { tolerance, x_tolerance: 0.0, max_iterations: 60, max_step: f64::INFINITY })
    }

    /// Also converged when the Newton step |f/f'| is at most `h` (≥ 0, finite): the root
    /// is then known to ±h although |f| may exceed the tolerance.
    pub fn with_x_tolerance(mut self, h: f64) -> Result<Self> {
        if !(h >= 0.0 && h.is_finite()) {
            return Err(Error::out_of_range("scalar root step tolerance", h, "finite and ≥ 0"));
        }
        self.x_tolerance = h;
        Ok(self)
    }

    /// Whether (f, f') at a point meets the convergence test (see the module docs).
    pub fn converged(&self, f: f64, d: f64) -> bool {
        f.abs() <= self.tolerance || f.abs() <= self.x_tolerance * d.abs()
    }

    /// Iteration limit (≥ 1).
    pub fn with_max_iterations(mut self, n: usize) -> Result<Self> {
        if n == 0 {
            return Err(Error::out_of_range("scalar root iterations", 0.0, "≥ 1"));
        }
        self.max_iterations = n;
        Ok(self)
    }

    /// Largest Newton step |Δx| (> 0, may be infinite).
    pub fn with_max_step(mut self, h: f64) -> Result<Self> {
        if !(h > 0.0) {
            return Err(Error::out_of_range("scalar root step limit", h, "> 0"));
        }
        self.max_step = h;
        Ok(self)
    }

    /// The tolerance on |f|.
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    fn clamp(x: f64, bounds: Option<(f64, f64)>) -> f64 {
        match bounds {
            Some((lo, hi)) => x.clamp(lo, hi),
            None => x,
        }
    }

    /// Damped Newton from `guess` (see the module docs). Allocation-free.
    pub fn newton<P: ScalarProblem + ?Sized>(&self, p: &P, guess: f64) -> std::result::Result<ScalarRoot, Stalled> {
        let bounds = p.bracket();
        let mut x = Self::clamp(guess, bounds);
        let (mut f, mut d) = p.value_and_derivative(x);
        let at = |x, f, d, iterations| ScalarRoot { x, value: f, derivative: d, iterations };
        for it in 0..self.max_iterations {
            if self.converged(f, d) {
                return Ok(at(x, f, d, it));
            }
            if !(d.is_finite() && d.abs() > 1e-300) {
                return Err(Stalled { at: at(x, f, d, it), reason: Stall::FlatDerivative });
            }
            let mut step = (-f / d).clamp(-self.max_step, self.max_step);
            let mut accepted = false;
            for _ in 0..40 {
                let trial = Self::clamp(x + step, bounds);
                let (ft, dt) = p.value_and_derivative(trial);
                if ft.abs() < f.abs() {
                    (x, f, d) = (trial, ft, dt);
                    accepted = true;
                    break;
                }
                step *= 0.5;
            }
            if !accepted {
                return Err(Stalled { at: at(x, f, d, it), reason: Stall::NoDecrease });
            }
        }
        if self.converged(f, d) {
            return Ok(at(x, f, d, self.max_iterations));
        }
        Err(Stalled { at: at(x, f, d, self.max_iterations), reason: Stall::IterationLimit })
    }

    /// Newton safeguarded by bisection in [a, b], where f(a) and f(b) must differ in sign
    /// (or one vanish). Converges to a root in [a, b] whatever the derivative does; a
    /// bracket without a sign change is refused ([`Stall::NoDecrease`] at the better end).
    pub fn bracketed<P: ScalarProblem + ?Sized>(
        &self,
        p: &P,
        a: f64,
        b: f64,
    ) -> std::result::Result<ScalarRoot, Stalled> {
        let (mut lo, mut hi) = (a.min(b), a.max(b));
        let (flo, dlo) = p.value_and_derivative(lo);
        let (fhi, dhi) = p.value_and_derivative(hi);
        let root = |x, f, d, iterations| ScalarRoot { x, value: f, derivative: d, iterations };
        if self.converged(flo, dlo) {
            return Ok(root(lo, flo, dlo, 0));
        }
        if self.converged(fhi, dhi) {
            return Ok(root(hi, fhi, dhi, 0));
        }
        if flo.signum() == fhi.signum() {
            let best = if flo.abs() < fhi.abs() { root(lo, flo, dlo, 0) } else { root(hi, fhi, dhi, 0) };
            return Err(Stalled { at: best, reason: Stall::NoDecrease });
        }
        let rising = flo < 0.0;
        // Start from the end with the smaller |f|.
        let (mut x, mut f, mut d) = if flo.abs() < fhi.abs() { (lo, flo, dlo) } else { (hi, fhi, dhi) };
        let mut width_before = hi - lo;
        // Bisection and Newton together: up to 64 halvings of a float interval plus Newton's.
        let limit = self.max_iterations.max(200);
        for it in 1..=limit {
            let newton = x - f / d;
            let width = hi - lo;
            // Newton when it stays inside and shrinks the bracket fast enough, else bisect.
            let next = if d.is_finite() && d != 0.0 && newton > lo && newton < hi && width < 0.75 * width_before {
                newton
            } else {
                0.5 * (lo + hi)
            };
            width_before = width;
            let (fn_, dn) = p.value_and_derivative(next);
            (x, f, d) = (next, fn_, dn);
            if self.converged(f, d) || hi - lo <= 4.0 * f64::EPSILON * (lo.abs() + hi.abs()) {
                return Ok(root(x, f, d, it));
            }
            if (f < 0.0) == rising {
                lo = x;
            } else {
                hi = x;
            }
        }
        Err(Stalled { at: root(x, f, d, limit), reason: Stall::IterationLimit })
    }

    /// Sign-changing brackets of `p` in [lo, hi] sampled at `samples` equal intervals,
    /// outward from `guess` alternately on either side, nearest first.
    pub fn scan<P: ScalarProblem + ?Sized>(p: &P, lo: f64, hi: f64, guess: f64, samples: usize) -> Vec<(f64, f64)> {
        let mut out = Vec::new();
        if !(lo < hi) || samples == 0 {
            return out;
        }
        let h = (hi - lo) / samples as f64;
        let g = guess.clamp(lo, hi);
        let mut right = (g, p.value(g));
        let mut left = right;
        loop {
            let mut moved = false;
            for (end, dir) in [(&mut right, 1.0), (&mut left, -1.0)] {
                let x = (end.0 + dir * h).clamp(lo, hi);
                if x == end.0 {
                    continue;
                }
                moved = true;
                let fx = p.value(x);
                if end.1 == 0.0 || end.1.signum() != fx.signum() {
                    out.push((end.0.min(x), end.0.max(x)));
                }
                *end = (x, fx);
            }
            if !moved {
                break;
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// f(x) = x² − 2 on [1, 2].
    struct Sqrt2;
    impl ScalarProblem for Sqrt2 {
        fn value_and_derivative(&self, x: f64) -> (f64, f64) {
            (x * x - 2.0, 2.0 * x)
        }
        fn bracket(&self) -> Option<(f64, f64)> {
            Some((1.0, 2.0))
        }
    }

    /// f(x) = cos x − x (Dottie number 0.739085133215160…).
    struct Dottie;
    impl ScalarProblem for Dottie {
        fn value_and_derivative(&self, x: f64) -> (f64, f64) {
            (x.cos() - x, -x.sin() - 1.0)
        }
    }

    /// f(x) = atan x: plain Newton diverges from |x0| > 1.39; damping must hold it.
    struct Atan;
    impl ScalarProblem for Atan {
        fn value_and_derivative(&self, x: f64) -> (f64, f64) {
            (x.atan(), 1.0 / (1.0 + x * x))
        }
    }

    /// f(x) = x² + 1: no root; |f| has its minimum at 0.
    struct NoRoot;
    impl ScalarProblem for NoRoot {
        fn value_and_derivative(&self, x: f64) -> (f64, f64) {
            (x * x + 1.0, 2.0 * x)
        }
    }

    /// f(x) = sin x on [−10, 10]: roots at kπ.
    struct Sine;
    impl ScalarProblem for Sine {
        fn value_and_derivative(&self, x: f64) -> (f64, f64) {
            (x.sin(), x.cos())
        }
    }

    fn solver() -> ScalarSolver {
        ScalarSolver::new(1e-14).unwrap()
    }

    #[test]
    fn newton_finds_closed_form_roots_quadratically() {
        let r = solver().newton(&Sqrt2, 1.0).unwrap();
        assert!((r.x - 2f64.sqrt()).abs() < 1e-15, "{r:?}");
        assert!(r.iterations <= 6, "quadratic convergence: {} iterations", r.iterations);
        let r = solver().newton(&Dottie, 0.0).unwrap();
        assert!((r.x - 0.739_085_133_215_160_6).abs() < 1e-15, "{r:?}");
        assert!((r.derivative - (-(r.x.sin()) - 1.0)).abs() < 1e-15);
    }

    #[test]
    fn damping_keeps_newton_from_diverging() {
        // undamped Newton from 3 on atan overshoots to −9.5, then +124, …
        let r = solver().newton(&Atan, 3.0).unwrap();
        assert!(r.x.abs() < 1e-14, "{r:?}");
    }

    #[test]
    fn the_bracket_bounds_the_iterates() {
        // from −5 the iterate is clamped to the bracket's low end and walks up to √2
        let r = solver().newton(&Sqrt2, -5.0).unwrap();
        assert!((r.x - 2f64.sqrt()).abs() < 1e-15, "{r:?}");
    }

    #[test]
    fn no_root_stalls_at_the_minimum_of_the_residual() {
        let e = solver().newton(&NoRoot, 3.0).unwrap_err();
        assert!(matches!(e.reason, Stall::NoDecrease | Stall::FlatDerivative), "{e:?}");
        assert!(e.at.x.abs() < 1e-6, "stalls next to the minimum of |f|: {e:?}");
        assert!(e.at.value >= 1.0);
    }

    #[test]
    fn step_limit_and_iteration_limit_are_honoured() {
        let s = solver().with_max_step(0.1).unwrap().with_max_iterations(5).unwrap();
        // 5 steps of at most 0.1 from 3 cannot reach atan's root at 0
        let e = s.newton(&Atan, 3.0).unwrap_err();
        assert_eq!(e.reason, Stall::IterationLimit);
        assert!((e.at.x - 2.5).abs() < 1e-12, "{e:?}");
        assert!(ScalarSolver::new(0.0).is_err() && ScalarSolver::new(f64::NAN).is_err());
        assert!(solver().with_max_iterations(0).is_err() && solver().with_max_step(-1.0).is_err());
    }

    /// f(x) = 10¹⁸ (x² − 2): |f| ≥ 440 at every double (x² is 2 ± 4.4e-16 at best).
    struct Steep;
    impl ScalarProblem for Steep {
        fn value_and_derivative(&self, x: f64) -> (f64, f64) {
            (1e18 * (x * x - 2.0), 2e18 * x)
        }
    }

    #[test]
    fn a_steep_function_converges_on_the_step_tolerance() {
        let plain = ScalarSolver::new(1e-3).unwrap().with_max_iterations(20).unwrap();
        assert!(plain.newton(&Steep, 1.3).is_err(), "|f| ≤ 1e-3 is below round-off");
        let r = plain.with_x_tolerance(1e-15).unwrap().newton(&Steep, 1.3).unwrap();
        assert!((r.x - 2f64.sqrt()).abs() <= 1e-15 && r.value.abs() > 1e-3, "{r:?}");
        assert!(plain.with_x_tolerance(-1.0).is_err());
    }

    #[test]
    fn bracketed_newton_converges_in_the_bracket_whatever_newton_does() {
        // atan on [−20, 3]: Newton from either end would leave the bracket
        let r = solver().bracketed(&Atan, -20.0, 3.0).unwrap();
        assert!(r.x.abs() < 1e-14, "{r:?}");
        // sin on [3, 3.3] holds π only
        let r = solver().bracketed(&Sine, 3.0, 3.3).unwrap();
        assert!((r.x - std::f64::consts::PI).abs() < 1e-14, "{r:?}");
        assert!(r.iterations < 10, "Newton's rate near the root: {r:?}");
        // no sign change: refused
        assert!(solver().bracketed(&NoRoot, -1.0, 1.0).is_err());
    }

    #[test]
    fn scan_lists_brackets_nearest_first() {
        let b = ScalarSolver::scan(&Sine, -10.0, 10.0, 2.0, 2000);
        let roots: Vec<f64> =
            b.iter().map(|&(lo, hi)| solver().bracketed(&Sine, lo, hi).unwrap().x / std::f64::consts::PI).collect();
        // kπ for k = −3 … 3, ordered by distance from 2: π (1.14), 0 (2), 2π (4.28), −π, 3π, …
        let expected = [1.0, 0.0, 2.0, -1.0, 3.0, -2.0, -3.0];
        assert_eq!(roots.len(), expected.len(), "{roots:?}");
        for (r, e) in roots.iter().zip(expected) {
            assert!((r - e).abs() < 1e-12, "{roots:?}");
        }
    }
}
