//! `rmcr plan`: a scenario of reprogram and field steps that takes the robot from its start
//! to a target tip pose with modules attached, in the least time on a lattice of controls
//! (the library's `planning::plan`; docs/inverse.md, "Planning").

use super::ik::pair;
use super::solve::{field_from_flags, load_robot, model_parser};
use super::{CliError, CliResult, print_json};
use rmcr::inverse::Target;
use rmcr::models::{Model, ModelKind, ModelOptions, Resolution, TipPose};
use rmcr::planning::reach::{self, Heating, Reach};
use rmcr::planning::{self, Move, Plan, PlanOptions, PlanStart, PlanStop, PlanTarget, SnapPolicy};
use rmcr::robot::Robot;
use rmcr::scenario::Scenario;
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

/// Flags of `rmcr plan`.
#[derive(clap::Args)]
pub struct Args {
    /// Target tip angle, degrees CCW from +x, unwrapped along the path (300 is not −60).
    #[arg(long, value_parser = super::args::angle_deg, allow_negative_numbers = true)]
    pub target_tip_deg: f64,
    /// Target tip position too, X,Y in mm.
    #[arg(long, value_name = "X,Y", allow_negative_numbers = true)]
    pub target_tip_mm: Option<String>,
    /// Modules that must be attached (in contact) at the end, comma separated (at least two).
    #[arg(long, value_name = "LIST")]
    pub attached: Option<String>,
    /// Built-in robot name or robot file (TOML); default paper-rmcr. Not with --from SCENARIO.
    #[arg(long)]
    pub robot: Option<String>,
    /// Equilibrium model (default: rod, or the scenario's). Contacts need rod.
    #[arg(long, value_parser = model_parser())]
    pub model: Option<ModelKind>,
    /// Start state: `straight` (the ramp from the straight robot to --field-mt/--field-deg),
    /// or a scenario (built-in name or file) of reprogram and field steps; the plan file
    /// repeats the scenario's steps before its own.
    #[arg(long, default_value = "straight", value_name = "SCENARIO|straight")]
    pub from: String,
    /// From straight: the field magnitude, mT (kept by the lattice).
    #[arg(long, value_parser = super::args::field_mt)]
    pub field_mt: Option<f64>,
    /// From straight: the first field direction, degrees.
    #[arg(long, value_parser = super::args::angle_deg, allow_negative_numbers = true)]
    pub field_deg: Option<f64>,
    /// From straight: largest increment of a followed move, degrees (written as the plan's
    /// resolution_deg; its resolution_mt is a tenth of it in mT).
    #[arg(long, default_value_t = 5.0)]
    pub resolution_deg: f64,
    /// Write the plan, a scenario file that `rmcr simulate` follows, here.
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// Lattice step of the field direction, degrees (0.5 to 180).
    #[arg(long, default_value_t = 30.0)]
    pub field_step_deg: f64,
    /// The field direction stays within ± this of the start's, degrees.
    #[arg(long, default_value_t = 180.0)]
    pub field_span_deg: f64,
    /// Lattice step of each psi, degrees (0.5 to 360).
    #[arg(long, default_value_t = 45.0)]
    pub psi_step_deg: f64,
    /// Field direction slew rate of the coil system, degrees per second.
    #[arg(long, default_value_t = 90.0)]
    pub slew_deg_per_s: f64,
    /// Field magnitudes of the lattice, mT, comma-separated (e.g. 2,4,6; the start's is
    /// added; each within 0 < B ≤ 8). Default: the start's magnitude only.
    #[arg(long, value_name = "B,B,...")]
    pub field_mt_values: Option<String>,
    /// Field magnitude ramp rate of the coil system, mT per second (the cost of a move on
    /// the magnitude axis and of the refinement's magnitude change).
    #[arg(long, default_value_t = 8.0)]
    pub field_mt_per_s: f64,
    /// Snaps on the way: `report` (taken and listed) or `forbid` (never taken).
    #[arg(long, default_value = "report", value_parser = ["report", "forbid"])]
    pub snaps: String,
    /// A lattice node this close to the target angle is refined, degrees.
    #[arg(long, default_value_t = 10.0)]
    pub window_deg: f64,
    /// A lattice node this close to the target position is refined, mm.
    #[arg(long, default_value_t = 5.0)]
    pub window_mm: f64,
    /// Do not refine the last leg by inverse kinematics (the windows are then the tolerances).
    #[arg(long)]
    pub no_refine: bool,
    /// Tip angle tolerance of the refined plan, degrees.
    #[arg(long, default_value_t = 0.01)]
    pub tolerance_deg: f64,
    /// Tip position tolerance, mm.
    #[arg(long, default_value_t = 0.01)]
    pub tolerance_mm: f64,
    /// Most edges followed before giving up (at most 1000000).
    #[arg(long, default_value_t = 20_000)]
    pub max_edges: usize,
    /// Modules whose psi range (and SMA rates) are derived by heating their SMA spring on
    /// the robot from the start (the default MRM mechanism), comma separated; a robot
    /// file's psi_range_deg wins.
    #[arg(long, value_name = "LIST")]
    pub mechanism: Option<String>,
    /// The heating of --mechanism, CURRENT_MA:SECONDS.
    #[arg(long, default_value = "130:8", value_name = "MA:S")]
    pub heat: String,
    /// Print the result as JSON (docs/json.md, "plan").
    #[arg(long)]
    pub json: bool,
}

