//! The chain rule from local energies to the unknowns (docs/rod3d.md, "Gradient and
//! Hessian").
//!
//! A point P at offset a along element k is P = x₀ + Σ_{i<k} l_i Q_i exp(ω̂_i) e₁ +
//! a Q_k exp(ω̂_k) e₁, so ∂P/∂ω_i = −w_i Q_i ê₁ (w_i = l_i for i < k, a for i = k) and, for a
//! covector f, the second derivative of f·P is block diagonal: per element
//! w_i[½(f′e₁ᵀ + e₁f′ᵀ) − f′₁ I], f′ = Q_iᵀf. A local energy e of a few points and body
//! rotations adds J∇e to the gradient and Jᵀ∇²eJ + Σ_P ∇_P e·∂²P to the Hessian. The ∇_P e
//! parts of every term are collected per element and spread in one suffix sum
//! ([`Workspace::finish`]); Jᵀ∇²eJ is a dense product restricted to the bodies up to the
//! most distal one involved.

use super::layout::{Frames, Layout};
use crate::models::EnergySplit;
use crate::models::rod::jet::Jet;
use nalgebra::{DMatrix, Matrix3, Vector3};

/// Most local variables of one term (a capsule pair: four points).
pub(crate) const MAX_LOCAL: usize = 12;

/// Reused buffers of one solve.
#[derive(Debug, Clone)]
pub(crate) struct Workspace {
    pub frames: Frames,
    pub grad: Vec<f64>,
    pub hess: DMatrix<f64>,
    /// Column-major Cholesky factor.
    pub factor: Vec<f64>,
    pub step: Vec<f64>,
    pf_sum: Vec<Vector3<f64>>,
    pf_mom: Vec<Vector3<f64>>,
    jloc: DMatrix<f64>,
    tmp: DMatrix<f64>,
    hloc: DMatrix<f64>,
    pub split: EnergySplit,
    pub energy: f64,
    /// Smallest surface gap of the last evaluation, m (∞ without contact).
    pub min_gap: f64,
    /// Skip the Hessian (gradient-only evaluations of chord steps).
    pub gradient_only: bool,
}

impl Workspace {
    pub fn new(layout: &Layout) -> Self {
        let (n, ne) = (layout.n_dof(), layout.elements.len());
        Workspace {
            frames: Frames::default(),
            grad: vec![0.0; n],
            hess: DMatrix::zeros(n, n),
            factor: vec![0.0; n * n],
            step: vec![0.0; n],
            pf_sum: vec![Vector3::zeros(); ne],
            pf_mom: vec![Vector3::zeros(); ne],
            jloc: DMatrix::zeros(MAX_LOCAL, n),
            tmp: DMatrix::zeros(MAX_LOCAL, n),
            hloc: DMatrix::zeros(MAX_LOCAL, MAX_LOCAL),
            split: EnergySplit::default(),
            energy: 0.0,
            min_gap: f64::INFINITY,
            gradient_only: false,
        }
    }

    /// Clears the derivative accumulators.
    pub fn start(&mut self) {
        self.grad.fill(0.0);
        if !self.gradient_only {
            self.hess.as_mut_slice().fill(0.0);
        }
        self.pf_sum.fill(Vector3::zeros());
        self.pf_mom.fill(Vector3::zeros());
    }

    /// Adds gradient `g` and Hessian `h` of a term in body `b`'s own rotation.
    #[inline]
    pub fn add_rotation(&mut self, b: usize, g: &Vector3<f64>, h: &Matrix3<f64>) {
        for r in 0..3 {
            self.grad[3 * b + r] += g[r];
        }
        if !self.gradient_only {
            for r in 0..3 {
                for c in 0..3 {
                    self.hess[(3 * b + r, 3 * b + c)] += h[(r, c)];
                }
            }
        }
    }

    /// A potential linear in a point, −F·P: only its gradient ∇_P = −F is collected.
    #[inline]
    pub fn add_point_gradient(&mut self, element: usize, offset: f64, f: &Vector3<f64>) {
        self.pf_sum[element] += f;
        self.pf_mom[element] += f * offset;
    }

