//! The actuation schedule of a scenario: the time series a lab's driver plays — each coil
//! pair's current and each MRM's SMA heating current at a stated sample rate — with the
//! field each row should produce, checked against the coils' current limits and the SMA's
//! current range; and the same schedule as a scenario of `coils` and `heat` steps, which
//! `rmcr simulate` follows (docs/inverse.md, "Actuation schedule").
//!
//! Timing: the scenario's initial field is raised from zero, and every field step turned
//! and scaled, at the coil system's slew rates ([`ScheduleOptions`]): a step changing the
//! direction by Δα and the magnitude by ΔB lasts max(|Δα|/ω, |ΔB|/ρ), direction and
//! magnitude interpolated linearly in the same parameter (as a scenario's field step). A
//! heat step lasts its heating plus its cooling time, the current on and then off, as the
//! SMA model of the heat step times them. At every row the coil currents are I = M⁻¹B with
//! M the coils' centre field per ampere. A module whose last heat step ended with the
//! current on keeps that current through the steps that follow (its psi is held by the
//! heating; the scenario takes those steps as instantaneous).
//!
//! A `reprogram` step prescribes psi: it is scheduled as the heat step that the heat-step
//! model says delivers it — heating at [`ScheduleOptions::reprogram_current_ma`] (or
//! cooling) for the time it takes psi to get there, then the hold current that keeps it
//! ([`reprogram`]); a psi beyond the module's reach is refused, naming the step. Scenarios
//! already driven by sources are refused: the schedule maps a scenario's ideal uniform field
//! onto a coil system.

pub mod reprogram;

pub use reprogram::ReprogramHeat;

use super::{Action, Scenario};
use crate::input::bounds::HEAT_CURRENT_MA;
use crate::magnetics::SourceSet;
use crate::models::ModelKind;
use crate::models::rod::InteractionModel;
use crate::robot::Robot;
use crate::units::MT;
use crate::{Error, Result};
use nalgebra::Vector3;
use std::fmt::Write;

/// Most rows of one schedule.
pub const MAX_ROWS: f64 = 1e6;

/// Options of [`schedule`].
#[derive(Debug, Clone, PartialEq)]
pub struct ScheduleOptions {
    /// Rows per second, Hz (default 20).
    pub rate_hz: f64,
    /// Slew rate of the field direction, deg/s (default 45; an assumption, as the coils').
    pub rotation_deg_per_s: f64,
    /// Slew rate of the field magnitude, mT/s (default 4; an assumption).
    pub field_mt_per_s: f64,
    /// The SMA's heating-current range, mA (default 0–2000, the library's bound on a heating
    /// current).
    pub sma_range_ma: [f64; 2],
    /// Heating current of the heat steps that deliver a reprogram step's psi, mA (default
    /// 130, the paper's).
    pub reprogram_current_ma: f64,
    /// The model whose heat steps time the reprogram steps (None: the scenario's).
    pub model: Option<ModelKind>,
}

impl Default for ScheduleOptions {
    fn default() -> Self {
        ScheduleOptions {
            rate_hz: 20.0,
            rotation_deg_per_s: 45.0,
            field_mt_per_s: 4.0,
            sma_range_ma: [HEAT_CURRENT_MA.min, HEAT_CURRENT_MA.max],
            reprogram_current_ma: 130.0,
            model: None,
        }
    }
}

/// One row: what the driver plays at `t_s`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ScheduleRow {
    /// Time, s.
    pub t_s: f64,
    /// The step the row belongs to (`start` for the initial ramp).
    pub step: String,
    /// Currents of the x, y and z coil pairs, A.
    pub coil_currents_a: [f64; 3],
    /// The centre field the currents make, mT (x, y, z).
    pub field_mt: [f64; 3],
    /// Its magnitude, mT.
    pub field_magnitude_mt: f64,
    /// Its direction in the robot's plane, deg CCW from +x (unwrapped as the scenario ramps it).
    pub field_deg: f64,
    /// Each MRM's SMA heating current, mA, in the order of [`Schedule::modules`].
    pub sma_current_ma: Vec<f64>,
}

/// A step's place in time.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ScheduledStep {
    /// Step name (`start`: the initial ramp).
    pub name: String,
    /// Start and end, s.
    pub start_s: f64,
    /// End, s.
    pub end_s: f64,
}

