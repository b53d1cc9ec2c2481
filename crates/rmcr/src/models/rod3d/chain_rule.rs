//! The chain rule from local energies to the unknowns (docs/rod3d.md, "Gradient and
//! Hessian").
//!
//! A point P at offset a along element k is P = x₀ + Σ_{i<k} l_i Q_i exp(ω̂_i) e₁ +
//! a Q_k exp(ω̂_k) e₁, so ∂P/∂ω_i = −w_i Q_i ê₁ (w_i = l_i for i < k, a for i = k) and, for a
//! covector f, the second derivative of f·P is block diagonal: per element
//! w_i[½(f′e₁ᵀ + e₁f′ᵀ) − f′₁ I], f′ = Q_iᵀf. A local energy e of a few points and body
//! rotations adds J∇e to the gradient and Jᵀ∇²eJ + Σ_P ∇_P e·∂²P to the Hessian. The ∇_P e
//! parts of every term are collected per element and spread in one suffix sum
//! ([`Scratch::finish`]); Jᵀ∇²eJ is assembled per pair of body intervals on which the
//! points' weights are proportional (a few 3 × 3 products per term, then 2 × 2 blocks).

use super::layout::{Frames, Layout};
use crate::models::EnergySplit;
use crate::models::rod::jet::Jet;
use nalgebra::{DMatrix, Matrix3, Vector3};

/// Reused buffers of one solve.
#[derive(Debug, Clone)]
pub(crate) struct Scratch {
    pub frames: Frames,
    pub grad: Vec<f64>,
    pub hess: DMatrix<f64>,
    /// Column-major Cholesky factor.
    pub factor: Vec<f64>,
    pub step: Vec<f64>,
    pf_sum: Vec<Vector3<f64>>,
    pf_mom: Vec<Vector3<f64>>,
    /// Per body: ρ_b(p) of the current local term (see [`Scratch::add_jet`]).
    rho: Vec<[f64; 4]>,
    intervals: Vec<(usize, usize)>,
    g_body: Vec<nalgebra::Matrix3x2<f64>>,
    pub split: EnergySplit,
    pub energy: f64,
    /// Smallest surface gap of the last evaluation, m (∞ without contact).
    pub min_gap: f64,
    /// Skip the Hessian (gradient-only evaluations of chord steps).
    pub gradient_only: bool,
}

