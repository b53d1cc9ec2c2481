//! Reading robot description files (TOML; docs/robot-file.md).
//!
//! Every error names the file, the line and the key, and says what would be valid.
//! Unknown keys are errors, so a typo never silently falls back to a default; every number
//! is checked against its documented bound ([`crate::input::bounds`]).

use super::{Base, DeadLoad, LoadPoint, Magnet, Magnetization, Material, Module, Part, Robot, Segment};
use crate::Result;
use crate::input::bounds::{
    DENSITY_KG_M3, DIAMETER_MM, FORCE_MN, LOAD_MOMENT_MN_MM, MAGNET_HEIGHT_MM, MAGNETIZATION_KA_PER_M, MASS_G,
    MAX_LOADS, MAX_PARTS, MOMENT_A_M2, PART_LENGTH_MM, POSITION_MM, REMANENCE_T, ROBOT_LENGTH_MM, YOUNGS_MODULUS_MPA,
};
use crate::input::{self, SourceText};
use crate::magnetics::MagnetGeometry;
use crate::units::{GRAM, MM, MN, MPA, N_MM};
use nalgebra::Vector2;
use serde::Deserialize;
use std::collections::HashMap;
use std::ops::Range;
use std::path::Path;
use toml::Spanned;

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
    psi_range_deg: Option<Spanned<Vec<f64>>>,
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

/// Parses a robot description from TOML text; `file` names the source in errors.
pub fn from_toml_str(text: &str, file: &str) -> Result<Robot> {
    let src = SourceText::new(text, file);
    let raw: RawRobot = src.parse()?;
    let name = raw.name.map(|n| n.into_inner()).unwrap_or_else(|| input::stem_or(file, "robot"));

    let mut base = Base::default();
    if let Some(b) = &raw.base {
        if let Some(p) = &b.position_mm {
            base.position = Vector2::from(src.vector::<2>(p, "base.position_mm", &POSITION_MM)?) * MM;
        }
        if let Some(a) = &b.angle_deg {
            base.angle = src.angle_deg(a, "base.angle_deg")?.to_radians();
        }
    }

    let mut materials: HashMap<String, Material> = HashMap::new();
    for (i, m) in raw.materials.iter().enumerate() {
        let key = |k: &str| format!("materials[{}].{k}", i + 1);
        let mname = m.name.get_ref().clone();
        if materials.contains_key(&mname) {
            return Err(src.error(m.name.span(), key("name"), format!("material '{mname}' is defined twice")));
        }
        let e = src.bounded(&m.youngs_modulus_mpa, &key("youngs_modulus_mpa"), &YOUNGS_MODULUS_MPA)?;
        let rho = match &m.density_kg_m3 {
            Some(d) => src.bounded(d, &key("density_kg_m3"), &DENSITY_KG_M3)?,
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
    src.at_most("parts", raw.parts.len(), MAX_PARTS, "parts")?;
    src.at_most("loads", raw.loads.len(), MAX_LOADS, "loads")?;
    let mut parts = Vec::with_capacity(raw.parts.len());
    let mut seen: HashMap<String, usize> = HashMap::new();
    let mut total_length_mm = 0.0;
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
            "segment" => Part::Segment(segment(&src, p, &prefix, &materials).map_err(|e| of_part(e, &pname))?),
            "module" => Part::Module(module(&src, p, &prefix).map_err(|e| of_part(e, &pname))?),
            other => {
                return Err(src.error(
                    p.kind.span(),
                    format!("{prefix}.kind"),
                    format!("unknown part kind '{other}'; valid: \"segment\", \"module\""),
                ));
            }
        };
        total_length_mm += part.length() / MM;
        if !ROBOT_LENGTH_MM.contains(total_length_mm) {
            return Err(src.error(
                p.length_mm.span(),
                format!("{prefix}.length_mm"),
                format!(
                    "the parts up to here are {} mm long: expected {}",
                    crate::error::Readable::sig(total_length_mm, 6),
                    ROBOT_LENGTH_MM.describe("robot length")
                ),
            ));
        }
        parts.push(part);
    }
    let total_length: f64 = parts.iter().map(Part::length).sum();

    let mut loads = Vec::with_capacity(raw.loads.len());
    for (i, l) in raw.loads.iter().enumerate() {
        loads.push(dead_load(&src, l, &format!("loads[{}]", i + 1), total_length)?);
    }

    let mut robot = Robot { name, base, parts, loads };
    super::orientation::apply(&src, &mut robot)?;
    Ok(robot)
}

/// An error inside part `name` says so by name (its key says `parts[N]`).
fn of_part(e: crate::Error, name: &str) -> crate::Error {
    match e {
        crate::Error::Input { file, line, key, message } => {
            crate::Error::Input { file, line, key, message: format!("{message} (part '{name}')") }
        }
        other => other,
    }
}

