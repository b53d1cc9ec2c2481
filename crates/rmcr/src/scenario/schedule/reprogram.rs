//! Reprogram steps as heat steps: for a prescribed psi, the heating (or cooling) time that
//! the heat step's own model — the MRM mechanism coupled to the robot, `scenario::heat` —
//! says delivers it, and the hold current that keeps it (docs/inverse.md, "Actuation
//! schedule").
//!
//! For a step turning a module from ψ to ψ\* (rest ψ_r, the robot file's psi; the default
//! MRM of heat steps turns clockwise, s = −1, housing angle θ = s (ψ − ψ_r) ≥ 0):
//!
//! - θ\* > θ: heat at the schedule's heating current; θ\* < θ: cool (0 mA);
//! - the step is run by the heat-step model from the state the schedule's converted steps so
//!   far reach, until the first MRM time step whose psi reaches ψ\* (psi(t) is monotone
//!   while heating and while cooling: the housing never turns back, docs/mechanism.md §6),
//!   so this is the root of psi(t) − ψ\* on the model's time grid; of the time steps either
//!   side of the root the one with psi nearer ψ\* is taken (the housing moves in
//!   stick–slip slides, so psi is a staircase in t and is met to within a slide);
//! - cooling back to rest stops where the SMAS is fully martensitic again (friction holds
//!   the housing a few degrees short of rest; nothing moves after that);
//! - ψ\* beyond the module's reach (on the far side of rest, farther than heating for
//!   [`SEARCH_S`] takes it, or nearer rest than cooling brings it) is refused, naming the
//!   step, the reach and the target.
//!
//! After a heating the schedule plays the **hold current** I_h that keeps the SMAS at the
//! temperature it reached with the phase it has: I_h² R(ξ) = h(ΔT) A ΔT (docs/mechanism.md
//! §4), so neither phase curve is crossed and psi holds while the scenario's other steps
//! (which take no time in the model) are played.

use crate::mechanism::sma::{SmaParams, thermal};
use crate::models::{FrameDetail, ModelKind};
use crate::scenario::heat::HeatPoint;
use crate::scenario::simulate::{self, stream_until};
use crate::scenario::{Action, Scenario, Step};
use crate::{Error, Result};
use serde::Serialize;

/// Longest heating or cooling one reprogram step may take, s: far beyond the SMAS's
/// thermal settling (a few seconds), so a target not met by then is out of reach.
pub const SEARCH_S: f64 = 30.0;

/// How one reprogram step was scheduled.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReprogramHeat {
    /// Step name.
    pub step: String,
    /// Module.
    pub module: String,
    /// psi before the step, deg.
    pub from_deg: f64,
    /// The prescribed psi, deg.
    pub target_deg: f64,
    /// The psi the heat step delivers, deg.
    pub reached_deg: f64,
    /// Current during the step, mA (0: cooling).
    pub current_ma: f64,
    /// Length of the step, s (0: the module is already there).
    pub duration_s: f64,
    /// Current held after the step, mA (0 after a cooling).
    pub hold_ma: f64,
    /// SMAS temperature at the end of the step, °C.
    pub temperature_c: f64,
}

/// A scenario whose reprogram steps are heat steps.
#[derive(Debug, Clone)]
pub(super) struct Converted {
    pub scenario: Scenario,
    pub reprograms: Vec<ReprogramHeat>,
}

/// The hold current of the SMAS at temperature `t_c` with martensite fraction `xi`, A:
/// Joule heating equal to the convective loss, `I² R(ξ) = h(ΔT) A ΔT`.
pub fn hold_current_a(p: &SmaParams, t_c: f64, xi: f64) -> f64 {
    if t_c <= p.ambient_c {
        return 0.0;
    }
    (thermal::convection_w(p, t_c) / p.resistance(xi)).sqrt()
}

/// An angle for a message: at most 6 decimals, without trailing zeros.
fn short(deg: f64) -> f64 {
    (deg * 1e6).round() / 1e6 + 0.0
}

