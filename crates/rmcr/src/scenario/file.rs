//! Reading scenario files (TOML, MODEL.md §4), with the same located errors as robot files:
//! unknown keys are errors, and every error names the file, line and key.

use super::drive::{self, RawCoils, RawMove};
use super::{Action, Scenario, Step};
use crate::models::ModelKind;
use crate::models::rod::InteractionModel;
use crate::robot::Robot;
use crate::robot::file::{self as robot_file, SourceText};
use crate::units::{MM, MT};
use crate::{Error, Result};
use serde::Deserialize;
use std::collections::HashMap;
use std::path::Path;
use toml::Spanned;

/// Field-magnitude increment per quasi-static step when a file gives none, mT.
pub const DEFAULT_RESOLUTION_MT: f64 = 0.1;
/// Angle increment when a file gives none, degrees.
pub const DEFAULT_RESOLUTION_DEG: f64 = 1.0;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    name: Option<Spanned<String>>,
    robot: Option<Spanned<String>>,
    model: Option<Spanned<String>>,
    resolution_deg: Option<Spanned<f64>>,
    resolution_mt: Option<Spanned<f64>>,
    field: Option<RawField>,
    sources: Option<Spanned<String>>,
    sources_offset_mm: Option<Spanned<Vec<f64>>>,
    coils: Option<Spanned<RawCoils>>,
    resolution_mm: Option<Spanned<f64>>,
    interaction: Option<Spanned<String>>,
    #[serde(default)]
    steps: Vec<RawStep>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawField {
    magnitude_mt: Option<Spanned<f64>>,
    angle_deg: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawStep {
    name: Spanned<String>,
    reprogram: Option<Spanned<RawReprogram>>,
    field: Option<Spanned<RawFieldStep>>,
    heat: Option<Spanned<super::heat::RawHeat>>,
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
    magnitude_mt: Option<Spanned<f64>>,
}

/// Parses a scenario from TOML text. `file` names the source in errors; a robot given as a
/// path is resolved against `dir` (the scenario file's folder), or the working directory.
pub fn from_toml_str(text: &str, file: &str, dir: Option<&Path>) -> Result<Scenario> {
    let src = SourceText { text, file };
    let raw: RawScenario = src.parse()?;
    let name = raw
        .name
        .map(|n| n.into_inner())
        .unwrap_or_else(|| Path::new(file).file_stem().and_then(|s| s.to_str()).unwrap_or("scenario").to_string());

    let robot_key = raw.robot.as_ref().ok_or_else(|| {
        src.error_no_line(
            "robot",
            format!(
                "a scenario needs robot = \"NAME\" (built-ins: {}) or a robot file path",
                Robot::BUILTINS.join(", ")
            ),
        )
    })?;
    let robot = load_robot(&src, robot_key, dir)?;

    let model = match &raw.model {
        None => ModelKind::Pcc,
        Some(m) => ModelKind::from_name(m.get_ref()).map_err(|e| src.error(m.span(), "model", e.to_string()))?,
    };
    let drive = match (&raw.sources, &raw.sources_offset_mm, &raw.coils) {
        (Some(k), offset, coils) => Some(drive::parse_drive(&src, k, offset.as_ref(), coils.as_ref(), dir)?),
        (None, Some(o), _) => return Err(src.error(o.span(), "sources_offset_mm", "sources_offset_mm needs sources")),
        (None, None, Some(c)) => {
            return Err(src.error(c.span(), "coils", "[coils] needs sources = \"paper-hcs\" (or a sources file)"));
        }
        (None, None, None) => None,
    };
    if let (Some(d), ModelKind::Pcc) = (&drive, model)
        && !d.is_uniform()
    {
        let span = raw.model.as_ref().map(|m| m.span()).or(raw.sources.as_ref().map(|s| s.span())).unwrap_or(0..0);
        return Err(src.error(span, "model", drive::pcc_refuses(&d.sources.name)));
    }
    let resolution_mm = match &raw.resolution_mm {
        Some(r) => src.number(r, "resolution_mm", |x| x > 0.0, "a length increment > 0 mm")?,
        None => drive::DEFAULT_RESOLUTION_MM,
    };
    let interaction = match &raw.interaction {
        None => InteractionModel::Dipole,
        Some(i) => {
            InteractionModel::from_name(i.get_ref()).map_err(|e| src.error(i.span(), "interaction", e.to_string()))?
        }
    };
    if let (InteractionModel::Exact, ModelKind::Pcc, Some(i)) = (interaction, model, &raw.interaction) {
        return Err(src.error(
            i.span(),
            "interaction",
            "interaction = \"exact\" needs model = \"rod\" (pcc has no interaction)",
        ));
    }
    let mut coils_now = drive.as_ref().and_then(|d| d.coils);
    let resolution_deg = match &raw.resolution_deg {
        Some(r) => {
            src.number(r, "resolution_deg", |x| x > 0.0 && x <= 90.0, "an angle increment 0 < resolution ≤ 90 degrees")?
        }
        None => DEFAULT_RESOLUTION_DEG,
    };
    let resolution_mt = match &raw.resolution_mt {
        Some(r) => src.number(r, "resolution_mt", |x| x > 0.0, "a field increment > 0 mT")?,
        None => DEFAULT_RESOLUTION_MT,
    };
    let (mut magnitude_mt, mut angle_deg) = (0.0, 90.0);
    if let Some(f) = &raw.field {
        if let Some(m) = &f.magnitude_mt {
            magnitude_mt = src.number(
                m,
                "field.magnitude_mt",
                |x| x >= 0.0,
                "a magnitude ≥ 0 mT (reverse the field with angle_deg)",
            )?;
        }
        if let Some(a) = &f.angle_deg {
            angle_deg = src.number(a, "field.angle_deg", |_| true, "an angle in degrees")?;
        }
    }

    if raw.steps.is_empty() {
        return Err(src.error_no_line("steps", "the scenario has no steps; add [[steps]] tables with reprogram = { module, to_deg } or field = { to_deg | magnitude_mt }"));
    }
    let mut steps = Vec::with_capacity(raw.steps.len());
    let mut seen: HashMap<String, usize> = HashMap::new();
    let mut senses = HashMap::new();
    for (i, s) in raw.steps.iter().enumerate() {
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
            if drive.as_ref().is_some_and(|d| !d.is_uniform()) {
                return Err(src.error(
                    h.span(),
                    format!("{prefix}.heat"),
                    "heat steps are not supported together with non-uniform field sources yet; use [field] (a uniform field) with heat steps",
                ));
            }
            let action = super::heat::parse(&src, &robot, h, &prefix, &mut senses)?;
            steps.push(Step { name: sname, action });
            continue;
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
            let action = drive::parse_coil_step(&src, drive.as_ref(), &mut coils_now, c, &prefix)?;
            steps.push(Step { name: sname, action });
            continue;
        }
        if let Some(m) = &s.move_to {
            let action = drive::parse_move(&src, drive.as_ref(), m, &prefix)?;
            steps.push(Step { name: sname, action });
            continue;
        }
        let action = match (&s.reprogram, &s.field) {
            (Some(_), Some(f)) => {
                return Err(src.error(
                    f.span(),
                    format!("{prefix}.field"),
                    "a step either reprograms a module or changes the field, not both; split it into two steps",
                ));
            }
            (None, None) => {
                return Err(src.error(s.name.span(), prefix, "a step needs reprogram = { module = \"NAME\", to_deg = ... }, heat = { module = \"NAME\", current_ma = ..., duration_s = ... } or field = { to_deg = ... } / { magnitude_mt = ... }"));
            }
            (Some(r), None) => {
                let r = r.get_ref();
                if let Some((_, line)) = senses.get(r.module.get_ref()) {
                    return Err(src.error(
                        r.module.span(),
                        format!("{prefix}.reprogram.module"),
                        format!(
                            "module '{}' is driven by heating since line {line}: its psi follows the MRM and cannot also be prescribed; use a heat step (current_ma = 0 to cool)",
                            r.module.get_ref()
                        ),
                    ));
                }
                reprogram(&src, &robot, r, &prefix)?
            }
            (None, Some(f)) => {
                let f = f.get_ref();
                if f.to_deg.is_none() && f.magnitude_mt.is_none() {
                    return Err(src.error(
                        s.name.span(),
                        format!("{prefix}.field"),
                        "a field step needs to_deg and/or magnitude_mt",
                    ));
                }
                let to_angle = match &f.to_deg {
                    Some(a) => Some(
                        src.number(a, &format!("{prefix}.field.to_deg"), |_| true, "an angle in degrees")?.to_radians(),
                    ),
                    None => None,
                };
                let to_magnitude = match &f.magnitude_mt {
                    Some(m) => Some(
                        src.number(m, &format!("{prefix}.field.magnitude_mt"), |x| x >= 0.0, "a magnitude ≥ 0 mT")?
                            * MT,
                    ),
                    None => None,
                };
                Action::Field { to_angle, to_magnitude }
            }
        };
        steps.push(Step { name: sname, action });
    }

    Ok(Scenario {
        name,
        robot,
        model,
        resolution: resolution_deg.to_radians(),
        resolution_magnitude: resolution_mt * MT,
        field_magnitude: magnitude_mt * MT,
        field_angle: angle_deg.to_radians(),
        steps,
        drive,
        resolution_length: resolution_mm * MM,
        interaction,
    })
}

