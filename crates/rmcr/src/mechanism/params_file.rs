//! The MRM parameter file (TOML) read by `rmcr sma … --params FILE` and
//! `rmcr mrm simulate --params FILE`. Every key is optional and overrides
//! [`MrmParams::paper_mrm`] / [`SmaParams::paper_smas`](crate::mechanism::sma::SmaParams::paper_smas); unknown keys are errors; errors name
//! file, line and key.
//!
//! ```toml
//! sws_stiffness_mn_per_mm = 8.375
//! preload_mn = 45.0
//! lever_arm_mm = 1.5
//! max_rotation_deg = 225.0
//! pin_radius_mm = 0.2
//! mu_static = 0.3
//! mu_sliding = 0.2
//! moment_a_m2 = 0.02145
//! turns_clockwise = true
//!
//! [sma]
//! wire_diameter_mm = 0.10
//! mean_diameter_mm = 0.70
//! turns = 8.0
//! mf_c = 20.0
//! ms_c = 30.0
//! as_c = 33.0
//! af_c = 46.0
//! ambient_c = 25.0
//! convection_h50_w_per_m2_k = 100.0
//! attached_heat_capacity_mj_per_k = 0.5
//! c_m_mpa_per_c = 8.0
//! c_a_mpa_per_c = 8.0
//! ```

