//! Reading scenario files (TOML; docs/scenarios.md), with the same located errors as robot
//! files: unknown keys are errors, every number is checked against its documented bound
//! ([`crate::input::bounds`]), and every error names the file, line and key. The steps are
//! read in [`steps`] (reprogram, field and heat steps; the coil and move steps of real
//! sources in [`super::drive`]); [`work`] estimates what following the scenario costs and
//! refuses it beyond the documented limits before anything runs.

pub mod obstacles;
mod steps;
pub mod work;

use super::Scenario;
use super::drive::{self, RawCoils};
use crate::Result;
use crate::input::bounds::{ANGLE_DEG, Bound, FIELD_MT, MAX_STEPS, RESOLUTION_DEG, RESOLUTION_MM, RESOLUTION_MT};
use crate::input::{self, SourceText};
use crate::models::ModelKind;
use crate::models::rod::InteractionModel;
use crate::robot::Robot;
use crate::robot::file as robot_file;
use crate::units::{MM, MT};
use serde::Deserialize;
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
    steps: Vec<steps::RawStep>,
    #[serde(default)]
    obstacles: Vec<obstacles::RawObstacle>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawField {
    magnitude_mt: Option<Spanned<f64>>,
    angle_deg: Option<Spanned<f64>>,
}

/// Parses a scenario from TOML text. `file` names the source in errors; a robot given as a
/// path is resolved against `dir` (the scenario file's folder), or the working directory.
pub fn from_toml_str(text: &str, file: &str, dir: Option<&Path>) -> Result<Scenario> {
    let src = SourceText::new(text, file);
    let raw: RawScenario = src.parse()?;
    let name = raw.name.map(|n| n.into_inner()).unwrap_or_else(|| input::stem_or(file, "scenario"));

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

    // No `model` key: the rod model, as for the built-ins and `rmcr solve` (rod3d when the
    // scenario has obstacles or turns the field out of the x–y plane, see below).
    let mut model = match &raw.model {
        None => ModelKind::Rod,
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
    let resolution = |v: &Option<Spanned<f64>>, key: &str, bound: &Bound, default: f64| match v {
        Some(r) => src.bounded(r, key, bound),
        None => Ok(default),
    };
    let resolution_mm = resolution(&raw.resolution_mm, "resolution_mm", &RESOLUTION_MM, drive::DEFAULT_RESOLUTION_MM)?;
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
    if let (InteractionModel::Exact, ModelKind::Rod3d, Some(i)) = (interaction, model, &raw.interaction) {
        return Err(src.error(
            i.span(),
            "interaction",
            "interaction = \"exact\" needs model = \"rod\" (rod3d takes point dipoles only)",
        ));
    }
    let resolution_deg = resolution(&raw.resolution_deg, "resolution_deg", &RESOLUTION_DEG, DEFAULT_RESOLUTION_DEG)?;
    let resolution_mt = resolution(&raw.resolution_mt, "resolution_mt", &RESOLUTION_MT, DEFAULT_RESOLUTION_MT)?;
    let (mut magnitude_mt, mut angle_deg) = (0.0, 90.0);
    if let Some(f) = &raw.field {
        if let Some(m) = &f.magnitude_mt {
            magnitude_mt = src.number(
                m,
                "field.magnitude_mt",
                |x| FIELD_MT.contains(x),
                &format!("{} (reverse the field with angle_deg)", FIELD_MT.describe("magnitude")),
            )?;
        }
        if let Some(a) = &f.angle_deg {
            angle_deg = src.bounded(a, "field.angle_deg", &ANGLE_DEG)?;
        }
    }

    if raw.steps.is_empty() {
        return Err(src.error_no_line("steps", "the scenario has no steps; add [[steps]] tables with reprogram = { module, to_deg } or field = { to_deg | magnitude_mt }"));
    }
    src.at_most("steps", raw.steps.len(), MAX_STEPS, "steps")?;
    let steps = steps::parse_steps(&src, &robot, drive.as_ref(), &raw.steps)?;
    let obstacles = obstacles::parse_obstacles(&src, &raw.obstacles)?;
    if let Some(why) = super::needs_rod3d(&steps, &obstacles) {
        match &raw.model {
            None => model = ModelKind::Rod3d,
            Some(m) if model != ModelKind::Rod3d => {
                return Err(src.error(
                    m.span(),
                    "model",
                    format!("the {} model is planar, but {why}: that needs model = \"rod3d\"", model.name()),
                ));
            }
            Some(_) => {}
        }
    }

    let scenario = Scenario {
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
        obstacles,
    };
    let keys = work::Keys {
        resolution_deg: raw.resolution_deg.as_ref().map(|r| r.span()),
        resolution_mt: raw.resolution_mt.as_ref().map(|r| r.span()),
        resolution_mm: raw.resolution_mm.as_ref().map(|r| r.span()),
    };
    work::check(&src, &scenario, &keys)?;
    Ok(scenario)
}

fn load_robot(src: &SourceText, key: &Spanned<String>, dir: Option<&Path>) -> Result<Robot> {
    let Some(path) = input::builtin_or_file_in(src, key, "robot", dir, &input::ROBOTS)? else {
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

/// Reads a scenario file; a relative robot path is resolved against the file's folder.
pub fn from_path(path: &Path) -> Result<Scenario> {
    from_toml_str(&input::read_text(path)?, &path.display().to_string(), path.parent())
}

/// A built-in scenario when `name_or_path` names one, else the file at that path.
pub fn load(name_or_path: &str) -> Result<Scenario> {
    input::builtin_or_path(name_or_path, &input::SCENARIOS, Scenario::builtin, from_path)
}