/// Where the value of `key_name` points when it names a built-in (`None`) or a file,
/// relative to the scenario's folder `dir` when relative (the path, which must exist);
/// `what` and `builtins` go into the error.
pub(super) fn builtin_or_file(
    src: &SourceText,
    key: &Spanned<String>,
    dir: Option<&Path>,
    builtins: &[&str],
    (key_name, what): (&str, &str),
) -> Result<Option<std::path::PathBuf>> {
    let given = key.get_ref();
    if builtins.contains(&given.as_str()) {
        return Ok(None);
    }
    let path = match dir {
        Some(d) if Path::new(given).is_relative() => d.join(given),
        _ => Path::new(given).to_path_buf(),
    };
    if !path.is_file() {
        return Err(src.error(
            key.span(),
            key_name,
            format!(
                "'{given}' is neither a built-in {what} ({}) nor a file (looked for {})",
                builtins.join(", "),
                path.display()
            ),
        ));
    }
    Ok(Some(path))
}

fn load_robot(src: &SourceText, key: &Spanned<String>, dir: Option<&Path>) -> Result<Robot> {
    let Some(path) = builtin_or_file(src, key, dir, Robot::BUILTINS, ("robot", "robot"))? else {
        return Robot::builtin(key.get_ref());
    };
    let robot = robot_file::from_path(&path)?;
    robot.validate()?;
    Ok(robot)
}

