//! The robot description: flexible segments and rigid modules from base to tip
//! (docs/robot-file.md). SI units throughout; file units are converted in [`file`].

pub mod file;
pub mod material;
mod orientation;
mod params;

pub use material::Material;

use crate::input::bounds::{ANGLE_DEG, MAX_PARTS, MOMENT_A_M2, PART_LENGTH_MM, ROBOT_LENGTH_MM};
use crate::input::builtin;
use crate::magnetics::MagnetGeometry;
use crate::{Error, Result};
use nalgebra::Vector2;
use std::f64::consts::PI;

/// The clamped base: position and tangent direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Base {
    /// Position in metres.
    pub position: Vector2<f64>,
    /// Tangent angle in radians, CCW from +x (default π/2: the robot points along +y).
    pub angle: f64,
    /// Full 3D frame of the clamp for the `rod3d` model (body x = the robot's direction,
    /// body z = the default reprogramming axis); `None`: R_z(angle), the planar base.
    pub orientation: Option<nalgebra::UnitQuaternion<f64>>,
}

impl Default for Base {
    fn default() -> Self {
        Base { position: Vector2::zeros(), angle: PI / 2.0, orientation: None }
    }
}

/// A flexible silicone segment: a tube (or solid rod) of one material.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// Unique part name.
    pub name: String,
    /// Arc length in metres.
    pub length: f64,
    /// Outer diameter in metres.
    pub outer_diameter: f64,
    /// Inner (channel) diameter in metres, 0 for a solid rod.
    pub inner_diameter: f64,
    /// Elastomer.
    pub material: Material,
    /// Optional continuous magnetisation (hard-magnetic elastomer).
    pub magnetization: Option<Magnetization>,
}

/// Continuous magnetisation of a segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Magnetization {
    /// Magnitude in A/m.
    pub magnitude: f64,
    /// Body-frame angle in radians from the local tangent, CCW (as for psi).
    pub angle: f64,
}

impl Segment {
    /// Cross-section area π(D² − d²)/4 in m².
    pub fn area(&self) -> f64 {
        PI / 4.0 * (self.outer_diameter.powi(2) - self.inner_diameter.powi(2))
    }

    /// Second moment of area I = π(D⁴ − d⁴)/64 in m⁴.
    pub fn second_moment(&self) -> f64 {
        PI / 64.0 * (self.outer_diameter.powi(4) - self.inner_diameter.powi(4))
    }

    /// Bending stiffness EI in N·m².
    pub fn bending_stiffness(&self) -> f64 {
        self.material.youngs_modulus * self.second_moment()
    }

    /// Mass per unit length in kg/m.
    pub fn mass_per_length(&self) -> f64 {
        self.material.density * self.area()
    }
}

/// A rigid module (an MRM, or a fixed magnet housing) carrying one magnet at its centre.
#[derive(Debug, Clone, PartialEq)]
pub struct Module {
    /// Unique part name.
    pub name: String,
    /// Length along the robot in metres.
    pub length: f64,
    /// Body diameter in metres (capsule diameter for contact).
    pub diameter: f64,
    /// Mass in kg (housing and magnet).
    pub mass: f64,
    /// Whether the magnet can be turned in place (an MRM).
    pub reprogrammable: bool,
    /// Body-frame magnetisation angle psi in radians (0: along the robot toward the tip).
    pub psi: f64,
    /// The psi range [lo, hi] (rad) the module's mechanism can deliver, when the robot file
    /// gives it (`psi_range_deg`): controls refuse psi outside it. `None`: any psi.
    pub psi_range: Option<[f64; 2]>,
    /// The magnet.
    pub magnet: Magnet,
    /// Body-frame axis (⟂ the module's axis, body x) that psi turns the magnet about in
    /// 3D; `None`: body z, which makes psi mean what it means in the plane.
    pub reprogramming_axis: Option<nalgebra::Vector3<f64>>,
}

/// A module's magnet: its moment, and its shape when known.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Magnet {
    /// Dipole moment magnitude in A·m².
    pub moment: f64,
    /// Geometry, when the magnet was given by shape and remanence.
    pub geometry: Option<MagnetGeometry>,
}

impl Magnet {
    /// A magnet from its geometry, m = Br·V/μ0.
    pub fn from_geometry(geometry: MagnetGeometry) -> Self {
        Magnet { moment: geometry.moment(), geometry: Some(geometry) }
    }
}

/// One part of the robot, base to tip.
#[derive(Debug, Clone, PartialEq)]
pub enum Part {
    /// Flexible segment.
    Segment(Segment),
    /// Rigid module.
    Module(Module),
}

impl Part {
    /// The part's name.
    pub fn name(&self) -> &str {
        match self {
            Part::Segment(s) => &s.name,
            Part::Module(m) => &m.name,
        }
    }
    /// The part's length in metres.
    pub fn length(&self) -> f64 {
        match self {
            Part::Segment(s) => s.length,
            Part::Module(m) => m.length,
        }
    }
}

/// Where a dead load acts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LoadPoint {
    /// At the free tip.
    Tip,
    /// At this arc length from the base, in metres.
    ArcLength(f64),
}

/// A dead load in the global frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeadLoad {
    /// Point of application.
    pub at: LoadPoint,
    /// Force in newtons.
    pub force: Vector2<f64>,
    /// Moment (z) in N·m.
    pub moment: f64,
}

/// A magnetic continuum robot: clamped base, then parts from base to tip.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    /// Robot name.
    pub name: String,
    /// Clamped base.
    pub base: Base,
    /// Parts, base to tip.
    pub parts: Vec<Part>,
    /// Dead loads.
    pub loads: Vec<DeadLoad>,
}

