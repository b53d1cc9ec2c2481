//! What following a scenario costs, estimated from the file before anything runs: every
//! step is cut into ⌈|Δ|/resolution⌉ increments (as [`crate::scenario::simulate`] cuts it),
//! each one equilibrium followed. A scenario beyond [`MAX_INCREMENTS`] is refused at read
//! time, naming the resolution at fault and the smallest value that fits.

use crate::Result;
use crate::error::Readable;
use crate::input::SourceText;
use crate::input::bounds::MAX_INCREMENTS;
use crate::robot::Robot;
use crate::scenario::drive::CoilSetting;
use crate::scenario::{Action, Scenario};
use crate::units::{MM, MT};
use nalgebra::{Vector2, Vector3};
use std::ops::Range;

/// The increments of a scenario, split by the resolution that sets them.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Work {
    /// Angle travelled by psi, the field and the coil field, degrees (set by
    /// `resolution_deg`).
    pub angle_deg: f64,
    /// Increments set by the angle resolution.
    pub angle_increments: f64,
    /// Field magnitude travelled, mT (set by `resolution_mt`, initial ramp included).
    pub magnitude_mt: f64,
    /// Increments set by the magnitude resolution.
    pub magnitude_increments: f64,
    /// Distance travelled by moved sources, mm (set by `resolution_mm`).
    pub length_mm: f64,
    /// Increments set by the length resolution.
    pub length_increments: f64,
}

impl Work {
    /// All increments (an upper bound: a step that turns and scales the field is counted
    /// for both).
    pub fn increments(&self) -> f64 {
        self.angle_increments + self.magnitude_increments + self.length_increments
    }
}

/// Where the resolution keys are written (None: the default applies).
pub(super) struct Keys {
    pub resolution_deg: Option<Range<usize>>,
    pub resolution_mt: Option<Range<usize>>,
    pub resolution_mm: Option<Range<usize>>,
}

fn count(travel: f64, resolution: f64) -> f64 {
    (travel / resolution).ceil().max(1.0)
}

/// The straight robot's module centres, m.
fn straight_module_centres(robot: &Robot) -> Vec<Vector3<f64>> {
    let t = Vector2::new(robot.base.angle.cos(), robot.base.angle.sin());
    let mut s = 0.0;
    let mut out = Vec::new();
    for p in &robot.parts {
        if let crate::robot::Part::Module(m) = p {
            let c = robot.base.position + t * (s + 0.5 * m.length);
            out.push(Vector3::new(c.x, c.y, 0.0));
        }
        s += p.length();
    }
    out
}