    /// Adds a local energy whose variables are the points `points` (element, offset; three
    /// coordinates each, first) and the rotations of `rotations` (bodies, or `None` for the
    /// clamp; three each, after the points).
    pub fn add_jet<const N: usize>(
        &mut self,
        layout: &Layout,
        points: &[(usize, f64)],
        rotations: &[Option<usize>],
        e: &Jet<N>,
    ) {
        let np = points.len();
        debug_assert_eq!(3 * (np + rotations.len()), N);
        for (j, &(k, a)) in points.iter().enumerate() {
            self.add_point_gradient(k, a, &Vector3::new(e.g[3 * j], e.g[3 * j + 1], e.g[3 * j + 2]));
        }
        for (r, b) in rotations.iter().enumerate() {
            if let Some(b) = b {
                for c in 0..3 {
                    self.grad[3 * b + c] += e.g[3 * (np + r) + c];
                }
            }
        }
        if self.gradient_only {
            return;
        }
        // Columns up to the most distal body involved.
        let last_body = points
            .iter()
            .filter_map(|&(k, _)| (0..=k).rev().find_map(|i| layout.elements[i].body))
            .chain(rotations.iter().flatten().copied())
            .max();
        let Some(last_body) = last_body else { return };
        let m = 3 * (last_body + 1);
        self.jloc.view_mut((0, 0), (N, m)).fill(0.0);
        for (j, &(k, a)) in points.iter().enumerate() {
            for i in 0..=k {
                let Some(b) = layout.elements[i].body else { continue };
                let w = if i < k { layout.elements[i].length } else { a };
                let q = &self.frames.q[i];
                // −w Q ê₁ = w [0, −d₃, d₂]
                for r in 0..3 {
                    self.jloc[(3 * j + r, 3 * b + 1)] -= w * q[(r, 2)];
                    self.jloc[(3 * j + r, 3 * b + 2)] += w * q[(r, 1)];
                }
            }
        }
        for (r, b) in rotations.iter().enumerate() {
            if let Some(b) = b {
                for c in 0..3 {
                    self.jloc[(3 * (np + r) + c, 3 * b + c)] += 1.0;
                }
            }
        }
        for r in 0..N {
            for c in 0..N {
                self.hloc[(r, c)] = e.h[r][c];
            }
        }
        let jl = self.jloc.view((0, 0), (N, m));
        self.tmp.view_mut((0, 0), (N, m)).gemm(1.0, &self.hloc.view((0, 0), (N, N)), &jl, 0.0);
        self.hess.view_mut((0, 0), (m, m)).gemm_tr(1.0, &jl, &self.tmp.view((0, 0), (N, m)), 1.0);
    }

    /// Spreads the collected point gradients over the unknowns: the gradient
    /// e₁ × Q_iᵀ f_i and the second-order term of every element, with
    /// f_i = l_i Σ_{beyond} ∇_P e + Σ_{own} a ∇_P e.
    pub fn finish(&mut self, layout: &Layout) {
        let mut beyond = Vector3::zeros();
        for i in (0..layout.elements.len()).rev() {
            let el = &layout.elements[i];
            let f = beyond * el.length + self.pf_mom[i];
            beyond += self.pf_sum[i];
            let Some(b) = el.body else { continue };
            let fp = self.frames.q[i].transpose() * f;
            let g = Vector3::x().cross(&fp);
            for r in 0..3 {
                self.grad[3 * b + r] += g[r];
            }
            if !self.gradient_only {
                // ½(f′e₁ᵀ + e₁f′ᵀ) − f′₁ I (its (1, 1) entry vanishes)
                let base = 3 * b;
                self.hess[(base + 1, base)] += 0.5 * fp.y;
                self.hess[(base, base + 1)] += 0.5 * fp.y;
                self.hess[(base + 2, base)] += 0.5 * fp.z;
                self.hess[(base, base + 2)] += 0.5 * fp.z;
                self.hess[(base + 1, base + 1)] -= fp.x;
                self.hess[(base + 2, base + 2)] -= fp.x;
            }
        }
    }
}
