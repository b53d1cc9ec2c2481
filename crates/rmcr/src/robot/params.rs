//! Design parameters of a robot by name, in file units: `PART.KEY` (a segment's or module's
//! dimension, `Segment-2.length_mm`) or `MATERIAL.KEY` (every segment of that material,
//! `ecoflex-00-30.youngs_modulus_mpa`). Design sweeps vary these.

use super::{Magnet, Part, Robot};
use crate::magnetics::MagnetGeometry;
use crate::units::{GRAM, MM, MPA};
use crate::{Error, Result};

/// Keys of a segment, in file units.
pub const SEGMENT_KEYS: &[&str] =
    &["length_mm", "outer_diameter_mm", "inner_diameter_mm", "youngs_modulus_mpa", "density_kg_m3"];
/// Keys of a module, in file units (`magnet_*` only for magnets given by shape).
pub const MODULE_KEYS: &[&str] = &[
    "length_mm",
    "diameter_mm",
    "mass_g",
    "psi_deg",
    "moment_a_m2",
    "magnet_outer_diameter_mm",
    "magnet_inner_diameter_mm",
    "magnet_height_mm",
    "magnet_remanence_t",
];
/// Keys of a material (applied to every segment made of it).
pub const MATERIAL_KEYS: &[&str] = &["youngs_modulus_mpa", "density_kg_m3"];

impl Robot {
    /// The value of design parameter `name` (`PART.KEY` or `MATERIAL.KEY`, file units; see
    /// the module docs). A material's value is that of its first segment.
    pub fn param(&self, name: &str) -> Result<f64> {
        let (target, key) = split(name)?;
        if let Some(part) = self.parts.iter().find(|p| p.name() == target) {
            return match part {
                Part::Segment(s) => match key {
                    "length_mm" => Ok(s.length / MM),
                    "outer_diameter_mm" => Ok(s.outer_diameter / MM),
                    "inner_diameter_mm" => Ok(s.inner_diameter / MM),
                    "youngs_modulus_mpa" => Ok(s.material.youngs_modulus / MPA),
                    "density_kg_m3" => Ok(s.material.density),
                    _ => Err(unknown_key(name, target, key, SEGMENT_KEYS)),
                },
                Part::Module(m) => {
                    let g = m.magnet.geometry;
                    let shape = |f: fn(&MagnetGeometry) -> f64| g.as_ref().map(f).ok_or_else(|| no_shape(name, target));
                    match key {
                        "length_mm" => Ok(m.length / MM),
                        "diameter_mm" => Ok(m.diameter / MM),
                        "mass_g" => Ok(m.mass / GRAM),
                        "psi_deg" => Ok(m.psi.to_degrees()),
                        "moment_a_m2" => Ok(m.magnet.moment),
                        "magnet_outer_diameter_mm" => shape(|g| g.outer_diameter / MM),
                        "magnet_inner_diameter_mm" => shape(|g| g.inner_diameter / MM),
                        "magnet_height_mm" => shape(|g| g.height / MM),
                        "magnet_remanence_t" => shape(|g| g.remanence),
                        _ => Err(unknown_key(name, target, key, MODULE_KEYS)),
                    }
                }
            };
        }
        let s = self.segments().find(|s| s.material.name == target).ok_or_else(|| self.unknown_target(name, target))?;
        match key {
            "youngs_modulus_mpa" => Ok(s.material.youngs_modulus / MPA),
            "density_kg_m3" => Ok(s.material.density),
            _ => Err(unknown_key(name, target, key, MATERIAL_KEYS)),
        }
    }

    /// Sets design parameter `name` to `value` (file units; see the module docs) and checks
    /// the robot's invariants. A module's `psi_deg` needs a reprogrammable module; a magnet
    /// given by shape keeps its moment |m| = Br·V/μ0 in step with its shape, and setting
    /// `moment_a_m2` drops the shape (the magnet becomes a point moment).
    /// A parameter that fails leaves the robot unchanged.
    pub fn set_param(&mut self, name: &str, value: f64) -> Result<()> {
        if !value.is_finite() {
            return Err(Error::out_of_range(name, value, "a finite number"));
        }
        let mut next = self.clone();
        next.apply_param(name, value)?;
        next.validate().map_err(|e| Error::Invalid { message: format!("{name} = {value}: {e}") })?;
        for p in &next.parts {
            let bad = match p {
                Part::Segment(s) => !(s.material.density > 0.0),
                Part::Module(m) => !(m.diameter > 0.0 && m.mass >= 0.0),
            };
            if bad {
                return Err(Error::out_of_range(name, value, "a density > 0, a diameter > 0, a mass ≥ 0"));
            }
        }
        *self = next;
        Ok(())
    }