fn dead_load(src: &SourceText, l: &RawLoad, prefix: &str, total_length: f64) -> Result<DeadLoad> {
    let key = |k: &str| format!("{prefix}.{k}");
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
        Some(f) => Vector2::from(src.vector::<2>(f, &key("force_mn"), &FORCE_MN)?) * MN,
        None => Vector2::zeros(),
    };
    let moment = match &l.moment_mn_mm {
        Some(m) => src.bounded(m, &key("moment_mn_mm"), &LOAD_MOMENT_MN_MM)? * N_MM,
        None => 0.0,
    };
    Ok(DeadLoad { at, force, moment })
}

/// Errors when a key that belongs to the other part kind is present.
fn reject(src: &SourceText, prefix: &str, kind: &str, keys: &[(&str, Option<Range<usize>>)]) -> Result<()> {
    for (k, span) in keys {
        if let Some(span) = span {
            return Err(src.error(span.clone(), format!("{prefix}.{k}"), format!("'{k}' is not a key of a {kind}")));
        }
    }
    Ok(())
}

fn sp<T>(o: &Option<Spanned<T>>) -> Option<Range<usize>> {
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
            ("psi_range_deg", sp(&p.psi_range_deg)),
            ("magnet", sp(&p.magnet)),
            ("moment_a_m2", sp(&p.moment_a_m2)),
        ],
    )?;
    let key = |k: &str| format!("{prefix}.{k}");
    let length = src.bounded(&p.length_mm, &key("length_mm"), &PART_LENGTH_MM)? * MM;
    let od = match &p.outer_diameter_mm {
        Some(v) => src.bounded(v, &key("outer_diameter_mm"), &DIAMETER_MM)? * MM,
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
    let material = segment_material(src, p, &key, materials)?;
    let magnetization = match (&p.magnetization_ka_per_m, &p.magnetization_angle_deg) {
        (Some(m), a) => {
            let magnitude = src.bounded(m, &key("magnetization_ka_per_m"), &MAGNETIZATION_KA_PER_M)? * 1e3;
            let angle = match a {
                Some(a) => src.angle_deg(a, &key("magnetization_angle_deg"))?.to_radians(),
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

fn segment_material(
    src: &SourceText,
    p: &RawPart,
    key: &dyn Fn(&str) -> String,
    materials: &HashMap<String, Material>,
) -> Result<Material> {
    match (&p.material, &p.youngs_modulus_mpa) {
        (Some(_), Some(e)) => Err(src.error(
            e.span(),
            key("youngs_modulus_mpa"),
            "give either material = \"NAME\" or youngs_modulus_mpa, not both",
        )),
        (Some(m), None) => {
            if let Some(d) = &p.density_kg_m3 {
                return Err(src.error(
                    d.span(),
                    key("density_kg_m3"),
                    "density_kg_m3 goes with an inline youngs_modulus_mpa; the named material has its own density",
                ));
            }
            let n = m.get_ref();
            materials.get(n).cloned().or_else(|| Material::builtin(n)).ok_or_else(|| {
                let mut valid: Vec<String> = materials.keys().cloned().collect();
                valid.extend(super::material::BUILTIN_NAMES.iter().map(|s| s.to_string()));
                valid.sort();
                valid.dedup();
                src.error(m.span(), key("material"), format!("unknown material '{n}'; valid: {}", valid.join(", ")))
            })
        }
        (None, Some(e)) => {
            let e = src.bounded(e, &key("youngs_modulus_mpa"), &YOUNGS_MODULUS_MPA)? * MPA;
            let density = match &p.density_kg_m3 {
                Some(d) => src.bounded(d, &key("density_kg_m3"), &DENSITY_KG_M3)?,
                None => Material::ecoflex_00_30().density,
            };
            Ok(Material { name: "inline".into(), youngs_modulus: e, density, poisson_ratio: None })
        }
        (None, None) => Err(src.error(
            p.name.span(),
            key("material"),
            format!(
                "a segment needs material = \"NAME\" (built-ins: {}) or youngs_modulus_mpa",
                super::material::BUILTIN_NAMES.join(", ")
            ),
        )),
    }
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
    let length_mm = src.bounded(&p.length_mm, &key("length_mm"), &PART_LENGTH_MM)?;
    // The body is a capsule of total length L and diameter D (the rod model's contact
    // body): its axis is L − D long, so D ≤ L.
    let diameter_mm = match &p.diameter_mm {
        Some(v) => {
            let d = src.bounded(v, &key("diameter_mm"), &DIAMETER_MM)?;
            src.number(v, &key("diameter_mm"), |x| x <= length_mm, &format!(
                "a diameter ≤ the module's length {length_mm} mm (the body is a capsule of that length; its axis is length − diameter)"
            ))?;
            d
        }
        None => {
            return Err(src.error(p.name.span(), key("diameter_mm"), "a module needs diameter_mm (its body diameter)"));
        }
    };
    let mass = match &p.mass_g {
        Some(v) => src.bounded(v, &key("mass_g"), &MASS_G)? * GRAM,
        None => 0.0,
    };
    let psi = match &p.moment_angle_deg {
        Some(v) => src.angle_deg(v, &key("moment_angle_deg"))?.to_radians(),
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
        (Some(g), None) => magnet(src, g, prefix, (length_mm, diameter_mm))?,
        (None, Some(m)) => Magnet { moment: src.bounded(m, &key("moment_a_m2"), &MOMENT_A_M2)?, geometry: None },
        (None, None) => {
            return Err(src.error(
                p.name.span(),
                key("magnet"),
                "a module needs a magnet: magnet = { outer_diameter_mm, inner_diameter_mm, height_mm, remanence_t } or moment_a_m2",
            ));
        }
    };
    let reprogrammable = p.reprogrammable.as_ref().map(|r| *r.get_ref()).unwrap_or(false);
    let psi_range = match &p.psi_range_deg {
        None => None,
        Some(v) => {
            let k = key("psi_range_deg");
            if !reprogrammable {
                return Err(src.error(
                    v.span(),
                    k,
                    "a psi range belongs to a reprogrammable module (reprogrammable = true)",
                ));
            }
            let [lo, hi] = src.vector::<2>(v, &k, &crate::input::bounds::ANGLE_DEG)?;
            if !(lo < hi) {
                return Err(src.error(v.span(), k, format!("expected [lo, hi] with lo < hi, got [{lo}, {hi}]")));
            }
            let psi_deg = psi.to_degrees();
            if !(lo <= psi_deg + 1e-9 && psi_deg <= hi + 1e-9) {
                let span = p.moment_angle_deg.as_ref().map_or(v.span(), |m| m.span());
                return Err(src.error(
                    span,
                    key("moment_angle_deg"),
                    format!("psi {psi_deg}° lies outside the module's psi_range_deg [{lo}, {hi}]"),
                ));
            }
            Some([lo.to_radians(), hi.to_radians()])
        }
    };
    Ok(Module {
        name: p.name.get_ref().clone(),
        length: length_mm * MM,
        diameter: diameter_mm * MM,
        mass,
        reprogrammable,
        psi,
        psi_range,
        magnet,
        reprogramming_axis: None,
    })
}

/// A magnet given by shape; it must fit in its module (length, diameter in mm).
fn magnet(src: &SourceText, g: &Spanned<RawMagnet>, prefix: &str, (length, diameter): (f64, f64)) -> Result<Magnet> {
    let mkey = |k: &str| format!("{prefix}.magnet.{k}");
    let raw = g.get_ref();
    let od = src.bounded(&raw.outer_diameter_mm, &mkey("outer_diameter_mm"), &DIAMETER_MM)?;
    let inside = |what: &str, size: f64| format!("the magnet sits inside its module: ≤ the module's {what} {size} mm");
    src.number(&raw.outer_diameter_mm, &mkey("outer_diameter_mm"), |x| x <= diameter, &inside("diameter", diameter))?;
    let id = match &raw.inner_diameter_mm {
        Some(v) => src.number(
            v,
            &mkey("inner_diameter_mm"),
            |x| x >= 0.0 && x < od,
            &format!("0 ≤ inner diameter < outer diameter {od} mm (0 for a cylinder)"),
        )?,
        None => 0.0,
    };
    let h = src.bounded(&raw.height_mm, &mkey("height_mm"), &MAGNET_HEIGHT_MM)?;
    src.number(&raw.height_mm, &mkey("height_mm"), |x| x <= length, &inside("length", length))?;
    let br = src.bounded(&raw.remanence_t, &mkey("remanence_t"), &REMANENCE_T)?;
    let magnet = Magnet::from_geometry(MagnetGeometry {
        outer_diameter: od * MM,
        inner_diameter: id * MM,
        height: h * MM,
        remanence: br,
    });
    if !MOMENT_A_M2.contains(magnet.moment) {
        return Err(src.error(
            g.span(),
            format!("{prefix}.magnet"),
            format!(
                "its moment Br·V/μ0 = {} A·m²: expected {}",
                crate::error::Readable::sig(magnet.moment, 4),
                MOMENT_A_M2.describe("moment")
            ),
        ));
    }
    Ok(magnet)
}

/// Reads a robot file.
pub fn from_path(path: &Path) -> Result<Robot> {
    from_toml_str(&input::read_text(path)?, &path.display().to_string())
}

/// A built-in robot when `name_or_path` names one, else the file at that path.
pub fn load(name_or_path: &str) -> Result<Robot> {
    input::builtin_or_path(name_or_path, &input::ROBOTS, Robot::builtin, from_path)
}