/// The index of a reprogrammable module named by `module` (errors at its span under `key`).
pub(super) fn module_index(src: &SourceText, robot: &Robot, module_key: &Spanned<String>, key: &str) -> Result<usize> {
    let module = module_key.get_ref();
    let modules: Vec<_> = robot.modules().collect();
    let index = modules.iter().position(|m| &m.name == module).ok_or_else(|| {
        let valid: Vec<&str> = modules.iter().map(|m| m.name.as_str()).collect();
        src.error(
            module_key.span(),
            key,
            format!("robot '{}' has no module '{module}'; modules: {}", robot.name, valid.join(", ")),
        )
    })?;
    if !modules[index].reprogrammable {
        let valid: Vec<&str> = modules.iter().filter(|m| m.reprogrammable).map(|m| m.name.as_str()).collect();
        return Err(src.error(
            module_key.span(),
            key,
            format!(
                "module '{module}' of robot '{}' has a fixed magnet and cannot be reprogrammed; reprogrammable modules: {}",
                robot.name,
                if valid.is_empty() { "none".to_string() } else { valid.join(", ") }
            ),
        ));
    }
    Ok(index)
}

fn reprogram(src: &SourceText, robot: &Robot, r: &RawReprogram, prefix: &str) -> Result<Action> {
    let module = r.module.get_ref();
    let index = module_index(src, robot, &r.module, &format!("{prefix}.reprogram.module"))?;
    let to =
        src.number(&r.to_deg, &format!("{prefix}.reprogram.to_deg"), |_| true, "an angle in degrees")?.to_radians();
    Ok(Action::Reprogram { module: module.clone(), index, to })
}

/// Reads a scenario file; a relative robot path is resolved against the file's folder.
pub fn from_path(path: &Path) -> Result<Scenario> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
    from_toml_str(&text, &path.display().to_string(), path.parent())
}

/// A built-in scenario when `name_or_path` names one, else the file at that path.
pub fn load(name_or_path: &str) -> Result<Scenario> {
    if Scenario::BUILTINS.contains(&name_or_path) {
        return Scenario::builtin(name_or_path);
    }
    let path = Path::new(name_or_path);
    if !path.is_file() {
        return Err(Error::UnknownName {
            what: "scenario (not a built-in name nor an existing file)",
            name: name_or_path.to_string(),
            valid: Scenario::BUILTINS.iter().map(|s| s.to_string()).collect(),
        });
    }
    from_path(path)
}
