//! Lumped thermal model of the SMAS wire.
//!
//! `(m c + C_att) dT/dt = I² R(ξ) − h(ΔT) A (T − T∞) + m L dξ/dt`
//!
//! with m the wire mass, c its specific heat, C_att the heat capacity of what is glued to the
//! wire, R(ξ) the phase-dependent resistance, A = π d ℓ the wire surface, L the latent heat
//! (released when martensite forms, dξ > 0; absorbed when it reverts), and natural convection
//! `h = h50 (|ΔT| / 50 K)^n`. The step is backward Euler in T, with ξ evaluated at the new
//! temperature, so the latent heat is exactly the enthalpy of the fraction transformed.

use super::{SmaParams, SmaState, StepReport};

/// Convection coefficient at temperature `t_c`, W/(m²·K).
pub fn convection_h(p: &SmaParams, t_c: f64) -> f64 {
    let dt = (t_c - p.ambient_c).abs().max(1e-6);
    p.convection_h50 * (dt / 50.0).powf(p.convection_exponent)
}

/// Convective loss at temperature `t_c`, W.
pub fn convection_w(p: &SmaParams, t_c: f64) -> f64 {
    convection_h(p, t_c) * p.surface() * (t_c - p.ambient_c)
}

/// Total heat capacity, J/K.
pub fn heat_capacity(p: &SmaParams) -> f64 {
    p.mass() * p.specific_heat + p.attached_heat_capacity
}

/// Steady temperature at `current_a` with a fixed phase `xi` (no transformation), °C: solves
/// `I² R(ξ) = h(ΔT) A ΔT`.
pub fn steady_temperature_c(p: &SmaParams, current_a: f64, xi: f64) -> f64 {
    let q = current_a * current_a * p.resistance(xi);
    // h50 (ΔT/50)^n A ΔT = q  →  ΔT = (q 50^n / (h50 A))^(1/(1+n))
    let n = p.convection_exponent;
    p.ambient_c + (q * 50f64.powf(n) / (p.convection_h50 * p.surface())).powf(1.0 / (1.0 + n))
}

/// One backward-Euler step: returns (new temperature °C, new ξ, heat flows). `xi_at(T)` gives
/// the martensite fraction the phase law reaches at temperature T from the old state; it must
/// be non-increasing in T (it is for the Liang–Rogers law).
pub fn implicit_step(
    p: &SmaParams,
    s: &SmaState,
    dt: f64,
    current_a: f64,
    xi_at: impl Fn(f64) -> f64,
) -> (f64, f64, StepReport) {
    let c = heat_capacity(p);
    let joule = current_a * current_a * p.resistance(s.xi);
    let ml = p.mass() * p.latent_heat;
    let residual = |t: f64| c * (t - s.temperature_c) - dt * (joule - convection_w(p, t)) - ml * (xi_at(t) - s.xi);
    let mut lo = s.temperature_c.min(p.ambient_c) - 1.0;
    let mut hi = s.temperature_c.max(p.ambient_c) + dt * joule / c + ml / c + 1.0;
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if residual(mid) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
        if hi - lo < 1e-10 {
            break;
        }
    }
    let t = 0.5 * (lo + hi);
    let xi = xi_at(t);
    let report = StepReport { joule_w: joule, convection_w: convection_w(p, t), latent_w: ml * (xi - s.xi) / dt };
    (t, xi, report)
}
