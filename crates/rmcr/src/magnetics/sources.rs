//! A set of placed field sources as read from a sources file, and the built-in sets.
//!
//! Built-in `paper-hcs`: the paper's three-axis Helmholtz coil system (80 mm cube
//! workspace, 0–8 mT). The paper gives only the workspace and the field range; the coil
//! sizes below are **our assumptions**, chosen so that the pairs nest around the
//! workspace (the innermost coils sit at ±75 mm, well outside the ±40 mm cube), the field
//! stays within a few per cent of the centre field over the whole cube, and each pair
//! reaches 9 mT at its 5 A limit:
//!
//! | pair | axis | radius = separation | turns per coil | limit | centre field at limit |
//! |---|---|---|---|---|---|
//! | x | global x | 150 mm | 300 | 5 A | 8.99 mT |
//! | y | global y | 170 mm | 340 | 5 A | 8.99 mT |
//! | z | global z | 190 mm | 380 | 5 A | 8.99 mT |
//!
//! The set (the file `examples/sources/paper-hcs.toml`) starts with all currents zero; set
//! them with [`SourceSet::set_coil_field`].

use super::UniformField;
use super::{CurrentLoop, CylinderMagnet, Dipole, FieldSample, FieldSource, HelmholtzPair, HelmholtzSystem};
use crate::input::{self, builtin};
use crate::{Error, Result};
use nalgebra::{Matrix3, Vector3};
use std::path::Path;

/// One source of a [`SourceSet`].
#[derive(Debug, Clone, PartialEq)]
pub enum Source {
    /// A loop or thin coil.
    Loop(CurrentLoop),
    /// A Helmholtz pair.
    Helmholtz(HelmholtzPair),
    /// A three-axis Helmholtz system (boxed: it is much larger than the other sources).
    System(Box<HelmholtzSystem>),
    /// A cylinder or ring magnet.
    Cylinder(CylinderMagnet),
    /// A point dipole.
    Dipole(Dipole),
    /// A uniform field.
    Uniform(UniformField),
}

impl Source {
    fn as_dyn(&self) -> &dyn FieldSource {
        match self {
            Source::Loop(s) => s,
            Source::Helmholtz(s) => s,
            Source::System(s) => s.as_ref(),
            Source::Cylinder(s) => s,
            Source::Dipole(s) => s,
            Source::Uniform(s) => s,
        }
    }

    /// The source's centre in metres (a uniform field has none).
    pub fn position(&self) -> Option<Vector3<f64>> {
        match self {
            Source::Loop(s) => Some(s.frame.origin),
            Source::Helmholtz(s) => Some(s.frame.origin),
            Source::System(s) => Some(s.frame.origin),
            Source::Cylinder(s) => Some(s.frame.origin),
            Source::Dipole(s) => Some(s.position),
            Source::Uniform(_) => None,
        }
    }

    /// Places the source's centre at `p` (metres), orientation unchanged. A uniform field
    /// has no place and a three-axis coil system is the fixed frame of the workspace: both
    /// refuse.
    pub fn set_position(&mut self, p: Vector3<f64>) -> Result<()> {
        if !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()) {
            return Err(Error::out_of_range("source position (m)", p.norm(), "finite"));
        }
        match self {
            Source::Loop(s) => s.frame.origin = p,
            Source::Helmholtz(s) => s.frame.origin = p,
            Source::Cylinder(s) => s.frame.origin = p,
            Source::Dipole(s) => s.position = p,
            Source::System(_) | Source::Uniform(_) => {
                return Err(Error::Invalid {
                    message: format!(
                        "a {} source cannot be moved (movable: loop, coil, helmholtz, cylinder, dipole)",
                        self.kind()
                    ),
                });
            }
        }
        Ok(())
    }

    /// Shifts the source by `d` (metres), orientation unchanged (a uniform field stays).
    pub fn translate(&mut self, d: &Vector3<f64>) {
        match self {
            Source::Loop(s) => s.frame.origin += d,
            Source::Helmholtz(s) => s.frame.origin += d,
            Source::System(s) => {
                s.frame.origin += d;
                for p in &mut s.pairs {
                    p.frame.origin += d;
                }
            }
            Source::Cylinder(s) => s.frame.origin += d,
            Source::Dipole(s) => s.position += d,
            Source::Uniform(_) => {}
        }
    }

    /// The kind name used in sources files.
    pub fn kind(&self) -> &'static str {
        match self {
            Source::Loop(l) if l.turns == 1 => "loop",
            Source::Loop(_) => "coil",
            Source::Helmholtz(_) => "helmholtz",
            Source::System(_) => "helmholtz-system",
            Source::Cylinder(_) => "cylinder",
            Source::Dipole(_) => "dipole",
            Source::Uniform(_) => "uniform",
        }
    }
}

