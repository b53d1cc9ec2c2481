//! The smallest eigenpair of a symmetric matrix from its Cholesky factorisation and
//! products only: Lanczos iteration on the shift-inverted matrix (H + τI)⁻¹.
//!
//! The shift: τ = 0 when H is positive definite; otherwise the failed factorisation bounds
//! λ_min ≤ −(τ + δ) and τ grows (to 2(τ + δ), at least doubling) until H + τI factorises,
//! so −τ < λ_min ≤ −(previous τ + δ): the shift lies within a factor of about two of the
//! eigenvalue sought, and (λ₁ + τ)⁻¹ is the well-separated largest eigenvalue of the
//! inverse. Lanczos with full reorthogonalisation then converges in a few steps (exactly
//! after n of them); its Ritz vector x gives λ = xᵀHx, accepted when ‖Hx − λx‖ ≤ 10⁻¹¹·S
//! (S = max|H_ii|), else restarted from x (at most four rounds). For a matrix that is not
//! positive definite the value is capped by the proven bound −(τ + δ), so its sign always
//! agrees with the Cholesky verdict.

use super::{Factor, SymmetricMatrix};
use nalgebra::DMatrix;

/// Lanczos steps per round.
const STEPS: usize = 40;
/// Restarts from the last Ritz vector.
const ROUNDS: usize = 4;

/// Smallest eigenvalue and a unit eigenvector of `h` (see the module notes); NaN for a
/// matrix with a NaN.
pub fn smallest<H: SymmetricMatrix>(h: &H) -> (f64, Vec<f64>) {
    let n = h.dim();
    if n == 0 {
        return (f64::NAN, Vec::new());
    }
    let scale = h.max_abs_diagonal().max(1e-300);
    let mut factor = H::Factor::default();
    let mut tau = 0.0;
    let mut upper = f64::INFINITY;
    let mut tries = 0;
    while let Err(more) = h.cholesky(tau, &mut factor) {
        tries += 1;
        if !more.is_finite() || tries > 200 {
            return (f64::NAN, vec![f64::NAN; n]);
        }
        upper = upper.min(-(tau + more));
        tau = (2.0 * (tau + more)).max(2.0 * tau).max(1e-12 * scale);
    }
    let mut x = start_vector(n);
    let mut hx = vec![0.0; n];
    let mut lambda = f64::NAN;
    for _ in 0..ROUNDS {
        x = lanczos_ritz(&factor, &x, STEPS.min(n));
        h.mul_vec(&x, &mut hx);
        lambda = dot(&x, &hx);
        let residual = hx.iter().zip(&x).map(|(a, b)| (a - lambda * b).powi(2)).sum::<f64>().sqrt();
        if residual <= 1e-11 * scale || n <= STEPS {
            break;
        }
    }
    (lambda.min(upper), x)
}

/// A fixed pseudo-random unit vector (deterministic; no structure to be orthogonal to).
fn start_vector(n: usize) -> Vec<f64> {
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut v: Vec<f64> = (0..n)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
        .collect();
    normalise(&mut v);
    v
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    super::dense::dot(a, b)
}

fn normalise(v: &mut [f64]) -> f64 {
    let norm = dot(v, v).sqrt();
    if norm > 0.0 {
        v.iter_mut().for_each(|x| *x /= norm);
    }
    norm
}

/// `steps` Lanczos steps on (LLᵀ)⁻¹ from `start` with full reorthogonalisation; the unit
/// Ritz vector of the largest Ritz value.
fn lanczos_ritz<F: Factor>(factor: &F, start: &[f64], steps: usize) -> Vec<f64> {
    let n = start.len();
    let mut basis: Vec<Vec<f64>> = Vec::with_capacity(steps);
    let mut alpha = Vec::with_capacity(steps);
    let mut beta: Vec<f64> = Vec::with_capacity(steps);
    let mut q = start.to_vec();
    normalise(&mut q);
    for k in 0..steps {
        let mut w = q.clone();
        factor.solve_in_place(&mut w);
        let a = dot(&q, &w);
        basis.push(q);
        alpha.push(a);
        // twice Gram–Schmidt against the whole basis (full reorthogonalisation)
        for _ in 0..2 {
            for b in &basis {
                let c = dot(b, &w);
                w.iter_mut().zip(b).for_each(|(x, y)| *x -= c * y);
            }
        }
        let norm = normalise(&mut w);
        if k + 1 == steps || !(norm > 1e-14 * a.abs()) {
            break;
        }
        beta.push(norm);
        q = w;
    }
    let m = alpha.len();
    let t = DMatrix::from_fn(m, m, |i, j| match i.abs_diff(j) {
        0 => alpha[i],
        1 => beta[i.min(j)],
        _ => 0.0,
    });
    let eig = nalgebra::SymmetricEigen::new(t);
    let (i, _) = eig.eigenvalues.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1)).unwrap_or((0, &0.0));
    let y = eig.eigenvectors.column(i);
    let mut x = vec![0.0; n];
    for (b, c) in basis.iter().zip(y.iter()) {
        x.iter_mut().zip(b).for_each(|(xi, bi)| *xi += c * bi);
    }
    normalise(&mut x);
    x
}
