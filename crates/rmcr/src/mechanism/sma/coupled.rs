//! One time step of the SMAS held at a given extension, with temperature, phase and stress
//! consistent at the end of the step (backward Euler in all three).
//!
//! The transformation temperatures move with the stress (Clausius–Clapeyron, [`super::phase`]),
//! the stress with the phase (`G(ξ)`, eq. 2) and the phase with the temperature, which the
//! latent heat ties back to the phase ([`super::thermal`]). In the MRM these form an algebraic
//! loop with a gain above one: on the heating curve a drop dξ stiffens the spring
//! (`∂F/∂ξ = F (G_M − G_A)/G(ξ)`, about −60 mN at ξ = 0.5, F = 70 mN), which raises the
//! transformation temperatures by `√3 dτ / C_A` (0.39 K per mN for the default SMAS), which
//! raises `ξ_heat` by about 0.12 per K: a loop gain near −2.8. Lagging the stress by one step
//! (as [`super::thermal_phase_step`] does, with the force of the previous step) is then not a
//! small error that vanishes with dt: after a housing slide the phase jumps a finite amount
//! in the next step, whatever dt is, and whether that jump starts another slide is a
//! threshold decision that solver noise flips (docs/mechanism.md §5). Solving the three
//! together removes the lag.
//!
//! With the extension x held, for a trial temperature T the phase is the root of
//! `ξ = play(ξ_old; T, τ(ξ))`, `τ(ξ) = F(ξ, x)/(π d³/(8 Dm))`, with `F` from the spring law
//! with detwinning ([`super::phase::spring_force`]; the detwinned extension scaled by
//! `ξ/ξ_old` on reverse transformation). The right side is non-increasing in ξ (a softer,
//! more martensitic spring carries less stress, which lowers the transformation temperatures),
//! so the root is unique. The temperature is then the root of the backward-Euler energy
//! balance of [`super::thermal`] with that ξ(T), which is increasing in T.

use super::phase::{fraction_after, spring_force};
use super::thermal::{convection_w, heat_capacity};
use super::{SmaParams, SmaState};

/// Root of `f` in the bracket `[a, b]` (`f(a)`, `f(b)` of opposite signs or zero) to a
/// bracket width `tol`: regula falsi with the Illinois modification, and a bisection step
/// whenever three steps have not halved the bracket. Returns the midpoint of the final
/// bracket (or an exact zero).
pub(crate) fn bracketed_root(f: impl Fn(f64) -> f64, a: f64, b: f64, tol: f64) -> f64 {
    let (mut a, mut b) = (a, b);
    let (mut fa, mut fb) = (f(a), f(b));
    if fa == 0.0 {
        return a;
    }
    if fb == 0.0 {
        return b;
    }
    let (mut side, mut width) = (0i8, (b - a).abs());
    for k in 0..400 {
        if (b - a).abs() <= tol {
            break;
        }
        let secant = (a * fb - b * fa) / (fb - fa);
        let lo_hi = (a.min(b), a.max(b));
        let x = if k % 3 == 2 && (b - a).abs() > 0.5 * width || !(secant > lo_hi.0 && secant < lo_hi.1) {
            0.5 * (a + b)
        } else {
            secant
        };
        if k % 3 == 2 {
            width = (b - a).abs();
        }
        let fx = f(x);
        if fx == 0.0 {
            return x;
        }
        if (fx > 0.0) == (fb > 0.0) {
            (b, fb) = (x, fx);
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        } else {
            (a, fa) = (x, fx);
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        }
    }
    0.5 * (a + b)
}