/// Named set of sources whose fields add up; itself a [`FieldSource`].
#[derive(Debug, Clone, PartialEq)]
pub struct SourceSet {
    /// Name (file stem or built-in name).
    pub name: String,
    /// The sources.
    pub sources: Vec<Source>,
    /// One name per source: its `name` key in the file, else `sources[N]` (1-based).
    pub labels: Vec<String>,
}

impl SourceSet {
    /// Built-in source-set names.
    pub const BUILTINS: &'static [&'static str] = builtin::SOURCE_SET_NAMES;

    /// A built-in set by name: the file `examples/sources/NAME.toml`, compiled in.
    pub fn builtin(name: &str) -> Result<Self> {
        match builtin::source_set(name) {
            Some(text) => super::sources_file::from_toml_str(text, &builtin::file_name(name)),
            None => Err(Error::UnknownName {
                what: "source set",
                name: name.into(),
                valid: Self::BUILTINS.iter().map(|s| s.to_string()).collect(),
            }),
        }
    }

    /// Reads a sources file.
    pub fn from_path(path: &Path) -> Result<Self> {
        super::sources_file::from_toml_str(&input::read_text(path)?, &path.display().to_string())
    }

    /// A built-in set when `name_or_path` names one, else the file at that path.
    pub fn load(name_or_path: &str) -> Result<Self> {
        input::builtin_or_path(name_or_path, &input::SOURCE_SETS, Self::builtin, Self::from_path)
    }

    /// Parses sources-file text; `file` names it in errors.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self> {
        super::sources_file::from_toml_str(text, file)
    }

    /// Index of the source called `label` (see [`labels`](Self::labels)).
    pub fn index_of(&self, label: &str) -> Option<usize> {
        self.labels.iter().position(|l| l == label)
    }

    /// Mutable access to the set's only three-axis coil system.
    pub fn coil_system_mut(&mut self) -> Result<&mut HelmholtzSystem> {
        self.coil_system()?;
        match self.sources.iter_mut().find_map(|s| if let Source::System(c) = s { Some(c) } else { None }) {
            Some(c) => Ok(c),
            None => unreachable!("checked above"),
        }
    }

    /// The set's only three-axis coil system, if it has exactly one.
    pub fn coil_system(&self) -> Result<&HelmholtzSystem> {
        let mut it = self.sources.iter().filter_map(|s| if let Source::System(c) = s { Some(c) } else { None });
        match (it.next(), it.next()) {
            (Some(c), None) => Ok(c),
            (None, _) => {
                Err(Error::Invalid { message: format!("source set '{}' has no helmholtz-system to drive", self.name) })
            }
            _ => Err(Error::Invalid {
                message: format!("source set '{}' has more than one helmholtz-system; give it one", self.name),
            }),
        }
    }

    /// Sets the coil system's currents for field `b` (T) at its centre; returns them.
    pub fn set_coil_field(&mut self, b: &Vector3<f64>) -> Result<[f64; 3]> {
        self.coil_system()?;
        let sys = self.sources.iter_mut().find_map(|s| if let Source::System(c) = s { Some(c) } else { None });
        match sys {
            Some(c) => c.set_field(b),
            None => unreachable!("checked above"),
        }
    }

    /// The workspace centre: the coil system's centre, else the first placed source's,
    /// else the origin (metres).
    pub fn centre(&self) -> Vector3<f64> {
        if let Ok(c) = self.coil_system() {
            return c.frame.origin;
        }
        self.sources.iter().find_map(Source::position).unwrap_or_else(Vector3::zeros)
    }
}

