//! The 3D keys of a robot file, for the `rod3d` model (docs/rod3d.md, "Robot file"):
//!
//! - `[base] orientation = { tangent = [x, y, z], normal = [x, y, z] }`: the clamp's frame,
//!   body x along `tangent` (the robot's direction at the base), body z along `normal`
//!   (perpendicular to it; the default reprogramming axis);
//! - `reprogramming_axis = [x, y, z]` on a module: the body-frame axis psi turns the magnet
//!   about, perpendicular to the module's axis (body x); default [0, 0, 1];
//! - `poisson_ratio` on a material or an inline segment: ν in G = E/(2(1 + ν)), default 0.5.
//!
//! The file's other keys are read by `file.rs`, which passes these through to [`apply`].

use super::{Part, Robot};
use crate::Result;
use crate::input::SourceText;
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use serde::Deserialize;
use toml::Spanned;

#[derive(Deserialize)]
struct Raw {
    base: Option<RawBase>,
    #[serde(default)]
    materials: Vec<RawMaterial>,
    #[serde(default)]
    parts: Vec<RawPart>,
}

#[derive(Deserialize)]
struct RawBase {
    orientation: Option<Spanned<RawOrientation>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawOrientation {
    tangent: Spanned<Vec<f64>>,
    normal: Spanned<Vec<f64>>,
}

#[derive(Deserialize)]
struct RawMaterial {
    name: String,
    poisson_ratio: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
struct RawPart {
    poisson_ratio: Option<Spanned<f64>>,
    reprogramming_axis: Option<Spanned<Vec<f64>>>,
}

fn vector3(src: &SourceText, v: &Spanned<Vec<f64>>, key: &str) -> Result<Vector3<f64>> {
    let xs = v.get_ref();
    let ok = xs.len() == 3 && xs.iter().all(|x| x.is_finite()) && xs.iter().any(|x| *x != 0.0);
    if !ok {
        return Err(src.error(
            v.span(),
            key,
            format!("expected three finite numbers [x, y, z], not all zero, got {xs:?}"),
        ));
    }
    Ok(Vector3::new(xs[0], xs[1], xs[2]))
}

fn poisson(src: &SourceText, v: &Spanned<f64>, key: &str) -> Result<f64> {
    src.number(v, key, |x| x > -1.0 && x <= 0.5, "a Poisson ratio −1 < ν ≤ 0.5 (silicone: 0.5)")
}

/// Reads the 3D keys of `src` into `robot` (parsed from the same text by `file.rs`).
pub(super) fn apply(src: &SourceText, robot: &mut Robot) -> Result<()> {
    let raw: Raw = src.parse()?;
    if let Some(o) = raw.base.as_ref().and_then(|b| b.orientation.as_ref()) {
        let t = vector3(src, &o.get_ref().tangent, "base.orientation.tangent")?.normalize();
        let n = vector3(src, &o.get_ref().normal, "base.orientation.normal")?.normalize();
        if t.dot(&n).abs() > 1e-6 {
            return Err(src.error(
                o.get_ref().normal.span(),
                "base.orientation.normal",
                format!(
                    "the normal must be perpendicular to the tangent (their angle is {:.4}°)",
                    t.dot(&n).acos().to_degrees()
                ),
            ));
        }
        let n = (n - t * t.dot(&n)).normalize();
        let m = Matrix3::from_columns(&[t, n.cross(&t), n]);
        robot.base.orientation = Some(UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m)));
    }
    for m in &raw.materials {
        if let Some(v) = &m.poisson_ratio {
            let nu = poisson(src, v, &format!("materials '{}'.poisson_ratio", m.name))?;
            for p in &mut robot.parts {
                if let Part::Segment(s) = p
                    && s.material.name == m.name
                {
                    s.material.poisson_ratio = Some(nu);
                }
            }
        }
    }
    for (i, (raw_part, part)) in raw.parts.iter().zip(robot.parts.iter_mut()).enumerate() {
        let key = |k: &str| format!("parts[{}].{k}", i + 1);
        match part {
            Part::Segment(s) => {
                if let Some(a) = &raw_part.reprogramming_axis {
                    return Err(src.error(
                        a.span(),
                        key("reprogramming_axis"),
                        "'reprogramming_axis' is not a key of a segment",
                    ));
                }
                if let Some(v) = &raw_part.poisson_ratio {
                    s.material.poisson_ratio = Some(poisson(src, v, &key("poisson_ratio"))?);
                }
            }
            Part::Module(m) => {
                if let Some(v) = &raw_part.poisson_ratio {
                    return Err(src.error(v.span(), key("poisson_ratio"), "'poisson_ratio' is not a key of a module"));
                }
                if let Some(a) = &raw_part.reprogramming_axis {
                    let axis = vector3(src, a, &key("reprogramming_axis"))?;
                    if axis.x.abs() > 1e-6 * axis.norm() {
                        return Err(src.error(
                            a.span(),
                            key("reprogramming_axis"),
                            "the reprogramming axis is a body-frame direction perpendicular to the module's axis (body x): its x must be 0, e.g. [0, 0, 1] or [0, 1, 0]",
                        ));
                    }
                    m.reprogramming_axis = Some(Vector3::new(0.0, axis.y, axis.z).normalize());
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::file::from_toml_str;
    use crate::Error;

    const ROBOT: &str = r#"
[base]
orientation = { tangent = [0, 0, 1], normal = [1, 0, 0] }

[[materials]]
name = "soft"
youngs_modulus_mpa = 0.2
poisson_ratio = 0.45

[[parts]]
kind = "segment"
name = "s1"
length_mm = 10
outer_diameter_mm = 2
material = "soft"

[[parts]]
kind = "module"
name = "m1"
length_mm = 5
diameter_mm = 3
mass_g = 0.1
moment_a_m2 = 0.01
reprogramming_axis = [0, 1, 0]

[[parts]]
kind = "segment"
name = "s2"
length_mm = 10
outer_diameter_mm = 2
youngs_modulus_mpa = 1
poisson_ratio = 0.3
"#;

    #[test]
    fn the_3d_keys_are_read() {
        let r = from_toml_str(ROBOT, "r.toml").unwrap();
        let q = r.base.orientation.unwrap();
        assert!((q * nalgebra::Vector3::x() - nalgebra::Vector3::z()).norm() < 1e-15);
        assert!((q * nalgebra::Vector3::z() - nalgebra::Vector3::x()).norm() < 1e-15);
        let segs: Vec<_> = r.segments().map(|s| s.material.poisson_ratio).collect();
        assert_eq!(segs, vec![Some(0.45), Some(0.3)]);
        assert_eq!(r.modules().next().unwrap().reprogramming_axis, Some(nalgebra::Vector3::y()));
    }

    #[test]
    fn bad_3d_keys_are_located_errors() {
        for (bad, key) in [
            ("reprogramming_axis = [0, 1, 0]", "parts[2].reprogramming_axis"),
            ("normal = [1, 0, 0] }", "base.orientation.normal"),
            ("poisson_ratio = 0.3", "parts[3].poisson_ratio"),
        ] {
            let text = match key {
                "parts[2].reprogramming_axis" => ROBOT.replace(bad, "reprogramming_axis = [1, 0, 0]"),
                "base.orientation.normal" => ROBOT.replace(bad, "normal = [0, 1, 1] }"),
                _ => ROBOT.replace(bad, "poisson_ratio = 0.7"),
            };
            match from_toml_str(&text, "r.toml") {
                Err(Error::Input { key: k, line: Some(_), .. }) => assert_eq!(k, key),
                other => panic!("{key}: {other:?}"),
            }
        }
    }
}
