//! The robot cut into elements: every flexible segment into equal straight elements,
//! every module into one rigid element of its true length (docs/rod-model.md).
//!
//! The unknowns are element tangent angles θ. Node positions follow by summation,
//! x_{k+1} = x_k + l_k (cos θ_k, sin θ_k), so the rod is inextensible by construction. Two
//! elements joined without a flexible side (a module at the base, two modules in a row)
//! share one unknown; an element rigidly joined to the clamp has none.

use crate::robot::{Magnetization, Part, Robot};
use crate::{Error, Result};
use nalgebra::Vector2;

/// What an element is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum ElementKind {
    /// A piece of flexible segment `segment` (index into the robot's parts).
    Flexible {
        /// Bending stiffness EI, N·m².
        ei: f64,
        /// Mass per length, kg/m.
        mass_per_length: f64,
        /// Outer radius, m (rod capsule radius for contact).
        radius: f64,
        /// Continuous magnetisation times cross-section area (A·m) and its body angle.
        magnetization: Option<(f64, f64)>,
    },
    /// Module number `module` (base to tip).
    Module {
        /// Index among the modules.
        module: usize,
    },
}

/// One element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Element {
    pub kind: ElementKind,
    /// Length, m.
    pub length: f64,
    /// Arc length of its proximal end, m.
    pub s_start: f64,
    /// Index of the robot part it belongs to.
    pub part: usize,
    /// Unknown that sets its angle; `None`: clamped to the base angle.
    pub dof: Option<usize>,
}

/// A bending spring between two elements (or the clamp and element 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Joint {
    /// Proximal element (`None`: the clamp).
    pub a: Option<usize>,
    /// Distal element.
    pub b: usize,
    /// Rotational stiffness EI/ℓ in N·m/rad, ℓ the Voronoi length (series sum over the
    /// flexible sides: 1/c = Σ (l/2)/EI).
    pub stiffness: f64,
}

/// A module's data the energy needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ModuleData {
    /// Its element.
    pub element: usize,
    /// Moment magnitude, A·m².
    pub moment: f64,
    /// Mass, kg.
    pub mass: f64,
    /// Capsule radius, m.
    pub radius: f64,
    /// Magnet shape, when the robot gives it (the exact interaction needs it).
    pub geometry: Option<crate::magnetics::MagnetGeometry>,
}

/// Node positions and element tangents of one state (reused buffers).
#[derive(Debug, Clone, Default)]
pub(crate) struct Frames {
    /// x_0 … x_n, m.
    pub nodes: Vec<Vector2<f64>>,
    /// Unit tangent of every element.
    pub tangents: Vec<Vector2<f64>>,
}

/// The discretised robot.
#[derive(Debug, Clone)]
pub(crate) struct Layout {
    pub elements: Vec<Element>,
    pub joints: Vec<Joint>,
    pub modules: Vec<ModuleData>,
    pub n_dof: usize,
    pub base: Vector2<f64>,
    pub base_angle: f64,
    pub length: f64,
    /// Largest EI over the segments (load scale), N·m².
    pub ei_max: f64,
    /// Per unknown: the total length of its elements, m, and its first element.
    pub dof_length: Vec<f64>,
    pub dof_first: Vec<usize>,
}

