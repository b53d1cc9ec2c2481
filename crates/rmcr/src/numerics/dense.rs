//! Dense Cholesky kernels and a dense [`SymmetricMatrix`]: for problems small enough that
//! n³ does not matter, and as the reference the structured factorisation is tested against.
//!
//! On x86-64 CPUs with AVX2 the kernels run in a copy compiled for it (detected at run
//! time): the same element-wise operations in wider vectors, no fused multiply-add, so the
//! results are bit-identical to the portable path.

use super::{Factor, SymmetricMatrix};
use nalgebra::DMatrix;

/// Dot product with four independent accumulators (a plain sum is latency-bound: float
/// addition is not reassociated by the compiler).
#[inline(always)]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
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

/// Cholesky factor of `a + shift·I` (n × n) into `l`, column-major (column j holds L_ij,
/// i ≥ j). Right-looking: each column update is an axpy on contiguous memory.
///
/// `Err(δ)` if not positive definite, with δ ≥ 0 a lower bound on how much more shift is
/// needed: when the pivot d ≤ 0 of row j is met, the vector x = (−A₁₁⁻¹a, 1) of the leading
/// (j+1)-block [[A₁₁, a], [aᵀ, α]] has xᵀAx = d, so λ_min(A) ≤ d/|x|², and
/// |x|² = 1 + |L₁₁⁻ᵀ y|² with y = (L_j0 … L_j,j−1) the row already factorised.
pub fn cholesky(a: &DMatrix<f64>, shift: f64, l: &mut [f64]) -> Result<(), f64> {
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
fn cholesky_avx2(a: &DMatrix<f64>, shift: f64, l: &mut [f64]) -> Result<(), f64> {
    cholesky_body(a, shift, l)
}

#[inline(always)]
fn cholesky_body(a: &DMatrix<f64>, shift: f64, l: &mut [f64]) -> Result<(), f64> {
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
pub fn cholesky_solve(l: &[f64], x: &mut [f64]) {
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

/// The dense Cholesky factor of [`cholesky`] (column-major n × n).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DenseCholesky {
    n: usize,
    l: Vec<f64>,
}

impl DenseCholesky {
    /// Factorises `a + shift·I` (see [`cholesky`]).
    pub fn factorise(&mut self, a: &DMatrix<f64>, shift: f64) -> Result<(), f64> {
        self.n = a.nrows();
        self.l.resize(self.n * self.n, 0.0);
        cholesky(a, shift, &mut self.l)
    }
}

impl Factor for DenseCholesky {
    fn dim(&self) -> usize {
        self.n
    }

    fn solve_in_place(&self, b: &mut [f64]) {
        cholesky_solve(&self.l, b)
    }
}

/// A dense symmetric matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct DenseSymmetric(pub DMatrix<f64>);

impl SymmetricMatrix for DenseSymmetric {
    type Factor = DenseCholesky;

    fn dim(&self) -> usize {
        self.0.nrows()
    }

    fn max_abs_diagonal(&self) -> f64 {
        self.0.diagonal().iter().fold(0.0, |m, x| m.max(x.abs()))
    }

    fn mul_vec(&self, x: &[f64], y: &mut [f64]) {
        dense_mul_vec(&self.0, x, y)
    }

    fn cholesky(&self, shift: f64, factor: &mut DenseCholesky) -> Result<(), f64> {
        factor.factorise(&self.0, shift)
    }

    fn smallest_eigenpair(&self) -> (f64, Vec<f64>) {
        dense_smallest_eigenpair(&self.0)
    }
}

/// y = A x for a dense symmetric A (column by column).
pub(crate) fn dense_mul_vec(a: &DMatrix<f64>, x: &[f64], y: &mut [f64]) {
    let n = a.nrows();
    let s = a.as_slice();
    for (i, yi) in y.iter_mut().enumerate().take(n) {
        *yi = dot(&s[i * n..(i + 1) * n], x);
    }
}

/// Smallest eigenvalue and its unit eigenvector by the full symmetric eigendecomposition.
pub(crate) fn dense_smallest_eigenpair(a: &DMatrix<f64>) -> (f64, Vec<f64>) {
    let eig = nalgebra::SymmetricEigen::new(a.clone());
    let (i, &lam) = eig.eigenvalues.iter().enumerate().min_by(|a, b| a.1.total_cmp(b.1)).unwrap_or((0, &0.0));
    (lam, eig.eigenvectors.column(i).iter().copied().collect())
}
