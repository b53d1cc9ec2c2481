//! `rmcr branches`: every equilibrium along one control — the branch diagram (folds,
//! branch points, stability) and the hysteresis loop of a quasi-static sweep up and down.

use super::solve::{controls_with_psi, field_from_flags, load_robot, model_parser};
use super::{CliError, CliResult, print_json};
use rmcr::branches::{self, BranchEnd, BranchOptions, Control, Diagram, Origin, SpecialKind, Sweep};
use rmcr::models::{Model, ModelKind, ModelOptions};
use std::path::PathBuf;

/// Flags of `rmcr branches`.
#[derive(clap::Args)]
pub struct Args {
    /// Built-in robot name or robot file (TOML) (default paper-rmcr; with --start SCENARIO
    /// the scenario's robot).
    #[arg(long)]
    pub robot: Option<String>,
    /// Equilibrium model: rod or pcc (default rod; with --start SCENARIO the scenario's).
    #[arg(long, value_parser = model_parser())]
    pub model: Option<ModelKind>,
    /// The control to vary: "psi NAME" (as simulate prints it), field-deg or field-mt.
    #[arg(long, value_name = "CONTROL")]
    pub control: String,
    /// One end of the control's range (degrees, or mT for field-mt).
    #[arg(long, allow_negative_numbers = true)]
    pub from: f64,
    /// The other end of the range.
    #[arg(long, allow_negative_numbers = true)]
    pub to: f64,
    /// Uniform field magnitude, mT (the start's value when the control is field-mt;
    /// default 4, or the scenario's end value with --start SCENARIO).
    #[arg(long, allow_negative_numbers = true)]
    pub field_mt: Option<f64>,
    /// Field direction, degrees CCW from +x (the start's value when the control is
    /// field-deg; default 90, or the scenario's end value).
    #[arg(long, value_parser = super::args::angle_deg, allow_negative_numbers = true)]
    pub field_deg: Option<f64>,
    /// psi of a reprogrammable module, NAME=DEG (repeatable; the start's value for the
    /// module whose psi is the control; with --start SCENARIO it overrides the end's).
    #[arg(long = "psi", value_name = "NAME=DEG", allow_negative_numbers = true)]
    pub psi: Vec<String>,
    /// Where the first branch starts: `straight` (the straight robot ramped to the controls
    /// above), or a scenario (built-in name or file): the state it ends in, contact and
    /// attachment included, followed on to the --field-*/--psi given.
    #[arg(long, value_name = "straight|SCENARIO", default_value = "straight")]
    pub start: String,
    /// Largest continuation step (arclength in rad of shape and control, or mT).
    #[arg(long, default_value_t = 0.2, allow_negative_numbers = true)]
    pub max_step: f64,
    /// Increments of the quasi-static sweep each way (0: no sweep).
    #[arg(long, default_value_t = 720)]
    pub sweep_increments: usize,
    /// Instead of the diagram: every fold of the start's branch followed in --control2,
    /// the curves in the plane of the two controls (where a snap can happen).
    #[arg(long, requires = "control2")]
    pub folds: bool,
    /// The second control of --folds, named like --control.
    #[arg(long, value_name = "CONTROL", requires = "folds")]
    pub control2: Option<String>,
    /// One end of the second control's range (default: the start's value − 45, or 0 mT).
    #[arg(long, allow_negative_numbers = true)]
    pub from2: Option<f64>,
    /// The other end (default: the start's value + 45, or twice the start's mT).
    #[arg(long, allow_negative_numbers = true)]
    pub to2: Option<f64>,
    /// Step of the second control along a fold curve (default 1° or 0.1 mT).
    #[arg(long, allow_negative_numbers = true)]
    pub step2: Option<f64>,
    /// Print the diagram as JSON (docs/json.md, "branches").
    #[arg(long)]
    pub json: bool,
    /// Draw the diagram to this SVG file.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    #[command(flatten)]
    pub figure: super::args::FigureArgs,
}

/// The JSON of `rmcr branches --json`.
#[derive(serde::Serialize)]
struct Output<'a> {
    robot: &'a str,
    model: &'static str,
    start_from: &'a str,
    field_mt: f64,
    field_deg: f64,
    #[serde(flatten)]
    diagram: &'a Diagram,
    sweep: Option<&'a Sweep>,
}

