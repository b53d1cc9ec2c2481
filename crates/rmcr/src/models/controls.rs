//! The controls of a robot in a uniform field: the field, every module's psi, and the load
//! factor of a ramp.
//!
//! psi lives here. A robot's `moment_angle_deg` ([`Module::psi`](crate::robot::Module::psi))
//! is the initial value only: [`Controls::new`] copies it, and from then on every model,
//! scenario and [`Follower`](super::Follower) reads psi from the controls.

use crate::robot::Robot;
use crate::units::MT;
use crate::{Error, Result};
use nalgebra::{Vector2, Vector3};
use std::sync::Arc;

/// What the robot is asked to do: a uniform field, the psi of every module, and a factor on
/// every other load.
///
/// Build them by module name from a robot:
///
/// ```
/// # use rmcr::prelude::*;
/// let robot = Robot::builtin("paper-rmcr")?;
/// let c = Controls::new(&robot).field_mt_deg(4.0, 90.0).psi_deg("MRM-1", -90.0)?;
/// assert_eq!(c.psi, vec![0.0, (-90f64).to_radians()]);
/// assert!(Controls::new(&robot).psi_deg("MRM-9", 0.0).is_err());
/// # Ok::<(), rmcr::Error>(())
/// ```
///
/// Two controls are equal when their field, psi and load factor are (the module names they
/// remember for [`psi_deg`](Self::psi_deg) do not count). They serialise without the module
/// names.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Controls {
    /// Uniform applied field in the global frame, T. The planar models (`pcc`, `rod`) work in
    /// the x–y plane and refuse a non-zero z component ([`Error::OutOfPlane`]).
    #[serde(with = "vector3_serde")]
    pub b: Vector3<f64>,
    /// Body-frame psi per module (base to tip), rad: the angle of the magnet's moment from
    /// the module's axis (toward the tip), counter-clockwise.
    pub psi: Vec<f64>,
    /// Factor on every load but the uniform field — dead loads, gravity, magnet–magnet
    /// interaction and a model's background source — in [0, 1]: 1 except along a ramp from
    /// the straight robot, which raises it from 0 together with the field
    /// ([`ramp_from_straight`](super::ramp_from_straight)).
    pub load_factor: f64,
    #[serde(skip)]
    modules: Option<Arc<ModuleNames>>,
}

/// The module names of the robot some controls were built for.
#[derive(Debug, PartialEq)]
struct ModuleNames {
    names: Vec<String>,
    reprogrammable: Vec<bool>,
    /// The psi range of each module, when its robot gives one (rad).
    ranges: Vec<Option<[f64; 2]>>,
}

impl PartialEq for Controls {
    fn eq(&self, other: &Self) -> bool {
        self.b == other.b && self.psi == other.psi && self.load_factor == other.load_factor
    }
}

impl Controls {
    /// No field, the robot's initial psi values, full loads; psi can then be set by module
    /// name.
    pub fn new(robot: &Robot) -> Controls {
        let names = ModuleNames {
            names: robot.modules().map(|m| m.name.clone()).collect(),
            reprogrammable: robot.modules().map(|m| m.reprogrammable).collect(),
            ranges: robot.modules().map(|m| m.psi_range).collect(),
        };
        Controls {
            b: Vector3::zeros(),
            psi: robot.modules().map(|m| m.psi).collect(),
            load_factor: 1.0,
            modules: Some(Arc::new(names)),
        }
    }

    /// Controls from a field (T) and psi values (rad, base to tip), with full loads. They do
    /// not know module names: set psi by index in [`psi`](Self::psi).
    pub fn from_parts(b: Vector3<f64>, psi: Vec<f64>) -> Controls {
        Controls { b, psi, load_factor: 1.0, modules: None }
    }

    /// These controls with the field `b` (T).
    pub fn field(mut self, b: Vector3<f64>) -> Self {
        self.b = b;
        self
    }

    /// These controls with an in-plane field of `magnitude_mt` millitesla at `angle_deg`
    /// degrees counter-clockwise from +x.
    pub fn field_mt_deg(mut self, magnitude_mt: f64, angle_deg: f64) -> Self {
        self.b = planar_field(magnitude_mt * MT, angle_deg.to_radians());
        self
    }

    /// These controls with the load factor `f` (0 ≤ f ≤ 1).
    pub fn with_load_factor(mut self, f: f64) -> Result<Self> {
        if !(0.0..=1.0).contains(&f) {
            return Err(Error::out_of_range("load factor", f, "0 ≤ factor ≤ 1"));
        }
        self.load_factor = f;
        Ok(self)
    }