use super::mrm::MrmParams;
use crate::input::bounds::{
    Bound, FRICTION, MECHANISM_LENGTH_MM, MOMENT_A_M2, SPRING_FORCE_MN, STIFFNESS_MN_PER_MM, TEMPERATURE_C,
    WIRE_DIAMETER_MM,
};
use crate::input::{self, SourceText};
use crate::units::MM;
use crate::{Error, Result};
use serde::Deserialize;
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMrm {
    sws_stiffness_mn_per_mm: Option<Spanned<f64>>,
    preload_mn: Option<Spanned<f64>>,
    lever_arm_mm: Option<Spanned<f64>>,
    max_rotation_deg: Option<Spanned<f64>>,
    pin_radius_mm: Option<Spanned<f64>>,
    mu_static: Option<Spanned<f64>>,
    mu_sliding: Option<Spanned<f64>>,
    moment_a_m2: Option<Spanned<f64>>,
    turns_clockwise: Option<bool>,
    sma: Option<RawSma>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSma {
    wire_diameter_mm: Option<Spanned<f64>>,
    mean_diameter_mm: Option<Spanned<f64>>,
    turns: Option<Spanned<f64>>,
    mf_c: Option<Spanned<f64>>,
    ms_c: Option<Spanned<f64>>,
    as_c: Option<Spanned<f64>>,
    af_c: Option<Spanned<f64>>,
    ambient_c: Option<Spanned<f64>>,
    convection_h50_w_per_m2_k: Option<Spanned<f64>>,
    attached_heat_capacity_mj_per_k: Option<Spanned<f64>>,
    c_m_mpa_per_c: Option<Spanned<f64>>,
    c_a_mpa_per_c: Option<Spanned<f64>>,
}

/// Housing rotation limit, degrees (two turns).
const ROTATION_DEG: Bound = Bound::above(0.0, 720.0, "°");
/// Turns of the SMA spring.
const SPRING_TURNS: Bound = Bound::above(0.0, 1e4, "");
/// Convection coefficient at 50 °C, W/(m²·K) (free air is 5–25, forced water 10⁴).
const CONVECTION_W_PER_M2_K: Bound = Bound::above(0.0, 1e6, "W/(m²·K)");
/// Heat capacity attached to the wire, mJ/K.
const HEAT_CAPACITY_MJ_PER_K: Bound = Bound::closed(0.0, 1e6, "mJ/K");
/// Clausius–Clapeyron stress rates C_M, C_A, MPa/°C (NiTi: 5–20).
const STRESS_RATE_MPA_PER_C: Bound = Bound::above(0.0, 1000.0, "MPa/°C");

/// Parses an MRM parameter file; `file` names the source in errors.
pub fn mrm_params_from_toml_str(text: &str, file: &str) -> Result<MrmParams> {
    let src = SourceText::new(text, file);
    let raw: RawMrm = src.parse()?;
    let mut p = MrmParams::paper_mrm();
    let set = |target: &mut f64, v: &Option<Spanned<f64>>, key: &str, scale: f64, bound: &Bound| -> Result<()> {
        if let Some(v) = v {
            *target = src.bounded(v, key, bound)? * scale;
        }
        Ok(())
    };
    let deg = 1f64.to_radians();
    set(&mut p.sws_stiffness, &raw.sws_stiffness_mn_per_mm, "sws_stiffness_mn_per_mm", 1.0, &STIFFNESS_MN_PER_MM)?;
    set(&mut p.preload, &raw.preload_mn, "preload_mn", 1e-3, &SPRING_FORCE_MN)?;
    set(&mut p.lever_arm, &raw.lever_arm_mm, "lever_arm_mm", MM, &MECHANISM_LENGTH_MM)?;
    set(&mut p.max_rotation, &raw.max_rotation_deg, "max_rotation_deg", deg, &ROTATION_DEG)?;
    set(&mut p.pin_radius, &raw.pin_radius_mm, "pin_radius_mm", MM, &MECHANISM_LENGTH_MM)?;
    set(&mut p.mu_static, &raw.mu_static, "mu_static", 1.0, &FRICTION)?;
    set(&mut p.mu_sliding, &raw.mu_sliding, "mu_sliding", 1.0, &FRICTION)?;
    set(&mut p.moment, &raw.moment_a_m2, "moment_a_m2", 1.0, &MOMENT_A_M2.with_min_exclusive())?;
    if let Some(cw) = raw.turns_clockwise {
        p.sense = if cw { -1.0 } else { 1.0 };
    }
    if p.mu_sliding > p.mu_static {
        let key = "mu_sliding";
        return Err(match &raw.mu_sliding {
            Some(v) => src.error(v.span(), key, format!("{} exceeds mu_static = {}", p.mu_sliding, p.mu_static)),
            None => src.error_no_line(key, format!("the default {} exceeds mu_static = {}", p.mu_sliding, p.mu_static)),
        });
    }
    if let Some(s) = &raw.sma {
        let q = &mut p.sma;
        set(&mut q.wire_diameter, &s.wire_diameter_mm, "sma.wire_diameter_mm", MM, &WIRE_DIAMETER_MM)?;
        set(&mut q.mean_diameter, &s.mean_diameter_mm, "sma.mean_diameter_mm", MM, &MECHANISM_LENGTH_MM)?;
        set(&mut q.turns, &s.turns, "sma.turns", 1.0, &SPRING_TURNS)?;
        set(&mut q.mf_c, &s.mf_c, "sma.mf_c", 1.0, &TEMPERATURE_C)?;
        set(&mut q.ms_c, &s.ms_c, "sma.ms_c", 1.0, &TEMPERATURE_C)?;
        set(&mut q.as_c, &s.as_c, "sma.as_c", 1.0, &TEMPERATURE_C)?;
        set(&mut q.af_c, &s.af_c, "sma.af_c", 1.0, &TEMPERATURE_C)?;
        set(&mut q.ambient_c, &s.ambient_c, "sma.ambient_c", 1.0, &TEMPERATURE_C)?;
        let h = &s.convection_h50_w_per_m2_k;
        set(&mut q.convection_h50, h, "sma.convection_h50_w_per_m2_k", 1.0, &CONVECTION_W_PER_M2_K)?;
        let c = &s.attached_heat_capacity_mj_per_k;
        set(&mut q.attached_heat_capacity, c, "sma.attached_heat_capacity_mj_per_k", 1e-3, &HEAT_CAPACITY_MJ_PER_K)?;
        set(&mut q.c_m, &s.c_m_mpa_per_c, "sma.c_m_mpa_per_c", 1e6, &STRESS_RATE_MPA_PER_C)?;
        set(&mut q.c_a, &s.c_a_mpa_per_c, "sma.c_a_mpa_per_c", 1e6, &STRESS_RATE_MPA_PER_C)?;
    }
    p.validate().map_err(|e| Error::Input {
        file: file.into(),
        line: None,
        key: String::new(),
        message: e.to_string(),
    })?;
    Ok(p)
}

/// Reads an MRM parameter file.
pub fn mrm_params_from_path(path: &std::path::Path) -> Result<MrmParams> {
    mrm_params_from_toml_str(&input::read_text(path)?, &path.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overrides_and_located_errors() {
        let p = mrm_params_from_toml_str("preload_mn = 50.0\nturns_clockwise = false\n[sma]\naf_c = 50.0\n", "m.toml")
            .unwrap();
        assert_eq!((p.preload, p.sense, p.sma.af_c), (50e-3, 1.0, 50.0));
        let e = mrm_params_from_toml_str("preload_mn = 50.0\n\n[sma]\nturns = -2\n", "m.toml").unwrap_err().to_string();
        assert!(e.contains("m.toml:4") && e.contains("sma.turns"), "{e}");
        let e = mrm_params_from_toml_str("[sma]\nAf_c = 50.0\n", "m.toml").unwrap_err().to_string();
        assert!(e.contains("m.toml:2") && e.contains("Af_c"), "{e}");
        let e = mrm_params_from_toml_str("mu_sliding = 0.5\n", "m.toml").unwrap_err().to_string();
        assert!(e.contains("m.toml:1") && e.contains("mu_static"), "{e}");
        let e = mrm_params_from_toml_str("[sma]\nmf_c = 40.0\n", "m.toml").unwrap_err().to_string();
        assert!(e.contains("Mf < Ms"), "{e}");
    }
}
