//! The shape-memory-alloy spring (SMAS) that turns the MRM's magnet (paper §II-A, §IV-A,
//! Figs. 6–7): a NiTi wire coiled into a tension spring, heated by a current through it.
//!
//! The model has three parts, each in its own file:
//!
//! - [`thermal`]: one lumped temperature for the wire, with Joule heating through a
//!   phase-dependent resistance, natural convection to the ambient, and the latent heat of the
//!   martensite ↔ austenite transformation;
//! - [`phase`]: the martensite fraction ξ by the Liang–Rogers cosine law with stress-shifted
//!   transformation temperatures (hysteresis between heating and cooling), and Brinson's split
//!   into a detwinned part that carries the recoverable strain;
//! - [`rig`]: the paper's test set-up (the SMAS in series with a soft tension spring on a
//!   mechanical tester, preloaded, then heated and cooled) and the quantities of Figs. 6–7.
//!
//! Spring kinematics: an extension δ of a helical spring of N turns, mean diameter Dm and wire
//! diameter d shears the wire surface by `γ = d δ / (π N Dm²)`, and an axial force F gives
//! `τ = 8 F Dm / (π d³)`, so that `τ = G γ` reproduces eq. (2). The SMA constitutive law in
//! shear is `τ = G(ξ) (γ − γ_t)` with `G(ξ) = G_A + ξ (G_M − G_A)` and γ_t the detwinned
//! (pseudo-plastic, recoverable) strain.

pub mod coupled;
pub mod phase;
pub mod rig;
pub mod thermal;

pub use rig::{RigProtocol, RigResponse, RigSample, SweepRow};

use crate::{Error, Result};
use std::f64::consts::PI;

/// NiTi material and SMAS geometry. Defaults: see [`SmaParams::paper_smas`].
#[derive(Debug, Clone, PartialEq)]
pub struct SmaParams {
    /// Wire diameter, m.
    pub wire_diameter: f64,
    /// Mean coil diameter, m.
    pub mean_diameter: f64,
    /// Active turns.
    pub turns: f64,
    /// Density, kg/m³.
    pub density: f64,
    /// Specific heat, J/(kg·K).
    pub specific_heat: f64,
    /// Heat capacity attached to the wire (leads, adhesive, silicone at the joints), J/K.
    pub attached_heat_capacity: f64,
    /// Latent heat of transformation, J/kg.
    pub latent_heat: f64,
    /// Resistivity of martensite, Ω·m.
    pub resistivity_m: f64,
    /// Resistivity of austenite, Ω·m.
    pub resistivity_a: f64,
    /// Convection coefficient at a 50 K temperature rise, W/(m²·K).
    pub convection_h50: f64,
    /// Exponent of natural convection, `h = h50 (ΔT/50 K)^n` (laminar: 1/4).
    pub convection_exponent: f64,
    /// Ambient temperature, °C.
    pub ambient_c: f64,
    /// Stress-free martensite finish temperature, °C.
    pub mf_c: f64,
    /// Martensite start, °C.
    pub ms_c: f64,
    /// Austenite start, °C.
    pub as_c: f64,
    /// Austenite finish, °C.
    pub af_c: f64,
    /// Stress influence coefficient of the martensite transformation, Pa/K (tension).
    pub c_m: f64,
    /// Stress influence coefficient of the austenite transformation, Pa/K (tension).
    pub c_a: f64,
    /// Shear modulus of austenite, Pa.
    pub g_a: f64,
    /// Shear modulus of martensite, Pa.
    pub g_m: f64,
    /// Largest recoverable shear strain (fully detwinned martensite).
    pub gamma_l: f64,
    /// Shear stress at which detwinning starts, Pa.
    pub tau_s: f64,
    /// Shear stress at which detwinning is complete, Pa.
    pub tau_f: f64,
}

impl SmaParams {
    /// A NiTi spring like the paper's SMAS. Material data: density, specific heat, latent
    /// heat and resistivities from Dynalloy's *Technical Characteristics of Flexinol Actuator
    /// Wires* (6450 kg/m³, 0.2 cal/(g·°C), 5.78 cal/g, 76 / 82 μΩ·cm); elastic moduli, maximum
    /// recoverable strain, stress influence coefficient and critical detwinning stresses from
    /// Brinson (J. Intell. Mater. Syst. Struct. 4, 1993: E_A = 67 GPa, E_M = 26.3 GPa,
    /// ε_L = 0.067, C_M = 8 MPa/°C, σ_s = 100 MPa, σ_f = 170 MPa; C_A is set equal to C_M, so the
    /// heating and cooling windows never cross at high stress), turned into
    /// shear with ν = 0.33 and von Mises equivalence (γ_L = √3 ε_L, τ = σ/√3). Calibrated (not
    /// sourced, see docs/mechanism.md): the transformation temperatures, the spring geometry,
    /// the convection coefficient and the attached heat capacity, so that the test rig shows
    /// the trends of the paper's Figs. 6–7.
    pub fn paper_smas() -> Self {
        let nu = 0.33;
        SmaParams {
            wire_diameter: 0.10e-3,
            mean_diameter: 0.70e-3,
            turns: 8.0,
            density: 6450.0,
            specific_heat: 837.0,
            attached_heat_capacity: 0.5e-3,
            latent_heat: 24.2e3,
            resistivity_m: 76e-8,
            resistivity_a: 82e-8,
            convection_h50: 100.0,
            convection_exponent: 0.25,
            ambient_c: 25.0,
            mf_c: 20.0,
            ms_c: 30.0,
            as_c: 33.0,
            af_c: 46.0,
            c_m: 8.0e6,
            c_a: 8.0e6,
            g_a: 67e9 / (2.0 * (1.0 + nu)),
            g_m: 26.3e9 / (2.0 * (1.0 + nu)),
            gamma_l: 3f64.sqrt() * 0.067,
            tau_s: 100e6 / 3f64.sqrt(),
            tau_f: 170e6 / 3f64.sqrt(),
        }
    }

