//! Choosing the steel wire preload spring (SWS) of an MRM: the feasible design region of
//! paper §II-C and Fig. 3.
//!
//! The SWS is anchored to the shell and pulls on a tendon that wraps the magnet housing at
//! radius `lever_arm` (the paper ties its springs to 0.08 mm enamelled wire), so turning the
//! housing by θ extends the SWS by `r θ`. At rest the SWS carries the preload `F_pre`, which
//! needs the extension `x₀ = F_pre / K`. A spring (d, D0, N) is feasible when
//!
//! - **(a)** its preloaded length fits in the module: `L_free + x₀ ≤ L_avail`, with the free
//!   length `L_free = (N + 1) d + hooks` (close-wound body plus the two end loops);
//! - **(b)** at the largest rotation its extension stays within eq. (5):
//!   `x₀ + r θ_max ≤ γ = π N Dm² τmax / (Kw G d)`;
//! - **(c)** (rmcr's addition, when `sma_force_mn` is given) the SMAS can still pull it there:
//!   `F_pre + K r θ_max ≤ F_SMAS`.
//!
//! The optimum, as in the paper, is the softest feasible spring (for a given wire and coil
//! diameter, the longest one): it lets the magnet turn with the least driving force.

mod file;

pub use file::{config_from_path, config_from_toml_str};

use super::spring::{ExtensionSpring, WireMaterial};
use crate::units::MM;
use crate::{Error, Result};
use serde::Serialize;

/// A scanned parameter range `min..=max` in `steps` equal steps (inclusive).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Range {
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// Number of values (≥ 1).
    pub steps: usize,
}

impl Range {
    /// The values of the range.
    pub fn values(&self) -> Vec<f64> {
        if self.steps <= 1 {
            return vec![self.min];
        }
        (0..self.steps).map(|i| self.min + (self.max - self.min) * i as f64 / (self.steps - 1) as f64).collect()
    }
}

/// MRM geometry, loads and the SWS parameter ranges to scan (SI).
#[derive(Debug, Clone, PartialEq)]
pub struct DesignConfig {
    /// Room for the preloaded SWS between its shell anchor and the tendon, m.
    pub available_length: f64,
    /// Radius at which the tendon wraps the magnet housing, m.
    pub lever_arm: f64,
    /// Largest rotation of the magnet housing the spring must allow, rad.
    pub rotation: f64,
    /// SWS force at rest (holds the magnet against the magnetic torque), N.
    pub preload: f64,
    /// Largest SMAS contraction force, N; constraint (c) is skipped when `None`.
    pub sma_force: Option<f64>,
    /// Length of the two end loops together, m; `None`: one mean coil diameter per loop.
    pub hook_allowance: Option<f64>,
    /// Wire material.
    pub material: WireMaterial,
    /// Wire diameters to try, m.
    pub wire_diameters: Vec<f64>,
    /// Outer coil diameters to scan, m.
    pub outer_diameter: Range,
    /// Active turns to scan (rounded to whole turns).
    pub turns: Range,
    /// Spring indices C = Dm/d outside this range are not manufactured and not scanned.
    pub index_range: [f64; 2],
}

impl DesignConfig {
    /// The paper's 6 mm MRM (see docs/mechanism.md for the assumptions): 15 mm long module,
    /// housing with a 1.5 mm tendon radius, 225° rotation (MRM-1's 90° → −135°), 8 mm of room for
    /// the SWS along the module, 45 mN preload (enough to detwin the SMAS, so that it stores the
    /// stroke; cf. the 35–56 mN preloads of Fig. 7), SMAS force 110 mN, music wire 0.05–0.10 mm.
    pub fn paper_6mm() -> Self {
        DesignConfig {
            available_length: 8.0 * MM,
            lever_arm: 1.5 * MM,
            rotation: 225f64.to_radians(),
            preload: 45e-3,
            sma_force: Some(110e-3),
            hook_allowance: None,
            material: WireMaterial::music_wire(),
            wire_diameters: vec![0.05 * MM, 0.06 * MM, 0.08 * MM, 0.10 * MM],
            outer_diameter: Range { min: 0.4 * MM, max: 1.6 * MM, steps: 49 },
            turns: Range { min: 2.0, max: 60.0, steps: 59 },
            index_range: [4.0, 16.0],
        }
    }