/// The start of `rmcr branches`: the robot, the model, the start's equilibrium and its
/// controls.
struct Start {
    robot: rmcr::robot::Robot,
    kind: ModelKind,
    model: Model,
    state: rmcr::models::ModelState,
    controls: rmcr::models::Controls,
    /// The start's field magnitude (mT) and direction (deg, as given or as the scenario
    /// ramped it).
    field: (f64, f64),
}

/// `--start straight`: the robot of `--robot` ramped from straight to the flags' controls.
fn start_straight(args: &Args) -> Result<Start, CliError> {
    let robot = load_robot(args.robot.as_deref().unwrap_or("paper-rmcr"))?;
    let kind = args.model.unwrap_or(ModelKind::Rod);
    let (mt, deg) = (args.field_mt.unwrap_or(4.0), args.field_deg.unwrap_or(90.0));
    let controls = controls_with_psi(&robot, &args.psi)?.field(field_from_flags(mt, deg)?);
    let model = Model::new(kind, &robot, &ModelOptions::default())?;
    let (state, _) = rmcr::models::ramp_from_straight(&model, &controls)?;
    Ok(Start { robot, kind, model, state, controls, field: (mt, deg) })
}

/// `--start SCENARIO`: the scenario followed to its end, then on to the controls the
/// `--field-*`/`--psi` flags change (one move, as a scenario step).
fn start_scenario(args: &Args, name: &str) -> Result<Start, CliError> {
    if let Some(r) = &args.robot {
        return Err(CliError::Flag(
            format!("--robot {r}"),
            format!("--start {name} gives the robot; --robot applies to --start straight only"),
        ));
    }
    let scenario = super::simulate::load(name).map_err(|e| match e {
        CliError::Flag(_, why) => CliError::Flag(format!("--start {name}"), why),
        e => e,
    })?;
    let kind = super::simulate::model_kind(args.model, &scenario);
    let model = rmcr::scenario::simulate::model(&scenario, kind)?;
    let mut follower = rmcr::scenario::follow::follower_at_end(model, &scenario).map_err(|e| match e {
        rmcr::Error::Invalid { message } => CliError::Flag(format!("--start {name}"), message),
        e => CliError::Lib(e),
    })?;
    let mut to = follower.setpoint().clone();
    if let Some(mt) = args.field_mt {
        field_from_flags(mt, 0.0)?;
        to.magnitude = mt * rmcr::units::MT;
    }
    if let Some(deg) = args.field_deg {
        field_from_flags(0.0, deg)?;
        to.angle = deg.to_radians();
    }
    let named = controls_with_psi(&scenario.robot, &args.psi)?;
    for raw in &args.psi {
        let name = raw.rsplit_once('=').map_or(raw.as_str(), |(n, _)| n).trim();
        if let Some(i) = scenario.robot.modules().position(|m| m.name == name) {
            to.psi[i] = named.psi[i];
        }
    }
    if &to != follower.setpoint() {
        follower.follow_to(&to, &mut |_| {})?;
    }
    let (state, controls) = (follower.model_state().clone(), follower.controls().clone());
    let field = (to.magnitude / rmcr::units::MT, to.angle.to_degrees());
    Ok(Start { robot: scenario.robot.clone(), kind, model: follower.model().clone(), state, controls, field })
}

