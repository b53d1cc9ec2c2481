//! Helical extension springs: stiffness, spring index, Wahl factor, shear stress and the
//! largest extension before the wire reaches its allowable stress (paper eqs. 2–5).
//!
//! # The paper's eq. (2) and SI
//!
//! The paper writes `K = G d⁴ g / (8000 Dm³ N)` with K in mN/mm and does not say in which
//! unit G is taken. With d and Dm in millimetres and g = 9.80665 m/s², the expression equals
//! the SI stiffness `K = G d⁴ / (8 Dm³ N)` (N/m, which is numerically mN/mm) exactly when G
//! is given in kgf/m² (that is, `G_SI = g · G`): then `G·g` is in pascals and the factor 1000
//! turns `Pa·mm` into N/m. Any other reading (G in MPa, or kgf/mm², or gf/mm²) is off by a
//! factor 1000 or g. rmcr implements the SI form; [`paper_eq2_stiffness_mn_per_mm`] evaluates
//! the paper's expression under that reading so the mapping is tested.

use crate::units::STANDARD_GRAVITY;
use crate::{Error, Result};
use std::f64::consts::PI;

/// A spring wire material: shear modulus and allowable shear stress.
///
/// The allowable stress follows Shigley's extension-spring practice: the minimum tensile
/// strength of the wire `S_ut = A / d^m` (d in mm, S_ut in MPa) times a static allowable
/// fraction for the coil body in torsion.
#[derive(Debug, Clone, PartialEq)]
pub struct WireMaterial {
    /// Name used in files (`music-wire`, `stainless-302`).
    pub name: String,
    /// Shear modulus G, Pa.
    pub shear_modulus_pa: f64,
    /// Tensile-strength coefficient A of `S_ut = A/d^m`, MPa·mm^m.
    pub strength_a_mpa: f64,
    /// Tensile-strength exponent m of `S_ut = A/d^m`.
    pub strength_m: f64,
    /// Allowable body shear stress as a fraction of S_ut (static extension spring).
    pub allowable_fraction: f64,
    /// Where the numbers come from.
    pub source: &'static str,
}

impl WireMaterial {
    /// Music wire, ASTM A228: G = 81.7 GPa (d < 0.8 mm), S_ut = 2211/d^0.145 MPa,
    /// allowable body torsion 45 % of S_ut (Budynas & Nisbett, *Shigley's Mechanical
    /// Engineering Design*, 9th ed., Tables 10-4, 10-5 and 10-7).
    pub fn music_wire() -> Self {
        WireMaterial {
            name: "music-wire".into(),
            shear_modulus_pa: 81.7e9,
            strength_a_mpa: 2211.0,
            strength_m: 0.145,
            allowable_fraction: 0.45,
            source: "ASTM A228; Shigley 9th ed. Tables 10-4 (A = 2211 MPa·mm^m, m = 0.145), \
                     10-5 (G = 81.7 GPa), 10-7 (45 % S_ut, extension spring body, static)",
        }
    }

    /// Stainless steel 302, ASTM A313: G = 69.0 GPa, S_ut = 1867/d^0.146 MPa, allowable body
    /// torsion 35 % of S_ut (Shigley 9th ed., Tables 10-4, 10-5, 10-7).
    pub fn stainless_302() -> Self {
        WireMaterial {
            name: "stainless-302".into(),
            shear_modulus_pa: 69.0e9,
            strength_a_mpa: 1867.0,
            strength_m: 0.146,
            allowable_fraction: 0.35,
            source: "ASTM A313 (302); Shigley 9th ed. Tables 10-4 (A = 1867 MPa·mm^m, m = 0.146), \
                     10-5 (G = 69.0 GPa), 10-7 (35 % S_ut, austenitic stainless, static)",
        }
    }

    /// The built-in materials.
    pub fn builtins() -> Vec<WireMaterial> {
        vec![Self::music_wire(), Self::stainless_302()]
    }

    /// A built-in material by name.
    pub fn builtin(name: &str) -> Result<Self> {
        Self::builtins().into_iter().find(|m| m.name == name).ok_or_else(|| Error::UnknownName {
            what: "wire material",
            name: name.to_string(),
            valid: Self::builtins().into_iter().map(|m| m.name).collect(),
        })
    }

