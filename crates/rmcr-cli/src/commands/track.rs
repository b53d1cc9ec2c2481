//! `rmcr track`: resolved-rate tracking of a tip path, closed loop on the simulated robot,
//! optionally with a controller whose Young's moduli are off (the library's
//! `inverse::track`; docs/inverse.md, "Tracking").

use super::solve::{controls_with_psi, field_from_flags, load_robot, model_parser};
use super::{CliError, CliResult, print_json};
use crate::figures::chart::{self, Chart, Style};
use crate::figures::style;
use rmcr::inverse::IkStart;
use rmcr::inverse::track::{self, Feedback, TipPath, TrackOptions, TrackResult, Tracker};
use rmcr::models::{Model, ModelKind, ModelOptions, Resolution, Setpoint};
use rmcr::robot::Robot;
use rmcr::units::MT;
use serde_json::{Value, json};
use std::path::PathBuf;

/// Flags of `rmcr track`.
#[derive(clap::Args)]
pub struct Args {
    /// Built-in robot name or robot file (TOML): the plant, and the controller's model
    /// unless --controller-youngs-scale changes it.
    #[arg(long, default_value = "paper-rmcr")]
    pub robot: String,
    /// The path: CSV with t_s, tip_angle_deg and optionally tip_x_mm, tip_y_mm (docs/inverse.md).
    #[arg(long, value_name = "FILE.csv")]
    pub tip_path: PathBuf,
    /// Equilibrium model of the plant and the controller.
    #[arg(long, value_parser = model_parser(), default_value = "rod")]
    pub model: ModelKind,
    /// Free controls, comma separated: field-mt, field-deg, psi:MODULE.
    #[arg(long, default_value = "field-deg", value_name = "LIST")]
    pub free: String,
    /// Start field magnitude, mT (kept when field-mt is not free); the start is reached by
    /// the ramp from straight, as `rmcr solve`.
    #[arg(long, default_value_t = 4.0, value_parser = super::args::field_mt)]
    pub field_mt: f64,
    /// Start field direction, degrees (kept when field-deg is not free).
    #[arg(long, default_value_t = 90.0, value_parser = super::args::angle_deg, allow_negative_numbers = true)]
    pub field_deg: f64,
    /// A module's start psi, NAME=DEG (repeatable; kept when not free).
    #[arg(long = "psi", value_name = "NAME=DEG", allow_negative_numbers = true)]
    pub psi: Vec<String>,
    /// Range of the field magnitude, LO,HI in mT (default 0,8: the paper's coil system).
    #[arg(long, value_name = "LO,HI", default_value = "0,8")]
    pub field_range_mt: String,
    /// The controller's model has every Young's modulus times this factor (a model
    /// mismatch, e.g. 0.8); with a factor other than 1 the open-loop replay of the
    /// controller's own controls is run and reported too.
    #[arg(long, default_value_t = 1.0, value_parser = youngs_scale)]
    pub controller_youngs_scale: f64,
    /// Damping of the least-squares step, relative to diag(JᵀJ).
    #[arg(long, default_value_t = 0.01, value_parser = damping)]
    pub damping: f64,
    /// Weight μ of a pull of the free controls toward their start values (0 ≤ μ ≤ 1e6;
    /// default 0: none). Against the drift along a weakly seen combination of controls when
    /// the path has more rows than free controls (docs/inverse.md, tracking).
    #[arg(long, default_value_t = 0.0, value_parser = damping)]
    pub regularisation: f64,
    /// Print the result as JSON (docs/json.md, "track").
    #[arg(long)]
    pub json: bool,
    /// Draw target and tip against time, and the error, to this SVG file.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    #[command(flatten)]
    pub figure: super::args::FigureArgs,
}

fn youngs_scale(s: &str) -> Result<f64, String> {
    let v: f64 = s.trim().parse().map_err(|_| format!("'{s}' is not a number"))?;
    match v.is_finite() && (0.01..=100.0).contains(&v) {
        true => Ok(v),
        false => Err(format!("{s} is out of range: expected 0.01 ≤ factor ≤ 100")),
    }
}

fn damping(s: &str) -> Result<f64, String> {
    let v: f64 = s.trim().parse().map_err(|_| format!("'{s}' is not a number"))?;
    match v.is_finite() && (0.0..=1e6).contains(&v) {
        true => Ok(v),
        false => Err(format!("{s} is out of range: expected 0 ≤ value ≤ 1e6")),
    }
}

