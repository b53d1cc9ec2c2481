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
use crate::mechanism::spring::WireMaterial;
use crate::robot::file::SourceText;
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

const POSITIVE: &str = "a number > 0";

/// Parses a design configuration from TOML text; `file` names the source in errors.
pub fn config_from_toml_str(text: &str, file: &str) -> Result<DesignConfig> {
    let src = SourceText { text, file };
    let raw: RawConfig = src.parse()?;
    let mut cfg = DesignConfig::paper_6mm();
    let positive = |v: &Option<Spanned<f64>>, key: &str| -> Result<Option<f64>> {
        v.as_ref().map(|v| src.number(v, key, |x| x > 0.0, POSITIVE)).transpose()
    };
    if let Some(v) = positive(&raw.available_length_mm, "available_length_mm")? {
        cfg.available_length = v * MM;
    }
    if let Some(v) = positive(&raw.lever_arm_mm, "lever_arm_mm")? {
        cfg.lever_arm = v * MM;
    }
    if let Some(v) = &raw.rotation_deg {
        cfg.rotation =
            src.number(v, "rotation_deg", |x| x > 0.0 && x <= 720.0, "0 < angle ≤ 720 degrees")?.to_radians();
    }
    if let Some(v) = &raw.preload_mn {
        cfg.preload = src.number(v, "preload_mn", |x| x >= 0.0, "a number ≥ 0")? * 1e-3;
    }
    if let Some(v) = &raw.sma_force_mn {
        let f = src.number(v, "sma_force_mn", |x| x >= 0.0, "a number ≥ 0 (0 drops constraint (c))")?;
        cfg.sma_force = (f > 0.0).then_some(f * 1e-3);
    }
    if let Some(v) = &raw.hook_allowance_mm {
        cfg.hook_allowance = Some(src.number(v, "hook_allowance_mm", |x| x >= 0.0, "a number ≥ 0")? * MM);
    }
    if let Some(m) = &raw.material {
        cfg.material = match m.get_ref() {
            RawMaterial::Name(n) => {
                WireMaterial::builtin(n).map_err(|e| src.error(m.span(), "material", e.to_string()))?
            }
            RawMaterial::Inline(i) => {
                if !(i.shear_modulus_gpa.is_finite() && i.shear_modulus_gpa > 0.0) {
                    return Err(src.error(m.span(), "material.shear_modulus_gpa", "expected a number > 0"));
                }
                if !(i.allowable_shear_mpa.is_finite() && i.allowable_shear_mpa > 0.0) {
                    return Err(src.error(m.span(), "material.allowable_shear_mpa", "expected a number > 0"));
                }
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
        if v.get_ref().is_empty() || v.get_ref().iter().any(|d| !(d.is_finite() && *d > 0.0)) {
            return Err(src.error(v.span(), "wire_diameters_mm", "expected a non-empty list of diameters > 0 mm"));
        }
        cfg.wire_diameters = v.get_ref().iter().map(|d| d * MM).collect();
    }
    if let Some(r) = &raw.outer_diameter_mm {
        cfg.outer_diameter = range(&src, r, "outer_diameter_mm", MM, 41)?;
    }
    if let Some(r) = &raw.turns {
        let t = range(&src, r, "turns", 1.0, 0)?;
        let steps = if r.steps.is_some() { t.steps } else { (t.max.round() - t.min.round()) as usize + 1 };
        cfg.turns = Range { steps, ..t };
    }
    if let Some(v) = &raw.index_range {
        let r = v.get_ref();
        if r.len() != 2 || !(r[0] > 1.0 && r[1] > r[0] && r[1].is_finite()) {
            return Err(src.error(v.span(), "index_range", "expected [min, max] with 1 < min < max"));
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

fn range(src: &SourceText, r: &RawRange, key: &str, unit: f64, default_steps: usize) -> Result<Range> {
    let min = src.number(&r.min, &format!("{key}.min"), |x| x > 0.0, POSITIVE)?;
    let max = src.number(&r.max, &format!("{key}.max"), |x| x >= min, &format!("a number ≥ min ({min})"))?;
    let steps = match &r.steps {
        Some(s) => {
            let n = *s.get_ref();
            if !(1..=2000).contains(&n) {
                return Err(src.error(
                    s.span(),
                    format!("{key}.steps"),
                    format!("{n} is not valid: expected 1 to 2000"),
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
    let text = std::fs::read_to_string(path).map_err(|e| Error::Io { path: path.to_path_buf(), source: e })?;
    config_from_toml_str(&text, &path.display().to_string())
}