    /// Minimum tensile strength `S_ut = A / d^m` of a wire of diameter `d_m` (metres), Pa.
    /// Shigley fits the data for d ≥ 0.1 mm (music wire) and d ≥ 0.3 mm (302); thinner wire
    /// is extrapolated.
    pub fn tensile_strength_pa(&self, d_m: f64) -> f64 {
        self.strength_a_mpa / (d_m * 1e3).powf(self.strength_m) * 1e6
    }

    /// Allowable shear stress τmax of eq. (5) for wire diameter `d_m`, Pa.
    pub fn allowable_shear_pa(&self, d_m: f64) -> f64 {
        self.allowable_fraction * self.tensile_strength_pa(d_m)
    }
}

/// A close-wound helical extension spring (SI).
#[derive(Debug, Clone, PartialEq)]
pub struct ExtensionSpring {
    /// Wire diameter d, m.
    pub wire_diameter_m: f64,
    /// Outer coil diameter D0, m.
    pub outer_diameter_m: f64,
    /// Active turns N.
    pub turns: f64,
    /// Shear modulus G, Pa.
    pub shear_modulus_pa: f64,
}

impl ExtensionSpring {
    /// A spring, checked: d > 0, D0 > 2d (spring index above 1), N > 0, G > 0.
    pub fn new(wire_diameter_m: f64, outer_diameter_m: f64, turns: f64, shear_modulus_pa: f64) -> Result<Self> {
        let pos = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 { Ok(()) } else { Err(Error::out_of_range(name, v, "a finite number > 0")) }
        };
        pos("wire diameter d (m)", wire_diameter_m)?;
        pos("turns N", turns)?;
        pos("shear modulus G (Pa)", shear_modulus_pa)?;
        if !(outer_diameter_m.is_finite() && outer_diameter_m > 2.0 * wire_diameter_m) {
            return Err(Error::out_of_range(
                "outer diameter D0 (m)",
                outer_diameter_m,
                format!("more than twice the wire diameter ({:.4e} m), so that Dm/d > 1", wire_diameter_m),
            ));
        }
        Ok(ExtensionSpring { wire_diameter_m, outer_diameter_m, turns, shear_modulus_pa })
    }

    /// Mean coil diameter `Dm = D0 − d`, m (paper, below eq. 2).
    pub fn mean_diameter_m(&self) -> f64 {
        self.outer_diameter_m - self.wire_diameter_m
    }

    /// Spring index `C = Dm / d` (paper, below eq. 4).
    pub fn index(&self) -> f64 {
        self.mean_diameter_m() / self.wire_diameter_m
    }

    /// Stiffness `K = G d⁴ / (8 Dm³ N)`, N/m — paper eq. (2) in SI (see the module docs).
    pub fn stiffness_n_per_m(&self) -> f64 {
        let d = self.wire_diameter_m;
        self.shear_modulus_pa * d.powi(4) / (8.0 * self.mean_diameter_m().powi(3) * self.turns)
    }

    /// Wahl correction factor `Kw = (4C − 1)/(4C − 4) + 0.615/C`, paper eq. (4).
    pub fn wahl_factor(&self) -> f64 {
        wahl_factor(self.index())
    }

    /// Corrected wire shear stress `τ = 8 Kw F Dm / (π d³)` under axial force `force_n`, Pa —
    /// paper eq. (3).
    pub fn shear_stress_pa(&self, force_n: f64) -> f64 {
        8.0 * self.wahl_factor() * force_n * self.mean_diameter_m() / (PI * self.wire_diameter_m.powi(3))
    }

    /// The force at which the wire reaches `tau_max_pa`, N (eq. 3 solved for F).
    pub fn force_at_stress_n(&self, tau_max_pa: f64) -> f64 {
        tau_max_pa * PI * self.wire_diameter_m.powi(3) / (8.0 * self.wahl_factor() * self.mean_diameter_m())
    }

    /// Largest extension before the wire reaches `tau_max_pa`, m — paper eq. (5):
    /// `γ = F_max / K = π N Dm² τmax / (Kw G d)`.
    pub fn max_extension_m(&self, tau_max_pa: f64) -> f64 {
        let d = self.wire_diameter_m;
        PI * self.turns * self.mean_diameter_m().powi(2) * tau_max_pa / (self.wahl_factor() * self.shear_modulus_pa * d)
    }

    /// Close-wound body length `(N + 1) d`, m.
    pub fn body_length_m(&self) -> f64 {
        (self.turns + 1.0) * self.wire_diameter_m
    }
}