pub fn run(args: Args) -> CliResult {
    let robot = load_robot(&args.robot)?;
    let valid = ["field-mt", "field-deg", "psi:MODULE"];
    let free = super::args::input_list(
        &robot,
        "--free",
        &args.free,
        "free control",
        &["field-mt", "field-deg", "psi"],
        &valid,
    )?;
    let text = rmcr::input::read_text(&args.tip_path)?;
    let path = TipPath::from_csv(&text, &args.tip_path.display().to_string())?;
    let controls = controls_with_psi(&robot, &args.psi)?.field(field_from_flags(args.field_mt, args.field_deg)?);
    let field_range_mt = super::ik::pair("--field-range-mt", &args.field_range_mt)?;
    let start = |robot: &Robot| -> Result<IkStart, CliError> {
        let model = Model::new(args.model, robot, &ModelOptions::default())?;
        Ok(IkStart::straight(model, Resolution::default(), &controls)?)
    };
    let plant = start(&robot)?;
    let mismatch = args.controller_youngs_scale != 1.0;
    let controller = match mismatch {
        true => Some(start(&track::with_youngs_scaled(&robot, args.controller_youngs_scale)?)?),
        false => None,
    };
    let run = |feedback| -> Result<TrackResult, CliError> {
        let options = TrackOptions {
            field_range_mt,
            damping: args.damping,
            regularisation: args.regularisation,
            feedback,
            ..TrackOptions::default()
        };
        let mut tracker = Tracker::new(&plant, controller.as_ref(), &free, &options)?;
        Ok(track::track(&mut tracker, &path)?)
    };
    let closed = run(Feedback::Plant)?;
    let open = match mismatch {
        true => Some(run(Feedback::Controller)?),
        false => None,
    };
    if let Some(file) = &args.svg {
        let doc = figure(&robot, args.model, args.controller_youngs_scale, &closed, open.as_ref());
        super::write_svg_announced(file, &doc, &args.figure.size())?;
    }
    let info = Info { robot: &robot, kind: args.model, file: &args.tip_path, scale: args.controller_youngs_scale };
    if args.json {
        return print_json(&to_json(&info, &closed, open.as_ref()));
    }
    print(&info, &closed, open.as_ref());
    Ok(())
}

struct Info<'a> {
    robot: &'a Robot,
    kind: ModelKind,
    file: &'a PathBuf,
    scale: f64,
}

fn controls_json(robot: &Robot, sp: &Setpoint) -> Value {
    let psi: serde_json::Map<String, Value> =
        robot.modules().zip(&sp.psi).map(|(m, p)| (m.name.clone(), json!(p.to_degrees()))).collect();
    json!({ "field_mt": sp.magnitude / MT, "field_deg": sp.angle.to_degrees(), "psi_deg": psi })
}

fn run_json(robot: &Robot, r: &TrackResult) -> Value {
    let samples: Vec<Value> = r
        .samples
        .iter()
        .map(|s| {
            json!({
                "t_s": s.sample.t_s,
                "line": s.sample.line,
                "target": { "tip_angle_deg": s.sample.target.tip_angle_deg, "tip_position_mm": s.sample.target.tip_position_mm },
                "tip": s.step.tip,
                "model_tip": s.step.model_tip,
                "error_deg": s.error_deg,
                "error_mm": s.error_mm,
                "controls": controls_json(robot, &s.step.setpoint),
                "at_bound": s.step.at_bound,
                "near_fold": s.step.near_fold,
                "events": s.step.events,
            })
        })
        .collect();
    let snaps: Vec<Value> = r.snaps.iter().map(|(t, e)| json!({ "t_s": t, "event": e })).collect();
    json!({
        "feedback": match r.feedback { Feedback::Plant => "plant", Feedback::Controller => "controller" },
        "rms_error_deg": r.rms_deg,
        "max_error_deg": r.max_deg,
        "rms_error_mm": r.rms_mm,
        "max_error_mm": r.max_mm,
        "snaps": snaps,
        "samples": samples,
    })
}

fn to_json(i: &Info, closed: &TrackResult, open: Option<&TrackResult>) -> Value {
    json!({
        "robot": i.robot.name,
        "model": i.kind.name(),
        "tip_path": i.file.display().to_string(),
        "free": closed.free.iter().map(rmcr::inverse::control_name).collect::<Vec<_>>(),
        "controller_youngs_scale": i.scale,
        "closed_loop": run_json(i.robot, closed),
        "open_loop": open.map(|o| run_json(i.robot, o)),
    })
}