    /// [`set_param`](Self::set_param) by value.
    pub fn with_param(mut self, name: &str, value: f64) -> Result<Robot> {
        self.set_param(name, value)?;
        Ok(self)
    }

    fn apply_param(&mut self, name: &str, value: f64) -> Result<()> {
        let (target, key) = split(name)?;
        if self.parts.iter().any(|p| p.name() == target) {
            if key == "psi_deg" {
                return self.set_psi(target, value.to_radians());
            }
            let part = self.parts.iter_mut().find(|p| p.name() == target).ok_or_else(|| unreachable_part(target))?;
            match part {
                Part::Segment(s) => match key {
                    "length_mm" => s.length = value * MM,
                    "outer_diameter_mm" => s.outer_diameter = value * MM,
                    "inner_diameter_mm" => s.inner_diameter = value * MM,
                    "youngs_modulus_mpa" => s.material.youngs_modulus = value * MPA,
                    "density_kg_m3" => s.material.density = value,
                    _ => return Err(unknown_key(name, target, key, SEGMENT_KEYS)),
                },
                Part::Module(m) => match key {
                    "length_mm" => m.length = value * MM,
                    "diameter_mm" => m.diameter = value * MM,
                    "mass_g" => m.mass = value * GRAM,
                    "moment_a_m2" => m.magnet = Magnet { moment: value, geometry: None },
                    "magnet_outer_diameter_mm"
                    | "magnet_inner_diameter_mm"
                    | "magnet_height_mm"
                    | "magnet_remanence_t" => {
                        let mut g = m.magnet.geometry.ok_or_else(|| no_shape(name, target))?;
                        match key {
                            "magnet_outer_diameter_mm" => g.outer_diameter = value * MM,
                            "magnet_inner_diameter_mm" => g.inner_diameter = value * MM,
                            "magnet_height_mm" => g.height = value * MM,
                            _ => g.remanence = value,
                        }
                        let g = MagnetGeometry::new(g.outer_diameter, g.inner_diameter, g.height, g.remanence)
                            .map_err(|e| Error::Invalid { message: format!("{name} = {value}: {e}") })?;
                        m.magnet = Magnet::from_geometry(g);
                    }
                    _ => return Err(unknown_key(name, target, key, MODULE_KEYS)),
                },
            }
        } else if self.segments().any(|s| s.material.name == target) {
            if !MATERIAL_KEYS.contains(&key) {
                return Err(unknown_key(name, target, key, MATERIAL_KEYS));
            }
            for p in &mut self.parts {
                if let Part::Segment(s) = p
                    && s.material.name == target
                {
                    if key == "youngs_modulus_mpa" {
                        s.material.youngs_modulus = value * MPA;
                    } else {
                        s.material.density = value;
                    }
                }
            }
        } else {
            return Err(self.unknown_target(name, target));
        }
        Ok(())
    }

    /// Every design parameter's name (`PART.KEY`, then `MATERIAL.KEY`), base to tip.
    pub fn param_names(&self) -> Vec<String> {
        let mut names = Vec::new();
        for p in &self.parts {
            let keys: Vec<&str> = match p {
                Part::Segment(_) => SEGMENT_KEYS.to_vec(),
                Part::Module(m) => MODULE_KEYS
                    .iter()
                    .copied()
                    .filter(|k| {
                        (m.reprogrammable || *k != "psi_deg")
                            && (m.magnet.geometry.is_some() || !k.starts_with("magnet_"))
                    })
                    .collect(),
            };
            names.extend(keys.iter().map(|k| format!("{}.{k}", p.name())));
        }
        let mut materials: Vec<&str> = Vec::new();
        for s in self.segments() {
            if !materials.contains(&s.material.name.as_str()) && !self.parts.iter().any(|p| p.name() == s.material.name)
            {
                materials.push(&s.material.name);
            }
        }
        for m in materials {
            names.extend(MATERIAL_KEYS.iter().map(|k| format!("{m}.{k}")));
        }
        names
    }

    fn unknown_target(&self, name: &str, target: &str) -> Error {
        let mut valid: Vec<String> = self.parts.iter().map(|p| p.name().to_string()).collect();
        for s in self.segments() {
            if !valid.contains(&s.material.name) {
                valid.push(s.material.name.clone());
            }
        }
        Error::UnknownName {
            what: "part or material (in a design parameter)",
            name: format!("{target} (in '{name}')"),
            valid,
        }
    }
}