/// `scenario` with every reprogram step replaced by a heat step of the same name (see the
/// module's docs), simulated with `kind`, heating at `heat_ma`.
pub(super) fn as_heat_steps(scenario: &Scenario, kind: ModelKind, heat_ma: f64) -> Result<Converted> {
    if !(heat_ma.is_finite() && heat_ma > 0.0 && crate::input::bounds::HEAT_CURRENT_MA.contains(heat_ma)) {
        return Err(Error::out_of_range("reprogramming current (mA)", heat_ma, "0 < value ≤ 2000"));
    }
    let heated: Vec<&str> = scenario
        .steps
        .iter()
        .filter_map(|s| match &s.action {
            Action::Heat { module, .. } => Some(module.as_str()),
            _ => None,
        })
        .collect();
    let model = simulate::model(scenario, kind)?;
    let rest: Vec<f64> = scenario.robot.modules().map(|m| m.psi).collect();
    let mut psi = rest.clone();
    let mut out = scenario.clone();
    out.steps.clear();
    let mut reprograms = Vec::new();
    let sense = -1.0; // the default MRM of heat steps turns clockwise (MrmParams::paper_mrm)
    for step in &scenario.steps {
        let Action::Reprogram { module, index, to } = &step.action else {
            out.steps.push(step.clone());
            continue;
        };
        let at = |what: String| format!("scenario '{}', step '{}': {what}", scenario.name, step.name);
        if heated.contains(&module.as_str()) {
            return Err(Error::Invalid {
                message: at(format!(
                    "{module} is both reprogrammed and heated in this scenario; its heat steps' rest would be the reprogrammed psi — write its reprogramming as heat steps too"
                )),
            });
        }
        let (index, to) = (*index, *to);
        let (rest_deg, to_deg, now_deg) = (rest[index].to_degrees(), to.to_degrees(), psi[index].to_degrees());
        let (theta_to, theta_now) = ((to - rest[index]) / sense, (psi[index] - rest[index]) / sense);
        if theta_to < -1e-9 {
            return Err(Error::Invalid {
                message: at(format!(
                    "psi of {module} to {}° is beyond the module's reach: heating turns it clockwise from its rest {rest_deg}°, so it reaches psi ≤ {rest_deg}° only",
                    short(to_deg)
                )),
            });
        }
        let mut record = ReprogramHeat {
            step: step.name.clone(),
            module: module.clone(),
            from_deg: now_deg,
            target_deg: to_deg,
            reached_deg: now_deg,
            current_ma: 0.0,
            duration_s: 0.0,
            hold_ma: 0.0,
            temperature_c: f64::NAN,
        };
        if (theta_to - theta_now).abs() < 1e-9 {
            reprograms.push(record);
            continue;
        }
        let heating = theta_to > theta_now;
        let current = if heating { heat_ma * 1e-3 } else { 0.0 };
        let heat = |duration: f64| Action::Heat { module: module.clone(), index, current, duration, cool: 0.0, sense };
        let mut trial = out.clone();
        trial.steps.push(Step { name: step.name.clone(), action: heat(SEARCH_S) });
        let end =
            stream_until(&model, &trial, FrameDetail::LEAN, &mut |_| Ok(()), Some(to)).map_err(|e| Error::Invalid {
                message: at(format!("the heat-step model could not follow {module} toward {to_deg}°: {e}")),
            })?;
        let (c, peak_deg) = end
            .heat
            .last()
            .and_then(|r| r.crossing.as_ref().map(|c| (c, r.psi_peak_deg)))
            .ok_or_else(|| Error::Invalid { message: at("the heat step left no record".into()) })?;
        let pick: HeatPoint = if c.reached {
            if (c.before.psi - to).abs() < (c.after.psi - to).abs() { c.before } else { c.after }
        } else if !heating && theta_to.abs() < 1e-9 {
            c.after // cooled back: friction holds it where the SMAS stops pulling
        } else if heating {
            let end_deg = c.after.psi.to_degrees();
            let back = if (end_deg - peak_deg).abs() > 0.01 {
                format!("; it ends at {end_deg:.2}°, turned back by the magnetic torque")
            } else {
                String::new()
            };
            return Err(Error::Invalid {
                message: at(format!(
                    "psi of {module} to {}° is beyond the module's reach: heating at {heat_ma} mA from {now_deg:.2}° turns it to {peak_deg:.2}° at most (in {SEARCH_S} s; reach [{:.2}°, {rest_deg}°]){back}",
                    short(to_deg),
                    peak_deg.min(rest_deg)
                )),
            });
        } else {
            return Err(Error::Invalid {
                message: at(format!(
                    "psi of {module} to {}° is beyond the module's reach: cooling from {now_deg:.2}° brings it back only to {:.2}° (friction holds the housing once the SMAS is cold; rest {rest_deg}°)",
                    short(to_deg),
                    c.after.psi.to_degrees()
                )),
            });
        };
        if pick.t_s > 0.0 {
            out.steps.push(Step { name: step.name.clone(), action: heat(pick.t_s) });
            psi[index] = pick.psi;
            record.reached_deg = pick.psi.to_degrees();
            record.current_ma = current * 1e3;
            record.duration_s = pick.t_s;
            record.temperature_c = pick.temperature_c;
            record.hold_ma = if heating { hold_current_a(&c.sma, pick.temperature_c, pick.xi) * 1e3 } else { 0.0 };
        }
        reprograms.push(record);
    }
    Ok(Converted { scenario: out, reprograms })
}
