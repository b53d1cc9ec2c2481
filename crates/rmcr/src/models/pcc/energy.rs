//! The total potential energy of the PCC chain and its derivatives, whose critical points
//! are the roots of the shooting equation (paper eqs. 8–9) and whose Hessian decides
//! stability.
//!
//! In the node angles θ_k (the tangent at the distal end of arc k; θ_0 is the clamped base
//! angle), with a_j the node module j sits on (a clamped base module sits on node 0):
//!
//! ```text
//! E(θ) = Σ_i EI_i/(2 L_i) (θ_i − θ_{i−1})²  −  Σ_j m_j·B(θ_{a(j)} + ψ_j)  −  Σ_d M_d θ_{a(d)}
//! ```
//!
//! ∂E/∂θ_k = M_k − M_{k+1} − Σ_{j at k} τ_j − Σ_{d at k} M_d, with M_i = EI_i (θ_i − θ_{i−1})/L_i
//! the moment carried by arc i: zero for every k exactly when the moment drops by the
//! torques across every module (eq. 8) and vanishes at the tip (eq. 9). The Hessian is
//! tridiagonal, H_kk = EI_k/L_k + EI_{k+1}/L_{k+1} + Σ_{j at k} m_j·B and
//! H_{k,k+1} = −EI_{k+1}/L_{k+1}, so its inertia (stability) and a Newton step cost O(n).
//! The arc angles φ_i = θ_i − θ_{i−1} are a unimodular change of coordinates, so H in φ
//! (reported as `min_eigenvalue`) has the same inertia and determinant.
//!
//! The shooting derivative is that determinant: r'(M_0) = det H · Π_i L_i/EI_i (a
//! continued-fraction identity of the sweep, tested in `tests`), so r' changes sign exactly
//! where an eigenvalue of H crosses zero.

use super::chain::{Chain, Link, Load};

/// The magnet terms at one node: Σ m·B (N·m, the Hessian's) and Σ τ + dead moments (N·m, the gradient's).
#[inline]
fn magnet(moment: f64, theta: f64, psi: f64, l: &Load) -> (f64, f64) {
    let (s, c) = (theta + psi).sin_cos();
    (moment * (c * l.b.x + s * l.b.y), moment * (c * l.b.y - s * l.b.x))
}

impl Chain {
    /// E(θ) in J for node angles `theta` (length `n_arcs`).
    pub fn energy(&self, theta: &[f64], l: &Load) -> f64 {
        let mut e = 0.0;
        let (mut k, mut at) = (0usize, self.base_angle);
        for link in &self.links {
            match *link {
                Link::Arc { ei, length, .. } => {
                    let phi = theta[k] - at;
                    e += 0.5 * ei / length * phi * phi;
                    at = theta[k];
                    k += 1;
                }
                Link::Torque { moment } => e -= moment * l.dead * at,
                Link::Rigid { moment, module, .. } => e -= magnet(moment, at, l.psi[module], l).0,
            }
        }
        e
    }

    /// E(θ), its gradient (N·m) into `grad` and the tridiagonal Hessian (N·m/rad²) into
    /// `diag` (H_kk) and `off` (off[k] = H_{k,k+1}; the last entry is 0).
    pub fn energy_derivatives(
        &self,
        theta: &[f64],
        l: &Load,
        grad: &mut [f64],
        diag: &mut [f64],
        off: &mut [f64],
    ) -> f64 {
        grad.fill(0.0);
        diag.fill(0.0);
        off.fill(0.0);
        let mut e = 0.0;
        let (mut k, mut at) = (0usize, self.base_angle);
        for link in &self.links {
            match *link {
                Link::Arc { ei, length, .. } => {
                    let stiff = ei / length;
                    let phi = theta[k] - at;
                    e += 0.5 * stiff * phi * phi;
                    grad[k] += stiff * phi;
                    diag[k] += stiff;
                    if k > 0 {
                        grad[k - 1] -= stiff * phi;
                        diag[k - 1] += stiff;
                        off[k - 1] = -stiff;
                    }
                    at = theta[k];
                    k += 1;
                }
                Link::Torque { moment } => {
                    e -= moment * l.dead * at;
                    if k > 0 {
                        grad[k - 1] -= moment * l.dead;
                    }
                }
                Link::Rigid { moment, module, .. } => {
                    let (mb, tau) = magnet(moment, at, l.psi[module], l);
                    e -= mb;
                    if k > 0 {
                        grad[k - 1] -= tau;
                        diag[k - 1] += mb;
                    }
                }
            }
        }
        e
    }

    /// ∂(∇E)/∂s (N·m per unit of path) at node angles `theta` along a path whose loads
    /// change at `rate` (d/ds of field, psi and dead factor), into `out`: minus the rate of
    /// the torques at each node, ∂τ/∂s = m(cos(θ+ψ) B'_y − sin(θ+ψ) B'_x) − (m·B) ψ'.
    pub fn gradient_rate(&self, theta: &[f64], l: &Load, rate: &Load, out: &mut [f64]) {
        out.fill(0.0);
        let (mut k, mut at) = (0usize, self.base_angle);
        for link in &self.links {
            match *link {
                Link::Arc { .. } => {
                    at = theta[k];
                    k += 1;
                }
                Link::Torque { moment } => {
                    if k > 0 {
                        out[k - 1] -= moment * rate.dead;
                    }
                }
                Link::Rigid { moment, module, .. } => {
                    if k > 0 {
                        let (mb, _) = magnet(moment, at, l.psi[module], l);
                        let (_, tau_b) = magnet(moment, at, l.psi[module], rate);
                        out[k - 1] -= tau_b - mb * rate.psi[module];
                    }
                }
            }
        }
    }