/// `PART.KEY` at the last dot (part names may contain dots; keys never do).
fn split(name: &str) -> Result<(&str, &str)> {
    name.rsplit_once('.').filter(|(t, k)| !t.is_empty() && !k.is_empty()).ok_or_else(|| Error::Invalid {
        message: format!(
            "design parameter '{name}' is not of the form PART.KEY or MATERIAL.KEY (e.g. Segment-2.length_mm, ecoflex-00-30.youngs_modulus_mpa)"
        ),
    })
}

fn unknown_key(name: &str, target: &str, key: &str, valid: &[&str]) -> Error {
    Error::UnknownName {
        what: "design parameter key",
        name: format!("{key} (in '{name}', for {target})"),
        valid: valid.iter().map(|k| k.to_string()).collect(),
    }
}

fn no_shape(name: &str, module: &str) -> Error {
    Error::Invalid {
        message: format!(
            "{name}: module '{module}' has a point moment (moment_a_m2), no magnet shape; vary {module}.moment_a_m2 instead"
        ),
    }
}

fn unreachable_part(target: &str) -> Error {
    Error::Invalid { message: format!("part '{target}' vanished while being set") }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameters_read_back_in_file_units_and_materials_apply_to_every_segment() {
        let mut r = Robot::builtin("paper-rmcr").unwrap();
        assert_eq!(r.param("Segment-2.length_mm").unwrap(), 26.0);
        assert!((r.param("ecoflex-00-30.youngs_modulus_mpa").unwrap() - 0.1).abs() < 1e-15);
        r.set_param("Segment-2.length_mm", 30.0).unwrap();
        assert!((r.length() - (12.0 + 15.0 + 30.0 + 15.0 + 10.0) * MM).abs() < 1e-15);
        // Both dragon-skin segments change, ecoflex does not.
        r.set_param("dragon-skin-30.youngs_modulus_mpa", 2.0).unwrap();
        let e: Vec<f64> = r.segments().map(|s| s.material.youngs_modulus / MPA).collect();
        assert_eq!(e, [2.0, 0.1, 2.0]);
        r.set_param("MRM-1.psi_deg", -90.0).unwrap();
        assert!((r.param("MRM-1.psi_deg").unwrap() + 90.0).abs() < 1e-12);
    }

    #[test]
    fn a_magnet_shape_keeps_its_moment_in_step() {
        let mut r = Robot::builtin("paper-rmcr").unwrap();
        let m0 = r.param("MRM-1.moment_a_m2").unwrap();
        r.set_param("MRM-1.magnet_height_mm", 6.6).unwrap();
        // V is linear in h: the moment doubles.
        assert!((r.param("MRM-1.moment_a_m2").unwrap() / m0 - 2.0).abs() < 1e-12);
        r.set_param("MRM-1.moment_a_m2", 0.01).unwrap();
        assert!(r.param("MRM-1.magnet_height_mm").is_err());
    }

    #[test]
    fn bad_parameters_name_what_is_wrong() {
        let mut r = Robot::builtin("paper-rmcr").unwrap();
        let msg = |e: Error| e.to_string();
        assert!(msg(r.set_param("Segment-9.length_mm", 1.0).unwrap_err()).contains("Segment-9"));
        assert!(msg(r.set_param("Segment-2.width_mm", 1.0).unwrap_err()).contains("outer_diameter_mm"));
        assert!(msg(r.set_param("Segment-2.length_mm", -1.0).unwrap_err()).contains("length of Segment-2"));
        assert!(msg(r.set_param("Segment-2.inner_diameter_mm", 3.0).unwrap_err()).contains("inner"));
        assert!(msg(r.set_param("Segment-2.length_mm", f64::NAN).unwrap_err()).contains("finite"));
        assert!(msg(r.set_param("length_mm", 1.0).unwrap_err()).contains("PART.KEY"));
        assert!(msg(r.set_param("ecoflex-00-30.length_mm", 1.0).unwrap_err()).contains("youngs_modulus_mpa"));
        assert!(msg(r.set_param("ecoflex-00-30.density_kg_m3", 0.0).unwrap_err()).contains("density"));
        // A failed set leaves the robot unchanged, and the names list what can be set.
        assert_eq!(r, Robot::builtin("paper-rmcr").unwrap());
        let names = Robot::builtin("paper-mcr").unwrap().param_names();
        assert!(names.iter().any(|n| n == "Segment-2.length_mm"), "{names:?}");
        assert!(Robot::builtin("paper-rmcr").unwrap().param_names().contains(&"MRM-1.psi_deg".to_string()));
    }
}
