//! The design configuration file (TOML). Every key is optional and overrides the paper's
//! 6 mm MRM default; unknown keys are errors; errors name file, line and key.
//!
//! ```toml
//! available_length_mm = 6.0
//! lever_arm_mm = 1.5
//! rotation_deg = 225.0
//! preload_mn = 20.0
//! sma_force_mn = 100.0          # 0 drops constraint (c)
//! hook_allowance_mm = 1.0       # default: one mean coil diameter per end loop
//! material = "music-wire"       # or "stainless-302", or an inline table:
//! # material = { name = "x", shear_modulus_gpa = 79.0, allowable_shear_mpa = 900.0 }
//! wire_diameters_mm = [0.05, 0.08]
//! outer_diameter_mm = { min = 0.4, max = 1.6, steps = 49 }
//! turns = { min = 2, max = 60, steps = 59 }
//! index_range = [4.0, 16.0]
//! ```

use super::{DesignConfig, Range};
use crate::error::Readable;
use crate::input::bounds::{Bound, MAX_DESIGN_POINTS, MECHANISM_LENGTH_MM, SPRING_FORCE_MN, WIRE_DIAMETER_MM};
use crate::input::{self, SourceText};
use crate::mechanism::spring::WireMaterial;
use crate::units::MM;
use crate::{Error, Result};
use serde::Deserialize;
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawConfig {
    available_length_mm: Option<Spanned<f64>>,
    lever_arm_mm: Option<Spanned<f64>>,
    rotation_deg: Option<Spanned<f64>>,
    preload_mn: Option<Spanned<f64>>,
    sma_force_mn: Option<Spanned<f64>>,
    hook_allowance_mm: Option<Spanned<f64>>,
    material: Option<Spanned<RawMaterial>>,
    wire_diameters_mm: Option<Spanned<Vec<f64>>>,
    outer_diameter_mm: Option<RawRange>,
    turns: Option<RawRange>,
    index_range: Option<Spanned<Vec<f64>>>,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum RawMaterial {
    Name(String),
    Inline(InlineMaterial),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct InlineMaterial {
    name: String,
    shear_modulus_gpa: f64,
    allowable_shear_mpa: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRange {
    min: Spanned<f64>,
    max: Spanned<f64>,
    steps: Option<Spanned<i64>>,
}

/// Housing rotation, degrees.
const ROTATION_DEG: Bound = Bound::above(0.0, 720.0, "°");
/// Forces that may be zero (a preload, the SMAS force: 0 drops constraint (c)), mN.
const FORCE_OR_ZERO_MN: Bound = Bound::closed(0.0, SPRING_FORCE_MN.max, "mN");
/// Lengths that may be zero (the hook allowance), mm.
const LENGTH_OR_ZERO_MM: Bound = Bound::closed(0.0, MECHANISM_LENGTH_MM.max, "mm");
/// Shear modulus of a spring wire, GPa (steels ~80; nothing exceeds 1000).
const SHEAR_MODULUS_GPA: Bound = Bound::above(0.0, 1000.0, "GPa");
/// Allowable shear stress, MPa.
const ALLOWABLE_SHEAR_MPA: Bound = Bound::above(0.0, 1e5, "MPa");
/// Turns of a scanned spring.
const TURNS: Bound = Bound::above(0.0, 1e4, "");
/// Most wire diameters in one scan.
const MAX_WIRE_DIAMETERS: usize = 100;

/// Parses a design configuration from TOML text; `file` names the source in errors.
pub fn config_from_toml_str(text: &str, file: &str) -> Result<DesignConfig> {
    let src = SourceText::new(text, file);
    let raw: RawConfig = src.parse()?;
    let mut cfg = DesignConfig::paper_6mm();
    let get = |v: &Option<Spanned<f64>>, key: &str, bound: &Bound| -> Result<Option<f64>> {
        v.as_ref().map(|v| src.bounded(v, key, bound)).transpose()
    };
    if let Some(v) = get(&raw.available_length_mm, "available_length_mm", &MECHANISM_LENGTH_MM)? {
        cfg.available_length = v * MM;
    }
    if let Some(v) = get(&raw.lever_arm_mm, "lever_arm_mm", &MECHANISM_LENGTH_MM)? {
        cfg.lever_arm = v * MM;
    }
    if let Some(v) = get(&raw.rotation_deg, "rotation_deg", &ROTATION_DEG)? {
        cfg.rotation = v.to_radians();
    }
    if let Some(v) = get(&raw.preload_mn, "preload_mn", &FORCE_OR_ZERO_MN)? {
        cfg.preload = v * 1e-3;
    }
    if let Some(f) = get(&raw.sma_force_mn, "sma_force_mn", &FORCE_OR_ZERO_MN)? {
        cfg.sma_force = (f > 0.0).then_some(f * 1e-3);
    }
    if let Some(v) = get(&raw.hook_allowance_mm, "hook_allowance_mm", &LENGTH_OR_ZERO_MM)? {
        cfg.hook_allowance = Some(v * MM);
    }
    if let Some(m) = &raw.material {
        cfg.material = match m.get_ref() {
            RawMaterial::Name(n) => {
                WireMaterial::builtin(n).map_err(|e| src.error(m.span(), "material", e.to_string()))?
            }
            RawMaterial::Inline(i) => {
                let check = |key: &str, x: f64, bound: &Bound| {
                    bound.check(&input::what_of(key), x).map_err(|e| src.error(m.span(), key, e))
                };
                check("material.shear_modulus_gpa", i.shear_modulus_gpa, &SHEAR_MODULUS_GPA)?;
                check("material.allowable_shear_mpa", i.allowable_shear_mpa, &ALLOWABLE_SHEAR_MPA)?;
                // A constant allowable stress: S_ut = A with m = 0 and fraction 1.
                WireMaterial {
                    name: i.name.clone(),
                    shear_modulus_pa: i.shear_modulus_gpa * 1e9,
                    strength_a_mpa: i.allowable_shear_mpa,
                    strength_m: 0.0,
                    allowable_fraction: 1.0,
                    source: "user file",
                }
            }
        };
    }
    if let Some(v) = &raw.wire_diameters_mm {
        let ds = v.get_ref();
        if ds.is_empty() || ds.len() > MAX_WIRE_DIAMETERS {
            return Err(src.error(
                v.span(),
                "wire_diameters_mm",
                format!("expected 1 to {MAX_WIRE_DIAMETERS} diameters, got {}", ds.len()),
            ));
        }
        for d in ds {
            WIRE_DIAMETER_MM.check("wire diameter", *d).map_err(|e| src.error(v.span(), "wire_diameters_mm", e))?;
        }
        cfg.wire_diameters = ds.iter().map(|d| d * MM).collect();
    }
    if let Some(r) = &raw.outer_diameter_mm {
        cfg.outer_diameter = range(&src, r, "outer_diameter_mm", (MM, &MECHANISM_LENGTH_MM), 41)?;
    }
    if let Some(r) = &raw.turns {
        let t = range(&src, r, "turns", (1.0, &TURNS), 1)?;
        let steps = match r.steps {
            Some(_) => t.steps,
            None => {
                let n = (t.max.round() - t.min.round()) + 1.0;
                if n > MAX_RANGE_STEPS as f64 {
                    return Err(src.error(
                        r.max.span(),
                        "turns.max",
                        format!(
                            "one step per turn from {} to {} is {n} steps, more than {MAX_RANGE_STEPS}; give turns.steps or a narrower range",
                            t.min, t.max
                        ),
                    ));
                }
                n as usize
            }
        };
        cfg.turns = Range { steps, ..t };
    }
    let points = cfg.wire_diameters.len() as f64 * cfg.outer_diameter.steps as f64 * cfg.turns.steps as f64;
    if points > MAX_DESIGN_POINTS {
        let (key, span) = match (&raw.turns, &raw.outer_diameter_mm) {
            (Some(t), _) if cfg.turns.steps >= cfg.outer_diameter.steps => ("turns", t.min.span()),
            (_, Some(o)) => ("outer_diameter_mm", o.min.span()),
            _ => ("wire_diameters_mm", raw.wire_diameters_mm.as_ref().map_or(0..0, |w| w.span())),
        };
        return Err(src.error(
            span,
            key,
            format!(
                "the scan would evaluate {} springs ({} wire diameters × {} outer diameters × {} turns), more than {}; use fewer steps",
                Readable(points),
                cfg.wire_diameters.len(),
                cfg.outer_diameter.steps,
                cfg.turns.steps,
                Readable(MAX_DESIGN_POINTS)
            ),
        ));
    }
    if let Some(v) = &raw.index_range {
        let r = v.get_ref();
        if r.len() != 2 || !(r[0] > 1.0 && r[1] > r[0] && r[1] <= 1000.0) {
            return Err(src.error(v.span(), "index_range", "expected [min, max] with 1 < min < max ≤ 1000"));
        }
        cfg.index_range = [r[0], r[1]];
    }
    cfg.validate().map_err(|e| Error::Input {
        file: file.into(),
        line: None,
        key: String::new(),
        message: e.to_string(),
    })?;
    Ok(cfg)
}

/// Most steps of a range.
const MAX_RANGE_STEPS: i64 = 2000;

/// `{ min, max, steps }` in file units, each end inside `bound`; the range in `unit`.
fn range(
    src: &SourceText,
    r: &RawRange,
    key: &str,
    (unit, bound): (f64, &Bound),
    default_steps: usize,
) -> Result<Range> {
    let min = src.bounded(&r.min, &format!("{key}.min"), bound)?;
    let max = src.bounded(&r.max, &format!("{key}.max"), bound)?;
    src.number(&r.max, &format!("{key}.max"), |x| x >= min, &format!("a number ≥ min ({min})"))?;
    let steps = match &r.steps {
        Some(s) => {
            let n = *s.get_ref();
            if !(1..=MAX_RANGE_STEPS).contains(&n) {
                return Err(src.error(
                    s.span(),
                    format!("{key}.steps"),
                    format!("{n} is out of range: expected 1 to {MAX_RANGE_STEPS}"),
                ));
            }
            n as usize
        }
        None => default_steps.max(1),
    };
    Ok(Range { min: min * unit, max: max * unit, steps })
}

/// Reads a design configuration file.
pub fn config_from_path(path: &std::path::Path) -> Result<DesignConfig> {
    config_from_toml_str(&input::read_text(path)?, &path.display().to_string())
}
