//! The robot cut into elements in 3D (docs/rod3d.md, "State"): every flexible segment into
//! equal straight elements, every module into one rigid element of its true length.
//!
//! Each element carries an orthonormal frame Q (columns: tangent d₁ = Q e₁ toward the tip,
//! and the two bending axes d₂, d₃; a planar robot in the x–y plane has d₃ = +z). Node
//! positions follow by summation from the clamped base, x_{k+1} = x_k + l_k Q_k e₁, so the
//! rod is inextensible and unshearable by construction. Elements joined without a flexible
//! side (a module at the base, two modules in a row) form one rigid *body* with one frame;
//! a body rigidly joined to the clamp has no unknowns. The unknowns of a Newton step are the
//! body-frame rotation increments ω_b ∈ ℝ³ of every free body, Q_b ← Q_b exp(ω̂_b).

use crate::robot::{Magnetization, Part, Robot};
use crate::{Error, Result};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

/// What an element is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Kind {
    /// A piece of flexible segment.
    Flexible {
        /// Bending stiffness EI, N·m².
        ei: f64,
        /// Torsional stiffness GJ = E·I/(1 + ν) (J = 2I, G = E/(2(1 + ν))), N·m².
        gj: f64,
        /// Mass per length, kg/m.
        mass_per_length: f64,
        /// Outer radius, m.
        radius: f64,
        /// Magnetisation × area (A·m) and its body-frame direction.
        magnetization: Option<(f64, Vector3<f64>)>,
    },
    /// Module number `module`.
    Module { module: usize },
}

/// One element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Element {
    pub kind: Kind,
    /// Length, m.
    pub length: f64,
    /// Arc length of its proximal end, m.
    pub s_start: f64,
    /// Robot part index.
    pub part: usize,
    /// Rigid body whose frame it has; `None`: clamped to the base frame.
    pub body: Option<usize>,
}

/// A bending–torsion spring between two elements (or the clamp and element 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Joint {
    /// Proximal element (`None`: the clamp).
    pub a: Option<usize>,
    /// Distal element.
    pub b: usize,
    /// Stiffness about (d₁, d₂, d₃) in N·m/rad: (GJ, EI, EI)/ℓ with ℓ the Voronoi length
    /// (series sum over the flexible sides, 1/c = Σ (l/2)/K).
    pub stiffness: Vector3<f64>,
}

/// A module's data the energy needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ModuleData {
    pub element: usize,
    /// Moment magnitude, A·m².
    pub moment: f64,
    /// Mass, kg.
    pub mass: f64,
    /// Capsule radius, m.
    pub radius: f64,
    /// Body-frame axis psi turns the magnet about (unit, ⟂ e₁).
    pub axis: Vector3<f64>,
}

/// Frames, nodes and tangents of one state.
#[derive(Debug, Clone, Default)]
pub(crate) struct Frames {
    /// x₀ … x_n, m.
    pub nodes: Vec<Vector3<f64>>,
    /// Rotation matrix of every element.
    pub q: Vec<Matrix3<f64>>,
}

impl Frames {
    /// Tangent d₁ of element `i`.
    #[inline]
    pub fn tangent(&self, i: usize) -> Vector3<f64> {
        self.q[i].column(0).into_owned()
    }
}

/// The 3D geometry a planar robot description lacks.
#[derive(Debug, Clone, PartialEq)]
pub struct Spatial {
    /// Base position, m.
    pub base_position: Vector3<f64>,
    /// Base frame (d₁ = the robot's direction at the clamp).
    pub base_orientation: UnitQuaternion<f64>,
    /// Per module (base to tip): the body-frame reprogramming axis (unit, ⟂ e₁).
    pub reprogramming_axes: Vec<Vector3<f64>>,
    /// Per part: the Poisson ratio of a segment's material (modules: unused).
    pub poisson_ratios: Vec<f64>,
}

