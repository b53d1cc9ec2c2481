//! `rmcr ik`: controls that put the tip at a target, along a path from a start state
//! (the library's `inverse::solve`; docs/inverse.md).

use super::plan::{reach_json, reach_text, with_mechanism};
use super::solve::{controls_with_psi, field_from_flags, load_robot, model_parser};
use super::{CliError, CliResult, print_json};
use rmcr::inverse::{self, Attempt, IkOptions, IkResult, IkStart, PathKind, Solution, Stop, Target};
use rmcr::models::{Model, ModelKind, ModelOptions, Resolution, Setpoint};
use rmcr::planning::PlanStart;
use rmcr::robot::Robot;
use rmcr::sensitivity::Input;
use rmcr::units::MT;
use serde_json::{Value, json};

/// Flags of `rmcr ik`.
#[derive(clap::Args)]
pub struct Args {
    /// Target tip angle, degrees CCW from +x, unwrapped along the path (300 is not −60).
    #[arg(long, value_parser = super::args::angle_deg, allow_negative_numbers = true)]
    pub target_tip_deg: f64,
    /// Target tip position too, X,Y in mm (1 mm of position weighs as 1° of angle).
    #[arg(long, value_name = "X,Y", allow_negative_numbers = true)]
    pub target_tip_mm: Option<String>,
    /// Built-in robot name or robot file (TOML); default paper-rmcr. Not with --from
    /// SCENARIO (the scenario names its robot).
    #[arg(long)]
    pub robot: Option<String>,
    /// Equilibrium model (default: rod, or the scenario's).
    #[arg(long, value_parser = model_parser())]
    pub model: Option<ModelKind>,
    /// Start state: `straight` (every path begins with the ramp from the straight robot, as
    /// `rmcr solve`), or a scenario (built-in name or file) of reprogram and field steps,
    /// whose end state every path starts from.
    #[arg(long, default_value = "straight", value_name = "SCENARIO|straight")]
    pub from: String,
    /// Free controls, comma separated: field-mt, field-deg, psi:MODULE.
    #[arg(long, default_value = "field-deg", value_name = "LIST")]
    pub free: String,
    /// From straight: first field magnitude, mT (the value kept when field-mt is not free).
    #[arg(long, value_parser = super::args::field_mt)]
    pub field_mt: Option<f64>,
    /// From straight: first field direction, degrees (kept when field-deg is not free).
    #[arg(long, value_parser = super::args::angle_deg, allow_negative_numbers = true)]
    pub field_deg: Option<f64>,
    /// From straight: a module's first psi, NAME=DEG (repeatable; kept when not free).
    #[arg(long = "psi", value_name = "NAME=DEG", allow_negative_numbers = true)]
    pub psi: Vec<String>,
    /// Range of the field magnitude, LO,HI in mT (default 0,8: the paper's coil system).
    #[arg(long, value_name = "LO,HI", default_value = "0,8")]
    pub field_range_mt: String,
    /// Number of starts (the start's controls, then points spread over the bounds).
    #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u16).range(1..=64))]
    pub starts: u16,
    /// Tip angle tolerance, degrees.
    #[arg(long, default_value_t = 0.01)]
    pub tolerance_deg: f64,
    /// Tip position tolerance, mm.
    #[arg(long, default_value_t = 0.01)]
    pub tolerance_mm: f64,
    /// Modules whose psi range is derived by heating their SMA spring on the robot from the
    /// start, comma separated (as `rmcr plan --mechanism`); a robot file's psi_range_deg wins.
    #[arg(long, value_name = "LIST")]
    pub mechanism: Option<String>,
    /// The heating of --mechanism, CURRENT_MA:SECONDS.
    #[arg(long, default_value = "130:8", value_name = "MA:S")]
    pub heat: String,
    /// Print the result as JSON (docs/json.md, "ik").
    #[arg(long)]
    pub json: bool,
}

/// Two numbers `A,B` of flag `flag`.
pub fn pair(flag: &str, text: &str) -> Result<[f64; 2], CliError> {
    let bad = |why: &str| CliError::Flag(format!("{flag} {text}"), why.to_string());
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 2 {
        return Err(bad("expected two numbers, A,B"));
    }
    let mut out = [0.0f64; 2];
    for (o, p) in out.iter_mut().zip(&parts) {
        *o = p.parse().map_err(|_| bad(&format!("'{p}' is not a number")))?;
        if !o.is_finite() {
            return Err(bad("the numbers must be finite"));
        }
    }
    Ok(out)
}

