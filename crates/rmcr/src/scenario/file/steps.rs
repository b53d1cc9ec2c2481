//! The `[[steps]]` of a scenario file: `reprogram`, `field` and `heat` steps here, `coils`
//! and `move` steps in [`crate::scenario::drive`]. Each step does one thing; every number is
//! checked against its bound and every error names the step's key.

use super::module_index;
use crate::Result;
use crate::input::SourceText;
use crate::input::bounds::{ANGLE_DEG, COOL_S, DURATION_S, FIELD_MT, HEAT_CURRENT_MA, MAX_HEAT_TIME_STEPS};
use crate::robot::Robot;
use crate::scenario::drive::{self, Drive, RawCoils, RawMove};
use crate::scenario::heat::MRM_DT_S;
use crate::scenario::{Action, Step};
use crate::units::MT;
use serde::Deserialize;
use std::collections::HashMap;
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawStep {
    name: Spanned<String>,
    reprogram: Option<Spanned<RawReprogram>>,
    field: Option<Spanned<RawFieldStep>>,
    heat: Option<Spanned<RawHeat>>,
    coils: Option<Spanned<RawCoils>>,
    #[serde(rename = "move")]
    move_to: Option<Spanned<RawMove>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawReprogram {
    module: Spanned<String>,
    to_deg: Spanned<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFieldStep {
    to_deg: Option<Spanned<f64>>,
    to_direction: Option<Spanned<Vec<f64>>>,
    magnitude_mt: Option<Spanned<f64>>,
}

/// `heat = { module, current_ma, duration_s, cool_s, turns_clockwise }` as written.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawHeat {
    module: Spanned<String>,
    current_ma: Spanned<f64>,
    duration_s: Spanned<f64>,
    cool_s: Option<Spanned<f64>>,
    turns_clockwise: Option<Spanned<bool>>,
}

/// What the steps so far have fixed: each heated module's turning sense and the line that
/// set it, and the heating and cooling time so far (s).
#[derive(Default)]
struct Heated {
    senses: HashMap<String, (bool, usize)>,
    time_s: f64,
}

/// Reads every step, in order.
pub(super) fn parse_steps(
    src: &SourceText,
    robot: &Robot,
    drive: Option<&Drive>,
    raw: &[RawStep],
) -> Result<Vec<Step>> {
    let mut steps = Vec::with_capacity(raw.len());
    let mut seen: HashMap<String, usize> = HashMap::new();
    let mut heated = Heated::default();
    let mut coils_now = drive.and_then(|d| d.coils);
    for (i, s) in raw.iter().enumerate() {
        let prefix = format!("steps[{}]", i + 1);
        let sname = s.name.get_ref().clone();
        if sname.trim().is_empty() {
            return Err(src.error(s.name.span(), format!("{prefix}.name"), "step name is empty"));
        }
        if let Some(first) = seen.insert(sname.clone(), src.line_of(s.name.span().start)) {
            return Err(src.error(
                s.name.span(),
                format!("{prefix}.name"),
                format!("step name '{sname}' is already used on line {first}; step names must be unique"),
            ));
        }
        let action = step(src, robot, drive, s, &prefix, &mut heated, &mut coils_now)?;
        steps.push(Step { name: sname, action });
    }
    Ok(steps)
}

fn step(
    src: &SourceText,
    robot: &Robot,
    drive: Option<&Drive>,
    s: &RawStep,
    prefix: &str,
    heated: &mut Heated,
    coils_now: &mut Option<drive::CoilSetting>,
) -> Result<Action> {
    if let Some(h) = &s.heat {
        if let Some(other) = s
            .reprogram
            .as_ref()
            .map(|r| r.span())
            .or(s.field.as_ref().map(|f| f.span()))
            .or(s.coils.as_ref().map(|c| c.span()))
            .or(s.move_to.as_ref().map(|m| m.span()))
        {
            return Err(src.error(
                other,
                format!("{prefix}.heat"),
                "a heat step cannot also reprogram a module, change the field or drive sources; split it into two steps",
            ));
        }
        return heat(src, robot, h, prefix, heated);
    }
    let kinds = [s.reprogram.is_some(), s.field.is_some(), s.coils.is_some(), s.move_to.is_some()];
    let driven = match (&s.coils, &s.move_to) {
        (Some(c), _) => Some((c.span(), "coils")),
        (None, Some(m)) => Some((m.span(), "move")),
        (None, None) => None,
    };
    if let Some((span, k)) = driven
        && kinds.iter().filter(|k| **k).count() > 1
    {
        return Err(src.error(
            span,
            format!("{prefix}.{k}"),
            "a step does one thing (reprogram, field, coils or move); split it into several steps",
        ));
    }
    if let Some(c) = &s.coils {
        return drive::parse_coil_step(src, drive, coils_now, c, prefix);
    }
    if let Some(m) = &s.move_to {
        return drive::parse_move(src, drive, m, prefix);
    }
    match (&s.reprogram, &s.field) {
        (Some(_), Some(f)) => Err(src.error(
            f.span(),
            format!("{prefix}.field"),
            "a step either reprograms a module or changes the field, not both; split it into two steps",
        )),
        (None, None) => Err(src.error(s.name.span(), prefix, "a step needs reprogram = { module = \"NAME\", to_deg = ... }, heat = { module = \"NAME\", current_ma = ..., duration_s = ... } or field = { to_deg = ... } / { magnitude_mt = ... }")),
        (Some(r), None) => {
            let r = r.get_ref();
            if let Some((_, line)) = heated.senses.get(r.module.get_ref()) {
                return Err(src.error(
                    r.module.span(),
                    format!("{prefix}.reprogram.module"),
                    format!(
                        "module '{}' is driven by heating since line {line}: its psi follows the MRM and cannot also be prescribed; use a heat step (current_ma = 0 to cool)",
                        r.module.get_ref()
                    ),
                ));
            }
            let index = module_index(src, robot, &r.module, &format!("{prefix}.reprogram.module"))?;
            let to = src.bounded(&r.to_deg, &format!("{prefix}.reprogram.to_deg"), &ANGLE_DEG)?.to_radians();
            Ok(Action::Reprogram { module: r.module.get_ref().clone(), index, to })
        }
        (None, Some(f)) => {
            let f = f.get_ref();
            if f.to_deg.is_none() && f.magnitude_mt.is_none() && f.to_direction.is_none() {
                return Err(src.error(
                    s.name.span(),
                    format!("{prefix}.field"),
                    "a field step needs to_deg (in the x–y plane) or to_direction = [x, y, z], and/or magnitude_mt",
                ));
            }
            let to_magnitude = match &f.magnitude_mt {
                Some(m) => Some(src.bounded(m, &format!("{prefix}.field.magnitude_mt"), &FIELD_MT)? * MT),
                None => None,
            };
            if let Some(d) = &f.to_direction {
                let key = format!("{prefix}.field.to_direction");
                if let Some(a) = &f.to_deg {
                    return Err(src.error(
                        a.span(),
                        format!("{prefix}.field.to_deg"),
                        "a field step gives to_deg (in the x–y plane) or to_direction (in 3D), not both",
                    ));
                }
                let v = nalgebra::Vector3::from(src.vector::<3>(d, &key, &crate::input::bounds::Bound::symmetric(1e5, ""))?);
                if !(v.norm() > 1e-12) {
                    return Err(src.error(d.span(), key, "the direction is zero; give the direction the field turns to"));
                }
                return Ok(Action::Field3 { to_direction: v.normalize(), to_magnitude });
            }
            let to_angle = match &f.to_deg {
                Some(a) => Some(src.bounded(a, &format!("{prefix}.field.to_deg"), &ANGLE_DEG)?.to_radians()),
                None => None,
            };
            Ok(Action::Field { to_angle, to_magnitude })
        }
    }
}

/// A heat step. A module turns one way for the whole scenario: its first heat step fixes
/// the sense. The heating and cooling time of all heat steps together is bounded by
/// [`MAX_HEAT_TIME_STEPS`] time steps of [`MRM_DT_S`].
fn heat(src: &SourceText, robot: &Robot, h: &Spanned<RawHeat>, prefix: &str, heated: &mut Heated) -> Result<Action> {
    let raw = h.get_ref();
    let key = |k: &str| format!("{prefix}.heat.{k}");
    let index = module_index(src, robot, &raw.module, &key("module"))?;
    let current_ma = src.number(
        &raw.current_ma,
        &key("current_ma"),
        |x| HEAT_CURRENT_MA.contains(x),
        &format!("{} (0: cooling only)", HEAT_CURRENT_MA.describe("current")),
    )?;
    let duration = src.bounded(&raw.duration_s, &key("duration_s"), &DURATION_S)?;
    let cool = match &raw.cool_s {
        Some(c) => src.bounded(c, &key("cool_s"), &COOL_S)?,
        None => 0.0,
    };
    heated.time_s += duration + cool;
    let max_s = MAX_HEAT_TIME_STEPS * MRM_DT_S;
    if heated.time_s > max_s {
        return Err(src.error(
            h.span(),
            format!("{prefix}.heat"),
            format!(
                "the heat steps up to here last {} s in all; a scenario may heat and cool for at most {max_s} s ({MAX_HEAT_TIME_STEPS:e} time steps of {} ms)",
                heated.time_s,
                MRM_DT_S * 1e3
            ),
        ));
    }
    let module = raw.module.get_ref().clone();
    let clockwise = match (&raw.turns_clockwise, heated.senses.get(&module)) {
        (Some(c), Some(&(before, line))) if *c.get_ref() != before => {
            return Err(src.error(
                c.span(),
                key("turns_clockwise"),
                format!(
                    "module '{module}' was set to turn {} on line {line}; a module turns one way for the whole scenario",
                    if before { "clockwise" } else { "counter-clockwise" }
                ),
            ));
        }
        (Some(c), _) => *c.get_ref(),
        (None, Some(&(before, _))) => before,
        (None, None) => true,
    };
    heated.senses.entry(module.clone()).or_insert((clockwise, src.line_of(raw.module.span().start)));
    Ok(Action::Heat {
        module,
        index,
        current: current_ma * 1e-3,
        duration,
        cool,
        sense: if clockwise { -1.0 } else { 1.0 },
    })
}