fn list(text: Option<&str>) -> Vec<String> {
    text.map(|t| t.split(',').map(|s| s.trim().to_string()).filter(|s| !s.is_empty()).collect()).unwrap_or_default()
}

pub fn heating(text: &str) -> Result<Heating, CliError> {
    let bad = |why: String| CliError::Flag(format!("--heat {text}"), why);
    let Some((a, b)) = text.split_once(':') else { return Err(bad("expected CURRENT_MA:SECONDS, e.g. 130:8".into())) };
    let current_ma = super::args::current_ma(a).map_err(bad)?;
    let duration_s = super::args::duration_s(b).map_err(bad)?;
    if current_ma <= 0.0 {
        return Err(bad("the current must be > 0 mA to heat".into()));
    }
    Ok(Heating { current_ma, duration_s, ..Heating::default() })
}

/// `robot` with the reach of every `--mechanism` module (comma separated) derived by heating
/// it on the robot from `start` and set as its psi range where the robot file gives none:
/// the robot, the reaches, and for each whether it was applied.
pub fn with_mechanism(
    robot: &Robot,
    kind: ModelKind,
    options: &ModelOptions,
    start: &PlanStart,
    mechanism: Option<&str>,
    heat: &Heating,
) -> Result<(Robot, Vec<Reach>, Vec<bool>), CliError> {
    let mut reaches: Vec<Reach> = Vec::new();
    let names = list(mechanism);
    if !names.is_empty() {
        let model = Model::new(kind, robot, options)?;
        for m in &names {
            let r = reach::derive(&model, start, m, heat)
                .map_err(|e| CliError::Flag(format!("--mechanism {m}"), e.to_string()))?;
            reaches.push(r);
        }
    }
    let (robot, applied) = reach::with_reach(robot, &reaches)?;
    Ok((robot, reaches, applied))
}

/// The text line of one derived reach.
pub fn reach_text(r: &Reach, applied: bool) -> String {
    format!(
        "reach of {}: psi {:.1}° … {:.1}° by heating ({:.2} s rise, {:.1}°/s heating, {:.1}°/s cooling){}",
        r.module,
        r.range_deg[0],
        r.range_deg[1],
        r.rise_time_s,
        r.heat_rate_deg_per_s,
        r.cool_rate_deg_per_s,
        if applied { "" } else { " — not used: the robot file's psi_range_deg wins" }
    )
}

/// The JSON of the derived reaches.
pub fn reach_json(reaches: &[Reach], applied: &[bool]) -> Value {
    json!(
        reaches
            .iter()
            .zip(applied)
            .map(|(r, a)| json!({
                "module": r.module, "range_deg": r.range_deg, "peak_deg": r.peak_deg,
                "rise_time_s": r.rise_time_s, "return_time_s": r.return_time_s,
                "heat_rate_deg_per_s": r.heat_rate_deg_per_s, "cool_rate_deg_per_s": r.cool_rate_deg_per_s,
                "applied": a,
            }))
            .collect::<Vec<_>>()
    )
}

