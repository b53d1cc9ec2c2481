//! The MRM's force balance (paper §II-B, Fig. 2): the magnet housing turns about the NiTi
//! wire, pulled one way by the SMAS and the other way by the SWS, held by friction on the
//! wire, and loaded by the magnetic torque.
//!
//! The housing angle θ (from its rest position, positive in the SMAS's pulling sense) is the
//! module's state. Both springs act through tendons wrapped on the housing at the lever arm
//! r, so turning by θ shortens the SMAS by r θ and stretches the SWS by r θ. The torques about
//! the wire, positive in +θ, are
//!
//! `T_net(θ) = r F_SMAS(δ₀ − r θ) − r K_SWS (x₀ + r θ) + T_ext(θ)`,
//!
//! and friction on the wire resists up to `T_f = μ r_pin (F_SMAS + F_SWS)` (the spring pulls
//! press the housing onto the wire), μ = μ_s while stuck and μ_k while sliding. The rule is
//! rate-independent stick–slip:
//!
//! - stuck while `|T_net| ≤ μ_s r_pin N` (the paper's `F_s2 = F_s1 + f_s`, Fig. 2a);
//! - otherwise it slides in the sense of T_net until `T_net = ± μ_k r_pin N` (Fig. 2b, 2d), and
//!   sticks there; with μ_k < μ_s a slide overshoots, which is the stick–slip;
//! - end stops at θ = 0 and θ = θ_max take any torque pushing into them.
//!
//! A time step ([`MrmActuator::advance`]) is implicit in the SMAS (temperature, phase and
//! stress solved together at the end of the step, [`super::sma::coupled`]) and locates the
//! instant within the step at which static friction gives way: the SMAS is advanced stuck to
//! that instant, the housing slides (no time passes; the SMAS's phase follows the stress
//! along the slide), and the rest of the step starts again from there. Results therefore
//! converge as dt shrinks and do not jump with round-off (docs/mechanism.md §5).
//!
//! Every accepted step records the torque balance at its end
//! `T_SMAS + T_SWS + T_ext + T_friction + T_stop = 0`, with the friction and stop torques within
//! their bounds; see [`Balance`].

mod profile;
mod run;

pub use profile::CurrentProfile;
pub use run::{MrmRun, MrmSample, MrmSummary, simulate_fixed_module};

use super::sma::coupled::{bracketed_root, coupled_step};
use super::sma::rig::preload;
use super::sma::{SmaParams, SmaState};
use crate::{Error, Result};
use serde::Serialize;

/// MRM parameters (SI).
#[derive(Debug, Clone, PartialEq)]
pub struct MrmParams {
    /// The SMA spring.
    pub sma: SmaParams,
    /// SWS stiffness, N/m.
    pub sws_stiffness: f64,
    /// SWS (and SMAS) force at rest, N.
    pub preload: f64,
    /// Tendon radius on the housing, m.
    pub lever_arm: f64,
    /// Largest rotation (end stop), rad.
    pub max_rotation: f64,
    /// Radius of the NiTi wire the housing turns on, m.
    pub pin_radius: f64,
    /// Static friction coefficient, housing on wire.
    pub mu_static: f64,
    /// Sliding friction coefficient.
    pub mu_sliding: f64,
    /// Magnetic moment of the ring magnet, A·m².
    pub moment: f64,
    /// +1 if θ turns the moment counter-clockwise, −1 if clockwise (MRM-1 turns clockwise).
    pub sense: f64,
}