impl Scratch {
    pub fn new(layout: &Layout) -> Self {
        let (n, ne) = (layout.n_dof(), layout.elements.len());
        Scratch {
            frames: Frames::default(),
            grad: vec![0.0; n],
            hess: DMatrix::zeros(n, n),
            factor: vec![0.0; n * n],
            step: vec![0.0; n],
            pf_sum: vec![Vector3::zeros(); ne],
            pf_mom: vec![Vector3::zeros(); ne],
            rho: vec![[0.0; 4]; layout.n_bodies],
            intervals: Vec::with_capacity(16),
            g_body: vec![nalgebra::Matrix3x2::zeros(); layout.n_bodies],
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
        // Bodies up to the most distal one involved.
        let last_body = points
            .iter()
            .filter_map(|&(k, _)| (0..=k).rev().find_map(|i| layout.elements[i].body))
            .chain(rotations.iter().flatten().copied())
            .max();
        let Some(last_body) = last_body else { return };
        let nb = last_body + 1;
        // ρ_b(p) = W_b(p)/L_b: the weight of body b in point p (Σ l_i over its elements
        // before p's element, plus p's offset on its own), relative to the body's length.
        for r in &mut self.rho[..nb] {
            *r = [0.0; 4];
        }
        for (p, &(k, a)) in points.iter().enumerate() {
            for i in 0..=k {
                if let Some(b) = layout.elements[i].body {
                    self.rho[b][p] += if i < k { layout.elements[i].length } else { a };
                }
            }
        }
        for b in 0..nb {
            let l = layout.body_length[b];
            for p in 0..np {
                self.rho[b][p] /= l;
            }
        }
        // Intervals of consecutive bodies with the same ρ: there, J∇²eJᵀ between bodies b and c
        // is L_b L_c G_bᵀ S_IJ G_c with one 3 × 3 S_IJ = Σ_pq ρ_I(p) ρ_J(q) H_pq per pair of
        // intervals, and G = [0, −d₃, d₂] (a turn about the tangent moves no point).
        self.intervals.clear();
        for b in 0..nb {
            match self.intervals.last_mut() {
                Some((_, end)) if self.rho[*end - 1] == self.rho[b] => *end = b + 1,
                _ => self.intervals.push((b, b + 1)),
            }
        }
        let h = |r: usize, c: usize| e.h[r][c];
        let ni = self.intervals.len();
        // P_I = Σ_p ρ_I(p) H[p, ·] (3 × N), then S_IJ and the point–rotation blocks.
        // at most 2·(points) + 1 ≤ 9 intervals, at most 2 rotations
        let nr = rotations.len();
        debug_assert!(ni <= 9 && nr <= 2 && np <= 4);
        let mut s_ij = [[Matrix3::zeros(); 9]; 9];
        let mut r_i = [[Matrix3::zeros(); 2]; 9];
        for (ii, &(b0, _)) in self.intervals.iter().enumerate() {
            let rho_i = self.rho[b0];
            for (jj, &(c0, _)) in self.intervals.iter().enumerate() {
                let rho_j = self.rho[c0];
                let mut m = Matrix3::zeros();
                for (p, rp) in rho_i.iter().enumerate().take(np) {
                    for (q, rq) in rho_j.iter().enumerate().take(np) {
                        let w = rp * rq;
                        if w == 0.0 {
                            continue;
                        }
                        for r in 0..3 {
                            for c in 0..3 {
                                m[(r, c)] += w * h(3 * p + r, 3 * q + c);
                            }
                        }
                    }
                }
                s_ij[ii][jj] = m;
            }
            for (rr, slot) in r_i[ii].iter_mut().enumerate().take(nr) {
                let mut m = Matrix3::zeros();
                for (p, rp) in rho_i.iter().enumerate().take(np) {
                    for r in 0..3 {
                        for c in 0..3 {
                            m[(r, c)] += rp * h(3 * p + r, 3 * (np + rr) + c);
                        }
                    }
                }
                *slot = m;
            }
        }
        // g_b = L_b [−d₃, d₂] (3 × 2) per body
        for b in 0..nb {
            let q = &self.frames.q[layout.body_first[b]];
            let l = layout.body_length[b];
            self.g_body[b] = nalgebra::Matrix3x2::from_columns(&[-q.column(2) * l, q.column(1) * l]);
        }
        for (ii, &(b0, b1)) in self.intervals.iter().enumerate() {
            for (jj, &(c0, c1)) in self.intervals.iter().enumerate() {
                let m = &s_ij[ii][jj];
                if m.iter().all(|x| *x == 0.0) {
                    continue;
                }
                for c in c0..c1 {
                    let mc = m * self.g_body[c];
                    for b in b0..b1 {
                        let blk = self.g_body[b].transpose() * mc;
                        for r in 0..2 {
                            for k in 0..2 {
                                self.hess[(3 * b + 1 + r, 3 * c + 1 + k)] += blk[(r, k)];
                            }
                        }
                    }
                }
            }
            for (rr, br) in rotations.iter().enumerate() {
                let Some(br) = *br else { continue };
                let m = &r_i[ii][rr];
                for b in b0..b1 {
                    let blk = self.g_body[b].transpose() * m; // 2 × 3
                    for r in 0..2 {
                        for k in 0..3 {
                            self.hess[(3 * b + 1 + r, 3 * br + k)] += blk[(r, k)];
                            self.hess[(3 * br + k, 3 * b + 1 + r)] += blk[(r, k)];
                        }
                    }
                }
            }
        }
        for (r1, b1) in rotations.iter().enumerate() {
            let Some(b1) = *b1 else { continue };
            for (r2, b2) in rotations.iter().enumerate() {
                let Some(b2) = *b2 else { continue };
                for r in 0..3 {
                    for c in 0..3 {
                        self.hess[(3 * b1 + r, 3 * b2 + c)] += h(3 * (np + r1) + r, 3 * (np + r2) + c);
                    }
                }
            }
        }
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