/// What [`schedule`] made.
#[derive(Debug, Clone, PartialEq)]
pub struct Schedule {
    /// The reprogrammable modules (the SMA columns), base to tip.
    pub modules: Vec<String>,
    /// The steps with their times.
    pub steps: Vec<ScheduledStep>,
    /// The rows, every 1/rate s from 0, and the end of the last step.
    pub rows: Vec<ScheduleRow>,
    /// The coils' limits, A.
    pub max_current_a: [f64; 3],
    /// How each reprogram step of the scenario was made a heat step, in order.
    pub reprograms: Vec<ReprogramHeat>,
    /// Initial field of the scenario: magnitude (T) and direction (rad).
    initial: (f64, f64),
    /// The steps as they go into the scenario form.
    parts: Vec<Part>,
}

/// A step of the schedule's scenario.
#[derive(Debug, Clone, PartialEq)]
enum Part {
    Coils { name: String, magnitude: f64, angle: f64 },
    Heat { name: String, module: String, current_ma: f64, duration_s: f64, cool_s: f64, clockwise: bool },
}

/// One piece of the timeline: from `t0` for `dt` s, field linear from `b0` to `b1`
/// (magnitude, angle), SMA currents as a function of time into the piece.
struct Piece {
    step: String,
    t0: f64,
    dt: f64,
    b0: (f64, f64),
    b1: (f64, f64),
    /// (module index among the SMA columns, current mA, heat s) of a heat step.
    heat: Option<(usize, f64, f64)>,
    /// The held currents during the piece (mA per SMA column).
    held: Vec<f64>,
}

fn check_positive(what: &str, v: f64, max: f64) -> Result<()> {
    if !(v.is_finite() && v > 0.0 && v <= max) {
        return Err(Error::out_of_range(what, v, format!("0 < value ≤ {max}")));
    }
    Ok(())
}