impl MrmParams {
    /// The paper's MRM as rmcr assumes it: the default SMAS, the SWS chosen by
    /// `rmcr design spring` on its defaults (music wire d = 0.05 mm, D0 = 0.775 mm, N = 20:
    /// K = 8.375 mN/mm) with 45 mN preload, 1.5 mm lever arm, 225° range, a 0.2 mm-radius NiTi
    /// pin, μ_s = 0.3 and μ_k = 0.2 (typical dry polymer-on-metal values; assumed), the ring
    /// paper's ring magnet (0.02145 A·m²), turning clockwise.
    pub fn paper_mrm() -> Self {
        MrmParams {
            sma: SmaParams::paper_smas(),
            sws_stiffness: 8.375,
            preload: 45e-3,
            lever_arm: 1.5e-3,
            max_rotation: 225f64.to_radians(),
            pin_radius: 0.2e-3,
            mu_static: 0.3,
            mu_sliding: 0.2,
            moment: 0.02145,
            sense: -1.0,
        }
    }

    /// Checks ranges; errors name the parameter.
    pub fn validate(&self) -> Result<()> {
        self.sma.validate()?;
        for (name, v) in [
            ("sws_stiffness", self.sws_stiffness),
            ("preload", self.preload),
            ("lever_arm", self.lever_arm),
            ("max_rotation", self.max_rotation),
            ("pin_radius", self.pin_radius),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::out_of_range(name, v, "a finite number > 0"));
            }
        }
        if !(self.mu_sliding >= 0.0 && self.mu_static >= self.mu_sliding && self.mu_static.is_finite()) {
            return Err(Error::out_of_range("mu_static", self.mu_static, "≥ mu_sliding ≥ 0"));
        }
        if self.sense.abs() != 1.0 {
            return Err(Error::out_of_range("sense", self.sense, "+1 or −1"));
        }
        Ok(())
    }
}

/// Whether the housing moved in a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Motion {
    /// Held by static friction.
    Stuck,
    /// Slid (once or more) within the step and stopped where sliding friction balanced the
    /// load; held by static friction for what was left of the step.
    Slid,
    /// Against an end stop.
    AtStop,
}

/// The torque balance of one accepted step, N·m, positive in +θ.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Balance {
    /// SMAS torque `r F_SMAS`.
    pub sma_nm: f64,
    /// SWS torque `−r F_SWS`.
    pub sws_nm: f64,
    /// External (magnetic) torque.
    pub external_nm: f64,
    /// Friction torque on the wire.
    pub friction_nm: f64,
    /// End-stop reaction.
    pub stop_nm: f64,
    /// Static friction capacity `μ_s r_pin N` at this state.
    pub static_capacity_nm: f64,
    /// Sliding friction `μ_k r_pin N` at this state.
    pub sliding_nm: f64,
}

impl Balance {
    /// Sum of all torques (zero in equilibrium).
    pub fn residual(&self) -> f64 {
        self.sma_nm + self.sws_nm + self.external_nm + self.friction_nm + self.stop_nm
    }
}

/// The result of one [`MrmActuator::advance`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MrmStep {
    /// Housing angle after the step, rad.
    pub angle_rad: f64,
    /// What the housing did.
    pub motion: Motion,
    /// The torque balance at the end of the step.
    pub balance: Balance,
    /// SMAS force, N.
    pub sma_force_n: f64,
    /// SWS force, N.
    pub sws_force_n: f64,
}

/// Most slides in one time step before [`MrmActuator::advance`] gives up (each needs the
/// SMAS to heat or cool on from μ_k to μ_s; a step of ≤ 50 ms holds a few at most).
const MAX_SLIDES_PER_STEP: usize = 1000;

/// One MRM: SMAS state and housing angle, advanced in time by a heating current.
#[derive(Debug, Clone)]
pub struct MrmActuator {
    params: MrmParams,
    sma: SmaState,
    /// SMAS extension at θ = 0, m.
    sma_rest_extension: f64,
    theta: f64,
}

impl MrmActuator {
    /// A cold module at rest: the SMAS stretched (and detwinned) by the SWS preload, θ = 0.
    pub fn new(params: MrmParams) -> Result<Self> {
        params.validate()?;
        let mut sma = SmaState::cold(&params.sma);
        let (x, d) = preload(&params.sma, &sma, params.preload);
        sma.detwinned = d;
        Ok(MrmActuator { sma_rest_extension: x, sma, theta: 0.0, params })
    }