/// How the plan file names its robot: a built-in name, or the robot file's absolute path.
fn robot_reference(given: &str) -> Result<String, CliError> {
    if !Path::new(given).exists() && Robot::builtin(given).is_ok() {
        return Ok(given.to_string());
    }
    std::fs::canonicalize(given)
        .map(|p| p.display().to_string())
        .map_err(|e| CliError::Flag(format!("--robot {given}"), e.to_string()))
}

/// The robot reference of a start scenario: a built-in scenario's built-in robot, or what
/// the scenario file's `robot` key names (a built-in, or a file beside the scenario).
fn scenario_robot(name: &str, scenario: &Scenario) -> Result<String, CliError> {
    if !Path::new(name).exists() {
        return Ok(scenario.robot.name.clone());
    }
    let key = read_robot_key(name)
        .ok_or_else(|| CliError::Flag(format!("--from {name}"), "cannot find its `robot = \"…\"` line".into()))?;
    let beside = Path::new(name).parent().unwrap_or(Path::new(".")).join(&key);
    if !beside.exists() && Robot::builtin(&key).is_ok() {
        return Ok(key);
    }
    robot_reference(&beside.display().to_string())
}

/// The value of the scenario file's top-level `robot = "…"` line.
fn read_robot_key(path: &str) -> Option<String> {
    let text = std::fs::read_to_string(path).ok()?;
    text.lines().take_while(|l| !l.trim_start().starts_with('[')).find_map(|l| {
        let (k, v) = l.split_once('=')?;
        let v = v.split('#').next()?.trim();
        (k.trim() == "robot" && v.len() >= 2 && v.starts_with('"') && v.ends_with('"'))
            .then(|| v[1..v.len() - 1].to_string())
    })
}