/// The free controls of `--free`.
fn free_list(robot: &Robot, text: &str) -> Result<Vec<Input>, CliError> {
    let valid = ["field-mt", "field-deg", "psi:MODULE"];
    super::args::input_list(robot, "--free", text, "free control", &["field-mt", "field-deg", "psi"], &valid)
}

pub fn run(args: Args) -> CliResult {
    let target_mm = args.target_tip_mm.as_deref().map(|t| pair("--target-tip-mm", t)).transpose()?;
    let target = Target::new(args.target_tip_deg, target_mm)?;
    let field_range_mt = pair("--field-range-mt", &args.field_range_mt)?;
    let options = IkOptions {
        field_range_mt,
        starts: args.starts as usize,
        tolerance_deg: args.tolerance_deg,
        tolerance_mm: args.tolerance_mm,
        ..IkOptions::default()
    };
    let heat = super::plan::heating(&args.heat)?;
    let mechanism = args.mechanism.as_deref();
    let (robot, kind, start, from, reaches) = match args.from.as_str() {
        "straight" => {
            let robot = load_robot(args.robot.as_deref().unwrap_or("paper-rmcr"))?;
            let kind = args.model.unwrap_or(ModelKind::Rod);
            let (mt, deg) = (args.field_mt.unwrap_or(4.0), args.field_deg.unwrap_or(90.0));
            let controls = controls_with_psi(&robot, &args.psi)?.field(field_from_flags(mt, deg)?);
            // a derived reach is heated from the start: the robot at the start's psi
            let mut at_start = robot.clone();
            for (m, p) in robot.modules().zip(&controls.psi).filter(|(m, _)| m.reprogrammable) {
                at_start.set_psi(&m.name, *p)?;
            }
            let plan_start = PlanStart::straight(&at_start, mt, deg, Resolution::default())?;
            let (robot, reaches, applied) =
                with_mechanism(&robot, kind, &ModelOptions::default(), &plan_start, mechanism, &heat)?;
            let model = Model::new(kind, &robot, &ModelOptions::default())?;
            let start = IkStart::straight(model, Resolution::default(), &controls)?;
            (robot, kind, start, "straight".to_string(), (reaches, applied))
        }
        name => {
            let given = [
                (args.robot.is_some(), "--robot"),
                (args.field_mt.is_some(), "--field-mt"),
                (args.field_deg.is_some(), "--field-deg"),
                (!args.psi.is_empty(), "--psi"),
            ];
            if let Some((_, flag)) = given.iter().find(|(g, _)| *g) {
                return Err(CliError::Flag(
                    format!("--from {name}"),
                    format!(
                        "{flag} applies to --from straight only: the scenario gives the robot and the start controls"
                    ),
                ));
            }
            let scenario = super::simulate::load(name)?;
            let kind = super::simulate::model_kind(args.model, &scenario);
            let options = ModelOptions::default().with_interaction_model(scenario.interaction);
            let plan_start = PlanStart::from_scenario(&scenario)?;
            let (robot, reaches, applied) =
                with_mechanism(&scenario.robot, kind, &options, &plan_start, mechanism, &heat)?;
            let model = Model::new(kind, &robot, &options)?;
            let follower = rmcr::scenario::follow::follower_at_end(model, &scenario)?;
            (robot, kind, IkStart::at(&follower), scenario.name.clone(), (reaches, applied))
        }
    };
    let free = free_list(&robot, &args.free)?;
    let result = inverse::solve(&start, &free, &target, &options)?;
    if args.json {
        let mut v = to_json(&robot, kind, &from, &result);
        if !reaches.0.is_empty() {
            v["reach"] = reach_json(&reaches.0, &reaches.1);
        }
        return print_json(&v);
    }
    for (r, a) in reaches.0.iter().zip(&reaches.1) {
        outln!("{}", reach_text(r, *a));
    }
    print(&robot, kind, &from, &result);
    Ok(())
}

/// The controls of a setpoint, file units.
fn controls_json(robot: &Robot, sp: &Setpoint) -> Value {
    let psi: serde_json::Map<String, Value> =
        robot.modules().zip(&sp.psi).map(|(m, p)| (m.name.clone(), json!(p.to_degrees()))).collect();
    json!({ "field_mt": sp.magnitude / MT, "field_deg": sp.angle.to_degrees(), "psi_deg": psi })
}

fn stop_json(stop: &Stop) -> Value {
    let mut v = match stop {
        Stop::Reached => json!({ "kind": "reached" }),
        Stop::Bound { control, side, value, unit } => {
            json!({ "kind": "bound", "control": control, "side": side, "value": value, "unit": unit })
        }
        Stop::Fold { fold_margin, snapped } => {
            json!({ "kind": "fold", "fold_margin": fold_margin, "snapped": snapped })
        }
        Stop::LocalMinimum => json!({ "kind": "local_minimum" }),
        Stop::IterationLimit => json!({ "kind": "iteration_limit" }),
        Stop::Failed(_) => json!({ "kind": "failed" }),
    };
    v["message"] = json!(stop.describe());
    v
}