    /// Checks ranges; errors name the parameter.
    pub fn validate(&self) -> Result<()> {
        let pos = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 { Ok(()) } else { Err(Error::out_of_range(name, v, "a finite number > 0")) }
        };
        pos("available_length_mm", self.available_length / MM)?;
        pos("lever_arm_mm", self.lever_arm / MM)?;
        pos("rotation_deg", self.rotation.to_degrees())?;
        if !(self.preload.is_finite() && self.preload >= 0.0) {
            return Err(Error::out_of_range("preload_mn", self.preload * 1e3, "a finite number ≥ 0"));
        }
        if let Some(f) = self.sma_force {
            pos("sma_force_mn", f * 1e3)?;
        }
        if let Some(h) = self.hook_allowance
            && !(h.is_finite() && h >= 0.0)
        {
            return Err(Error::out_of_range("hook_allowance_mm", h / MM, "a finite number ≥ 0"));
        }
        if self.wire_diameters.is_empty() {
            return Err(Error::Invalid { message: "wire_diameters_mm is empty".into() });
        }
        for d in &self.wire_diameters {
            pos("wire_diameters_mm", d / MM)?;
        }
        for (name, r) in [("outer_diameter_mm", &self.outer_diameter), ("turns", &self.turns)] {
            pos(&format!("{name}.min"), r.min)?;
            if !(r.max.is_finite() && r.max >= r.min) {
                return Err(Error::out_of_range(format!("{name}.max"), r.max, format!("a number ≥ min ({})", r.min)));
            }
            if r.steps == 0 || r.steps > 2000 {
                return Err(Error::out_of_range(format!("{name}.steps"), r.steps as f64, "1 to 2000"));
            }
        }
        Ok(())
    }
}

/// Which constraint a design violates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Constraint {
    /// (a) the preloaded spring does not fit in the module.
    #[serde(rename = "a_fits_in_module")]
    FitsInModule,
    /// (b) the extension at the largest rotation exceeds eq. (5).
    #[serde(rename = "b_within_allowable_extension")]
    WithinAllowableExtension,
    /// (c) the SMAS cannot pull the spring to the largest rotation.
    #[serde(rename = "c_sma_can_drive")]
    SmaCanDrive,
}

impl Constraint {
    /// A short description.
    pub fn describe(self) -> &'static str {
        match self {
            Constraint::FitsInModule => "(a) preloaded SWS length ≤ room in the MRM",
            Constraint::WithinAllowableExtension => {
                "(b) extension at the largest rotation ≤ allowable extension (eq. 5)"
            }
            Constraint::SmaCanDrive => "(c) SWS force at the largest rotation ≤ SMAS force",
        }
    }
}

/// One evaluated spring, in file units (mm, mN).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignPoint {
    /// Wire diameter d, mm.
    pub wire_diameter_mm: f64,
    /// Outer diameter D0, mm.
    pub outer_diameter_mm: f64,
    /// Active turns N.
    pub turns: f64,
    /// Spring index C = Dm/d.
    pub index: f64,
    /// Stiffness K (eq. 2), mN/mm.
    pub stiffness_mn_per_mm: f64,
    /// Free length (N + 1) d + hooks, mm.
    pub free_length_mm: f64,
    /// Preload extension F_pre / K, mm.
    pub preload_extension_mm: f64,
    /// Extension at the largest rotation, x₀ + r θ, mm.
    pub max_extension_mm: f64,
    /// Allowable extension γ (eq. 5), mm.
    pub allowable_extension_mm: f64,
    /// Spring force at the largest rotation, mN.
    pub max_force_mn: f64,
    /// Margin of (a), mm: room − preloaded length (≥ 0 when satisfied).
    pub margin_a_mm: f64,
    /// Margin of (b), mm: γ − extension at the largest rotation.
    pub margin_b_mm: f64,
    /// Margin of (c), mN: SMAS force − SWS force at the largest rotation (absent without (c)).
    pub margin_c_mn: Option<f64>,
    /// The constraints this design violates (empty: feasible).
    pub violated: Vec<Constraint>,
}

impl DesignPoint {
    /// True when every constraint holds.
    pub fn feasible(&self) -> bool {
        self.violated.is_empty()
    }
}