/// The increments following `scenario` takes.
pub fn estimate(scenario: &Scenario) -> Work {
    let (res_a, res_b, res_l) = (scenario.resolution, scenario.resolution_magnitude, scenario.resolution_length);
    let mut w = Work::default();
    let add_magnitude = |w: &mut Work, db: f64| {
        w.magnitude_mt += db / MT;
        w.magnitude_increments += count(db, res_b);
    };
    // The initial ramp: one path in a uniform field; with sources cut by the larger of the
    // uniform field and the sources' largest field at a module.
    let ramp = scenario.field_magnitude;
    match &scenario.drive {
        Some(d) => {
            let src = d.source(&d.initial());
            let at = straight_module_centres(&scenario.robot);
            let peak = at.iter().map(|p| src.field(p).norm()).fold(0.0, f64::max);
            add_magnitude(&mut w, ramp.max(peak));
        }
        None => {
            w.magnitude_mt += ramp / MT;
            w.magnitude_increments += 1.0;
        }
    }
    let mut psi: Vec<f64> = scenario.robot.modules().map(|m| m.psi).collect();
    let (mut angle, mut magnitude) = (scenario.field_angle, scenario.field_magnitude);
    let mut drive_state = scenario.drive.as_ref().map(|d| d.initial());
    for step in &scenario.steps {
        match &step.action {
            Action::Reprogram { index, to, .. } => {
                let d = (to - psi[*index]).abs();
                w.angle_deg += d.to_degrees();
                w.angle_increments += count(d, res_a);
                psi[*index] = *to;
            }
            Action::Field { to_angle, to_magnitude } => {
                if let Some(a) = to_angle {
                    w.angle_deg += (a - angle).abs().to_degrees();
                    w.angle_increments += count((a - angle).abs(), res_a);
                    angle = *a;
                }
                if let Some(m) = to_magnitude {
                    add_magnitude(&mut w, (m - magnitude).abs());
                    magnitude = *m;
                }
            }
            Action::Field3 { to_magnitude, .. } => {
                // a great-circle turn of at most 180° (counted as such)
                w.angle_deg += 180.0;
                w.angle_increments += count(std::f64::consts::PI, res_a);
                if let Some(m) = to_magnitude {
                    add_magnitude(&mut w, (m - magnitude).abs());
                    magnitude = *m;
                }
            }
            Action::Heat { .. } => w.angle_increments += 1.0,
            Action::Coils { target } => {
                let (Some(d), Some(ds)) = (&scenario.drive, drive_state.as_mut()) else { continue };
                let Some(now) = ds.coils else { continue };
                let next = d.resolve(&now, target);
                match (now, next) {
                    (
                        CoilSetting::Field { magnitude: m0, angle: a0 },
                        CoilSetting::Field { magnitude: m1, angle: a1 },
                    ) => {
                        w.angle_deg += (a1 - a0).abs().to_degrees();
                        w.angle_increments += count((a1 - a0).abs(), res_a);
                        add_magnitude(&mut w, (m1 - m0).abs());
                    }
                    _ => {
                        add_magnitude(&mut w, (d.centre_field(&next) - d.centre_field(&now)).norm());
                    }
                }
                ds.coils = Some(next);
            }
            Action::Move { index, to, .. } => {
                let Some(ds) = drive_state.as_mut() else { continue };
                let dist = (to - ds.positions[*index]).norm();
                w.length_mm += dist / MM;
                w.length_increments += count(dist, res_l);
                ds.positions[*index] = *to;
            }
        }
    }
    w
}

/// Refuses a scenario whose [`estimate`] exceeds [`MAX_INCREMENTS`], naming the
/// resolution that contributes most and the smallest value of it that fits.
pub(super) fn check(src: &SourceText, scenario: &Scenario, keys: &Keys) -> Result<()> {
    let w = estimate(scenario);
    let total = w.increments();
    if total <= MAX_INCREMENTS {
        return Ok(());
    }
    let parts = [
        (
            "resolution_deg",
            w.angle_increments,
            w.angle_deg,
            "°",
            scenario.resolution.to_degrees(),
            &keys.resolution_deg,
        ),
        (
            "resolution_mt",
            w.magnitude_increments,
            w.magnitude_mt,
            " mT",
            scenario.resolution_magnitude / MT,
            &keys.resolution_mt,
        ),
        (
            "resolution_mm",
            w.length_increments,
            w.length_mm,
            " mm",
            scenario.resolution_length / MM,
            &keys.resolution_mm,
        ),
    ];
    let Some(&(key, n, travel, unit, value, span)) = parts.iter().max_by(|a, b| a.1.total_cmp(&b.1)) else {
        return Ok(());
    };
    let room = MAX_INCREMENTS - (total - n);
    let advice = if room >= 1.0 {
        format!("use {key} ≥ {}{unit}", Readable::up(travel / room, 3))
    } else {
        "split the scenario into shorter ones".to_string()
    };
    let message = format!(
        "following the steps would take about {} increments ({}{unit} in steps of {}{unit}), more than the limit of {}; {advice}",
        Readable(total.round()),
        Readable::sig(travel, 6),
        Readable(value),
        Readable(MAX_INCREMENTS),
    );
    Err(match span {
        Some(s) => src.error(s.clone(), key, message),
        None => src.error_no_line(key, format!("{message} (the default {key} applies)")),
    })
}
