//! Driving one MRM, clamped in a uniform field, through a current profile (`rmcr mrm
//! simulate`): the time series of the magnet angle and the figures a designer wants (angle
//! reached, time to reach it, time to return).

use super::{CurrentProfile, Motion, MrmActuator, MrmParams, uniform_field_torque};
use crate::{Error, Result};
use serde::Serialize;

/// One recorded instant (every 50 ms).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MrmSample {
    /// Time, s.
    pub time_s: f64,
    /// Current, mA.
    pub current_ma: f64,
    /// SMAS temperature, °C.
    pub temperature_c: f64,
    /// SMAS martensite fraction.
    pub martensite_fraction: f64,
    /// SMAS force, mN.
    pub sma_force_mn: f64,
    /// SWS force, mN.
    pub sws_force_mn: f64,
    /// Housing angle from rest, degrees.
    pub angle_deg: f64,
    /// Body-frame magnetisation angle psi, degrees.
    pub psi_deg: f64,
    /// Magnetic torque on the housing (+ in the SMAS sense), mN·mm.
    pub magnetic_torque_mn_mm: f64,
    /// What the housing did in the step ending here.
    pub motion: Motion,
}

/// Summary of a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MrmSummary {
    /// Largest housing angle, degrees.
    pub max_angle_deg: f64,
    /// Time from the first heating to 90 % of the largest angle, s.
    pub time_to_90pct_s: Option<f64>,
    /// Time from the end of the last heating until the angle is back within 10 % of the
    /// largest angle from rest, s.
    pub return_time_s: Option<f64>,
    /// Angle at the end, degrees.
    pub final_angle_deg: f64,
    /// Number of slides (stick–slip events).
    pub slips: usize,
    /// Accepted steps.
    pub steps: usize,
    /// Largest |torque balance residual| over all steps, N·m.
    pub max_balance_residual_nm: f64,
}

/// A run: summary and time series.
#[derive(Debug, Clone, Serialize)]
pub struct MrmRun {
    /// Field magnitude, mT.
    pub field_mt: f64,
    /// Field direction, degrees.
    pub field_deg: f64,
    /// Summary.
    pub summary: MrmSummary,
    /// Time series.
    pub samples: Vec<MrmSample>,
}

/// Simulates a module whose axis points at `axis_deg`, psi = `psi0_deg` at rest, held fixed in
/// a uniform field (`field_t`, `field_deg`), through `profile` with time step `dt`.
pub fn simulate_fixed_module(
    params: MrmParams,
    profile: &CurrentProfile,
    field_t: f64,
    field_deg: f64,
    axis_deg: f64,
    psi0_deg: f64,
    dt: f64,
) -> Result<MrmRun> {
    if !(field_t.is_finite() && field_deg.is_finite()) {
        return Err(Error::out_of_range("field", field_t, "a finite field"));
    }
    let torque = uniform_field_torque(&params, field_t, field_deg, axis_deg, psi0_deg);
    let sense = params.sense;
    let mut m = MrmActuator::new(params)?;
    let n = (profile.duration() / dt).round() as usize;
    let every = ((0.05 / dt).round() as usize).max(1);
    let (mut samples, mut slips, mut max_res, mut max_angle) = (vec![], 0, 0.0f64, 0.0f64);
    let mut angles = Vec::with_capacity(n);
    for i in 1..=n {
        let t = i as f64 * dt;
        let current = profile.current_at(t - 0.5 * dt);
        let s = m.advance(dt, current, &torque)?;
        slips += usize::from(s.motion == Motion::Slid);
        max_res = max_res.max(s.balance.residual().abs());
        max_angle = max_angle.max(s.angle_rad);
        angles.push((t, s.angle_rad));
        if i % every == 0 || i == n {
            let st = m.sma_state();
            samples.push(MrmSample {
                time_s: t,
                current_ma: current * 1e3,
                temperature_c: st.temperature_c,
                martensite_fraction: st.xi,
                sma_force_mn: s.sma_force_n * 1e3,
                sws_force_mn: s.sws_force_n * 1e3,
                angle_deg: s.angle_rad.to_degrees(),
                psi_deg: psi0_deg + sense * s.angle_rad.to_degrees(),
                magnetic_torque_mn_mm: s.balance.external_nm * 1e6,
                motion: s.motion,
            });
        }
    }
    let first_on = profile.segments.iter().scan(0.0, |t, s| {
        let start = *t;
        *t += s.1;
        Some((start, *t, s.0))
    });
    let on: Vec<(f64, f64, f64)> = first_on.filter(|s| s.2 > 0.0).collect();
    let time_to_90pct_s = on.first().and_then(|(start, _, _)| {
        angles.iter().find(|(_, a)| max_angle > 0.0 && *a >= 0.9 * max_angle).map(|(t, _)| t - start)
    });
    let return_time_s = on.last().and_then(|(_, end, _)| {
        angles
            .iter()
            .filter(|(t, _)| t > end)
            .find(|(_, a)| max_angle > 0.0 && *a <= 0.1 * max_angle)
            .map(|(t, _)| t - end)
    });
    let summary = MrmSummary {
        max_angle_deg: max_angle.to_degrees(),
        time_to_90pct_s,
        return_time_s,
        final_angle_deg: m.angle().to_degrees(),
        slips,
        steps: n,
        max_balance_residual_nm: max_res,
    };
    Ok(MrmRun { field_mt: field_t * 1e3, field_deg, summary, samples })
}