/// Wahl correction factor of spring index `c`, paper eq. (4).
pub fn wahl_factor(c: f64) -> f64 {
    (4.0 * c - 1.0) / (4.0 * c - 4.0) + 0.615 / c
}

/// The paper's eq. (2) taken literally, `K = G d⁴ g / (8000 Dm³ N)` in mN/mm, with
/// `g_kgf_per_m2` = G in kgf/m², d and Dm in mm. Equals [`ExtensionSpring::stiffness_n_per_m`]
/// for `G_SI = g · g_kgf_per_m2`.
pub fn paper_eq2_stiffness_mn_per_mm(g_kgf_per_m2: f64, d_mm: f64, dm_mm: f64, turns: f64) -> f64 {
    g_kgf_per_m2 * d_mm.powi(4) * STANDARD_GRAVITY / (8000.0 * dm_mm.powi(3) * turns)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    // d = 0.1 mm, D0 = 1.0 mm, N = 20, G = 69 GPa.
    fn sample() -> ExtensionSpring {
        ExtensionSpring::new(0.1e-3, 1.0e-3, 20.0, 69.0e9).unwrap()
    }

    #[test]
    fn stiffness_matches_hand_computation() {
        // K = 69e9 · (1e-4)^4 / (8 · (0.9e-3)^3 · 20) = 6.9e-6 / 1.16640e-7 = 59.15638 N/m.
        assert_relative_eq!(sample().stiffness_n_per_m(), 59.156_38, max_relative = 1e-6);
    }

    #[test]
    fn index_and_wahl_factor_match_hand_computation() {
        let s = sample();
        assert_relative_eq!(s.index(), 9.0, max_relative = 1e-12);
        // (35/32) + 0.615/9 = 1.09375 + 0.068333 = 1.162083
        assert_relative_eq!(s.wahl_factor(), 1.162_083_3, max_relative = 1e-7);
    }

    #[test]
    fn shear_stress_matches_hand_computation() {
        // τ = 8 · 1.1620833 · 0.05 N · 0.9e-3 / (π · 1e-12) = 133.165 MPa
        assert_relative_eq!(sample().shear_stress_pa(0.05), 1.331_649e8, max_relative = 1e-5);
    }

    #[test]
    fn eq5_is_force_at_stress_over_stiffness() {
        let s = sample();
        let tau = 800e6;
        // Hand value: π·20·(0.9e-3)²·8e8 / (1.1620833·69e9·1e-4) = 0.0050777 m
        assert_relative_eq!(s.max_extension_m(tau), 5.0777e-3, max_relative = 1e-4);
        assert_relative_eq!(
            s.max_extension_m(tau),
            s.force_at_stress_n(tau) / s.stiffness_n_per_m(),
            max_relative = 1e-12
        );
        assert_relative_eq!(s.shear_stress_pa(s.force_at_stress_n(tau)), tau, max_relative = 1e-12);
    }

    #[test]
    fn paper_eq2_equals_si_with_g_in_kgf_per_m2() {
        let s = sample();
        let k_paper = paper_eq2_stiffness_mn_per_mm(69.0e9 / STANDARD_GRAVITY, 0.1, 0.9, 20.0);
        assert_relative_eq!(k_paper, s.stiffness_n_per_m(), max_relative = 1e-12);
    }

    #[test]
    fn allowable_stress_of_builtin_wires() {
        // music wire, d = 1 mm: 0.45 · 2211 MPa
        assert_relative_eq!(WireMaterial::music_wire().allowable_shear_pa(1e-3), 0.45 * 2211e6, max_relative = 1e-12);
        // 302, d = 0.5 mm: 0.35 · 1867 / 0.5^0.146 = 0.35 · 2065.8 MPa = 723.04 MPa
        let t = WireMaterial::stainless_302().allowable_shear_pa(0.5e-3);
        assert_relative_eq!(t, 0.35 * 1867e6 / 0.5f64.powf(0.146), max_relative = 1e-12);
        assert_relative_eq!(t, 723.04e6, max_relative = 1e-4);
        assert!(WireMaterial::builtin("brass").is_err());
    }

    #[test]
    fn bad_geometry_is_rejected_with_its_name() {
        let e = ExtensionSpring::new(0.1e-3, 0.15e-3, 10.0, 69e9).unwrap_err().to_string();
        assert!(e.contains("outer diameter"), "{e}");
        let e = ExtensionSpring::new(0.1e-3, 1e-3, -1.0, 69e9).unwrap_err().to_string();
        assert!(e.contains("turns"), "{e}");
    }
}
