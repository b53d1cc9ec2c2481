//! Pseudo-arclength continuation of the equilibrium curve g(x, u) = 0 in the space of the
//! unknowns and the control, (x, u), with the arclength |Δx|² + Δu² (docs/branches.md).
//!
//! A step from a point P with unit tangent t moves a distance h along t and corrects by
//! Newton on the bordered system
//!
//! ```text
//! [ H   g_u ] [δx]     [ g                  ]
//! [ tₓᵀ  t_u ] [δu] = −[ t·((x, u) − P) − h  ]
//! ```
//!
//! which stays regular at folds (where H is singular and g_u is not in its range), so the
//! curve is followed through them onto its unstable parts and back. The tangent at the
//! corrected point solves the same matrix against (0, 1), which also orients it like t.
//! The sign of the tangent's control component t_u changes at a fold; the sign of the
//! bordered determinant det[H g_u; tᵀ] = det H / t_u (unit t with H tₓ = −g_u t_u) changes
//! at a simple branch point and not at a fold (det H and t_u change sign together there).
//! Both are located by bisection on the arclength with the corrector.

use super::system::{Equations, System};
use crate::{Error, Result};
use nalgebra::{DMatrix, DVector};

/// Corrector iterations of one step.
const CORRECTOR_ITERATIONS: usize = 10;

/// Corrector iterations of a first point (at fixed control, from a state that may be a
/// step of another control away, with the rod's no-tunnelling cap on every update).
const START_ITERATIONS: usize = 100;

/// A Newton update at most this large (rad per unknown, or units of the control) ends the
/// corrector as converged whatever the residual (the rod's round-off floor in contact).
const LOCATED_STEP: f64 = 1e-11;

/// Largest corrector update per unknown, rad.
const MAX_UPDATE: f64 = 0.5;

/// Largest distance the corrector may move the predicted point, as a fraction of the step
/// (the curve did not bend sharply within the step).
const MAX_CORRECTION: f64 = 0.3;

/// Smallest cosine between the tangents of two consecutive points.
const MIN_TANGENT_COSINE: f64 = 0.9;

/// Bisections of a special point's bracket.
const BISECTIONS: usize = 44;

/// How the continuation runs (internal units: rad for angles, mT for a field magnitude).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Settings {
    pub max_step: f64,
    pub min_step: f64,
    /// Relative residual ‖g‖∞/S of a converged point.
    pub tolerance: f64,
    /// Largest change of any unknown over one step, rad.
    pub max_turn: f64,
    /// Corrector iterations the whole diagram may spend.
    pub budget: usize,
}

/// A point of the curve.
#[derive(Debug, Clone)]
pub(crate) struct OnCurve {
    pub x: Vec<f64>,
    pub u: f64,
    /// Unit tangent (tₓ, t_u).
    pub t: Vec<f64>,
    /// Negative eigenvalues of H.
    pub unstable: usize,
    /// Sign of the bordered determinant.
    pub det_sign: f64,
    /// Corrector iterations it took.
    pub iterations: usize,
}

/// The kind of a special point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    Fold,
    BranchPoint,
}

/// A located special point and the stability on either side.
#[derive(Debug, Clone)]
pub(crate) struct Special {
    pub kind: Kind,
    pub at: OnCurve,
    /// The accepted point before it along the branch.
    pub before: OnCurve,
    pub unstable_before: usize,
    pub unstable_after: usize,
}

/// How a traced half-branch ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum End {
    /// It left the control range (its last point is on the bound).
    Range,
    /// It came back to its first point.
    Closed,
    /// The step fell below the smallest step at this control value.
    Stalled(f64),
}

/// The bordered matrix [H g_u; rowᵀ] ready to solve: by block elimination with the
/// system's Cholesky factor of H where H is positive definite (a stable point: no negative
/// eigenvalue, and det = det H · s with the Schur complement s = row_u − rowₓ·H⁻¹g_u),
/// else by LU with partial pivoting of the whole matrix.
enum Bordered {
    Definite { hb: Vec<f64>, schur: f64 },
    General(nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>),
}

impl Bordered {
    /// The sign of the determinant.
    fn det_sign(&self) -> f64 {
        match self {
            Bordered::Definite { schur, .. } => schur.signum(),
            Bordered::General(lu) => lu.u().diagonal().iter().fold(lu.p().determinant::<f64>(), |s, d| s * d.signum()),
        }
    }
}