/// The schedule of `scenario` on the coil system of `sources` (see the module's docs).
pub fn schedule(scenario: &Scenario, sources: &SourceSet, options: &ScheduleOptions) -> Result<Schedule> {
    check_positive("schedule rate (Hz)", options.rate_hz, 1e4)?;
    check_positive("field rotation rate (deg/s)", options.rotation_deg_per_s, 1e6)?;
    check_positive("field magnitude rate (mT/s)", options.field_mt_per_s, 1e6)?;
    check_positive("reprogramming current (mA)", options.reprogram_current_ma, HEAT_CURRENT_MA.max)?;
    let [lo, hi] = options.sma_range_ma;
    if !(lo.is_finite() && hi.is_finite() && 0.0 <= lo && lo <= hi) {
        return Err(Error::Invalid {
            message: format!("the SMA current range must be 0 ≤ low ≤ high mA, got [{lo}, {hi}]"),
        });
    }
    let coils = sources.coil_system()?;
    if scenario.drive.is_some() {
        return Err(Error::Invalid {
            message: format!(
                "scenario '{}' is already driven by field sources; the schedule maps a scenario's uniform field onto a coil system (give a scenario with [field] and field steps)",
                scenario.name
            ),
        });
    }
    let converted = if scenario.steps.iter().any(|s| matches!(s.action, Action::Reprogram { .. })) {
        let kind = options.model.unwrap_or(scenario.model);
        Some(reprogram::as_heat_steps(scenario, kind, options.reprogram_current_ma)?)
    } else {
        None
    };
    let reprograms = converted.as_ref().map(|c| c.reprograms.clone()).unwrap_or_default();
    let scenario = converted.as_ref().map_or(scenario, |c| &c.scenario);
    let hold = |step: &str| reprograms.iter().find(|r| r.step == step).map(|r| r.hold_ma);
    let modules: Vec<(usize, String)> = scenario
        .robot
        .modules()
        .enumerate()
        .filter(|(_, m)| m.reprogrammable)
        .map(|(i, m)| (i, m.name.clone()))
        .collect();
    let column = |index: usize| modules.iter().position(|(i, _)| *i == index);
    let mut pieces = Vec::new();
    let mut parts = Vec::new();
    let mut held = vec![0.0; modules.len()];
    let (mut b, mut a) = (scenario.field_magnitude, scenario.field_angle);
    let rate_b = options.field_mt_per_s * MT;
    let rate_a = options.rotation_deg_per_s.to_radians();
    let mut t = 0.0;
    let dt0 = b / rate_b;
    pieces.push(Piece {
        step: "start".into(),
        t0: 0.0,
        dt: dt0,
        b0: (0.0, a),
        b1: (b, a),
        heat: None,
        held: held.clone(),
    });
    t += dt0;
    for s in &scenario.steps {
        match &s.action {
            Action::Field { to_angle, to_magnitude } => {
                let (b1, a1) = (to_magnitude.unwrap_or(b), to_angle.unwrap_or(a));
                let dt = ((b1 - b).abs() / rate_b).max((a1 - a).abs() / rate_a);
                pieces.push(Piece {
                    step: s.name.clone(),
                    t0: t,
                    dt,
                    b0: (b, a),
                    b1: (b1, a1),
                    heat: None,
                    held: held.clone(),
                });
                parts.push(Part::Coils { name: s.name.clone(), magnitude: b1, angle: a1 });
                (b, a) = (b1, a1);
                t += dt;
            }
            Action::Heat { module, index, current, duration, cool, sense } => {
                let ma = current * 1e3;
                if ma < lo || ma > hi {
                    return Err(Error::Invalid {
                        message: format!(
                            "scenario '{}', step '{}': the SMA current of {module}, {ma} mA, is outside the SMA's range {lo}–{hi} mA",
                            scenario.name, s.name
                        ),
                    });
                }
                let c = column(*index).expect("a heated module is reprogrammable");
                let (heat_s, cool_s) = if ma == 0.0 { (0.0, duration + cool) } else { (*duration, *cool) };
                pieces.push(Piece {
                    step: s.name.clone(),
                    t0: t,
                    dt: duration + cool,
                    b0: (b, a),
                    b1: (b, a),
                    heat: Some((c, ma, heat_s)),
                    held: held.clone(),
                });
                parts.push(Part::Heat {
                    name: s.name.clone(),
                    module: module.clone(),
                    current_ma: ma,
                    duration_s: *duration,
                    cool_s: *cool,
                    clockwise: *sense < 0.0,
                });
                held[c] = if cool_s > 0.0 { 0.0 } else { hold(&s.name).unwrap_or(ma) };
                t += duration + cool;
            }
            Action::Reprogram { .. } => unreachable!("reprogram steps are heat steps here"),
            Action::Field3 { .. } => {
                return Err(Error::Invalid {
                    message: format!(
                        "scenario '{}', step '{}': a field step to a 3D direction is not mapped onto coil currents by the schedule (planar field steps only)",
                        scenario.name, s.name
                    ),
                });
            }
            Action::Coils { .. } | Action::Move { .. } => unreachable!("scenarios with sources are refused above"),
        }
    }
    let end = t;
    let n = (end * options.rate_hz).floor();
    if n + 2.0 > MAX_ROWS {
        return Err(Error::Invalid {
            message: format!(
                "the schedule lasts {end:.1} s: at {} Hz that is more than {MAX_ROWS:e} rows; lower the rate to at most {:.3} Hz",
                options.rate_hz,
                (MAX_ROWS - 2.0) / end
            ),
        });
    }
    let mut times: Vec<f64> = (0..=n as usize).map(|k| k as f64 / options.rate_hz).collect();
    if times.last().is_none_or(|l| end - l > 1e-9) {
        times.push(end);
    }
    let mut rows = Vec::with_capacity(times.len());
    let mut p = 0;
    for (k, &tk) in times.iter().enumerate() {
        // the piece holding tk (a row on a boundary belongs to the piece that starts there;
        // zero-length pieces hold no row unless they end the schedule)
        while p + 1 < pieces.len() && tk >= pieces[p].t0 + pieces[p].dt - 1e-12 {
            p += 1;
        }
        let pc = &pieces[p];
        let s = if pc.dt > 0.0 { ((tk - pc.t0) / pc.dt).clamp(0.0, 1.0) } else { 1.0 };
        let mag = pc.b0.0 + (pc.b1.0 - pc.b0.0) * s;
        let ang = pc.b0.1 + (pc.b1.1 - pc.b0.1) * s;
        let bv = Vector3::new(ang.cos(), ang.sin(), 0.0) * mag;
        let currents = coils.currents_for_field(&bv).map_err(|e| Error::Invalid {
            message: format!(
                "scenario '{}', schedule row {} (t = {tk:.3} s), step '{}' (field {:.3} mT at {:.2}°): {e}",
                scenario.name,
                k + 1,
                pc.step,
                mag / MT,
                ang.to_degrees()
            ),
        })?;
        let mut sma = pc.held.clone();
        if let Some((c, ma, heat_s)) = pc.heat {
            sma[c] = if tk - pc.t0 < heat_s - 1e-12 { ma } else { 0.0 };
        }
        rows.push(ScheduleRow {
            t_s: tk,
            step: pc.step.clone(),
            coil_currents_a: currents,
            field_mt: [bv.x / MT, bv.y / MT, bv.z / MT],
            field_magnitude_mt: mag / MT,
            field_deg: ang.to_degrees(),
            sma_current_ma: sma,
        });
    }
    let steps =
        pieces.iter().map(|p| ScheduledStep { name: p.step.clone(), start_s: p.t0, end_s: p.t0 + p.dt }).collect();
    Ok(Schedule {
        modules: modules.into_iter().map(|(_, n)| n).collect(),
        steps,
        rows,
        max_current_a: coils.max_current,
        reprograms,
        initial: (scenario.field_magnitude, scenario.field_angle),
        parts,
    })
}

