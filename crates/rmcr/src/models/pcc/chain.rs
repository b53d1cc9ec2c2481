//! The robot compiled into a chain of constant-curvature arcs and rigid links, and the
//! shooting map of the PCC model (paper eqs. 6–9).
//!
//! With torque-only loads the bending moment is constant inside a flexible segment and
//! drops by the magnet torque τ_j = (m_j × B)_z across module j (eq. 8, written for the
//! moment M = EI κ so that segments of different stiffness join correctly):
//!
//! ```text
//! κ_i = M_i / (E_i I_i),     M_{i+1} = M_i − τ_j(θ_j),     τ_j = |m_j||B| sin(φ − θ_j − ψ_j)
//! ```
//!
//! Shooting on the base moment M_0 (equivalently the first curvature κ_1 = M_0/EI_1),
//! the free-tip condition (eq. 9) is r(M_0) = M_tip = 0. One forward sweep gives r and
//! its exact derivative dr/dM_0.

use crate::robot::{Part, Robot};
use crate::{Error, Result};
use nalgebra::Vector2;

/// One link of the chain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Link {
    /// Flexible segment: constant curvature arc.
    Arc {
        /// Bending stiffness EI, N·m².
        ei: f64,
        /// Arc length, m.
        length: f64,
    },
    /// Rigid module with its magnet at the centre.
    Rigid {
        /// Length, m.
        length: f64,
        /// Moment magnitude, A·m².
        moment: f64,
        /// Index among the modules.
        module: usize,
    },
}

/// The compiled robot.
#[derive(Debug, Clone)]
pub(crate) struct Chain {
    pub links: Vec<Link>,
    pub base_angle: f64,
    pub base_position: Vector2<f64>,
    pub n_segments: usize,
    pub n_modules: usize,
}

/// Result of one shooting sweep.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Sweep {
    /// Moment left at the free tip, N·m (zero at equilibrium).
    pub residual: f64,
    /// d(residual)/dM_0.
    pub derivative: f64,
}

impl Chain {
    /// Compiles a robot. The PCC model is exact for uniform fields and torque-only loads;
    /// robots with dead loads or magnetised segments are refused rather than approximated.
    pub fn new(robot: &Robot) -> Result<Chain> {
        robot.validate()?;
        if !robot.loads.is_empty() {
            return Err(Error::Invalid {
                message: format!(
                    "robot '{}' has dead loads; the pcc model (paper eqs. 6–9) carries magnet torques only — use the rod model",
                    robot.name
                ),
            });
        }
        let mut links = Vec::with_capacity(robot.parts.len());
        let (mut n_segments, mut n_modules) = (0, 0);
        for p in &robot.parts {
            match p {
                Part::Segment(s) => {
                    if s.magnetization.is_some_and(|m| m.magnitude > 0.0) {
                        return Err(Error::Invalid {
                            message: format!(
                                "segment '{}' is magnetised; the pcc model treats magnets as point torques at modules only — use the rod model",
                                s.name
                            ),
                        });
                    }
                    links.push(Link::Arc { ei: s.bending_stiffness(), length: s.length });
                    n_segments += 1;
                }
                Part::Module(m) => {
                    links.push(Link::Rigid { length: m.length, moment: m.magnet.moment, module: n_modules });
                    n_modules += 1;
                }
            }
        }
        Ok(Chain { links, base_angle: robot.base.angle, base_position: robot.base.position, n_segments, n_modules })
    }

    /// Load scale Σ|m_j||B| in N·m: every equilibrium has |M_0| ≤ this bound.
    pub fn load_scale(&self, b: &Vector2<f64>) -> f64 {
        let bn = b.norm();
        self.links
            .iter()
            .map(|l| match l {
                Link::Rigid { moment, .. } => moment * bn,
                Link::Arc { .. } => 0.0,
            })
            .sum()
    }