/// Evaluates one spring (d, D0 in m) against the constraints.
pub fn evaluate(cfg: &DesignConfig, d: f64, d0: f64, turns: f64) -> Result<DesignPoint> {
    let s = ExtensionSpring::new(d, d0, turns, cfg.material.shear_modulus_pa)?;
    let k = s.stiffness_n_per_m();
    let tau = cfg.material.allowable_shear_pa(d);
    let hooks = cfg.hook_allowance.unwrap_or(2.0 * s.mean_diameter_m());
    let free = s.body_length_m() + hooks;
    let x0 = cfg.preload / k;
    let travel = cfg.lever_arm * cfg.rotation;
    let gamma = s.max_extension_m(tau);
    let f_max = cfg.preload + k * travel;
    let margin_a = cfg.available_length - (free + x0);
    let margin_b = gamma - (x0 + travel);
    let margin_c = cfg.sma_force.map(|f| f - f_max);
    let mut violated = vec![];
    if margin_a < 0.0 {
        violated.push(Constraint::FitsInModule);
    }
    if margin_b < 0.0 {
        violated.push(Constraint::WithinAllowableExtension);
    }
    if margin_c.is_some_and(|m| m < 0.0) {
        violated.push(Constraint::SmaCanDrive);
    }
    Ok(DesignPoint {
        wire_diameter_mm: d / MM,
        outer_diameter_mm: d0 / MM,
        turns,
        index: s.index(),
        // N/m and mN/mm are the same number.
        stiffness_mn_per_mm: k,
        free_length_mm: free / MM,
        preload_extension_mm: x0 / MM,
        max_extension_mm: (x0 + travel) / MM,
        allowable_extension_mm: gamma / MM,
        max_force_mn: f_max * 1e3,
        margin_a_mm: margin_a / MM,
        margin_b_mm: margin_b / MM,
        margin_c_mn: margin_c.map(|m| m * 1e3),
        violated,
    })
}

/// All springs of one wire diameter.
#[derive(Debug, Clone, Serialize)]
pub struct WireSlice {
    /// Wire diameter, mm.
    pub wire_diameter_mm: f64,
    /// Evaluated springs, outer diameter major, turns minor.
    pub points: Vec<DesignPoint>,
}

/// The scanned design space, its feasible part and the optimum.
#[derive(Debug, Clone, Serialize)]
pub struct DesignRegion {
    /// Springs by wire diameter.
    pub slices: Vec<WireSlice>,
    /// The softest feasible spring (ties: the longest), if any is feasible.
    pub optimum: Option<DesignPoint>,
    /// When nothing is feasible: the spring closest to feasibility (smallest total relative
    /// violation), to show which constraint fails and by how much.
    pub closest: Option<DesignPoint>,
    /// Number of feasible springs.
    pub feasible_count: usize,
}

/// Relative total violation used to rank infeasible springs.
fn violation(cfg: &DesignConfig, p: &DesignPoint) -> f64 {
    let travel = cfg.lever_arm * cfg.rotation / MM;
    let mut v = (-p.margin_a_mm).max(0.0) / (cfg.available_length / MM) + (-p.margin_b_mm).max(0.0) / travel;
    if let (Some(m), Some(f)) = (p.margin_c_mn, cfg.sma_force) {
        v += (-m).max(0.0) / (f * 1e3);
    }
    v
}

/// Scans every wire diameter × outer diameter × whole number of turns in the configured ranges
/// (skipping spring indices outside `index_range`).
pub fn scan(cfg: &DesignConfig) -> Result<DesignRegion> {
    cfg.validate()?;
    let mut turns: Vec<f64> = cfg.turns.values().iter().map(|n| n.round().max(1.0)).collect();
    turns.dedup();
    let mut slices = vec![];
    let (mut optimum, mut closest): (Option<DesignPoint>, Option<(f64, DesignPoint)>) = (None, None);
    let mut feasible_count = 0;
    for &d in &cfg.wire_diameters {
        let mut points = vec![];
        for d0 in cfg.outer_diameter.values() {
            let c = (d0 - d) / d;
            if c < cfg.index_range[0] || c > cfg.index_range[1] {
                continue;
            }
            for &n in &turns {
                let p = evaluate(cfg, d, d0, n)?;
                if p.feasible() {
                    feasible_count += 1;
                    let better = match &optimum {
                        None => true,
                        Some(o) => {
                            p.stiffness_mn_per_mm < o.stiffness_mn_per_mm * (1.0 - 1e-12)
                                || (p.stiffness_mn_per_mm <= o.stiffness_mn_per_mm * (1.0 + 1e-12)
                                    && p.free_length_mm > o.free_length_mm)
                        }
                    };
                    if better {
                        optimum = Some(p.clone());
                    }
                } else {
                    let v = violation(cfg, &p);
                    if closest.as_ref().is_none_or(|(cv, _)| v < *cv) {
                        closest = Some((v, p.clone()));
                    }
                }
                points.push(p);
            }
        }
        slices.push(WireSlice { wire_diameter_mm: d / MM, points });
    }
    if slices.iter().all(|s| s.points.is_empty()) {
        return Err(Error::Invalid {
            message: format!(
                "no spring in the scanned ranges has a spring index C = Dm/d within {:?}; widen outer_diameter_mm",
                cfg.index_range
            ),
        });
    }
    let closest = if optimum.is_none() { closest.map(|c| c.1) } else { None };
    Ok(DesignRegion { slices, optimum, closest, feasible_count })
}

#[cfg(test)]
mod tests;