    /// Checks that every parameter is in range; errors name it.
    pub fn validate(&self) -> Result<()> {
        let pos = [
            ("wire diameter (m)", self.wire_diameter),
            ("turns", self.turns),
            ("density", self.density),
            ("specific heat", self.specific_heat),
            ("resistivity (martensite)", self.resistivity_m),
            ("resistivity (austenite)", self.resistivity_a),
            ("convection coefficient", self.convection_h50),
            ("C_M", self.c_m),
            ("C_A", self.c_a),
            ("G_A", self.g_a),
            ("G_M", self.g_m),
            ("gamma_L", self.gamma_l),
            ("tau_s", self.tau_s),
        ];
        for (name, v) in pos {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::out_of_range(name, v, "a finite number > 0"));
            }
        }
        if !(self.mean_diameter > self.wire_diameter) {
            return Err(Error::out_of_range(
                "mean coil diameter (m)",
                self.mean_diameter,
                "more than the wire diameter",
            ));
        }
        if !(self.mf_c < self.ms_c && self.as_c < self.af_c) {
            return Err(Error::Invalid { message: "transformation temperatures need Mf < Ms and As < Af".into() });
        }
        if !(self.tau_f > self.tau_s) {
            return Err(Error::out_of_range("tau_f", self.tau_f, "more than tau_s"));
        }
        Ok(())
    }

    /// Wire length `π Dm N`, m.
    pub fn wire_length(&self) -> f64 {
        PI * self.mean_diameter * self.turns
    }

    /// Wire cross-section, m².
    pub fn wire_area(&self) -> f64 {
        PI * self.wire_diameter.powi(2) / 4.0
    }

    /// Wire mass, kg.
    pub fn mass(&self) -> f64 {
        self.density * self.wire_area() * self.wire_length()
    }

    /// Convective surface `π d ℓ`, m².
    pub fn surface(&self) -> f64 {
        PI * self.wire_diameter * self.wire_length()
    }

    /// Electrical resistance with martensite fraction ξ, Ω (rule of mixtures).
    pub fn resistance(&self, xi: f64) -> f64 {
        (xi * self.resistivity_m + (1.0 - xi) * self.resistivity_a) * self.wire_length() / self.wire_area()
    }

    /// Axial force per unit surface shear stress, `π d³ / (8 Dm)`, N/Pa.
    pub fn force_per_stress(&self) -> f64 {
        PI * self.wire_diameter.powi(3) / (8.0 * self.mean_diameter)
    }

    /// Extension per unit surface shear strain, `π N Dm² / d`, m.
    pub fn extension_per_strain(&self) -> f64 {
        PI * self.turns * self.mean_diameter.powi(2) / self.wire_diameter
    }

    /// Spring stiffness at martensite fraction ξ (eq. 2 with G(ξ)), N/m.
    pub fn stiffness(&self, xi: f64) -> f64 {
        let g = self.g_a + xi * (self.g_m - self.g_a);
        g * self.force_per_stress() / self.extension_per_strain()
    }
}

/// The SMAS's state: temperature, martensite fraction and detwinned extension.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmaState {
    /// Wire temperature, °C.
    pub temperature_c: f64,
    /// Martensite fraction ξ ∈ [0, 1].
    pub xi: f64,
    /// Extension carried by detwinned martensite, m (≤ ξ · γ_L · π N Dm²/d).
    pub detwinned: f64,
}

impl SmaState {
    /// Cold, fully twinned martensite at the ambient temperature, at its memorised length.
    pub fn cold(p: &SmaParams) -> Self {
        SmaState { temperature_c: p.ambient_c, xi: 1.0, detwinned: 0.0 }
    }
}

/// Outcome of one time step of the SMAS.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// Joule power, W.
    pub joule_w: f64,
    /// Convective loss, W.
    pub convection_w: f64,
    /// Latent heat released (> 0, forward transformation) per second, W.
    pub latent_w: f64,
}

/// Advances temperature and martensite fraction by `dt` with current `current_a`, with the
/// wire carrying `force_n` (which shifts the transformation temperatures). The mechanical
/// state (detwinned extension) is scaled on reverse transformation; the caller then resolves
/// the force balance with [`phase::spring_force`].
pub fn thermal_phase_step(p: &SmaParams, s: &mut SmaState, dt: f64, current_a: f64, force_n: f64) -> StepReport {
    let tau = force_n.max(0.0) / p.force_per_stress();
    let before = *s;
    let r = thermal::implicit_step(p, &before, dt, current_a, |t| phase::fraction_after(p, &before, t, tau));
    s.temperature_c = r.0;
    let xi_new = r.1;
    if xi_new < before.xi && before.xi > 0.0 {
        s.detwinned *= xi_new / before.xi;
    }
    s.xi = xi_new;
    r.2
}

#[cfg(test)]
mod tests;