    /// These controls with module `name`'s psi at `psi` rad. Fails for a module the robot
    /// does not have ([`Error::UnknownName`]), a module whose magnet is fixed
    /// ([`Error::NotReprogrammable`]), a non-finite angle, an angle outside the module's
    /// psi range when the robot gives one, or controls built without a robot.
    pub fn psi(mut self, name: &str, psi: f64) -> Result<Self> {
        let i = self.reprogrammable_index(name)?;
        // as in robot files: an angle beyond ten turns has no meaning (and loses precision)
        let bound = crate::input::bounds::ANGLE_DEG;
        if !bound.contains(psi.to_degrees()) {
            return Err(Error::out_of_range(format!("psi of {name} (deg)"), psi.to_degrees(), bound.describe("psi")));
        }
        if let Some([lo, hi]) = self.names()?.ranges[i]
            && !(lo - 1e-12 <= psi && psi <= hi + 1e-12)
        {
            return Err(Error::out_of_range(
                format!("psi of {name} (deg)"),
                psi.to_degrees(),
                format!(
                    "the module's psi_range_deg [{}, {}]",
                    crate::error::Readable((lo.to_degrees() * 1e9).round() / 1e9),
                    crate::error::Readable((hi.to_degrees() * 1e9).round() / 1e9)
                ),
            ));
        }
        self.psi[i] = psi;
        Ok(self)
    }

    /// The psi range [lo, hi] (rad) of module `name`, when its robot gives one.
    pub fn psi_range(&self, name: &str) -> Result<Option<[f64; 2]>> {
        let i = self.module_index(name)?;
        Ok(self.names()?.ranges[i])
    }

    /// [`psi`](Self::psi) in degrees (|psi| ≤ 3600°).
    pub fn psi_deg(self, name: &str, psi_deg: f64) -> Result<Self> {
        self.psi(name, psi_deg.to_radians())
    }

    /// Index (base to tip) of module `name`.
    pub fn module_index(&self, name: &str) -> Result<usize> {
        let m = self.names()?;
        m.names.iter().position(|n| n == name).ok_or_else(|| Error::UnknownName {
            what: "module",
            name: name.to_string(),
            valid: m.names.clone(),
        })
    }

    /// psi of module `name`, rad.
    pub fn psi_of(&self, name: &str) -> Result<f64> {
        Ok(self.psi[self.module_index(name)?])
    }

    /// Field magnitude, T.
    pub fn magnitude(&self) -> f64 {
        self.b.norm()
    }

    /// The controls a fraction `f` of the way up a ramp from nothing: field and load factor
    /// scaled by `f`, psi unchanged. `scaled(1.0)` is `self` bit for bit.
    pub fn scaled(&self, f: f64) -> Controls {
        Controls { b: self.b * f, load_factor: self.load_factor * f, ..self.clone() }
    }

    /// These controls with the module names of `other` when they have none (a copy of the
    /// names, not of the values).
    pub(crate) fn named_like(mut self, other: &Controls) -> Self {
        if self.modules.is_none() {
            self.modules = other.modules.clone();
        }
        self
    }

    fn names(&self) -> Result<&ModuleNames> {
        self.modules.as_deref().ok_or_else(|| Error::Invalid {
            message: "these controls were built without a robot and know no module names; build them with Controls::new(&robot), or set psi by index".into(),
        })
    }

    fn reprogrammable_index(&self, name: &str) -> Result<usize> {
        let i = self.module_index(name)?;
        let m = self.names()?;
        if !m.reprogrammable[i] {
            let reprogrammable =
                m.names.iter().zip(&m.reprogrammable).filter(|(_, r)| **r).map(|(n, _)| n.clone()).collect();
            return Err(Error::NotReprogrammable { name: name.to_string(), reprogrammable });
        }
        Ok(i)
    }

    /// Checks what every model needs: one finite psi per module, a finite field of at most
    /// [`MAX_FIELD_T`](crate::magnetics::MAX_FIELD_T), a load factor in [0, 1].
    pub fn check(&self, modules: usize) -> Result<()> {
        if self.psi.len() != modules {
            return Err(Error::Invalid {
                message: format!("{} psi values given for {} modules", self.psi.len(), modules),
            });
        }
        if let Some(p) = self.psi.iter().find(|p| !p.is_finite()) {
            return Err(Error::out_of_range("psi (rad)", *p, "a finite angle"));
        }
        crate::magnetics::check_applied_field(&self.b)?;
        if !(0.0..=1.0).contains(&self.load_factor) {
            return Err(Error::out_of_range("load factor", self.load_factor, "0 ≤ factor ≤ 1"));
        }
        Ok(())
    }

    /// The in-plane field of a planar model called `model`, after [`check`](Self::check):
    /// [`Error::OutOfPlane`] when B has a z component.
    pub fn planar_field(&self, model: &'static str, modules: usize) -> Result<Vector2<f64>> {
        self.check(modules)?;
        if self.b.z != 0.0 {
            return Err(Error::OutOfPlane { model, bz_mt: self.b.z / MT });
        }
        Ok(self.b.xy())
    }
}