pub fn run(args: Args) -> CliResult {
    for (flag, v) in [("--from", args.from), ("--to", args.to)] {
        if !v.is_finite() {
            return Err(CliError::Flag(format!("{flag} {v}"), "must be a finite number".into()));
        }
    }
    if args.from == args.to {
        return Err(CliError::Flag(
            format!("--from {} --to {}", args.from, args.to),
            "the range is empty: give two different ends".into(),
        ));
    }
    let options = BranchOptions::default()
        .with_steps(args.max_step, 1e-9)
        .map_err(|e| CliError::Flag(format!("--max-step {}", args.max_step), e.to_string()))?;
    if args.model == Some(ModelKind::Rod3d) {
        return Err(CliError::Flag(
            "--model rod3d".into(),
            "branches are traced under the planar models: rod or pcc".into(),
        ));
    }
    let Start { robot, kind, model, state: start, controls, field: (field_mt, field_deg) } = match args.start.as_str() {
        "straight" => start_straight(&args)?,
        name => start_scenario(&args, name)?,
    };
    if kind == ModelKind::Rod3d {
        return Err(CliError::Flag(
            format!("--start {}", args.start),
            "the scenario's model is rod3d; branches are traced under rod or pcc (give --model)".into(),
        ));
    }
    let control = Control::parse(&args.control, &robot)
        .map_err(|e| CliError::Flag(format!("--control {}", args.control), e.to_string()))?;
    let start_value = control.value(&controls);
    let (lo, hi) = (args.from.min(args.to), args.from.max(args.to));
    if !(lo..=hi).contains(&start_value) {
        let flag = match &control {
            Control::Psi { name, .. } => format!("--psi {name}={start_value}"),
            Control::FieldDirection => format!("--field-deg {start_value}"),
            Control::FieldMagnitude => format!("--field-mt {start_value}"),
        };
        return Err(CliError::Flag(
            flag,
            format!("the start's {} lies outside --from {} --to {}", control.name(), args.from, args.to),
        ));
    }
    if control == Control::FieldMagnitude && (lo < 0.0 || field_mt == 0.0) {
        return Err(CliError::Flag(
            format!("--from {} --to {} --field-mt {field_mt}", args.from, args.to),
            "field-mt as the control needs a range of magnitudes ≥ 0 and a non-zero start (its direction is --field-deg)"
                .into(),
        ));
    }
    let fields = (field_mt, field_deg);
    if args.folds {
        return folds(&args, (&robot, kind, fields), &model, &start, &controls, &control, &options);
    }
    let sweep = match args.sweep_increments {
        0 => None,
        n => Some(branches::sweep(&model, &start, &controls, &control, args.from, args.to, n)?),
    };
    let also = sweep.as_ref().map_or(&[][..], |s| s.states());
    let diagram = branches::diagram_with(&model, &start, &controls, &control, args.from, args.to, &options, also)?;
    if let Some(path) = &args.svg {
        let title = format!("{} — branches along {} ({} model)", robot.name, control.name(), kind.name());
        let doc = crate::figures::branches::svg(&diagram, sweep.as_ref(), &title, 760.0, 520.0);
        super::write_svg_announced(path, &doc, &args.figure.size())?;
    }
    if args.json {
        return print_json(&Output {
            robot: &robot.name,
            model: kind.name(),
            start_from: &args.start,
            field_mt,
            field_deg,
            diagram: &diagram,
            sweep: sweep.as_ref(),
        });
    }
    print_summary(&diagram, sweep.as_ref());
    Ok(())
}

fn print_summary(d: &Diagram, sweep: Option<&Sweep>) {
    let u = d.unit;
    outln!(
        "{} from {} to {} {u} (start at {} {u}): {} branch(es)",
        d.control,
        d.range[0],
        d.range[1],
        d.start,
        d.branches.len()
    );
    for (i, b) in d.branches.iter().enumerate() {
        let stable = b.points.iter().filter(|p| p.unstable == 0).count();
        let ends: Vec<String> = b
            .ends
            .iter()
            .map(|e| match e {
                BranchEnd::Range => "range".to_string(),
                BranchEnd::Closed => "closed".to_string(),
                BranchEnd::Stalled { control } => format!("stalled at {control:.4} {u}"),
            })
            .collect();
        let mut from = match (b.origin, b.from_special) {
            (Origin::BranchPoint, Some(k)) => format!("branch point {k}"),
            (Origin::Sweep, _) => "a state of the sweep".to_string(),
            _ => "the start".to_string(),
        };
        if let Some(c) = b.copy_of {
            from = format!("{from} (branch {c} turned by {}°)", b.shift);
        }
        outln!("  branch {i} from {from}: {} points ({stable} stable), ends: {}", b.points.len(), ends.join(", "));
    }
    for (k, s) in d.special.iter().enumerate() {
        let kind = match s.kind {
            SpecialKind::Fold => "fold",
            SpecialKind::BranchPoint => "branch point",
        };
        outln!(
            "  {k}: {kind} at {:.6} {u}, tip {:.2}° (branch {}; negative eigenvalues {} → {})",
            s.point.control,
            s.point.tip_angle_deg,
            s.branch,
            s.unstable_before,
            s.unstable_after
        );
    }
    if let Some(s) = sweep {
        for (name, leg) in [("up", &s.up), ("down", &s.down)] {
            for j in &leg.jumps {
                outln!(
                    "  sweep {name}: jump at {:.4} {u}, tip {:.2}° → {:.2}°",
                    j.control,
                    j.tip_before_deg,
                    j.tip_after_deg
                );
            }
        }
    }
}

