//! Elastomers of the flexible segments, with the built-in table.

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

/// Names of the built-in materials.
pub const BUILTIN_NAMES: &[&str] = &["dragon-skin-30", "ecoflex-00-30"];

impl Material {
    /// Smooth-On Dragon Skin 30 platinum silicone.
    ///
    /// E = 1.0 MPa: small-strain modulus from the maker's 100 % modulus (86 psi ≈ 0.59 MPa,
    /// Smooth-On technical bulletin) and published uniaxial fits (0.6–1.2 MPa); density
    /// 1080 kg/m³ (specific gravity 1.08, Smooth-On bulletin). Uncertain by up to 2×.
    pub fn dragon_skin_30() -> Self {
        Material { name: "dragon-skin-30".into(), youngs_modulus: 1.0e6, density: 1080.0, poisson_ratio: None }
    }

    /// Smooth-On Ecoflex 00-30 platinum silicone.
    ///
    /// E = 0.10 MPa: small-strain modulus; the maker's 100 % modulus is 10 psi ≈ 0.069 MPa
    /// (Smooth-On technical bulletin) and published fits give 0.05–0.13 MPa; density
    /// 1070 kg/m³ (specific gravity 1.07). Uncertain by up to 2×.
    pub fn ecoflex_00_30() -> Self {
        Material { name: "ecoflex-00-30".into(), youngs_modulus: 0.10e6, density: 1070.0, poisson_ratio: None }
    }

    /// A built-in material by name.
    pub fn builtin(name: &str) -> Option<Material> {
        match name {
            "dragon-skin-30" => Some(Self::dragon_skin_30()),
            "ecoflex-00-30" => Some(Self::ecoflex_00_30()),
            _ => None,
        }
    }
}
