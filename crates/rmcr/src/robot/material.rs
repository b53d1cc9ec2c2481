//! Elastomers of the flexible segments, with the built-in table.
//!
//! The makers publish the **100 % modulus** P₁₀₀ (nominal tensile stress at 100 % strain,
//! ASTM D412), not a small-strain Young's modulus. For the built-ins without a better
//! published small-strain value, E is the incompressible neo-Hookean solid through that one
//! point: nominal stress P = (E/3)(λ − λ⁻²), so at λ = 2 P₁₀₀ = (7/12) E and
//! E = (12/7) P₁₀₀ ≈ 1.71 P₁₀₀ ([`e_from_100_percent_modulus`]). Silicones stiffen or soften
//! away from the neo-Hookean curve and vary with mixing and curing, so every value is
//! uncertain by up to 2×; docs/robot-file.md gives each source.

/// A linear-elastic material for the flexible body.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// Name (`dragon-skin-30`, …, or `inline` for a modulus given on the part).
    pub name: String,
    /// Small-strain Young's modulus in Pa.
    pub youngs_modulus: f64,
    /// Density in kg/m³.
    pub density: f64,
    /// Poisson ratio ν for the shear modulus G = E/(2(1 + ν)) of the 3D rod's torsion;
    /// `None`: 0.5 (incompressible silicone).
    pub poisson_ratio: Option<f64>,
}

/// Pa per psi.
pub const PA_PER_PSI: f64 = 6894.757;

/// The small-strain modulus E (Pa) of the incompressible neo-Hookean solid whose nominal
/// stress at 100 % strain is `p100_pa`: E = (12/7) P₁₀₀.
pub fn e_from_100_percent_modulus(p100_pa: f64) -> f64 {
    12.0 / 7.0 * p100_pa
}

/// A built-in material: name, E (Pa), density (kg/m³).
struct Builtin {
    name: &'static str,
    youngs_modulus: f64,
    density: f64,
}

/// The built-in table (docs/robot-file.md, "Built-in materials", gives each source).
///
/// - `ecoflex-00-10`, `-00-20`, `-00-50`: Smooth-On Ecoflex series technical bulletin,
///   100 % modulus 8, 8 and 12 psi, specific gravity 1.04, 1.07, 1.07; E = (12/7) P₁₀₀
///   rounded to two digits.
/// - `ecoflex-00-30`: 0.10 MPa, the 100 % modulus 10 psi (0.069 MPa; (12/7) P₁₀₀ = 0.12)
///   and published small-strain fits (0.05–0.13 MPa); specific gravity 1.07.
/// - `dragon-skin-10`, `-20`: Smooth-On Dragon Skin series technical bulletin, 100 % modulus
///   22 and 49 psi, specific gravity 1.07, 1.08; E = (12/7) P₁₀₀ rounded to two digits.
/// - `dragon-skin-30`: 1.0 MPa, the 100 % modulus 86 psi (0.59 MPa; (12/7) P₁₀₀ = 1.02) and
///   published uniaxial fits (0.6–1.2 MPa); specific gravity 1.08.
/// - `sylgard-184`: Dow SYLGARD 184 at the usual 10:1 base : curing agent, 2.0 MPa, the
///   middle of the 1.3–3.0 MPa that Johnston et al. (J. Micromech. Microeng. 24, 035017,
///   2014) measured in tension for cure temperatures 25–200 °C (the maker gives no modulus);
///   specific gravity 1.03 (Dow product information).
const BUILTINS: &[Builtin] = &[
    Builtin { name: "dragon-skin-10", youngs_modulus: 0.26e6, density: 1070.0 },
    Builtin { name: "dragon-skin-20", youngs_modulus: 0.58e6, density: 1080.0 },
    Builtin { name: "dragon-skin-30", youngs_modulus: 1.0e6, density: 1080.0 },
    Builtin { name: "ecoflex-00-10", youngs_modulus: 0.095e6, density: 1040.0 },
    Builtin { name: "ecoflex-00-20", youngs_modulus: 0.095e6, density: 1070.0 },
    Builtin { name: "ecoflex-00-30", youngs_modulus: 0.10e6, density: 1070.0 },
    Builtin { name: "ecoflex-00-50", youngs_modulus: 0.14e6, density: 1070.0 },
    Builtin { name: "sylgard-184", youngs_modulus: 2.0e6, density: 1030.0 },
];

