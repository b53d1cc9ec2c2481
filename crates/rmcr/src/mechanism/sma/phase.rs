//! Phase transformation and detwinning of the SMAS.
//!
//! **Kinetics** (Liang & Rogers, J. Intell. Mater. Syst. Struct. 1, 1990, cosine law) with the
//! transformation temperatures shifted by the equivalent tensile stress σ = √3 τ through the
//! Clausius–Clapeyron coefficients (Brinson 1993):
//!
//! - major heating curve, `As + σ/C_A ≤ T ≤ Af + σ/C_A`:
//!   `ξ_heat = 1/2 · [cos(π (T − As − σ/C_A)/(Af − As)) + 1]` (1 below, 0 above);
//! - major cooling curve, `Mf + σ/C_M ≤ T ≤ Ms + σ/C_M`:
//!   `ξ_cool = 1/2 · [1 + cos(π (T − Mf − σ/C_M)/(Ms − Mf))]` (1 below, 0 above).
//!
//! The history is a play between the two curves: `ξ ← min(max(ξ, ξ_cool(T)), ξ_heat(T))`. On a
//! full heating or cooling this is exactly the Liang–Rogers loop; after a partial heating the
//! fraction stays put until the other curve is reached (flat inner loops, where Liang–Rogers
//! rescales the curve by ξ₀). The rule has no jumps, so the latent heat stays bounded, and it
//! needs no memory beyond ξ.
//!
//! **Detwinning** (Brinson's split ξ = ξ_S + ξ_T): only detwinned martensite carries strain.
//! Its extension δ_t grows, rate-independently, while the spring force exceeds the critical
//! force `F_cr = F_s + (F_f − F_s) · δ_t / (ξ δ_L)` (the critical stresses τ_s, τ_f times
//! πd³/(8Dm); δ_L = γ_L πNDm²/d is the fully detwinned extension), and shrinks in proportion to
//! ξ on reverse transformation. This is what the paper calls the SMAS's plastic deformation in
//! the soft state: a larger preload stores a larger recoverable extension (Fig. 6b).

use super::{SmaParams, SmaState};
use std::f64::consts::PI;

/// Austenite transformation progress `f_A(T) ∈ [1, 0]` (1 below As, 0 above Af) at shear
/// stress `tau`.
pub fn heating_curve(p: &SmaParams, t_c: f64, tau: f64) -> f64 {
    let shift = 3f64.sqrt() * tau / p.c_a;
    let (a, b) = (p.as_c + shift, p.af_c + shift);
    if t_c <= a {
        1.0
    } else if t_c >= b {
        0.0
    } else {
        0.5 * ((PI * (t_c - a) / (b - a)).cos() + 1.0)
    }
}

/// Martensite transformation progress `f_M(T) ∈ [0, 1]` (0 above Ms, 1 below Mf) at shear
/// stress `tau`.
pub fn cooling_curve(p: &SmaParams, t_c: f64, tau: f64) -> f64 {
    let shift = 3f64.sqrt() * tau / p.c_m;
    let (f, s) = (p.mf_c + shift, p.ms_c + shift);
    if t_c >= s {
        0.0
    } else if t_c <= f {
        1.0
    } else {
        0.5 * (1.0 + (PI * (t_c - f) / (s - f)).cos())
    }
}

/// The martensite fraction reached from state `s` when the temperature moves to `t_new` at
/// shear stress `tau`: `ξ = min(max(ξ_old, ξ_cool(T)), ξ_heat(T))`, where `ξ_cool = f_M` is the
/// major cooling curve and `ξ_heat = f_A` the major heating curve. Non-increasing in `t_new`.
pub fn fraction_after(p: &SmaParams, s: &SmaState, t_new: f64, tau: f64) -> f64 {
    s.xi.max(cooling_curve(p, t_new, tau)).min(heating_curve(p, t_new, tau)).clamp(0.0, 1.0)
}

/// Fully detwinned extension at fraction ξ, m.
pub fn detwin_capacity(p: &SmaParams, xi: f64) -> f64 {
    xi * p.gamma_l * p.extension_per_strain()
}

/// The SMAS force at extension `extension` (from its memorised length) and the detwinned
/// extension after return mapping: if the elastic trial force exceeds the critical
/// detwinning force, δ_t grows until they are equal (or detwinning is complete). Does not
/// modify the state; the caller commits the returned δ_t.
pub fn spring_force(p: &SmaParams, s: &SmaState, extension: f64) -> (f64, f64) {
    let k = p.stiffness(s.xi);
    let mut dt = s.detwinned;
    let cap = detwin_capacity(p, s.xi);
    if cap > 1e-15 && dt < cap {
        let fs = p.tau_s * p.force_per_stress();
        let ff = p.tau_f * p.force_per_stress();
        let b = (ff - fs) / cap;
        let f_cr = fs + b * dt;
        if k * (extension - dt) > f_cr {
            dt = ((k * extension - fs) / (k + b)).clamp(dt, cap);
        }
    }
    (k * (extension - dt), dt)
}