impl Spatial {
    /// The robot's 3D placement from its description: the base frame `base.orientation`
    /// (else the planar base turned into 3D, R_z(base angle)), each module's
    /// `reprogramming_axis` (else body z, so that psi means what it means in the plane) and
    /// each segment material's Poisson ratio (else 0.5).
    pub fn from_robot(robot: &Robot) -> Spatial {
        let b = robot.base;
        Spatial {
            base_position: Vector3::new(b.position.x, b.position.y, 0.0),
            base_orientation: b
                .orientation
                .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::z_axis(), b.angle)),
            reprogramming_axes: robot.modules().map(|m| m.reprogramming_axis.unwrap_or_else(Vector3::z)).collect(),
            poisson_ratios: robot
                .parts
                .iter()
                .map(|p| match p {
                    Part::Segment(s) => s.material.poisson_ratio.unwrap_or(0.5),
                    Part::Module(_) => 0.5,
                })
                .collect(),
        }
    }
}

/// The discretised robot.
#[derive(Debug, Clone)]
pub(crate) struct Layout {
    pub elements: Vec<Element>,
    pub joints: Vec<Joint>,
    pub modules: Vec<ModuleData>,
    /// Number of free bodies (unknowns: 3 each).
    pub n_bodies: usize,
    pub base: Vector3<f64>,
    pub base_q: UnitQuaternion<f64>,
    pub length: f64,
    /// Largest EI over the segments, N·m².
    pub ei_max: f64,
    /// Per body: its elements' total length, m, and its first element.
    pub body_length: Vec<f64>,
    pub body_first: Vec<usize>,
}

impl Layout {
    /// Cuts `robot` with `elements_per_mm` elements per mm of flexible segment (≥ 2 each).
    pub fn new(robot: &Robot, spatial: &Spatial, elements_per_mm: f64) -> Result<Layout> {
        robot.validate()?;
        let n_modules = robot.modules().count();
        if spatial.reprogramming_axes.len() != n_modules || spatial.poisson_ratios.len() != robot.parts.len() {
            return Err(Error::Invalid {
                message: format!(
                    "3D data for {} modules and {} parts given, the robot has {} and {}",
                    spatial.reprogramming_axes.len(),
                    spatial.poisson_ratios.len(),
                    n_modules,
                    robot.parts.len()
                ),
            });
        }
        let mut elements = Vec::new();
        let mut modules = Vec::new();
        let mut s = 0.0;
        let mut ei_max: f64 = 0.0;
        for (pi, part) in robot.parts.iter().enumerate() {
            match part {
                Part::Segment(seg) => {
                    let nu = spatial.poisson_ratios[pi];
                    if !(nu > -1.0 && nu <= 0.5) {
                        return Err(Error::out_of_range(format!("Poisson ratio of {}", seg.name), nu, "−1 < ν ≤ 0.5"));
                    }
                    let n = ((seg.length * 1e3 * elements_per_mm).ceil() as usize).max(2);
                    let l = seg.length / n as f64;
                    let magnetization = seg
                        .magnetization
                        .filter(|m: &Magnetization| m.magnitude != 0.0)
                        .map(|m| (m.magnitude * seg.area(), Vector3::new(m.angle.cos(), m.angle.sin(), 0.0)));
                    let ei = seg.bending_stiffness();
                    ei_max = ei_max.max(ei);
                    for k in 0..n {
                        elements.push(Element {
                            kind: Kind::Flexible {
                                ei,
                                gj: ei / (1.0 + nu),
                                mass_per_length: seg.mass_per_length(),
                                radius: 0.5 * seg.outer_diameter,
                                magnetization,
                            },
                            length: l,
                            s_start: s + k as f64 * l,
                            part: pi,
                            body: None,
                        });
                    }
                }
                Part::Module(m) => {
                    if !(m.diameter > 0.0 && m.diameter <= m.length) {
                        return Err(Error::out_of_range(
                            format!("diameter of module {} (m)", m.name),
                            m.diameter,
                            format!("0 < diameter ≤ module length {} (the body is a capsule)", m.length),
                        ));
                    }
                    let axis = spatial.reprogramming_axes[modules.len()];
                    let n = axis.norm();
                    if !(n.is_finite() && n > 0.0) || axis.x.abs() > 1e-9 * n {
                        return Err(Error::Invalid {
                            message: format!(
                                "reprogramming axis of module {} must be a non-zero body-frame vector perpendicular to the module axis (x), got [{}, {}, {}]",
                                m.name, axis.x, axis.y, axis.z
                            ),
                        });
                    }
                    modules.push(ModuleData {
                        element: elements.len(),
                        moment: m.magnet.moment,
                        mass: m.mass,
                        radius: 0.5 * m.diameter,
                        axis: Vector3::new(0.0, axis.y, axis.z) / n,
                    });
                    elements.push(Element {
                        kind: Kind::Module { module: modules.len() - 1 },
                        length: m.length,
                        s_start: s,
                        part: pi,
                        body: None,
                    });
                }
            }
            s += part.length();
        }
        if ei_max == 0.0 {
            return Err(Error::Invalid { message: "the rod3d model needs at least one flexible segment".into() });
        }
        let half = |e: &Element| match e.kind {
            Kind::Flexible { ei, gj, .. } => {
                Some(Vector3::new(0.5 * e.length / gj, 0.5 * e.length / ei, 0.5 * e.length / ei))
            }
            Kind::Module { .. } => None,
        };
        let mut joints = Vec::new();
        let mut n_bodies = 0;
        for i in 0..elements.len() {
            let compliance = match i {
                0 => half(&elements[0]),
                _ => match (half(&elements[i - 1]), half(&elements[i])) {
                    (None, None) => None,
                    (a, b) => Some(a.unwrap_or_default() + b.unwrap_or_default()),
                },
            };
            match compliance {
                Some(c) => {
                    elements[i].body = Some(n_bodies);
                    n_bodies += 1;
                    joints.push(Joint { a: i.checked_sub(1), b: i, stiffness: c.map(|x| 1.0 / x) });
                }
                None => elements[i].body = if i == 0 { None } else { elements[i - 1].body },
            }
        }
        let mut body_length = vec![0.0; n_bodies];
        let mut body_first = vec![usize::MAX; n_bodies];
        for (i, e) in elements.iter().enumerate() {
            if let Some(b) = e.body {
                body_length[b] += e.length;
                body_first[b] = body_first[b].min(i);
            }
        }
        Ok(Layout {
            elements,
            joints,
            modules,
            n_bodies,
            base: spatial.base_position,
            base_q: spatial.base_orientation,
            length: s,
            ei_max,
            body_length,
            body_first,
        })
    }