impl FieldSource for SourceSet {
    fn sample(&self, p: &Vector3<f64>) -> FieldSample {
        self.sources.iter().fold(FieldSample::zero(), |acc, s| acc + s.as_dyn().sample(p))
    }
    fn field(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.sources.iter().map(|s| s.as_dyn().field(p)).sum()
    }
    fn second_derivatives(&self, p: &Vector3<f64>) -> [Matrix3<f64>; 3] {
        let mut h = [Matrix3::zeros(); 3];
        for s in &self.sources {
            let hs = s.as_dyn().second_derivatives(p);
            for i in 0..3 {
                h[i] += hs[i];
            }
        }
        h
    }
    fn is_uniform(&self) -> bool {
        self.sources.iter().all(|s| s.as_dyn().is_uniform())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_hcs_reaches_8_mt_along_every_axis_and_refuses_beyond_its_limits() {
        let mut set = SourceSet::builtin("paper-hcs").unwrap();
        let sys = set.coil_system().unwrap();
        assert!(sys.max_uniform_field() > 8e-3 && sys.max_uniform_field() < 9.1e-3);
        for dir in [Vector3::x(), Vector3::y(), Vector3::z(), Vector3::new(1.0, 1.0, 0.0).normalize()] {
            let i = set.set_coil_field(&(dir * 8e-3)).unwrap();
            assert!(i.iter().all(|x| x.abs() <= 5.0));
            assert!((set.field(&Vector3::zeros()) - dir * 8e-3).norm() < 1e-12);
        }
        assert!(matches!(set.set_coil_field(&Vector3::new(0.0, 9.5e-3, 0.0)), Err(Error::CurrentLimit { .. })));
        // Over the 80 mm cube the field stays within a few per cent of the centre field.
        set.set_coil_field(&Vector3::new(4e-3, 0.0, 0.0)).unwrap();
        let corner = set.field(&Vector3::new(0.04, 0.04, 0.04));
        let dev = (corner - Vector3::new(4e-3, 0.0, 0.0)).norm() / 4e-3;
        assert!(dev < 0.03, "{corner:?}"); // 2.4 % at the corner for a field along x
        assert!(SourceSet::builtin("nope").is_err());
    }

    #[test]
    fn translating_and_moving_shift_the_field_with_the_source() {
        let mut set = SourceSet::builtin("paper-hcs").unwrap();
        set.set_coil_field(&Vector3::new(3e-3, 1e-3, 0.5e-3)).unwrap();
        let d = Vector3::new(0.01, 0.039, -0.002);
        let p = Vector3::new(0.02, -0.01, 0.03);
        let before = set.sample(&p);
        let mut moved = set.clone();
        for s in &mut moved.sources {
            s.translate(&d);
        }
        let after = moved.sample(&(p + d));
        assert!((after.b - before.b).norm() < 1e-15 && (after.gradient - before.gradient).norm() < 1e-12);
        assert!((moved.centre() - d).norm() < 1e-15);
        // A coil system does not move by name; a dipole does.
        assert!(set.sources[0].set_position(d).is_err());
        let mut dip = Source::Dipole(Dipole { position: Vector3::zeros(), moment: Vector3::new(0.0, 0.0, 1.0) });
        let b0 = dip.as_dyn().field(&Vector3::new(0.0, 0.0, 0.05));
        dip.set_position(d).unwrap();
        assert!((dip.as_dyn().field(&(d + Vector3::new(0.0, 0.0, 0.05))) - b0).norm() < 1e-18);
        assert!(dip.set_position(Vector3::new(f64::NAN, 0.0, 0.0)).is_err());
        assert_eq!(set.index_of("coils"), Some(0));
    }
}