/// A vector as an array of three numbers (serde).
pub(crate) mod vector3_serde {
    use nalgebra::Vector3;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(v: &Vector3<f64>, s: S) -> Result<S::Ok, S::Error> {
        [v.x, v.y, v.z].serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vector3<f64>, D::Error> {
        Ok(Vector3::from(<[f64; 3]>::deserialize(d)?))
    }
}

/// The in-plane field of magnitude `magnitude` (T) at `angle` (rad CCW from +x).
pub(crate) fn planar_field(magnitude: f64, angle: f64) -> Vector3<f64> {
    Vector3::new(angle.cos(), angle.sin(), 0.0) * magnitude
}

/// The in-plane fields of the points of a path, for a planar model: the first point that
/// cannot be taken (out of plane, malformed) is remembered and reported after the path.
pub(crate) struct PlanarPath {
    model: &'static str,
    modules: usize,
    error: std::cell::RefCell<Option<Error>>,
}

impl PlanarPath {
    pub(crate) fn new(model: &'static str, modules: usize) -> Self {
        PlanarPath { model, modules, error: std::cell::RefCell::new(None) }
    }

    /// The in-plane field of `c`; a field that cannot be taken becomes NaN (which stops the
    /// model's solve) and is remembered for [`finish`](Self::finish).
    pub(crate) fn field(&self, c: &Controls) -> Vector2<f64> {
        // A continuation probes points a round-off beyond its path's end (s slightly above
        // 1, so a load factor slightly above 1): these are the path extended, not input,
        // and only their field and psi are checked here (the path's ends were checked whole).
        let checked = match c.load_factor > 1.0 && c.load_factor <= 1.0 + 1e-6 {
            true => c.clone().with_load_factor(1.0).map(|p| p.planar_field(self.model, self.modules)),
            false => Ok(c.planar_field(self.model, self.modules)),
        };
        match checked.and_then(|r| r) {
            Ok(b) => b,
            Err(e) => {
                self.error.borrow_mut().get_or_insert(e);
                Vector2::new(f64::NAN, f64::NAN)
            }
        }
    }

    /// The model's result, or the first point it could not take.
    pub(crate) fn finish<T>(self, result: Result<T>) -> Result<T> {
        match self.error.into_inner() {
            Some(e) => Err(e),
            None => result,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builder_errors_name_what_is_wrong() {
        let robot = Robot::builtin("paper-rmcr").unwrap();
        let c = Controls::new(&robot);
        match c.clone().psi_deg("MRM-9", 1.0).unwrap_err() {
            Error::UnknownName { what, name, valid } => {
                assert_eq!((what, name.as_str()), ("module", "MRM-9"));
                assert_eq!(valid, vec!["MRM-2".to_string(), "MRM-1".to_string()]);
            }
            e => panic!("{e}"),
        }
        let mcr = Robot::builtin("paper-mcr").unwrap();
        let e = Controls::new(&mcr).psi_deg("MRM-1", 10.0).unwrap_err();
        assert!(matches!(e, Error::NotReprogrammable { .. }), "{e}");
        assert!(e.to_string().contains("MRM-1") && e.to_string().contains("not reprogrammable"), "{e}");
        assert!(c.clone().psi_deg("MRM-1", f64::NAN).is_err());
        let e = Controls::from_parts(Vector3::zeros(), vec![0.0, 0.0]).psi_deg("MRM-1", 1.0).unwrap_err();
        assert!(e.to_string().contains("Controls::new"), "{e}");
        assert!(c.clone().with_load_factor(1.5).is_err() && c.clone().with_load_factor(-0.1).is_err());
    }

    #[test]
    fn planar_models_refuse_an_out_of_plane_field() {
        let robot = Robot::builtin("paper-rmcr").unwrap();
        let c = Controls::new(&robot).field(Vector3::new(0.0, 4e-3, 1e-3));
        let e = c.planar_field("pcc", 2).unwrap_err();
        assert!(matches!(e, Error::OutOfPlane { model: "pcc", .. }), "{e}");
        let msg = e.to_string();
        assert!(msg.contains("pcc") && msg.contains("1 mT") && msg.contains("rod3d"), "{msg}");
        assert!(c.clone().field_mt_deg(4.0, 30.0).planar_field("pcc", 2).is_ok());
        assert!(c.clone().field(Vector3::new(f64::NAN, 0.0, 0.0)).planar_field("rod", 2).is_err());
        assert!(c.planar_field("rod", 3).unwrap_err().to_string().contains("3 modules"));
    }

    #[test]
    fn equality_ignores_names_and_scaling_by_one_is_exact() {
        let robot = Robot::builtin("paper-rmcr").unwrap();
        let c = Controls::new(&robot).field_mt_deg(4.0, 90.0).psi_deg("MRM-1", -90.0).unwrap();
        assert_eq!(c, Controls::from_parts(c.b, c.psi.clone()));
        assert_eq!(c.scaled(1.0), c);
        assert_eq!(c.scaled(0.0).b, Vector3::zeros());
        assert_eq!(c.scaled(0.5).load_factor, 0.5);
        assert_eq!(c.psi_of("MRM-1").unwrap(), (-90f64).to_radians());
    }
}