    /// Number of unknowns (3 per free body).
    pub fn n_dof(&self) -> usize {
        3 * self.n_bodies
    }

    /// The straight robot: every body at the base frame.
    pub fn straight(&self) -> Vec<UnitQuaternion<f64>> {
        vec![self.base_q; self.n_bodies]
    }

    /// The frame of element `i` for the body rotations `rot`.
    #[inline]
    pub fn frame(&self, rot: &[UnitQuaternion<f64>], i: usize) -> UnitQuaternion<f64> {
        self.elements[i].body.map_or(self.base_q, |b| rot[b])
    }

    /// Nodes and element frames of `rot` into `f`.
    pub fn frames(&self, rot: &[UnitQuaternion<f64>], f: &mut Frames) {
        f.nodes.clear();
        f.q.clear();
        let mut p = self.base;
        f.nodes.push(p);
        let base = self.base_q.to_rotation_matrix().into_inner();
        let mut cache: Option<(usize, Matrix3<f64>)> = None;
        for e in &self.elements {
            let q = match e.body {
                None => base,
                Some(b) => match cache {
                    Some((cb, q)) if cb == b => q,
                    _ => {
                        let q = rot[b].to_rotation_matrix().into_inner();
                        cache = Some((b, q));
                        q
                    }
                },
            };
            p += e.length * q.column(0);
            f.nodes.push(p);
            f.q.push(q);
        }
    }

    /// The point `offset` metres along element `i` from its proximal node.
    #[inline]
    pub fn point(&self, f: &Frames, i: usize, offset: f64) -> Vector3<f64> {
        f.nodes[i] + offset * f.q[i].column(0)
    }

    /// The element holding arc length `s` and the offset within it.
    pub fn locate(&self, s: f64) -> (usize, f64) {
        let i = self.elements.iter().rposition(|e| e.s_start <= s).unwrap_or(0);
        let e = &self.elements[i];
        (i, (s - e.s_start).clamp(0.0, e.length))
    }
}
