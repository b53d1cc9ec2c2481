//! Reading robot description files (TOML, MODEL.md §3).
//!
//! Every error names the file, the line and the key, and says what would be valid.
//! Unknown keys are errors, so a typo never silently falls back to a default.

use super::{Base, DeadLoad, LoadPoint, Magnet, Magnetization, Material, Module, Part, Robot, Segment};
use crate::magnetics::MagnetGeometry;
use crate::units::{GRAM, MM, MN, MPA, N_MM};
use crate::{Error, Result};
use nalgebra::Vector2;
use serde::Deserialize;
use std::collections::HashMap;
use std::path::Path;
use toml::Spanned;

/// Turns byte offsets into lines and builds located errors for one source text.
#[derive(Debug, Clone, Copy)]
pub struct SourceText<'a> {
    /// The text.
    pub text: &'a str,
    /// How to name the file in messages.
    pub file: &'a str,
}

impl<'a> SourceText<'a> {
    /// One-based line of a byte offset.
    pub fn line_of(&self, offset: usize) -> usize {
        let end = offset.min(self.text.len());
        self.text.as_bytes()[..end].iter().filter(|&&b| b == b'\n').count() + 1
    }

    /// An [`Error::Input`] at the start of `span`.
    pub fn error(&self, span: std::ops::Range<usize>, key: impl Into<String>, message: impl Into<String>) -> Error {
        Error::Input {
            file: self.file.to_string(),
            line: Some(self.line_of(span.start)),
            key: key.into(),
            message: message.into(),
        }
    }

    /// An [`Error::Input`] without a position (a key that is missing altogether).
    pub fn error_no_line(&self, key: impl Into<String>, message: impl Into<String>) -> Error {
        Error::Input { file: self.file.to_string(), line: None, key: key.into(), message: message.into() }
    }

    /// Deserialises the whole text, turning TOML and serde errors into located ones.
    pub fn parse<T: serde::de::DeserializeOwned>(&self) -> Result<T> {
        toml::from_str(self.text).map_err(|e| {
            let span = e.span().unwrap_or(0..0);
            let message = e
                .message()
                .trim()
                .replace("expected f64", "expected a number")
                .replace("expected a boolean", "expected true or false");
            // serde names the offending key in backticks ("unknown field `foo`").
            // serde names an unknown key in backticks ("unknown field `foo`"); for a bad
            // value, the key is what stands before `=` on the value's line.
            let key = message.split('`').nth(1).map(str::to_string).unwrap_or_else(|| self.key_before(span.start));
            Error::Input { file: self.file.to_string(), line: Some(self.line_of(span.start)), key, message }
        })
    }

    /// The key assigned on the line of `offset`, if the offset is inside its value.
    fn key_before(&self, offset: usize) -> String {
        let end = offset.min(self.text.len());
        let start = self.text[..end].rfind('\n').map_or(0, |i| i + 1);
        match self.text[start..end].rsplit_once('=') {
            Some((k, _)) => k.trim().trim_start_matches('{').trim().to_string(),
            None => String::new(),
        }
    }