fn summary(r: &TrackResult) -> String {
    let mm = match (r.rms_mm, r.max_mm) {
        (Some(a), Some(b)) => format!("; position RMS {a:.3} mm, largest {b:.3} mm"),
        _ => String::new(),
    };
    format!("angle error RMS {:.3}°, largest {:.3}°{mm}", r.rms_deg, r.max_deg)
}

fn print(i: &Info, closed: &TrackResult, open: Option<&TrackResult>) {
    let names: Vec<String> = closed.free.iter().map(rmcr::inverse::control_name).collect();
    outln!(
        "{} ({} model): {} samples of {}, free {}, controller Young's moduli ×{}",
        i.robot.name,
        i.kind.name(),
        closed.samples.len(),
        i.file.display(),
        names.join(", "),
        i.scale
    );
    outln!("closed loop (measured tip fed back): {}", summary(closed));
    if let Some(o) = open {
        outln!("open-loop replay of the controller's own controls: {}", summary(o));
    }
    for (t, e) in &closed.snaps {
        outln!("  snap at t = {t} s ({} {:.3} {})", e.control, e.value, e.unit);
    }
    let bound = closed.samples.iter().filter(|s| s.step.at_bound).count();
    if bound > 0 {
        outln!("  a control was clamped at a bound in {bound} samples");
    }
    let fold = closed.samples.iter().filter(|s| s.step.near_fold).count();
    if fold > 0 {
        outln!("  the controller's model was near a fold in {fold} samples (its Jacobian is then unreliable)");
    }
    outln!("      t_s   target°      tip°   error°  controls");
    for s in &closed.samples {
        let mm = s.error_mm.map(|m| format!(" {m:.3} mm")).unwrap_or_default();
        let values: Vec<String> = s.step.values.iter().map(|v| format!("{v:.3}")).collect();
        outln!(
            "  {:>7.3} {:>9.3} {:>9.3} {:>8.3}{mm}  {}",
            s.sample.t_s,
            s.sample.target.tip_angle_deg,
            s.step.tip.angle_deg,
            s.error_deg,
            values.join(" ")
        );
    }
}

/// Target and tip angle against time, and the error against time (with a position path,
/// the position error too), closed loop and, with a mismatch, the open-loop replay.
fn figure(robot: &Robot, kind: ModelKind, scale: f64, closed: &TrackResult, open: Option<&TrackResult>) -> String {
    let c = |i| style::hex(style::series(i));
    let pts = |r: &TrackResult, f: &dyn Fn(&track::TrackSample) -> f64| -> Vec<[f64; 2]> {
        r.samples.iter().map(|s| [s.sample.t_s, f(s)]).collect()
    };
    let who = format!("{} ({} model), controller moduli ×{scale}", robot.name, kind.name());
    let mut a = Chart::new(&format!("Tip angle: {who}"), "time (s)", "tip angle (°)");
    a.add("closed loop", pts(closed, &|s| s.step.tip.angle_deg), &c(0), Style::Line);
    if let Some(o) = open {
        a.add("open-loop replay", pts(o, &|s| s.step.tip.angle_deg), &c(1), Style::Line);
    }
    // drawn last, dashed, so that it shows over the tips
    a.add("target", pts(closed, &|s| s.sample.target.tip_angle_deg), "#222222", Style::Dashed);
    let mut e = Chart::new("Tracking error", "time (s)", "tip angle − target (°)");
    e.add("closed loop", pts(closed, &|s| s.error_deg), &c(0), Style::Line);
    if let Some(o) = open {
        e.add("open-loop replay", pts(o, &|s| s.error_deg), &c(1), Style::Line);
    }
    let n = closed.samples.len();
    let (t0, t1) = (closed.samples[0].sample.t_s, closed.samples[n - 1].sample.t_s);
    e.add("", vec![[t0, 0.0], [t1, 0.0]], "#888888", Style::Dashed);
    let mut charts = vec![a, e];
    if closed.rms_mm.is_some() {
        let mut p = Chart::new("Position error", "time (s)", "distance from target (mm)");
        p.add("closed loop", pts(closed, &|s| s.error_mm.unwrap_or(f64::NAN)), &c(0), Style::Line);
        if let Some(o) = open {
            p.add("open-loop replay", pts(o, &|s| s.error_mm.unwrap_or(f64::NAN)), &c(1), Style::Line);
        }
        charts.push(p);
    }
    chart::row(&charts, 560.0, 400.0)
}