/// The SMAS at the end of a step of `dt` seconds with current `current_a`, from the committed
/// state `s`, if its extension is `extension` (m) at the end: the new state (temperature,
/// phase and detwinned extension consistent with the force) and the force, N.
pub fn coupled_step(p: &SmaParams, s: &SmaState, dt: f64, current_a: f64, extension: f64) -> (SmaState, f64) {
    let c = heat_capacity(p);
    let joule = current_a * current_a * p.resistance(s.xi);
    let ml = p.mass() * p.latent_heat;
    let fps = p.force_per_stress();
    // Force and detwinned extension at phase ξ and temperature t.
    let force = |t: f64, xi: f64| {
        let d0 = if xi < s.xi && s.xi > 0.0 { s.detwinned * xi / s.xi } else { s.detwinned };
        spring_force(p, &SmaState { temperature_c: t, xi, detwinned: d0 }, extension)
    };
    let phase = |t: f64| {
        let h = |xi: f64| fraction_after(p, s, t, force(t, xi).0.max(0.0) / fps) - xi;
        // h falls as ξ rises; ξ_old is the root whenever the play rule holds the phase.
        match h(s.xi) {
            0.0 => s.xi,
            v if v < 0.0 => bracketed_root(h, 0.0, s.xi, 1e-15),
            _ => bracketed_root(h, s.xi, 1.0, 1e-15),
        }
    };
    let residual = |t: f64| c * (t - s.temperature_c) - dt * (joule - convection_w(p, t)) - ml * (phase(t) - s.xi);
    let mut lo = s.temperature_c.min(p.ambient_c) - 1.0;
    let mut hi = s.temperature_c.max(p.ambient_c) + dt * joule / c + ml / c + 1.0;
    // The residual grows with t; widen the bracket should the estimate above miss.
    for _ in 0..60 {
        match (residual(lo) <= 0.0, residual(hi) >= 0.0) {
            (true, true) => break,
            (false, _) => lo -= hi - lo,
            (_, false) => hi += hi - lo,
        }
    }
    let t = bracketed_root(residual, lo, hi, 1e-12);
    let xi = phase(t);
    let (f, d) = force(t, xi);
    (SmaState { temperature_c: t, xi, detwinned: d }, f)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mechanism::sma::rig::preload;

    #[test]
    fn the_root_finder_meets_its_tolerance_on_smooth_and_kinked_functions() {
        let r = bracketed_root(|x| x * x - 2.0, 0.0, 2.0, 1e-14);
        assert!((r - 2f64.sqrt()).abs() < 1e-14);
        let r = bracketed_root(|x: f64| (x - 0.3).max(0.0) * 1e6 + (x - 0.3).min(0.0), 0.0, 1.0, 1e-15);
        assert!((r - 0.3).abs() < 1e-14, "{r}");
        assert_eq!(bracketed_root(|x| x, 0.0, 1.0, 1e-9), 0.0);
    }

    /// The end state is an exact backward-Euler step: the energy balance, the phase law at the
    /// end stress and the spring law all hold together.
    #[test]
    fn temperature_phase_and_stress_are_consistent_at_the_end_of_the_step() {
        let p = SmaParams::paper_smas();
        let mut s = SmaState::cold(&p);
        let (x, d) = preload(&p, &s, 45e-3);
        s.detwinned = d;
        let mut hot = 0;
        for _ in 0..1200 {
            let (n, f) = coupled_step(&p, &s, 5e-3, 0.13, x);
            let tau = f.max(0.0) / p.force_per_stress();
            assert!((fraction_after(&p, &s, n.temperature_c, tau) - n.xi).abs() < 1e-12, "{n:?}");
            let d0 = if n.xi < s.xi { s.detwinned * n.xi / s.xi } else { s.detwinned };
            let (f2, _) = spring_force(&p, &SmaState { detwinned: d0, ..n }, x);
            assert!((f2 - f).abs() < 1e-15);
            let energy = heat_capacity(&p) * (n.temperature_c - s.temperature_c)
                - 5e-3 * (0.13f64.powi(2) * p.resistance(s.xi) - convection_w(&p, n.temperature_c))
                - p.mass() * p.latent_heat * (n.xi - s.xi);
            assert!(energy.abs() < 1e-12 * heat_capacity(&p), "{energy}");
            hot += usize::from(n.xi < 0.9);
            s = n;
        }
        assert!(hot > 0 && s.temperature_c > 60.0, "it transforms: {s:?}");
    }
}