impl Layout {
    /// Cuts `robot` with `elements_per_mm` elements per millimetre of flexible segment
    /// (at least two per segment).
    pub fn new(robot: &Robot, elements_per_mm: f64) -> Result<Layout> {
        robot.validate()?;
        let flexible: f64 = robot.segments().map(|s| (s.length * 1e3 * elements_per_mm).ceil().max(2.0)).sum();
        let fixed = robot.modules().count() + robot.segments().count();
        if flexible + robot.modules().count() as f64 > super::MAX_ELEMENTS as f64 {
            let length_mm = robot.segments().map(|s| s.length * 1e3).sum::<f64>();
            let fits = super::MAX_ELEMENTS.saturating_sub(fixed) as f64 / length_mm;
            return Err(Error::out_of_range(
                "rod elements",
                flexible + robot.modules().count() as f64,
                format!(
                    "at most {} ({length_mm:.0} mm of segments at {elements_per_mm} elements per mm); lower the elements per mm (--elements-per-mm) to at most {}",
                    super::MAX_ELEMENTS,
                    crate::error::Readable((fits * 1e3).floor() / 1e3)
                ),
            ));
        }
        let mut elements = Vec::new();
        let mut modules = Vec::new();
        let mut s = 0.0;
        let mut ei_max: f64 = 0.0;
        for (pi, part) in robot.parts.iter().enumerate() {
            match part {
                Part::Segment(seg) => {
                    let n = ((seg.length * 1e3 * elements_per_mm).ceil() as usize).max(2);
                    let l = seg.length / n as f64;
                    let magnetization = seg
                        .magnetization
                        .filter(|m: &Magnetization| m.magnitude != 0.0)
                        .map(|m| (m.magnitude * seg.area(), m.angle));
                    ei_max = ei_max.max(seg.bending_stiffness());
                    for k in 0..n {
                        elements.push(Element {
                            kind: ElementKind::Flexible {
                                ei: seg.bending_stiffness(),
                                mass_per_length: seg.mass_per_length(),
                                radius: 0.5 * seg.outer_diameter,
                                magnetization,
                            },
                            length: l,
                            s_start: s + k as f64 * l,
                            part: pi,
                            dof: None,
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
                    modules.push(ModuleData {
                        element: elements.len(),
                        moment: m.magnet.moment,
                        mass: m.mass,
                        radius: 0.5 * m.diameter,
                        geometry: m.magnet.geometry,
                    });
                    elements.push(Element {
                        kind: ElementKind::Module { module: modules.len() - 1 },
                        length: m.length,
                        s_start: s,
                        part: pi,
                        dof: None,
                    });
                }
            }
            s += part.length();
        }
        if ei_max == 0.0 {
            return Err(Error::Invalid { message: "the rod model needs at least one flexible segment".into() });
        }
        let half = |e: &Element| match e.kind {
            ElementKind::Flexible { ei, .. } => Some(0.5 * e.length / ei),
            ElementKind::Module { .. } => None,
        };
        let mut joints = Vec::new();
        let mut n_dof = 0;
        for i in 0..elements.len() {
            let compliance = match i {
                0 => half(&elements[0]),
                _ => match (half(&elements[i - 1]), half(&elements[i])) {
                    (None, None) => None,
                    (a, b) => Some(a.unwrap_or(0.0) + b.unwrap_or(0.0)),
                },
            };
            match compliance {
                Some(c) => {
                    elements[i].dof = Some(n_dof);
                    n_dof += 1;
                    joints.push(Joint { a: i.checked_sub(1), b: i, stiffness: 1.0 / c });
                }
                None => elements[i].dof = if i == 0 { None } else { elements[i - 1].dof },
            }
        }
        let mut dof_length = vec![0.0; n_dof];
        let mut dof_first = vec![usize::MAX; n_dof];
        for (i, e) in elements.iter().enumerate() {
            if let Some(d) = e.dof {
                dof_length[d] += e.length;
                dof_first[d] = dof_first[d].min(i);
            }
        }
        Ok(Layout {
            elements,
            joints,
            modules,
            n_dof,
            base: robot.base.position,
            base_angle: robot.base.angle,
            length: s,
            ei_max,
            dof_length,
            dof_first,
        })
    }

    /// Angle of element `i` for the unknowns `theta`.
    #[inline]
    pub fn angle(&self, theta: &[f64], i: usize) -> f64 {
        self.elements[i].dof.map_or(self.base_angle, |d| theta[d])
    }

    /// Node positions x_0 … x_n (n elements) and element tangents into `frames`.
    pub fn nodes(&self, theta: &[f64], frames: &mut Frames) {
        frames.nodes.clear();
        frames.tangents.clear();
        let mut p = self.base;
        frames.nodes.push(p);
        for (i, e) in self.elements.iter().enumerate() {
            let (s, c) = self.angle(theta, i).sin_cos();
            let t = Vector2::new(c, s);
            p += e.length * t;
            frames.nodes.push(p);
            frames.tangents.push(t);
        }
    }

    /// The point `offset` metres along element `i` from its proximal node.
    #[inline]
    pub fn point(&self, f: &Frames, i: usize, offset: f64) -> Vector2<f64> {
        f.nodes[i] + offset * f.tangents[i]
    }

    /// The element holding arc length `s` and the offset within it.
    pub fn locate(&self, s: f64) -> (usize, f64) {
        let i = self.elements.iter().rposition(|e| e.s_start <= s).unwrap_or(0);
        let e = &self.elements[i];
        (i, (s - e.s_start).clamp(0.0, e.length))
    }

    /// The straight robot (every unknown at the base angle).
    pub fn straight(&self) -> Vec<f64> {
        vec![self.base_angle; self.n_dof]
    }
}