    /// One forward sweep from base moment `m0` in the in-plane field `b` (T) with body-frame
    /// magnetisation angles `psi` (rad, one per module).
    #[inline]
    pub fn sweep(&self, m0: f64, b: &Vector2<f64>, psi: &[f64]) -> Sweep {
        let mut theta = self.base_angle;
        let mut dtheta = 0.0;
        let mut m = m0;
        let mut dm = 1.0;
        for link in &self.links {
            match *link {
                Link::Arc { ei, length } => {
                    theta += m / ei * length;
                    dtheta += dm / ei * length;
                }
                Link::Rigid { moment, module, .. } => {
                    let (s, c) = (theta + psi[module]).sin_cos();
                    let tau = moment * (c * b.y - s * b.x);
                    let dtau = -moment * (c * b.x + s * b.y);
                    m -= tau;
                    dm -= dtau * dtheta;
                }
            }
        }
        Sweep { residual: m, derivative: dm }
    }

    /// Bending moments per link (N·m, moment carried by each arc; for rigid links the moment
    /// just distal to the module) and link-start angles, for a given base moment.
    pub fn moments_and_angles(&self, m0: f64, b: &Vector2<f64>, psi: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let mut theta = self.base_angle;
        let mut m = m0;
        let mut moments = Vec::with_capacity(self.links.len());
        let mut angles = Vec::with_capacity(self.links.len());
        for link in &self.links {
            angles.push(theta);
            match *link {
                Link::Arc { ei, length } => theta += m / ei * length,
                Link::Rigid { moment, module, .. } => {
                    let (s, c) = (theta + psi[module]).sin_cos();
                    m -= moment * (c * b.y - s * b.x);
                }
            }
            moments.push(m);
        }
        (moments, angles)
    }

    /// Hessian of the total energy in the coordinates δθ_i = L_i δκ_i (the angle turned by
    /// each segment), N·m/rad²:
    ///
    /// ```text
    /// H_ik = (EI_i / L_i) δ_ik + Σ_{modules j distal to both i and k} m_j·B
    /// ```
    ///
    /// With torque-only loads the optimal perturbation between modules is linear in arc
    /// length, so positive definiteness here is exactly stability of the continuous rod.
    /// Returned row-major, `n_segments × n_segments`.
    pub fn hessian(&self, m0: f64, b: &Vector2<f64>, psi: &[f64]) -> Vec<f64> {
        let n = self.n_segments;
        let mut h = vec![0.0; n * n];
        let (_, angles) = self.moments_and_angles(m0, b, psi);
        let mut seg = 0usize;
        for (link, &theta) in self.links.iter().zip(&angles) {
            match *link {
                Link::Arc { ei, length } => {
                    h[seg * n + seg] += ei / length;
                    seg += 1;
                }
                Link::Rigid { moment, module, .. } => {
                    let (s, c) = (theta + psi[module]).sin_cos();
                    let mb = moment * (c * b.x + s * b.y);
                    // every segment proximal to this module (indices < seg) sees the term
                    for i in 0..seg {
                        for k in 0..seg {
                            h[i * n + k] += mb;
                        }
                    }
                }
            }
        }
        h
    }
}

/// Positive definiteness of a small dense symmetric matrix by an LDLᵀ sweep (Sylvester).
pub(crate) fn is_positive_definite(h: &[f64], n: usize) -> bool {
    let mut a = h.to_vec();
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k] * a[k * n + k];
        }
        if d.is_nan() || d <= 0.0 {
            return false;
        }
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut l = a[i * n + j];
            for k in 0..j {
                l -= a[i * n + k] * a[j * n + k] * a[k * n + k];
            }
            a[i * n + j] = l / d;
        }
    }
    true
}

/// Smallest eigenvalue of a small dense symmetric matrix.
pub(crate) fn min_eigenvalue(h: &[f64], n: usize) -> f64 {
    if n == 0 {
        return f64::INFINITY;
    }
    let m = nalgebra::DMatrix::from_row_slice(n, n, h);
    m.symmetric_eigenvalues().iter().cloned().fold(f64::INFINITY, f64::min)
}

/// Chord of a constant-curvature arc: displacement from its start, given the start angle
/// θ, curvature κ and length L (paper eq. 6 in the global frame), written with sinc so it
/// stays exact as κ → 0.
#[inline]
pub(crate) fn arc_chord(theta: f64, kappa: f64, length: f64) -> Vector2<f64> {
    let half = 0.5 * kappa * length;
    let sinc = if half.abs() < 1e-4 { 1.0 - half * half / 6.0 } else { half.sin() / half };
    let mid = theta + half;
    Vector2::new(mid.cos(), mid.sin()) * (length * sinc)
}