    /// The parameters.
    pub fn params(&self) -> &MrmParams {
        &self.params
    }

    /// Housing angle from rest, rad (+ in the SMAS's pulling sense).
    pub fn angle(&self) -> f64 {
        self.theta
    }

    /// Change of the magnet's body-frame angle psi, rad (`sense · θ`).
    pub fn psi_change(&self) -> f64 {
        self.params.sense * self.theta
    }

    /// The SMAS state.
    pub fn sma_state(&self) -> &SmaState {
        &self.sma
    }

    fn sws_force(&self, theta: f64) -> f64 {
        self.params.sws_stiffness * (self.params.preload / self.params.sws_stiffness + self.params.lever_arm * theta)
    }

    /// The SMAS at the end of a step of `dt` with current `amps` if the housing ends it at θ:
    /// temperature, phase, detwinning and force solved together ([`coupled_step`]).
    fn sma_end(&self, dt: f64, amps: f64, theta: f64) -> (SmaState, f64) {
        coupled_step(&self.params.sma, &self.sma, dt, amps, self.sma_rest_extension - self.params.lever_arm * theta)
    }

    /// (SMAS torque, SWS torque, external torque, friction lever × normal force) at θ with
    /// SMAS force `fs`.
    fn torques(&self, theta: f64, fs: f64, external: &impl Fn(f64) -> f64) -> (f64, f64, f64, f64) {
        let r = self.params.lever_arm;
        let fw = self.sws_force(theta);
        let normal = fs.abs() + fw.abs();
        (r * fs, -r * fw, external(theta), self.params.pin_radius * normal)
    }

    /// Advances by `dt` seconds with heating current `current_a`; `external(θ)` is the torque
    /// on the housing (N·m, + in +θ) at angle θ, e.g. the magnetic torque. Returns the step's
    /// angle and torque balance.
    ///
    /// The SMAS's end state (temperature, phase, detwinning, force) is solved together with
    /// the housing's angle, so the stick test and a slide both see the SMAS as it is at that
    /// instant, with the stress-shifted transformation following the slide; a stick → slip
    /// transition is located within the step (to 1e-12 dt), and the step goes on from there
    /// (docs/mechanism.md §5).
    pub fn advance(&mut self, dt: f64, current_a: f64, external: impl Fn(f64) -> f64) -> Result<MrmStep> {
        if !(dt.is_finite() && dt > 0.0 && dt <= 0.05) {
            return Err(Error::out_of_range("dt (s)", dt, "0 < dt ≤ 0.05 s"));
        }
        if !(current_a.is_finite() && (0.0..=2.0).contains(&current_a)) {
            return Err(Error::out_of_range("current (A)", current_a, "0 to 2 A"));
        }
        let mu_s = self.params.mu_static;
        let mut left = dt;
        let mut slid = false;
        let (mut stop_hit, mut fs) = (false, 0.0);
        for _ in 0..MAX_SLIDES_PER_STEP {
            let (sma, f_end) = self.sma_end(left, current_a, self.theta);
            let (a, b, c, n) = self.torques(self.theta, f_end, &external);
            let net = a + b + c;
            if !net.is_finite() {
                return Err(Error::out_of_range("external torque (N·m)", c, "a finite torque"));
            }
            let at_lo = self.theta <= 0.0 && net <= 0.0;
            let at_hi = self.theta >= self.params.max_rotation && net >= 0.0;
            if at_lo || at_hi || net.abs() <= mu_s * n {
                // Held (by friction or a stop) to the end of the step.
                (self.sma, fs, stop_hit) = (sma, f_end, at_lo || at_hi);
                left = 0.0;
                break;
            }
            // Static friction gives way within the step: find when, advance the SMAS
            // (stuck) to that instant, slide there (no time passes in a slide), and go on
            // with what is left of the step.
            let sense = net.signum();
            let excess = |tau: f64| {
                let (a, b, c, n) = self.torques(self.theta, self.sma_end(tau, current_a, self.theta).1, &external);
                sense * (a + b + c) - mu_s * n
            };
            let e0 = excess(0.0);
            let t_slip = if e0 < -1e-12 * mu_s * n {
                bracketed_root(excess, 0.0, left, 1e-12 * dt)
            } else if slid {
                // Still at the static limit after a slide (μ_k = μ_s): the housing creeps with
                // the load, and ends the step where it balances it.
                left
            } else {
                0.0
            };
            self.sma = self.sma_end(t_slip, current_a, self.theta).0;
            self.theta = self.slide(0.0, current_a, sense, &external)?;
            (self.sma, fs) = self.sma_end(0.0, current_a, self.theta);
            slid = true;
            left -= t_slip;
        }
        if left > 0.0 {
            return Err(Error::NoConvergence {
                solver: "MRM step",
                residual: left,
                iterations: MAX_SLIDES_PER_STEP,
                detail: "the housing slid too many times in one time step".into(),
            });
        }
        let motion = if stop_hit {
            Motion::AtStop
        } else if slid {
            Motion::Slid
        } else {
            Motion::Stuck
        };
        let (a, b, c, n) = self.torques(self.theta, fs, &external);
        let net = a + b + c;
        let (friction, stop) = match motion {
            Motion::Stuck => (-net, 0.0),
            Motion::Slid => (-net, 0.0),
            Motion::AtStop => (0.0, -net),
        };
        let balance = Balance {
            sma_nm: a,
            sws_nm: b,
            external_nm: c,
            friction_nm: friction,
            stop_nm: stop,
            static_capacity_nm: mu_s * n,
            sliding_nm: self.params.mu_sliding * n,
        };
        Ok(MrmStep { angle_rad: self.theta, motion, balance, sma_force_n: fs, sws_force_n: self.sws_force(self.theta) })
    }