    /// The inertia of the Hessian at the shape with base moment `m0`, in one allocation-free
    /// sweep: the number of negative pivots of its LDLᵀ factorisation (Sylvester: the number
    /// of negative eigenvalues) and the smallest |pivot|. Stable ⇔ no negative pivot and
    /// no zero one.
    pub fn inertia(&self, m0: f64, l: &Load) -> (usize, f64) {
        let mut theta = self.base_angle;
        let mut m = m0;
        // diagonal of the open node (None: the clamped base, not an unknown); coupling of the
        // open node to the previous unknown one; the previous pivot
        let mut open: Option<f64> = None;
        let mut coupling = 0.0;
        let mut prev = 1.0;
        let (mut negative, mut smallest) = (0usize, f64::INFINITY);
        let mut close = |d: f64, coupling: f64, prev: f64| -> f64 {
            let pivot = if coupling == 0.0 { d } else { d - coupling * coupling / prev };
            if !(pivot > 0.0) {
                negative += 1;
            }
            smallest = smallest.min(pivot.abs());
            pivot
        };
        for link in &self.links {
            match *link {
                Link::Arc { ei, length, .. } => {
                    let stiff = ei / length;
                    coupling = match open {
                        Some(d) => {
                            prev = close(d + stiff, coupling, prev);
                            -stiff
                        }
                        None => 0.0,
                    };
                    open = Some(stiff);
                    theta += m / ei * length;
                }
                Link::Torque { moment } => m -= moment * l.dead,
                Link::Rigid { moment, module, .. } => {
                    let (mb, tau) = magnet(moment, theta, l.psi[module], l);
                    if let Some(d) = open.as_mut() {
                        *d += mb;
                    }
                    m -= tau;
                }
            }
        }
        if let Some(d) = open {
            close(d, coupling, prev);
        }
        (negative, smallest)
    }

    /// Hessian of the energy in the arc angles φ_i = θ_i − θ_{i−1}, N·m/rad², row-major
    /// `n_arcs × n_arcs`:
    ///
    /// ```text
    /// H_ik = (EI_i / L_i) δ_ik + Σ_{modules j distal to both i and k} m_j·B
    /// ```
    ///
    /// With torque-only loads the optimal perturbation between modules is linear in arc
    /// length, so positive definiteness here is exactly stability of the continuous rod.
    pub fn arc_hessian(&self, m0: f64, l: &Load) -> Vec<f64> {
        let n = self.n_arcs;
        let mut h = vec![0.0; n * n];
        let mut theta = self.base_angle;
        let mut m = m0;
        let mut seg = 0usize;
        for link in &self.links {
            match *link {
                Link::Arc { ei, length, .. } => {
                    h[seg * n + seg] += ei / length;
                    seg += 1;
                    theta += m / ei * length;
                }
                Link::Torque { moment } => m -= moment * l.dead,
                Link::Rigid { moment, module, .. } => {
                    let (mb, tau) = magnet(moment, theta, l.psi[module], l);
                    for i in 0..seg {
                        for k in 0..seg {
                            h[i * n + k] += mb;
                        }
                    }
                    m -= tau;
                }
            }
        }
        h
    }
}

/// Smallest eigenvalue of a small dense symmetric matrix (∞ for an empty one).
pub(crate) fn min_eigenvalue(h: &[f64], n: usize) -> f64 {
    if n == 0 {
        return f64::INFINITY;
    }
    let m = nalgebra::DMatrix::from_row_slice(n, n, h);
    m.symmetric_eigenvalues().iter().cloned().fold(f64::INFINITY, f64::min)
}

/// LDLᵀ of the symmetric tridiagonal matrix (diag, off) + shift·I into `pivots` and
/// `ratios` (L's sub-diagonal); false when a pivot is not positive.
pub(crate) fn factor_tridiagonal(
    diag: &[f64],
    off: &[f64],
    shift: f64,
    pivots: &mut [f64],
    ratios: &mut [f64],
) -> bool {
    let n = diag.len();
    for k in 0..n {
        let d = diag[k] + shift - if k > 0 { ratios[k - 1] * off[k - 1] } else { 0.0 };
        if !(d > 0.0) {
            return false;
        }
        pivots[k] = d;
        if k + 1 < n {
            ratios[k] = off[k] / d;
        }
    }
    true
}

/// Solves L D Lᵀ x = b in place with the factor of [`factor_tridiagonal`].
pub(crate) fn solve_tridiagonal(pivots: &[f64], ratios: &[f64], x: &mut [f64]) {
    let n = x.len();
    for k in 1..n {
        x[k] -= ratios[k - 1] * x[k - 1];
    }
    for k in 0..n {
        x[k] /= pivots[k];
    }
    for k in (0..n.saturating_sub(1)).rev() {
        x[k] -= ratios[k] * x[k + 1];
    }
}