/// Names of the built-in materials.
pub const BUILTIN_NAMES: &[&str] = &[
    "dragon-skin-10",
    "dragon-skin-20",
    "dragon-skin-30",
    "ecoflex-00-10",
    "ecoflex-00-20",
    "ecoflex-00-30",
    "ecoflex-00-50",
    "sylgard-184",
];

impl Material {
    /// Smooth-On Dragon Skin 30 platinum silicone.
    ///
    /// E = 1.0 MPa: small-strain modulus from the maker's 100 % modulus (86 psi ≈ 0.59 MPa,
    /// Smooth-On technical bulletin) and published uniaxial fits (0.6–1.2 MPa); density
    /// 1080 kg/m³ (specific gravity 1.08, Smooth-On bulletin). Uncertain by up to 2×.
    pub fn dragon_skin_30() -> Self {
        Self::builtin("dragon-skin-30").expect("dragon-skin-30 is in the built-in table")
    }

    /// Smooth-On Ecoflex 00-30 platinum silicone.
    ///
    /// E = 0.10 MPa: small-strain modulus; the maker's 100 % modulus is 10 psi ≈ 0.069 MPa
    /// (Smooth-On technical bulletin) and published fits give 0.05–0.13 MPa; density
    /// 1070 kg/m³ (specific gravity 1.07). Uncertain by up to 2×.
    pub fn ecoflex_00_30() -> Self {
        Self::builtin("ecoflex-00-30").expect("ecoflex-00-30 is in the built-in table")
    }

    /// A built-in material by name ([`BUILTIN_NAMES`]).
    pub fn builtin(name: &str) -> Option<Material> {
        BUILTINS.iter().find(|b| b.name == name).map(|b| Material {
            name: b.name.into(),
            youngs_modulus: b.youngs_modulus,
            density: b.density,
            poisson_ratio: None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_builtin_name_has_a_row_and_every_row_a_name() {
        assert_eq!(BUILTIN_NAMES.len(), BUILTINS.len());
        for (n, b) in BUILTIN_NAMES.iter().zip(BUILTINS) {
            assert_eq!(*n, b.name);
            let m = Material::builtin(n).unwrap();
            assert!(m.youngs_modulus > 1e4 && m.youngs_modulus < 1e7, "{n}");
            assert!(m.density > 1000.0 && m.density < 1100.0, "{n}");
        }
        assert!(Material::builtin("ecoflex-00-40").is_none());
    }

    /// The neo-Hookean conversion: the nominal stress (E/3)(λ − λ⁻²) at λ = 2 is P₁₀₀.
    #[test]
    fn the_100_percent_modulus_converts_through_the_neo_hookean_curve() {
        let e = e_from_100_percent_modulus(1.0);
        let lambda: f64 = 2.0;
        assert!((e / 3.0 * (lambda - lambda.powi(-2)) - 1.0).abs() < 1e-15);
    }

    /// The tabled moduli are the bulletin's 100 % moduli converted and rounded to two
    /// digits (within 3 %), for the materials whose value is that conversion.
    #[test]
    fn tabled_moduli_follow_the_bulletins() {
        for (name, p100_psi) in [
            ("ecoflex-00-10", 8.0),
            ("ecoflex-00-20", 8.0),
            ("ecoflex-00-50", 12.0),
            ("dragon-skin-10", 22.0),
            ("dragon-skin-20", 49.0),
        ] {
            let e = e_from_100_percent_modulus(p100_psi * PA_PER_PSI);
            let tabled = Material::builtin(name).unwrap().youngs_modulus;
            assert!((tabled / e - 1.0).abs() < 0.03, "{name}: {tabled} vs {e}");
        }
        // the softer grade is never the stiffer one
        let e = |n: &str| Material::builtin(n).unwrap().youngs_modulus;
        assert!(e("ecoflex-00-30") <= e("ecoflex-00-50") && e("ecoflex-00-50") < e("dragon-skin-10"));
        assert!(e("dragon-skin-10") < e("dragon-skin-20") && e("dragon-skin-20") < e("dragon-skin-30"));
        assert!(e("dragon-skin-30") < e("sylgard-184"));
    }
}
