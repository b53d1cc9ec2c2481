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

use crate::magnetics::planar_torque;
use crate::robot::{LoadPoint, Part, Robot};
use crate::{Error, Result};
use nalgebra::Vector2;

/// One link of the chain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Link {
    /// Flexible segment (or the piece of one between point loads): constant curvature arc.
    Arc {
        /// Bending stiffness EI, N·m².
        ei: f64,
        /// Arc length, m.
        length: f64,
        /// Index of the robot part.
        part: usize,
    },
    /// Rigid module with its magnet at the centre.
    Rigid {
        /// Length, m.
        length: f64,
        /// Moment magnitude, A·m².
        moment: f64,
        /// Index among the modules.
        module: usize,
        /// Index of the robot part.
        part: usize,
    },
    /// A dead moment (N·m, CCW) applied at a point.
    Torque {
        /// Moment, N·m.
        moment: f64,
    },
}

/// The compiled robot.
#[derive(Debug, Clone)]
pub(crate) struct Chain {
    pub links: Vec<Link>,
    pub base_angle: f64,
    pub base_position: Vector2<f64>,
    /// Number of arc links (segments, split at point moments).
    pub n_arcs: usize,
    pub n_modules: usize,
    /// max EI_i/L_i over the arcs, N·m per rad.
    pub stiffest: f64,
}