impl Schedule {
    /// The CSV text: `t_s,step,ix_a,iy_a,iz_a,bx_mt,by_mt,bz_mt,b_mt,field_deg,sma_ma:MODULE...`.
    pub fn to_csv(&self) -> String {
        let mut out = String::from("t_s,step,ix_a,iy_a,iz_a,bx_mt,by_mt,bz_mt,b_mt,field_deg");
        for m in &self.modules {
            let _ = write!(out, ",sma_ma:{m}");
        }
        out.push('\n');
        for r in &self.rows {
            let i = r.coil_currents_a;
            let b = r.field_mt;
            let _ = write!(
                out,
                "{:.4},{},{:.6},{:.6},{:.6},{:.5},{:.5},{:.5},{:.5},{:.4}",
                r.t_s, r.step, i[0], i[1], i[2], b[0], b[1], b[2], r.field_magnitude_mt, r.field_deg
            );
            for c in &r.sma_current_ma {
                let _ = write!(out, ",{c:.3}");
            }
            out.push('\n');
        }
        out
    }

    /// The schedule as a scenario of `coils` and `heat` steps on the coil system `sources`
    /// (a built-in name or a file path, written as given) centred at `offset_mm`, for
    /// `rmcr simulate`: the robot, model, resolutions and interaction of `scenario`, the
    /// initial field as the coils' `[coils]` setting, each field step as a `coils` step to
    /// the same centre field, each heat step as itself. The robot must be a built-in (the
    /// file names it by name).
    pub fn to_scenario_toml(&self, scenario: &Scenario, sources: &str, offset_mm: [f64; 3]) -> Result<String> {
        let robot = &scenario.robot;
        if Robot::builtin(&robot.name).ok().as_ref() != Some(robot) {
            return Err(Error::Invalid {
                message: format!(
                    "the scenario's robot '{}' is not a built-in robot; the schedule's scenario names its robot, so write it for a built-in one or edit its robot key",
                    robot.name
                ),
            });
        }
        let q = |s: &str| toml::Value::String(s.to_string()).to_string();
        // numbers as written, without the round-off of the unit conversions
        let n = |v: f64| (v * 1e9).round() / 1e9 + 0.0;
        let mut out = String::new();
        let _ =
            writeln!(out, "# The actuation schedule of '{}' as coil and heat steps (rmcr schedule).", scenario.name);
        let _ = writeln!(out, "name = {}", q(&format!("{}-schedule", scenario.name)));
        let _ = writeln!(out, "robot = {}", q(&robot.name));
        let _ = writeln!(out, "model = {}", q(scenario.model.name()));
        let _ = writeln!(out, "resolution_deg = {}", n(scenario.resolution.to_degrees()));
        let _ = writeln!(out, "resolution_mt = {}", n(scenario.resolution_magnitude / MT));
        let _ = writeln!(out, "sources = {}", q(sources));
        let _ = writeln!(out, "sources_offset_mm = [{}, {}, {}]", n(offset_mm[0]), n(offset_mm[1]), n(offset_mm[2]));
        if scenario.interaction == InteractionModel::Exact {
            let _ = writeln!(out, "interaction = \"exact\"");
        }
        let _ =
            writeln!(out, "\n[coils]\nfield_mt = {}\nangle_deg = {}", self.initial.0 / MT, self.initial.1.to_degrees());
        for p in &self.parts {
            match p {
                Part::Coils { name, magnitude, angle } => {
                    let _ = writeln!(
                        out,
                        "\n[[steps]]\nname = {}\ncoils = {{ to_deg = {}, field_mt = {} }}",
                        q(name),
                        n(angle.to_degrees()),
                        n(magnitude / MT)
                    );
                }
                Part::Heat { name, module, current_ma, duration_s, cool_s, clockwise } => {
                    let _ = writeln!(
                        out,
                        "\n[[steps]]\nname = {}\nheat = {{ module = {}, current_ma = {current_ma}, duration_s = {duration_s}, cool_s = {cool_s}, turns_clockwise = {clockwise} }}",
                        q(name),
                        q(module)
                    );
                }
            }
        }
        Ok(out)
    }
}

/// Where the coil system's centre goes by default: the middle of the straight robot.
pub fn robot_centre_mm(robot: &Robot) -> [f64; 3] {
    let half = robot.length() / 2.0;
    let (s, c) = robot.base.angle.sin_cos();
    [(robot.base.position.x + half * c) * 1e3, (robot.base.position.y + half * s) * 1e3, 0.0]
}

#[cfg(test)]
mod tests;