/// `--folds`: the fold curves in the plane of `--control` and `--control2`.
fn folds(
    args: &Args,
    (robot, kind, (field_mt, field_deg)): (&rmcr::robot::Robot, ModelKind, (f64, f64)),
    model: &Model,
    start: &rmcr::models::ModelState,
    controls: &rmcr::models::Controls,
    control: &Control,
    options: &BranchOptions,
) -> CliResult {
    let text = args.control2.clone().unwrap_or_default();
    let control2 =
        Control::parse(&text, robot).map_err(|e| CliError::Flag(format!("--control2 {text}"), e.to_string()))?;
    if &control2 == control {
        return Err(CliError::Flag(
            format!("--control2 {text}"),
            "the second control must differ from --control".into(),
        ));
    }
    let v0 = control2.value(controls);
    let magnitude = control2 == Control::FieldMagnitude;
    let from2 = args.from2.unwrap_or(if magnitude { 0.0 } else { v0 - 45.0 });
    let to2 = args.to2.unwrap_or(if magnitude { 2.0 * v0 } else { v0 + 45.0 });
    let step2 = args.step2.unwrap_or(if magnitude { 0.1 } else { 1.0 });
    for (flag, v) in [("--from2", from2), ("--to2", to2), ("--step2", step2)] {
        if !v.is_finite() {
            return Err(CliError::Flag(format!("{flag} {v}"), "must be a finite number".into()));
        }
    }
    if from2 == to2 || !(step2 > 0.0 && step2 <= (to2 - from2).abs()) {
        return Err(CliError::Flag(
            format!("--from2 {from2} --to2 {to2} --step2 {step2}"),
            "the second range needs two different ends and a step 0 < step ≤ its length".into(),
        ));
    }
    if !(from2.min(to2)..=from2.max(to2)).contains(&v0) || (magnitude && from2.min(to2) < 0.0) {
        return Err(CliError::Flag(
            format!("--from2 {from2} --to2 {to2}"),
            format!("the start's {} ({v0}) must lie in the second range (magnitudes ≥ 0)", control2.name()),
        ));
    }
    let curves = branches::fold_curves(
        model,
        start,
        controls,
        (control, args.from, args.to),
        (&control2, from2, to2),
        step2,
        options,
    )?;
    if let Some(path) = &args.svg {
        let title = format!("{} — fold curves ({} model)", robot.name, kind.name());
        let doc = crate::figures::branches::folds_svg(&curves, &title, 760.0, 520.0);
        super::write_svg_announced(path, &doc, &args.figure.size())?;
    }
    if args.json {
        #[derive(serde::Serialize)]
        struct Out<'a> {
            robot: &'a str,
            model: &'static str,
            start_from: &'a str,
            field_mt: f64,
            field_deg: f64,
            #[serde(flatten)]
            curves: &'a branches::FoldCurves,
        }
        return print_json(&Out {
            robot: &robot.name,
            model: kind.name(),
            start_from: &args.start,
            field_mt,
            field_deg,
            curves: &curves,
        });
    }
    outln!(
        "fold curves of {} ({}) in {} ({}) from {} to {}: {} curve(s)",
        curves.control,
        curves.unit,
        curves.control2,
        curves.unit2,
        curves.range2[0],
        curves.range2[1],
        curves.curves.len()
    );
    for (i, c) in curves.curves.iter().enumerate() {
        let (Some(a), Some(b)) = (c.points.first(), c.points.last()) else { continue };
        outln!(
            "  curve {i}: {} points, from ({:.4}, {:.4}) to ({:.4}, {:.4}), ends {:?}",
            c.points.len(),
            a.control,
            a.control2,
            b.control,
            b.control2,
            c.ends
        );
    }
    Ok(())
}