    /// A finite number satisfying `ok`, else a located error saying `expected`.
    pub fn number(&self, v: &Spanned<f64>, key: &str, ok: impl Fn(f64) -> bool, expected: &str) -> Result<f64> {
        let x = *v.get_ref();
        if x.is_finite() && ok(x) {
            Ok(x)
        } else {
            Err(self.error(v.span(), key, format!("{x} is not valid: expected {expected}")))
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRobot {
    name: Option<Spanned<String>>,
    base: Option<RawBase>,
    #[serde(default)]
    materials: Vec<RawMaterial>,
    #[serde(default)]
    parts: Vec<RawPart>,
    #[serde(default)]
    loads: Vec<RawLoad>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBase {
    position_mm: Option<Spanned<Vec<f64>>>,
    angle_deg: Option<Spanned<f64>>,
    // 3D keys, read by `orientation.rs`
    #[serde(rename = "orientation")]
    _orientation: Option<toml::Value>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMaterial {
    name: Spanned<String>,
    youngs_modulus_mpa: Spanned<f64>,
    density_kg_m3: Option<Spanned<f64>>,
    #[serde(rename = "poisson_ratio")]
    _poisson_ratio: Option<toml::Value>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPart {
    kind: Spanned<String>,
    name: Spanned<String>,
    length_mm: Spanned<f64>,
    // segment keys
    outer_diameter_mm: Option<Spanned<f64>>,
    inner_diameter_mm: Option<Spanned<f64>>,
    material: Option<Spanned<String>>,
    youngs_modulus_mpa: Option<Spanned<f64>>,
    density_kg_m3: Option<Spanned<f64>>,
    magnetization_ka_per_m: Option<Spanned<f64>>,
    magnetization_angle_deg: Option<Spanned<f64>>,
    // module keys
    diameter_mm: Option<Spanned<f64>>,
    mass_g: Option<Spanned<f64>>,
    reprogrammable: Option<Spanned<bool>>,
    moment_angle_deg: Option<Spanned<f64>>,
    magnet: Option<Spanned<RawMagnet>>,
    moment_a_m2: Option<Spanned<f64>>,
    // 3D keys, read by `orientation.rs`
    #[serde(rename = "poisson_ratio")]
    _poisson_ratio: Option<toml::Value>,
    #[serde(rename = "reprogramming_axis")]
    _reprogramming_axis: Option<toml::Value>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMagnet {
    outer_diameter_mm: Spanned<f64>,
    #[serde(default)]
    inner_diameter_mm: Option<Spanned<f64>>,
    height_mm: Spanned<f64>,
    remanence_t: Spanned<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLoad {
    at: Option<Spanned<String>>,
    arc_length_mm: Option<Spanned<f64>>,
    force_mn: Option<Spanned<Vec<f64>>>,
    moment_mn_mm: Option<Spanned<f64>>,
}

const POSITIVE: &str = "a number > 0";

/// Parses a robot description from TOML text; `file` names the source in errors.
pub fn from_toml_str(text: &str, file: &str) -> Result<Robot> {
    let src = SourceText { text, file };
    let raw: RawRobot = src.parse()?;
    let name = raw
        .name
        .map(|n| n.into_inner())
        .unwrap_or_else(|| Path::new(file).file_stem().and_then(|s| s.to_str()).unwrap_or("robot").to_string());

    let base = match raw.base {
        None => Base::default(),
        Some(b) => {
            let mut base = Base::default();
            if let Some(p) = &b.position_mm {
                base.position = vector2(&src, p, "base.position_mm", MM)?;
            }
            if let Some(a) = &b.angle_deg {
                base.angle = src.number(a, "base.angle_deg", |_| true, "an angle in degrees")?.to_radians();
            }
            base
        }
    };

    let mut materials: HashMap<String, Material> = HashMap::new();
    for (i, m) in raw.materials.iter().enumerate() {
        let key = |k: &str| format!("materials[{}].{k}", i + 1);
        let mname = m.name.get_ref().clone();
        if materials.contains_key(&mname) {
            return Err(src.error(m.name.span(), key("name"), format!("material '{mname}' is defined twice")));
        }
        let e = src.number(&m.youngs_modulus_mpa, &key("youngs_modulus_mpa"), |x| x > 0.0, POSITIVE)?;
        let rho = match &m.density_kg_m3 {
            Some(d) => src.number(d, &key("density_kg_m3"), |x| x > 0.0, POSITIVE)?,
            None => Material::ecoflex_00_30().density,
        };
        materials.insert(
            mname.clone(),
            Material { name: mname, youngs_modulus: e * MPA, density: rho, poisson_ratio: None },
        );
    }

    if raw.parts.is_empty() {
        return Err(src.error_no_line(
            "parts",
            "the robot has no parts; add at least one [[parts]] table with kind = \"segment\" or \"module\"",
        ));
    }
    let mut parts = Vec::with_capacity(raw.parts.len());
    let mut seen: HashMap<String, usize> = HashMap::new();
    for (i, p) in raw.parts.iter().enumerate() {
        let pname = p.name.get_ref().clone();
        let prefix = format!("parts[{}]", i + 1);
        if pname.trim().is_empty() {
            return Err(src.error(p.name.span(), format!("{prefix}.name"), "part name is empty"));
        }
        if let Some(first) = seen.insert(pname.clone(), src.line_of(p.name.span().start)) {
            return Err(src.error(
                p.name.span(),
                format!("{prefix}.name"),
                format!("part name '{pname}' is already used on line {first}; part names must be unique"),
            ));
        }
        let part = match p.kind.get_ref().as_str() {
            "segment" => Part::Segment(segment(&src, p, &prefix, &materials)?),
            "module" => Part::Module(module(&src, p, &prefix)?),
            other => {
                return Err(src.error(
                    p.kind.span(),
                    format!("{prefix}.kind"),
                    format!("unknown part kind '{other}'; valid: \"segment\", \"module\""),
                ));
            }
        };
        parts.push(part);
    }
    let total_length: f64 = parts.iter().map(Part::length).sum();

    let mut loads = Vec::new();
    for (i, l) in raw.loads.iter().enumerate() {
        let key = |k: &str| format!("loads[{}].{k}", i + 1);
        let at = match (&l.at, &l.arc_length_mm) {
            (Some(_), Some(s)) => {
                return Err(src.error(
                    s.span(),
                    key("arc_length_mm"),
                    "give either at = \"tip\" or arc_length_mm, not both",
                ));
            }
            (Some(a), None) => {
                if a.get_ref() != "tip" {
                    return Err(src.error(
                        a.span(),
                        key("at"),
                        format!("'{}' is not valid: expected \"tip\" (or use arc_length_mm)", a.get_ref()),
                    ));
                }
                LoadPoint::Tip
            }
            (None, Some(s)) => {
                let len_mm = total_length / MM;
                let x = src.number(
                    s,
                    &key("arc_length_mm"),
                    |x| (0.0..=len_mm + 1e-9).contains(&x),
                    &format!("0 ≤ arc length ≤ the robot's length {len_mm} mm"),
                )?;
                LoadPoint::ArcLength(x * MM)
            }
            (None, None) => return Err(src.error_no_line(key("at"), "a load needs at = \"tip\" or arc_length_mm")),
        };
        let force = match &l.force_mn {
            Some(f) => vector2(&src, f, &key("force_mn"), MN)?,
            None => Vector2::zeros(),
        };
        let moment = match &l.moment_mn_mm {
            Some(m) => src.number(m, &key("moment_mn_mm"), |_| true, "a number")? * N_MM,
            None => 0.0,
        };
        loads.push(DeadLoad { at, force, moment });
    }

    let mut robot = Robot { name, base, parts, loads };
    super::orientation::apply(&src, &mut robot)?;
    Ok(robot)
}

fn vector2(src: &SourceText, v: &Spanned<Vec<f64>>, key: &str, scale: f64) -> Result<Vector2<f64>> {
    let xs = v.get_ref();
    if xs.len() != 2 || xs.iter().any(|x| !x.is_finite()) {
        return Err(src.error(v.span(), key, format!("expected two finite numbers [x, y], got {} value(s)", xs.len())));
    }
    Ok(Vector2::new(xs[0], xs[1]) * scale)
}

/// Errors when a key that belongs to the other part kind is present.
fn reject(src: &SourceText, prefix: &str, kind: &str, keys: &[(&str, Option<std::ops::Range<usize>>)]) -> Result<()> {
    for (k, span) in keys {
        if let Some(span) = span {
            return Err(src.error(span.clone(), format!("{prefix}.{k}"), format!("'{k}' is not a key of a {kind}")));
        }
    }
    Ok(())
}

fn sp<T>(o: &Option<Spanned<T>>) -> Option<std::ops::Range<usize>> {
    o.as_ref().map(|s| s.span())
}

fn segment(src: &SourceText, p: &RawPart, prefix: &str, materials: &HashMap<String, Material>) -> Result<Segment> {
    reject(
        src,
        prefix,
        "segment",
        &[
            ("diameter_mm", sp(&p.diameter_mm)),
            ("mass_g", sp(&p.mass_g)),
            ("reprogrammable", sp(&p.reprogrammable)),
            ("moment_angle_deg", sp(&p.moment_angle_deg)),
            ("magnet", sp(&p.magnet)),
            ("moment_a_m2", sp(&p.moment_a_m2)),
        ],
    )?;
    let key = |k: &str| format!("{prefix}.{k}");
    let length = src.number(&p.length_mm, &key("length_mm"), |x| x > 0.0, POSITIVE)? * MM;
    let od = match &p.outer_diameter_mm {
        Some(v) => src.number(v, &key("outer_diameter_mm"), |x| x > 0.0, POSITIVE)? * MM,
        None => return Err(src.error(p.name.span(), key("outer_diameter_mm"), "a segment needs outer_diameter_mm")),
    };
    let id = match &p.inner_diameter_mm {
        Some(v) => {
            src.number(
                v,
                &key("inner_diameter_mm"),
                |x| x >= 0.0 && x * MM < od,
                &format!("0 ≤ inner diameter < outer diameter {} mm (0 for a solid rod)", od / MM),
            )? * MM
        }
        None => 0.0,
    };
    let material = match (&p.material, &p.youngs_modulus_mpa) {
        (Some(_), Some(e)) => {
            return Err(src.error(
                e.span(),
                key("youngs_modulus_mpa"),
                "give either material = \"NAME\" or youngs_modulus_mpa, not both",
            ));
        }
        (Some(m), None) => {
            if let Some(d) = &p.density_kg_m3 {
                return Err(src.error(
                    d.span(),
                    key("density_kg_m3"),
                    "density_kg_m3 goes with an inline youngs_modulus_mpa; the named material has its own density",
                ));
            }
            let n = m.get_ref();
            match materials.get(n).cloned().or_else(|| Material::builtin(n)) {
                Some(mat) => mat,
                None => {
                    let mut valid: Vec<String> = materials.keys().cloned().collect();
                    valid.extend(super::material::BUILTIN_NAMES.iter().map(|s| s.to_string()));
                    valid.sort();
                    valid.dedup();
                    return Err(src.error(
                        m.span(),
                        key("material"),
                        format!("unknown material '{n}'; valid: {}", valid.join(", ")),
                    ));
                }
            }
        }
        (None, Some(e)) => {
            let e = src.number(e, &key("youngs_modulus_mpa"), |x| x > 0.0, POSITIVE)? * MPA;
            let density = match &p.density_kg_m3 {
                Some(d) => src.number(d, &key("density_kg_m3"), |x| x > 0.0, POSITIVE)?,
                None => Material::ecoflex_00_30().density,
            };
            Material { name: "inline".into(), youngs_modulus: e, density, poisson_ratio: None }
        }
        (None, None) => {
            return Err(src.error(
                p.name.span(),
                key("material"),
                format!(
                    "a segment needs material = \"NAME\" (built-ins: {}) or youngs_modulus_mpa",
                    super::material::BUILTIN_NAMES.join(", ")
                ),
            ));
        }
    };
    let magnetization = match (&p.magnetization_ka_per_m, &p.magnetization_angle_deg) {
        (Some(m), a) => {
            let magnitude = src.number(m, &key("magnetization_ka_per_m"), |x| x >= 0.0, "a number ≥ 0")? * 1e3;
            let angle = match a {
                Some(a) => {
                    src.number(a, &key("magnetization_angle_deg"), |_| true, "an angle in degrees")?.to_radians()
                }
                None => 0.0,
            };
            Some(Magnetization { magnitude, angle })
        }
        (None, Some(a)) => {
            return Err(src.error(
                a.span(),
                key("magnetization_angle_deg"),
                "magnetization_angle_deg needs magnetization_ka_per_m",
            ));
        }
        (None, None) => None,
    };
    Ok(Segment {
        name: p.name.get_ref().clone(),
        length,
        outer_diameter: od,
        inner_diameter: id,
        material,
        magnetization,
    })
}

fn module(src: &SourceText, p: &RawPart, prefix: &str) -> Result<Module> {
    reject(
        src,
        prefix,
        "module",
        &[
            ("outer_diameter_mm", sp(&p.outer_diameter_mm)),
            ("inner_diameter_mm", sp(&p.inner_diameter_mm)),
            ("material", sp(&p.material)),
            ("youngs_modulus_mpa", sp(&p.youngs_modulus_mpa)),
            ("density_kg_m3", sp(&p.density_kg_m3)),
            ("magnetization_ka_per_m", sp(&p.magnetization_ka_per_m)),
            ("magnetization_angle_deg", sp(&p.magnetization_angle_deg)),
        ],
    )?;
    let key = |k: &str| format!("{prefix}.{k}");
    let length = src.number(&p.length_mm, &key("length_mm"), |x| x > 0.0, POSITIVE)? * MM;
    let diameter = match &p.diameter_mm {
        Some(v) => src.number(v, &key("diameter_mm"), |x| x > 0.0, POSITIVE)? * MM,
        None => {
            return Err(src.error(p.name.span(), key("diameter_mm"), "a module needs diameter_mm (its body diameter)"));
        }
    };
    let mass = match &p.mass_g {
        Some(v) => src.number(v, &key("mass_g"), |x| x >= 0.0, "a number ≥ 0")? * GRAM,
        None => 0.0,
    };
    let psi = match &p.moment_angle_deg {
        Some(v) => src.number(v, &key("moment_angle_deg"), |_| true, "an angle in degrees")?.to_radians(),
        None => 0.0,
    };
    let magnet = match (&p.magnet, &p.moment_a_m2) {
        (Some(_), Some(m)) => {
            return Err(src.error(
                m.span(),
                key("moment_a_m2"),
                "give either magnet = { ... } or moment_a_m2, not both",
            ));
        }
        (Some(g), None) => {
            let g = g.get_ref();
            let mkey = |k: &str| format!("{prefix}.magnet.{k}");
            let od = src.number(&g.outer_diameter_mm, &mkey("outer_diameter_mm"), |x| x > 0.0, POSITIVE)?;
            let id = match &g.inner_diameter_mm {
                Some(v) => src.number(
                    v,
                    &mkey("inner_diameter_mm"),
                    |x| x >= 0.0 && x < od,
                    &format!("0 ≤ inner diameter < outer diameter {od} mm (0 for a cylinder)"),
                )?,
                None => 0.0,
            };
            let h = src.number(&g.height_mm, &mkey("height_mm"), |x| x > 0.0, POSITIVE)?;
            let br = src.number(
                &g.remanence_t,
                &mkey("remanence_t"),
                |x| x > 0.0 && x <= 3.0,
                "0 < remanence ≤ 3 T (NdFeB: 1.2–1.45)",
            )?;
            Magnet::from_geometry(MagnetGeometry {
                outer_diameter: od * MM,
                inner_diameter: id * MM,
                height: h * MM,
                remanence: br,
            })
        }
        (None, Some(m)) => Magnet {
            moment: src.number(m, &key("moment_a_m2"), |x| (0.0..=1e3).contains(&x), "0 ≤ moment ≤ 1000 A·m²")?,
            geometry: None,
        },
        (None, None) => {
            return Err(src.error(
                p.name.span(),
                key("magnet"),
                "a module needs a magnet: magnet = { outer_diameter_mm, inner_diameter_mm, height_mm, remanence_t } or moment_a_m2",
            ));
        }
    };
    let reprogrammable = p.reprogrammable.as_ref().map(|r| *r.get_ref()).unwrap_or(false);
    Ok(Module {
        name: p.name.get_ref().clone(),
        length,
        diameter,
        mass,
        reprogrammable,
        psi,
        magnet,
        reprogramming_axis: None,
    })
}

/// Reads a robot file.
pub fn from_path(path: &Path) -> Result<Robot> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
    from_toml_str(&text, &path.display().to_string())
}

/// A built-in robot when `name_or_path` names one, else the file at that path.
pub fn load(name_or_path: &str) -> Result<Robot> {
    if Robot::BUILTINS.contains(&name_or_path) {
        return Robot::builtin(name_or_path);
    }
    let path = Path::new(name_or_path);
    if !path.exists() {
        return Err(Error::UnknownName {
            what: "robot (not a built-in name nor an existing file)",
            name: name_or_path.to_string(),
            valid: Robot::BUILTINS.iter().map(|s| s.to_string()).collect(),
        });
    }
    from_path(path)
}