impl Robot {
    /// Names of the built-in robots.
    pub const BUILTINS: &'static [&'static str] = builtin::ROBOT_NAMES;

    /// A built-in robot by name (`paper-rmcr`, `paper-mcr`): the file
    /// `examples/robots/NAME.toml`, compiled in.
    pub fn builtin(name: &str) -> Result<Robot> {
        match builtin::robot(name) {
            Some(text) => file::from_toml_str(text, &builtin::file_name(name)),
            None => Err(Error::UnknownName {
                what: "robot",
                name: name.to_string(),
                valid: Self::BUILTINS.iter().map(|s| s.to_string()).collect(),
            }),
        }
    }

    /// Total arc length in metres.
    pub fn length(&self) -> f64 {
        self.parts.iter().map(Part::length).sum()
    }

    /// Modules, base to tip.
    pub fn modules(&self) -> impl Iterator<Item = &Module> {
        self.parts.iter().filter_map(|p| match p {
            Part::Module(m) => Some(m),
            _ => None,
        })
    }

    /// Segments, base to tip.
    pub fn segments(&self) -> impl Iterator<Item = &Segment> {
        self.parts.iter().filter_map(|p| match p {
            Part::Segment(s) => Some(s),
            _ => None,
        })
    }

    /// The module called `name`, mutably.
    pub fn module_mut(&mut self, name: &str) -> Result<&mut Module> {
        let valid: Vec<String> = self.modules().map(|m| m.name.clone()).collect();
        self.parts
            .iter_mut()
            .find_map(|p| match p {
                Part::Module(m) if m.name == name => Some(m),
                _ => None,
            })
            .ok_or_else(|| Error::UnknownName { what: "module", name: name.to_string(), valid })
    }

    /// Sets the body-frame magnetisation angle of a reprogrammable module, in radians.
    ///
    /// Fails when the module does not exist or its magnet is fixed.
    pub fn set_psi(&mut self, name: &str, psi: f64) -> Result<()> {
        let reprogrammable: Vec<String> = self.modules().filter(|m| m.reprogrammable).map(|m| m.name.clone()).collect();
        if !ANGLE_DEG.contains(psi.to_degrees()) {
            return Err(Error::out_of_range(
                format!("psi of {name} (deg)"),
                psi.to_degrees(),
                ANGLE_DEG.describe("psi"),
            ));
        }
        let m = self.module_mut(name)?;
        if !m.reprogrammable {
            return Err(Error::NotReprogrammable { name: name.to_string(), reprogrammable });
        }
        m.psi = psi;
        Ok(())
    }

    /// [`Robot::set_psi`] in degrees, by value.
    pub fn with_psi_deg(mut self, name: &str, psi_deg: f64) -> Result<Robot> {
        self.set_psi(name, psi_deg.to_radians())?;
        Ok(self)
    }

    /// Checks the invariants every model relies on and the upper bounds of the robot file
    /// (docs/robot-file.md: parts, lengths, moments, angles); parsed and built-in robots
    /// satisfy them. Code may build parts shorter than a file allows (a point-like tip
    /// magnet of 10 nm), down to any length > 0, and modules wider than long (the rod
    /// model, whose bodies are capsules, refuses those itself).
    pub fn validate(&self) -> Result<()> {
        if self.parts.is_empty() || self.parts.len() > MAX_PARTS {
            return Err(Error::out_of_range("number of parts", self.parts.len() as f64, format!("1 to {MAX_PARTS}")));
        }
        if !(self.length() > 0.0 && self.length() * 1e3 <= ROBOT_LENGTH_MM.max) {
            let expected = format!("0 < length ≤ {} mm", ROBOT_LENGTH_MM.max);
            return Err(Error::out_of_range("robot length (mm)", self.length() * 1e3, expected));
        }
        let mut names = std::collections::HashSet::new();
        for p in &self.parts {
            if !names.insert(p.name()) {
                return Err(Error::Invalid {
                    message: format!("two parts are named '{}'; part names must be unique", p.name()),
                });
            }
            // Code may build parts shorter than a file allows (a point-like tip magnet).
            if !(p.length() > 0.0 && p.length() * 1e3 <= PART_LENGTH_MM.max) {
                return Err(Error::out_of_range(
                    format!("length of {} (mm)", p.name()),
                    p.length() * 1e3,
                    format!("0 < length ≤ {} mm", PART_LENGTH_MM.max),
                ));
            }
            match p {
                Part::Segment(s) => {
                    if !(s.outer_diameter > 0.0 && s.inner_diameter >= 0.0 && s.inner_diameter < s.outer_diameter) {
                        return Err(Error::out_of_range(
                            format!("inner diameter of {} (m)", s.name),
                            s.inner_diameter,
                            "0 ≤ inner < outer diameter",
                        ));
                    }
                    if !(s.material.youngs_modulus.is_finite() && s.material.youngs_modulus > 0.0) {
                        return Err(Error::out_of_range(
                            format!("Young's modulus of {} (Pa)", s.name),
                            s.material.youngs_modulus,
                            "finite and > 0",
                        ));
                    }
                }
                Part::Module(m) => {
                    if !MOMENT_A_M2.contains(m.magnet.moment) {
                        return Err(Error::out_of_range(
                            format!("magnet moment of {} (A·m²)", m.name),
                            m.magnet.moment,
                            MOMENT_A_M2.describe("moment"),
                        ));
                    }
                    if !ANGLE_DEG.contains(m.psi.to_degrees()) {
                        return Err(Error::out_of_range(
                            format!("psi of {} (deg)", m.name),
                            m.psi.to_degrees(),
                            ANGLE_DEG.describe("psi"),
                        ));
                    }
                }
            }
        }
        Ok(())
    }
}