fn attempt_json(robot: &Robot, a: &Attempt) -> Value {
    json!({
        "start": a.start,
        "controls": controls_json(robot, &a.setpoint),
        "tip": a.tip,
        "error_deg": a.error_deg,
        "error_mm": a.error_mm,
        "iterations": a.iterations,
        "evaluations": a.evaluations,
        "stop": stop_json(&a.stop),
    })
}

fn solution_json(robot: &Robot, s: &Solution) -> Value {
    json!({
        "controls": controls_json(robot, &s.attempt.setpoint),
        "tip": s.checked_tip,
        "error_deg": s.checked_error_deg,
        "error_mm": s.checked_error_mm,
        "path": {
            "kind": match s.path_kind { PathKind::Direct => "direct", PathKind::Waypoints => "waypoints" },
            "points": s.path.iter().map(|p| controls_json(robot, p)).collect::<Vec<_>>(),
        },
        "events": s.events,
        "start": s.attempt.start,
        "iterations": s.attempt.iterations,
    })
}

/// The JSON of `rmcr ik --json` (docs/json.md, "ik").
pub fn to_json(robot: &Robot, kind: ModelKind, from: &str, r: &IkResult) -> Value {
    json!({
        "robot": robot.name,
        "model": kind.name(),
        "from": from,
        "target": { "tip_angle_deg": r.target.tip_angle_deg, "tip_position_mm": r.target.tip_position_mm },
        "free": r.free.iter().map(inverse::control_name).collect::<Vec<_>>(),
        "reached": !r.solutions.is_empty(),
        "solutions": r.solutions.iter().map(|s| solution_json(robot, s)).collect::<Vec<_>>(),
        "closest": r.closest.as_ref().map(|a| attempt_json(robot, a)),
        "attempts": r.attempts.iter().map(|a| attempt_json(robot, a)).collect::<Vec<_>>(),
    })
}

fn controls_text(robot: &Robot, free: &[Input], sp: &Setpoint) -> String {
    free.iter()
        .map(|i| match i {
            Input::FieldMagnitude => format!("field {:.3} mT", sp.magnitude / MT),
            Input::FieldDirection => format!("field direction {:.3}°", sp.angle.to_degrees()),
            Input::Psi { index, .. } => {
                let name = robot.modules().nth(*index).map(|m| m.name.clone()).unwrap_or_default();
                format!("psi {name} {:.3}°", sp.psi[*index].to_degrees())
            }
            other => other.name(),
        })
        .collect::<Vec<_>>()
        .join(", ")
}

fn tip_text(tip: &rmcr::models::TipPose) -> String {
    format!("tip {:.3}° at ({:.3}, {:.3}) mm", tip.angle_deg, tip.position_mm[0], tip.position_mm[1])
}

fn print(robot: &Robot, kind: ModelKind, from: &str, r: &IkResult) {
    let names: Vec<String> = r.free.iter().map(inverse::control_name).collect();
    let at = r.target.tip_position_mm.map(|p| format!(" at ({}, {}) mm", p[0], p[1])).unwrap_or_default();
    outln!(
        "{} ({} model), from {from}: target tip {}°{at}, free {}",
        robot.name,
        kind.name(),
        r.target.tip_angle_deg,
        names.join(", ")
    );
    for (k, s) in r.solutions.iter().enumerate() {
        let path = match (s.path_kind, from) {
            (PathKind::Direct, "straight") => "the ramp from straight (as rmcr solve)".to_string(),
            (PathKind::Direct, _) => "one move from the start".to_string(),
            (PathKind::Waypoints, _) => format!("{} waypoints (the direct path ends on another branch)", s.path.len()),
        };
        outln!("solution {}: {}", k + 1, controls_text(robot, &r.free, &s.attempt.setpoint));
        outln!("  {}, checked along {path}", tip_text(&s.checked_tip));
        for e in &s.events {
            outln!("  event {:?} at {} {:.3} {}", e.event.kind, e.control, e.value, e.unit);
        }
    }
    if let Some(c) = &r.closest {
        outln!("unreachable: no start met the target");
        outln!("closest: {} with {}", tip_text(&c.tip), controls_text(robot, &r.free, &c.setpoint));
        let mm = c.error_mm.map(|mm| format!(", {mm:.3} mm")).unwrap_or_default();
        outln!("  error {:.3}°{mm}; {}", c.error_deg, c.stop.describe());
    }
}