/// The continuation of one system.
pub(crate) struct Tracer<'a, S: System> {
    pub sys: &'a mut S,
    pub settings: Settings,
    /// End a trace at its first fold.
    pub stop_at_fold: bool,
    /// Corrector iterations allowed.
    iterations: usize,
    pub eq: Equations,
    /// Corrector iterations spent.
    pub work: usize,
    ldl: DMatrix<f64>,
}

/// The number of negative eigenvalues of the symmetric `h`: the negative pivots of its
/// LDLᵀ factorisation without pivoting (Sylvester's law of inertia), when every pivot is
/// clearly away from zero relative to the diagonal; else (a leading minor nearly singular,
/// where round-off could flip a pivot's sign) from the eigenvalues themselves.
fn negative_eigenvalues(h: &DMatrix<f64>, work: &mut DMatrix<f64>) -> usize {
    let n = h.nrows();
    work.clone_from(h);
    let scale = (0..n).fold(0.0_f64, |m, i| m.max(h[(i, i)].abs())).max(f64::MIN_POSITIVE);
    let mut negative = 0;
    for k in 0..n {
        let p = work[(k, k)];
        if !(p.abs() > 1e-8 * scale) {
            return h.clone().symmetric_eigenvalues().iter().filter(|l| **l < 0.0).count();
        }
        negative += usize::from(p < 0.0);
        for j in k + 1..n {
            let l = work[(j, k)] / p;
            if l == 0.0 {
                continue;
            }
            for i in j..n {
                let v = work[(i, k)];
                work[(i, j)] -= l * v;
            }
        }
    }
    negative
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn normalise(v: &mut [f64]) {
    let n = dot(v, v).sqrt();
    if n > 0.0 {
        v.iter_mut().for_each(|x| *x /= n);
    }
}

impl<'a, S: System> Tracer<'a, S> {
    pub fn new(sys: &'a mut S, settings: Settings) -> Self {
        let n = sys.dim();
        Tracer {
            sys,
            settings,
            stop_at_fold: false,
            iterations: CORRECTOR_ITERATIONS,
            eq: Equations::new(n),
            work: 0,
            ldl: DMatrix::zeros(n, n),
        }
    }

    fn n(&self) -> usize {
        self.sys.dim()
    }

    fn check_budget(&self, u: f64) -> Result<()> {
        if self.work > self.settings.budget {
            return Err(Error::NoConvergence {
                solver: "branches",
                residual: f64::NAN,
                iterations: self.work,
                detail: format!(
                    "the continuation's budget of {} corrector iterations ran out at control {u:.6} (internal units)",
                    self.settings.budget
                ),
            });
        }
        Ok(())
    }

    /// The bordered matrix of the last evaluation with `row`, factorised.
    fn factorise(&mut self, row: &[f64]) -> Bordered {
        let n = self.n();
        if self.sys.definite() {
            let mut hb: Vec<f64> = self.eq.gu.iter().copied().collect();
            self.sys.solve(&mut hb);
            let schur = row[n] - dot(&row[..n], &hb);
            if schur.is_finite() && schur != 0.0 {
                return Bordered::Definite { hb, schur };
            }
        }
        self.sys.hessian(&mut self.eq);
        Bordered::General(self.bordered(row).lu())
    }

    /// Solves the factorised bordered system with `row` in place; `false` when singular.
    fn bordered_solve(&self, lin: &Bordered, row: &[f64], rhs: &mut DVector<f64>) -> bool {
        match lin {
            Bordered::Definite { hb, schur } => {
                let n = hb.len();
                let g = rhs[n];
                let f = &mut rhs.as_mut_slice()[..n];
                self.sys.solve(f);
                let y = (g - dot(&row[..n], f)) / schur;
                for (fi, hi) in f.iter_mut().zip(hb) {
                    *fi -= y * hi;
                }
                rhs[n] = y;
                y.is_finite()
            }
            Bordered::General(lu) => lu.solve_mut(rhs),
        }
    }

    /// The bordered matrix [H g_u; rowᵀ] of the last evaluation (its Hessian formed).
    fn bordered(&self, row: &[f64]) -> DMatrix<f64> {
        let n = self.n();
        let mut j = DMatrix::zeros(n + 1, n + 1);
        j.view_mut((0, 0), (n, n)).copy_from(&self.eq.h);
        for i in 0..n {
            j[(i, n)] = self.eq.gu[i];
        }
        for (k, r) in row.iter().enumerate() {
            j[(n, k)] = *r;
        }
        j
    }

    /// Newton on g(x, u) = 0, dir·((x, u) − anchor) = h from `guess`; the converged point
    /// with its tangent (oriented like `dir`), stability and determinant sign. `None` when
    /// it does not converge, leaves the feasible set or the matrix is singular.
    pub fn correct(&mut self, anchor: (&[f64], f64), dir: &[f64], h: f64, guess: (&[f64], f64)) -> Option<OnCurve> {
        let n = self.n();
        let (mut x, mut u) = (guess.0.to_vec(), guess.1);
        let mut delta = DVector::zeros(n + 1);
        for it in 1..=self.iterations {
            self.work += 1;
            if !self.sys.evaluate(&x, u, &mut self.eq) {
                return None;
            }
            let c = dot(&dir[..n], &x.iter().zip(anchor.0).map(|(a, b)| a - b).collect::<Vec<_>>())
                + dir[n] * (u - anchor.1)
                - h;
            let lin = self.factorise(dir);
            for i in 0..n {
                delta[i] = -self.eq.g[i];
            }
            delta[n] = -c;
            if !self.bordered_solve(&lin, dir, &mut delta) || delta.iter().any(|v| !v.is_finite()) {
                return None;
            }
            let residual = self.eq.g.amax();
            let step = delta.amax();
            let converged = (residual <= self.settings.tolerance && step <= 1e-7) || step <= LOCATED_STEP;
            let mut scale = self.sys.step_limit(&x, &delta.as_slice()[..n]);
            let big = delta.as_slice()[..n].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            if big > MAX_UPDATE {
                scale = scale.min(MAX_UPDATE / big);
            }
            for i in 0..n {
                x[i] += scale * delta[i];
            }
            u += scale * delta[n];
            if converged {
                // the tangent and the determinant from this (last) matrix: the update was
                // below the tolerance, far inside the matrix's own accuracy
                let mut t = DVector::zeros(n + 1);
                t[n] = 1.0;
                if !self.bordered_solve(&lin, dir, &mut t) {
                    return None;
                }
                let mut t: Vec<f64> = t.iter().copied().collect();
                normalise(&mut t);
                let det_sign = lin.det_sign();
                let unstable = match lin {
                    Bordered::Definite { .. } => 0,
                    Bordered::General(_) => negative_eigenvalues(&self.eq.h, &mut self.ldl),
                };
                if !(t.iter().all(|v| v.is_finite()) && x.iter().all(|v| v.is_finite()) && u.is_finite()) {
                    return None;
                }
                return Some(OnCurve { x, u, t, unstable, det_sign, iterations: it });
            }
        }
        None
    }

    /// A first point: x solves g(x, u) = 0 already (to the model's tolerance); corrected at
    /// fixed u, its tangent oriented toward increasing u.
    pub fn start(&mut self, x: &[f64], u: f64) -> Result<OnCurve> {
        let n = self.n();
        let mut e = vec![0.0; n + 1];
        e[n] = 1.0;
        self.iterations = START_ITERATIONS;
        let p = self.correct((x, u), &e, 0.0, (x, u));
        self.iterations = CORRECTOR_ITERATIONS;
        p.ok_or_else(|| Error::NoConvergence {
            solver: "branches",
            residual: f64::NAN,
            iterations: self.work,
            detail: "the start is not a regular point of the equilibrium curve (its corrector at fixed control did not converge)".into(),
        })
    }

    /// The point of the (changed) system's curve on the hyperplane through `p` normal to
    /// its tangent, with the tangent oriented like p's: `p` moved onto the curve of a
    /// slightly different other control, regular at folds as the bordered corrector is.
    pub fn onto(&mut self, p: &OnCurve) -> Option<OnCurve> {
        self.iterations = START_ITERATIONS;
        let q = self.correct((&p.x, p.u), &p.t, 0.0, (&p.x, p.u));
        self.iterations = CORRECTOR_ITERATIONS;
        q
    }

    /// One predictor–corrector step of arclength `h` from `p` along `dir`.
    fn step(&mut self, p: &OnCurve, dir: &[f64], h: f64) -> Option<OnCurve> {
        let n = self.n();
        let dx: Vec<f64> = dir[..n].iter().map(|d| h * d).collect();
        if self.sys.step_limit(&p.x, &dx) < 1.0 {
            return None;
        }
        let guess: Vec<f64> = p.x.iter().zip(&dx).map(|(a, b)| a + b).collect();
        let q = self.correct((&p.x, p.u), dir, h, (&guess, p.u + h * dir[n]))?;
        let moved = q.x.iter().zip(&p.x).fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
        let correction = (q.x.iter().zip(&guess).map(|(a, b)| (a - b).powi(2)).sum::<f64>()
            + (q.u - p.u - h * dir[n]).powi(2))
        .sqrt();
        let ok = moved <= self.settings.max_turn
            && correction <= MAX_CORRECTION * h
            && dot(&q.t, dir) >= MIN_TANGENT_COSINE
            && q.iterations <= 6;
        ok.then_some(q)
    }

    /// Bisection on the arclength from `a` along `dir` for the change of `indicator`
    /// between σ = 0 and σ = `h`; the point at the change.
    fn locate(
        &mut self,
        a: &OnCurve,
        b: &OnCurve,
        dir: &[f64],
        h: f64,
        indicator: impl Fn(&OnCurve) -> bool,
    ) -> OnCurve {
        let n = self.n();
        let want = indicator(a);
        let (mut lo, mut hi) = (0.0, h);
        let (mut p_lo, mut p_hi) = (a.clone(), b.clone());
        for _ in 0..BISECTIONS {
            if hi - lo <= 1e-14 * h.max(1.0) {
                break;
            }
            let mid = 0.5 * (lo + hi);
            let guess: Vec<f64> = p_lo.x.iter().zip(&dir[..n]).map(|(x, d)| x + (mid - lo) * d).collect();
            let gu = p_lo.u + (mid - lo) * dir[n];
            let Some(q) = self.correct((&a.x, a.u), dir, mid, (&guess, gu)) else { break };
            if indicator(&q) == want {
                lo = mid;
                p_lo = q;
            } else {
                hi = mid;
                p_hi = q;
            }
        }
        // the two ends agree to the bisection's width; the one whose control lies between
        if (p_hi.u - p_lo.u).abs() < 1e-12 { p_hi } else { p_lo }
    }

    /// Traces the curve from `p` along its tangent times `sign` until it leaves [lo, hi],
    /// returns to `p` or stalls; the points (the first being `p`) and the special points.
    pub fn trace(
        &mut self,
        p: &OnCurve,
        sign: f64,
        (lo, hi): (f64, f64),
        first_step: f64,
    ) -> Result<(Vec<OnCurve>, Vec<Special>, End)> {
        let n = self.n();
        let mut cur = p.clone();
        cur.t.iter_mut().for_each(|v| *v *= sign);
        // the bordered determinant is linear in its last row, the tangent
        cur.det_sign *= sign.signum();
        let start = cur.clone();
        let mut points = vec![cur.clone()];
        let mut specials = Vec::new();
        let mut h = first_step.min(self.settings.max_step);
        let mut travelled = 0.0;
        loop {
            self.check_budget(cur.u)?;
            let dir = cur.t.clone();
            let Some(next) = self.step(&cur, &dir, h) else {
                h *= 0.5;
                if h < self.settings.min_step {
                    return Ok((points, specials, End::Stalled(cur.u)));
                }
                continue;
            };
            if (next.t[n] > 0.0) != (cur.t[n] > 0.0) {
                let f = self.locate(&cur, &next, &dir, h, |q| q.t[n] > 0.0);
                specials.push(Special {
                    kind: Kind::Fold,
                    at: f.clone(),
                    before: cur.clone(),
                    unstable_before: cur.unstable,
                    unstable_after: next.unstable,
                });
                if f.u >= lo && f.u <= hi {
                    points.push(f);
                }
                if self.stop_at_fold {
                    return Ok((points, specials, End::Range));
                }
            } else if next.det_sign != cur.det_sign {
                let mut f = self.locate(&cur, &next, &dir, h, |q| q.det_sign > 0.0);
                // at the branch point the bordered matrix is singular and the tangent
                // solved there is any vector of the null space: keep the regular one
                f.t.clone_from(&dir);
                specials.push(Special {
                    kind: Kind::BranchPoint,
                    at: f.clone(),
                    before: cur.clone(),
                    unstable_before: cur.unstable,
                    unstable_after: next.unstable,
                });
                if f.u >= lo && f.u <= hi {
                    points.push(f);
                }
            }
            if next.u < lo || next.u > hi {
                let bound = if next.u < lo { lo } else { hi };
                let r = (bound - cur.u) / (next.u - cur.u);
                let guess: Vec<f64> = cur.x.iter().zip(&next.x).map(|(a, b)| a + r * (b - a)).collect();
                let mut e = vec![0.0; n + 1];
                e[n] = 1.0;
                if let Some(mut q) = self.correct((&guess, bound), &e, 0.0, (&guess, bound)) {
                    q.t = next.t.clone();
                    points.push(q);
                }
                return Ok((points, specials, End::Range));
            }
            travelled += h;
            let back = (next.x.iter().zip(&start.x).map(|(a, b)| (a - b).powi(2)).sum::<f64>()
                + (next.u - start.u).powi(2))
            .sqrt();
            let fast = next.iterations <= 3;
            points.push(next.clone());
            if travelled > 4.0 * h && back <= h && dot(&next.t, &start.t) > 0.0 {
                points.push(start);
                return Ok((points, specials, End::Closed));
            }
            cur = next;
            if fast {
                h = (h * 1.5).min(self.settings.max_step);
            }
        }
    }

    /// The direction of the other branch through the branch point `p`: the unit vector of
    /// the null space of [H g_u] orthogonal to p's tangent, from the eigendecomposition of
    /// H at p (the eigenvector φ of the eigenvalue nearest zero, and (w, 1) with
    /// H w = −g_u on the other eigenvectors).
    pub fn other_direction(&mut self, p: &OnCurve) -> Option<Vec<f64>> {
        let n = self.n();
        if !self.sys.evaluate(&p.x, p.u, &mut self.eq) {
            return None;
        }
        self.sys.hessian(&mut self.eq);
        let eig = self.eq.h.clone().symmetric_eigen();
        let k = (0..n).min_by(|&a, &b| eig.eigenvalues[a].abs().total_cmp(&eig.eigenvalues[b].abs()))?;
        let phi = eig.eigenvectors.column(k);
        let mut w = vec![0.0; n];
        for i in (0..n).filter(|&i| i != k) {
            let q = eig.eigenvectors.column(i);
            let c = -q.dot(&self.eq.gu) / eig.eigenvalues[i];
            for (wj, qj) in w.iter_mut().zip(q.iter()) {
                *wj += c * qj;
            }
        }
        let mut best: Option<Vec<f64>> = None;
        let candidates: [Vec<f64>; 2] =
            [phi.iter().copied().chain([0.0]).collect(), w.iter().copied().chain([1.0]).collect()];
        for mut c in candidates {
            normalise(&mut c);
            let along = dot(&c, &p.t);
            c.iter_mut().zip(&p.t).for_each(|(a, b)| *a -= along * b);
            let norm = dot(&c, &c).sqrt();
            if best.as_ref().is_none_or(|b| dot(b, b).sqrt() < norm) {
                best = Some(c);
            }
        }
        let mut d = best?;
        if dot(&d, &d).sqrt() < 1e-3 {
            return None;
        }
        normalise(&mut d);
        Some(d)
    }

    /// The first point of the branch leaving `p` along `dir`: the corrector on the plane
    /// at arclength h along `dir` (shorter steps until one lands), with its tangent
    /// oriented along `dir`.
    pub fn leave(&mut self, p: &OnCurve, dir: &[f64]) -> Option<OnCurve> {
        let n = self.n();
        let mut h = (0.05 * self.settings.max_step).max(self.settings.min_step);
        while h >= self.settings.min_step * 16.0 {
            let guess: Vec<f64> = p.x.iter().zip(&dir[..n]).map(|(x, d)| x + h * d).collect();
            if self.sys.step_limit(&p.x, &guess.iter().zip(&p.x).map(|(a, b)| a - b).collect::<Vec<_>>()) >= 1.0
                && let Some(q) = self.correct((&p.x, p.u), dir, h, (&guess, p.u + h * dir[n]))
                && dot(&q.t, dir) >= MIN_TANGENT_COSINE
            {
                return Some(q);
            }
            h *= 0.5;
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_inertia_from_ldlt_is_the_eigenvalues_count() {
        // symmetric matrices Q diag(λ) Qᵀ with known signs, Q from a QR of a fixed matrix
        let n = 12;
        let a = DMatrix::from_fn(n, n, |i, j| ((i * 7 + j * 3) as f64).sin() + if i == j { 2.0 } else { 0.0 });
        let q = a.qr().q();
        let mut work = DMatrix::zeros(n, n);
        for negatives in [0, 1, 3, 7, 12] {
            let lambda: Vec<f64> =
                (0..n).map(|i| if i < negatives { -(1.0 + i as f64) } else { 0.5 + i as f64 }).collect();
            let h = &q * DMatrix::from_diagonal(&DVector::from_vec(lambda)) * q.transpose();
            assert_eq!(negative_eigenvalues(&h, &mut work), negatives);
        }
        // a nearly singular leading minor takes the eigenvalues' way, with the same answer
        let mut h = DMatrix::identity(3, 3);
        h[(0, 0)] = 1e-14;
        h[(1, 1)] = -1.0;
        assert_eq!(negative_eigenvalues(&h, &mut DMatrix::zeros(3, 3)), 1);
    }
}
