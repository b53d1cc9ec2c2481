//! The controls a follower is driven along: the uniform field's magnitude and direction
//! and every module's psi, in SI, interpolated exactly as scenario steps are.

use rmcr::models::Setpoint;
use rmcr::robot::Robot;
use rmcr::units::MT;
use rmcr::{Error, Result};
use std::sync::Arc;

/// A module as the controls know it: its name and whether its magnet can turn.
#[derive(Debug, Clone, PartialEq)]
struct ModuleName {
    name: String,
    reprogrammable: bool,
}

/// The controls of a robot in a uniform in-plane field.
///
/// The direction is kept unwrapped (90° → 450° is a full CCW turn), so a path between
/// two settings is defined by their numbers, as in a scenario file.
#[derive(Debug, Clone, PartialEq)]
pub struct Controls {
    /// Field magnitude, T (≥ 0).
    pub magnitude: f64,
    /// Field direction, rad CCW from +x, unwrapped.
    pub angle: f64,
    /// Body-frame psi per module (base to tip), rad.
    pub psi: Vec<f64>,
    modules: Arc<[ModuleName]>,
}

impl Controls {
    /// No field, direction 90° (along the straight robot), and the robot's own psi values.
    pub fn new(robot: &Robot) -> Controls {
        let modules: Arc<[ModuleName]> =
            robot.modules().map(|m| ModuleName { name: m.name.clone(), reprogrammable: m.reprogrammable }).collect();
        Controls { magnitude: 0.0, angle: 90f64.to_radians(), psi: robot.modules().map(|m| m.psi).collect(), modules }
    }

    /// Sets the field: `mt` millitesla at `deg` degrees CCW from +x.
    pub fn field_mt_deg(mut self, mt: f64, deg: f64) -> Controls {
        self.magnitude = mt * MT;
        self.angle = deg.to_radians();
        self
    }

    /// Sets the psi of the reprogrammable module `name`, degrees.
    pub fn psi_deg(mut self, name: &str, deg: f64) -> Result<Controls> {
        let i = self.index_of(name)?;
        if !self.modules[i].reprogrammable {
            return Err(Error::NotReprogrammable { name: name.to_string(), reprogrammable: self.reprogrammable() });
        }
        if !deg.is_finite() {
            return Err(Error::out_of_range(format!("psi of {name} (deg)"), deg, "a finite angle"));
        }
        self.psi[i] = deg.to_radians();
        Ok(self)
    }

    /// Index of module `name` among the robot's modules, base to tip.
    pub fn index_of(&self, name: &str) -> Result<usize> {
        self.modules.iter().position(|m| m.name == name).ok_or_else(|| Error::UnknownName {
            what: "module",
            name: name.to_string(),
            valid: self.modules.iter().map(|m| m.name.clone()).collect(),
        })
    }

    /// Module names, base to tip.
    pub fn module_names(&self) -> impl Iterator<Item = &str> {
        self.modules.iter().map(|m| m.name.as_str())
    }

    /// Names of the modules whose magnet can turn.
    pub fn reprogrammable(&self) -> Vec<String> {
        self.modules.iter().filter(|m| m.reprogrammable).map(|m| m.name.clone()).collect()
    }

    /// The controls as the library's paths are linear in: field magnitude, unwrapped
    /// direction in the x–y plane, psi, full loads.
    pub fn setpoint(&self) -> Setpoint {
        Setpoint::planar(self.magnitude, self.angle, self.psi.clone())
    }

    /// These controls' robot at the (planar) setpoint `at`.
    pub fn at_setpoint(&self, at: &Setpoint) -> Controls {
        Controls { magnitude: at.magnitude, angle: at.angle, psi: at.psi.clone(), modules: self.modules.clone() }
    }

    /// Whether `other` belongs to the same robot (same modules).
    pub fn same_robot(&self, other: &Controls) -> bool {
        self.modules == other.modules
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn setpoints_keep_the_unwrapped_direction() {
        let robot = Robot::builtin("paper-rmcr").unwrap();
        let a = Controls::new(&robot).field_mt_deg(4.0, 450.0).psi_deg("MRM-1", -225.0).unwrap();
        let sp = a.setpoint();
        assert_eq!((sp.magnitude, sp.angle, &sp.psi), (a.magnitude, a.angle, &a.psi));
        assert_eq!(Controls::new(&robot).at_setpoint(&sp), a);
    }

    #[test]
    fn psi_of_a_fixed_or_unknown_module_is_refused() {
        let c = Controls::new(&Robot::builtin("paper-mcr").unwrap());
        assert!(matches!(c.clone().psi_deg("MRM-1", 10.0), Err(Error::NotReprogrammable { .. })));
        assert!(matches!(c.clone().psi_deg("MRM-9", 10.0), Err(Error::UnknownName { .. })));
        assert!(c.psi_deg("MRM-1", f64::NAN).is_err());
    }
}