pub fn run(args: Args) -> CliResult {
    let flag = |f: &str, v: &dyn std::fmt::Display, e: rmcr::Error| CliError::Flag(format!("{f} {v}"), e.to_string());
    let target_mm = args.target_tip_mm.as_deref().map(|t| pair("--target-tip-mm", t)).transpose()?;
    let tip = Target::new(args.target_tip_deg, target_mm)?;
    let snaps = if args.snaps == "forbid" { SnapPolicy::Forbid } else { SnapPolicy::Report };
    let mut options = PlanOptions {
        field_step_deg: args.field_step_deg,
        field_span_deg: args.field_span_deg,
        psi_step_deg: args.psi_step_deg,
        slew_deg_per_s: args.slew_deg_per_s,
        field_rate_mt_per_s: args.field_mt_per_s,
        field_mt_values: match &args.field_mt_values {
            Some(t) => t
                .split(',')
                .map(|v| {
                    v.trim().parse::<f64>().map_err(|_| {
                        CliError::Flag(
                            format!("--field-mt-values {t}"),
                            format!("'{}' is not a number of mT", v.trim()),
                        )
                    })
                })
                .collect::<Result<Vec<f64>, CliError>>()?,
            None => Vec::new(),
        },
        snaps,
        window_deg: args.window_deg,
        window_mm: args.window_mm,
        refine: !args.no_refine,
        tolerance_deg: args.tolerance_deg,
        tolerance_mm: args.tolerance_mm,
        max_edges: args.max_edges,
        ..PlanOptions::default()
    };
    options.check().map_err(|e| CliError::Flag("plan options".into(), e.to_string()))?;
    let heat = heating(&args.heat)?;
    let (robot, kind, start, from, robot_ref, interaction) = match args.from.as_str() {
        "straight" => {
            let given = args.robot.clone().unwrap_or_else(|| "paper-rmcr".into());
            let robot = load_robot(&given)?;
            let r = args.resolution_deg;
            let res = Resolution::from_deg_mt(r, r / 10.0).map_err(|e| flag("--resolution-deg", &r, e))?;
            let (mt, deg) = (args.field_mt.unwrap_or(4.0), args.field_deg.unwrap_or(90.0));
            field_from_flags(mt, deg)?;
            let start = PlanStart::straight(&robot, mt, deg, res)?;
            let kind = args.model.unwrap_or(ModelKind::Rod);
            (robot, kind, start, "straight".to_string(), robot_reference(&given)?, Default::default())
        }
        name => {
            let given = [
                (args.robot.is_some(), "--robot"),
                (args.field_mt.is_some(), "--field-mt"),
                (args.field_deg.is_some(), "--field-deg"),
            ];
            if let Some((_, f)) = given.iter().find(|(g, _)| *g) {
                return Err(CliError::Flag(
                    format!("--from {name}"),
                    format!("{f} applies to --from straight only: the scenario gives the robot and the start controls"),
                ));
            }
            let scenario = super::simulate::load(name)?;
            let start = PlanStart::from_scenario(&scenario).map_err(|e| flag("--from", &name, e))?;
            let kind = super::simulate::model_kind(args.model, &scenario);
            let reference = scenario_robot(name, &scenario)?;
            (scenario.robot.clone(), kind, start, scenario.name.clone(), reference, scenario.interaction)
        }
    };
    let attached = list(args.attached.as_deref());
    let target = PlanTarget::new(&robot, tip, attached.clone())
        .map_err(|e| flag("--attached", &args.attached.clone().unwrap_or_default(), e))?;
    if !attached.is_empty() && kind == ModelKind::Pcc {
        return Err(CliError::Flag(
            "--attached".into(),
            "the pcc model has no contact: plan attached modules with --model rod".into(),
        ));
    }
    let model_options = ModelOptions::default().with_interaction_model(interaction);
    let (robot, reaches, applied) =
        with_mechanism(&robot, kind, &model_options, &start, args.mechanism.as_deref(), &heat)?;
    for (r, a) in reaches.iter().zip(&applied) {
        if *a {
            options.module_rates.push((r.module.clone(), [r.heat_rate_deg_per_s, r.cool_rate_deg_per_s]));
        }
    }
    let model = Model::new(kind, &robot, &model_options)?;
    let plan = planning::plan(model, &start, &target, &options)?;
    let mut written = None;
    if plan.reached() {
        let mut scenario = plan.scenario(&start);
        scenario.name = args.out.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or("plan".into());
        let comment = vec![
            format!(
                "Written by `rmcr plan` ({} model, from {from}): tip {}°{}{}, {:.2} s on the lattice's clock.",
                kind.name(),
                target.tip.tip_angle_deg,
                target.tip.tip_position_mm.map(|p| format!(" at ({}, {}) mm", p[0], p[1])).unwrap_or_default(),
                if attached.is_empty() { String::new() } else { format!(" with {} attached", attached.join(", ")) },
                plan.total_s
            ),
            "`rmcr simulate` of this file follows the plan's path.".into(),
        ];
        let text = planning::scenario_toml(&scenario, &robot_ref, kind.name(), &comment);
        std::fs::write(&args.out, text)
            .map_err(|e| CliError::Other(format!("cannot write {}: {e}", args.out.display())))?;
        written = Some(args.out.display().to_string());
    }
    if args.json {
        print_json(&to_json(&robot, kind, &from, &plan, &reaches, &applied, written.as_deref()))?;
    } else {
        print(&robot, kind, &from, &plan, &reaches, &applied, written.as_deref());
    }
    match plan.reached() {
        true => Ok(()),
        false => Err(CliError::Other(format!("no plan: {}; nothing written", plan.stop.describe()))),
    }
}

fn stop_kind(s: PlanStop) -> &'static str {
    match s {
        PlanStop::Reached => "reached",
        PlanStop::Exhausted => "exhausted",
        PlanStop::EdgeLimit => "edge_limit",
    }
}