    /// Slides from θ in sense `s` to the first angle where `T_net = s μ_k r_pin N`, or to a
    /// stop, with the SMAS at each trial angle in its end-of-step state.
    fn slide(&self, dt: f64, amps: f64, s: f64, external: &impl Fn(f64) -> f64) -> Result<f64> {
        let g = |th: f64| {
            let (a, b, c, n) = self.torques(th, self.sma_end(dt, amps, th).1, external);
            s * (a + b + c) - self.params.mu_sliding * n
        };
        let (lo_stop, hi_stop) = (0.0, self.params.max_rotation);
        let step = 0.25f64.to_radians();
        let mut a = self.theta;
        for _ in 0..10_000 {
            let b = (a + s * step).clamp(lo_stop, hi_stop);
            let gb = g(b);
            if gb.is_nan() {
                return Err(Error::out_of_range("external torque (N·m)", external(b), "a finite torque"));
            }
            if gb <= 0.0 {
                // First root in [a, b].
                return Ok(bracketed_root(g, a, b, 1e-15));
            }
            if b == lo_stop || b == hi_stop {
                return Ok(b);
            }
            a = b;
        }
        Err(Error::NoConvergence {
            solver: "MRM slide",
            residual: g(a),
            iterations: 10_000,
            detail: "no stopping point found".into(),
        })
    }
}

/// Magnetic torque on the housing at angle θ for a module whose axis points at
/// `axis_deg` with body-frame angle `psi0_deg` at rest, in a uniform field `field_t` at
/// `field_deg`: `sense · m B sin(φ_B − φ_m)`, φ_m = axis + psi0 + sense·θ.
pub fn uniform_field_torque(
    p: &MrmParams,
    field_t: f64,
    field_deg: f64,
    axis_deg: f64,
    psi0_deg: f64,
) -> impl Fn(f64) -> f64 + use<> {
    let (m, sense) = (p.moment, p.sense);
    let (phi_b, base) = (field_deg.to_radians(), (axis_deg + psi0_deg).to_radians());
    move |theta: f64| sense * m * field_t * (phi_b - (base + sense * theta)).sin()
}

#[cfg(test)]
mod tests;