/// The loads of one solve: field, psi and the factor on the dead moments.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Load<'a> {
    /// In-plane uniform field, T.
    pub b: Vector2<f64>,
    /// Body-frame psi per module, rad.
    pub psi: &'a [f64],
    /// Factor on the dead moments (1 = as given; ramped from 0 by load ramps).
    pub dead: f64,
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
    /// Compiles a robot. The PCC model is exact for uniform fields and torque-only loads,
    /// so dead moments are accepted (a segment is split into arcs at each one) while robots
    /// with dead forces or magnetised segments are refused rather than approximated.
    pub fn new(robot: &Robot) -> Result<Chain> {
        robot.validate()?;
        let total = robot.length();
        let mut moments: Vec<(f64, f64)> = Vec::new();
        for load in &robot.loads {
            if load.force.norm() > 0.0 {
                return Err(Error::Invalid {
                    message: format!(
                        "robot '{}' has a dead force; the pcc model (paper eqs. 6–9) carries torques only — use the rod model",
                        robot.name
                    ),
                });
            }
            let at = match load.at {
                LoadPoint::Tip => total,
                LoadPoint::ArcLength(s) => s,
            };
            moments.push((at, load.moment));
        }
        moments.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut next = moments.iter().peekable();
        let mut links = Vec::with_capacity(robot.parts.len() + moments.len());
        let (mut n_arcs, mut n_modules) = (0, 0);
        let mut s0 = 0.0;
        for (part, p) in robot.parts.iter().enumerate() {
            while let Some(&&(at, moment)) = next.peek() {
                if at > s0 {
                    break;
                }
                links.push(Link::Torque { moment });
                next.next();
            }
            match p {
                Part::Segment(seg) => {
                    if seg.magnetization.is_some_and(|m| m.magnitude > 0.0) {
                        return Err(Error::Invalid {
                            message: format!(
                                "segment '{}' is magnetised; the pcc model treats magnets as point torques at modules only — use the rod model",
                                seg.name
                            ),
                        });
                    }
                    let ei = seg.bending_stiffness();
                    let end = s0 + seg.length;
                    let mut start = s0;
                    while let Some(&&(at, moment)) = next.peek() {
                        if at >= end {
                            break;
                        }
                        links.push(Link::Arc { ei, length: at - start, part });
                        n_arcs += 1;
                        links.push(Link::Torque { moment });
                        next.next();
                        start = at;
                    }
                    links.push(Link::Arc { ei, length: end - start, part });
                    n_arcs += 1;
                }
                Part::Module(m) => {
                    links.push(Link::Rigid { length: m.length, moment: m.magnet.moment, module: n_modules, part });
                    n_modules += 1;
                }
            }
            s0 += p.length();
        }
        for &(_, moment) in next {
            links.push(Link::Torque { moment });
        }
        let mut stiffest = 0.0_f64;
        for link in &links {
            if let Link::Arc { ei, length, .. } = *link {
                stiffest = stiffest.max(ei / length);
            }
        }
        Ok(Chain {
            links,
            base_angle: robot.base.angle,
            base_position: robot.base.position,
            n_arcs,
            n_modules,
            stiffest,
        })
    }

    /// Sum of the dead moments, N·m.
    fn dead_moments(&self) -> f64 {
        self.links.iter().map(|l| if let Link::Torque { moment } = l { moment.abs() } else { 0.0 }).sum()
    }

    /// Load scale Σ|m_j||B| + Σ|M_dead| in N·m: every equilibrium has |M_0| ≤ this bound.
    pub fn load_scale(&self, l: &Load) -> f64 {
        let bn = l.b.norm();
        let magnets: f64 =
            self.links.iter().map(|l| if let Link::Rigid { moment, .. } = l { moment * bn } else { 0.0 }).sum();
        magnets + l.dead * self.dead_moments()
    }

    /// One forward sweep from base moment `m0` under the loads `l`.
    #[inline]
    pub fn sweep(&self, m0: f64, l: &Load) -> Sweep {
        let mut theta = self.base_angle;
        let mut dtheta = 0.0;
        let mut m = m0;
        let mut dm = 1.0;
        for link in &self.links {
            match *link {
                Link::Arc { ei, length, .. } => {
                    theta += m / ei * length;
                    dtheta += dm / ei * length;
                }
                Link::Torque { moment } => m -= moment * l.dead,
                Link::Rigid { moment, module, .. } => {
                    let (s, c) = (theta + l.psi[module]).sin_cos();
                    let tau = planar_torque(moment, Vector2::new(c, s), &l.b);
                    let dtau = -moment * (c * l.b.x + s * l.b.y);
                    m -= tau;
                    dm -= dtau * dtheta;
                }
            }
        }
        Sweep { residual: m, derivative: dm }
    }

    /// The node angles θ_1 … θ_n (rad, the tangent at the distal end of every arc) of the
    /// shape with base moment `m0`, written into `out` (length `n_arcs`).
    pub fn node_angles(&self, m0: f64, l: &Load, out: &mut [f64]) {
        let mut theta = self.base_angle;
        let mut m = m0;
        let mut k = 0;
        for link in &self.links {
            match *link {
                Link::Arc { ei, length, .. } => {
                    theta += m / ei * length;
                    out[k] = theta;
                    k += 1;
                }
                Link::Torque { moment } => m -= moment * l.dead,
                Link::Rigid { moment, module, .. } => {
                    let (s, c) = (theta + l.psi[module]).sin_cos();
                    m -= moment * (c * l.b.y - s * l.b.x);
                }
            }
        }
    }

    /// The base moment (N·m) of the shape with node angles `theta`: the first arc's moment
    /// EI_1 (θ_1 − θ_0)/L_1 plus the torques of the links before it (clamped base modules,
    /// dead moments at the base). At an equilibrium the sweep from it gives `theta` again.
    pub fn base_moment_of(&self, theta: &[f64], l: &Load) -> f64 {
        let mut before = 0.0;
        for link in &self.links {
            match *link {
                Link::Arc { ei, length, .. } => return before + ei / length * (theta[0] - self.base_angle),
                Link::Torque { moment } => before += moment * l.dead,
                Link::Rigid { moment, module, .. } => {
                    let (s, c) = (self.base_angle + l.psi[module]).sin_cos();
                    before += moment * (c * l.b.y - s * l.b.x);
                }
            }
        }
        before
    }

    /// Sensitivity of the shape to the base moment, max_k |∂θ_k/∂M_0| (rad per N·m). Round-off
    /// δM_0 in the base moment moves the shape by this times δM_0: the conditioning of the
    /// shooting. Strongly loaded magnets in series multiply it (each by ≈ 1 + m·B L/EI).
    pub fn sensitivity(&self, m0: f64, l: &Load) -> f64 {
        let mut theta = self.base_angle;
        let (mut m, mut dtheta, mut dm) = (m0, 0.0_f64, 1.0);
        let mut most = 0.0_f64;
        for link in &self.links {
            match *link {
                Link::Arc { ei, length, .. } => {
                    theta += m / ei * length;
                    dtheta += dm / ei * length;
                    most = most.max(dtheta.abs());
                }
                Link::Torque { moment } => m -= moment * l.dead,
                Link::Rigid { moment, module, .. } => {
                    let (s, c) = (theta + l.psi[module]).sin_cos();
                    m -= moment * (c * l.b.y - s * l.b.x);
                    dm += moment * (c * l.b.x + s * l.b.y) * dtheta;
                }
            }
        }
        most
    }

    /// Bending moments per link (N·m, moment carried by each arc; for rigid links the moment
    /// just distal to the module) and link-start angles, for a given base moment.
    pub fn moments_and_angles(&self, m0: f64, l: &Load) -> (Vec<f64>, Vec<f64>) {
        let mut theta = self.base_angle;
        let mut m = m0;
        let mut moments = Vec::with_capacity(self.links.len());
        let mut angles = Vec::with_capacity(self.links.len());
        for link in &self.links {
            angles.push(theta);
            match *link {
                Link::Arc { ei, length, .. } => theta += m / ei * length,
                Link::Torque { moment } => m -= moment * l.dead,
                Link::Rigid { moment, module, .. } => {
                    let (s, c) = (theta + l.psi[module]).sin_cos();
                    m -= planar_torque(moment, Vector2::new(c, s), &l.b);
                }
            }
            moments.push(m);
        }
        (moments, angles)
    }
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