fn move_json(m: &planning::PlanMove) -> Value {
    let mut v = match &m.action {
        Move::Field { to_deg, magnitude_mt } => {
            json!({ "kind": "field", "to_deg": to_deg, "magnitude_mt": magnitude_mt })
        }
        Move::Reprogram { module, to_deg, .. } => json!({ "kind": "reprogram", "module": module, "to_deg": to_deg }),
    };
    v["cost_s"] = json!(m.cost_s);
    v["tip"] = json!(m.tip);
    v["contacts"] = json!(m.contacts);
    v["events"] = json!(m.events);
    v["refined"] = json!(m.refined);
    v
}

/// The JSON of `rmcr plan --json` (docs/json.md, "plan").
pub fn to_json(
    robot: &Robot,
    kind: ModelKind,
    from: &str,
    p: &Plan,
    reaches: &[Reach],
    applied: &[bool],
    out: Option<&str>,
) -> Value {
    json!({
        "robot": robot.name,
        "model": kind.name(),
        "from": from,
        "target": {
            "tip_angle_deg": p.target.tip.tip_angle_deg,
            "tip_position_mm": p.target.tip.tip_position_mm,
            "attached": p.target.attached,
        },
        "reached": p.reached(),
        "stop": { "kind": stop_kind(p.stop), "message": p.stop.describe() },
        "total_s": p.total_s,
        "tip": p.tip,
        "error_deg": p.error_deg,
        "error_mm": p.error_mm,
        "attached": p.attached,
        "contacts": p.contacts,
        "snaps": p.snaps().count(),
        "moves": p.moves.iter().map(move_json).collect::<Vec<_>>(),
        "search": { "nodes": p.nodes, "expanded": p.expanded, "edges": p.edges },
        "lattice": p.axes.iter().map(|(n, a)| json!({ "control": n, "values_deg": a })).collect::<Vec<_>>(),
        "reach": reach_json(reaches, applied),
        "out": out,
    })
}

fn tip_text(t: &TipPose) -> String {
    format!("tip {:.3}° at ({:.3}, {:.3}) mm", t.angle_deg, t.position_mm[0], t.position_mm[1])
}

fn print(robot: &Robot, kind: ModelKind, from: &str, p: &Plan, reaches: &[Reach], applied: &[bool], out: Option<&str>) {
    let t = &p.target;
    outln!(
        "{} ({} model), from {from}: target tip {}°{}{}",
        robot.name,
        kind.name(),
        t.tip.tip_angle_deg,
        t.tip.tip_position_mm.map(|q| format!(" at ({}, {}) mm", q[0], q[1])).unwrap_or_default(),
        if t.attached.is_empty() { String::new() } else { format!(", {} attached", t.attached.join(" and ")) }
    );
    for (r, a) in reaches.iter().zip(applied) {
        outln!("{}", reach_text(r, *a));
    }
    outln!("{} ({} lattice nodes, {} edges followed)", p.stop.describe(), p.nodes, p.edges);
    for (k, m) in p.moves.iter().enumerate() {
        let what = match &m.action {
            Move::Field { to_deg, magnitude_mt: None } => format!("field to {to_deg:.3}°"),
            Move::Field { to_deg, magnitude_mt: Some(b) } => format!("field to {to_deg:.3}°, {b:.3} mT"),
            Move::Reprogram { module, to_deg, .. } => format!("psi {module} to {to_deg:.3}°"),
        };
        let refined = if m.refined { " (refinement)" } else { "" };
        outln!("{:>3}. {what}{refined}: {:.2} s, {}", k + 1, m.cost_s, tip_text(&m.tip));
        for e in &m.events {
            outln!("     event {:?} at {} {:.3} {}", e.event.kind, e.control, e.value, e.unit);
        }
    }
    let mm = p.error_mm.map(|e| format!(", {e:.3} mm")).unwrap_or_default();
    outln!(
        "end: {}, error {:.4}°{mm}; {} s in all; {} snap(s); contacts: {}",
        tip_text(&p.tip),
        p.error_deg,
        format_args!("{:.2}", p.total_s),
        p.snaps().count(),
        if p.contacts.is_empty() {
            "none".to_string()
        } else {
            p.contacts.iter().map(|[a, b]| format!("{a}–{b}")).collect::<Vec<_>>().join(", ")
        }
    );
    if let Some(f) = out {
        outln!("wrote {f} (rmcr simulate {f})");
    }
}
