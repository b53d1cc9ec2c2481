//! `rmcr solve`: one equilibrium, reached by ramping the field from the straight robot.

use super::{CliError, CliResult, print_json};
use crate::figures::robot::{Scene, svg};
use clap::builder::{PossibleValuesParser, TypedValueParser};
use rmcr::models::rod::{self, RodOptions};
use rmcr::models::rod3d::Rod3dOptions;
use rmcr::models::{Controls, Model, ModelKind, ModelOptions};
use rmcr::robot::{Robot, file};
use rmcr::units::MT;
use std::path::PathBuf;

/// The `--model` flag's parser: the library's model names ([`ModelKind::ALL`]).
pub fn model_parser() -> impl TypedValueParser<Value = ModelKind> {
    let names = ModelKind::ALL.iter().map(|k| clap::builder::PossibleValue::new(k.name()).help(k.description()));
    PossibleValuesParser::new(names).try_map(|name| ModelKind::from_name(&name))
}

/// Flags of `rmcr solve`.
#[derive(clap::Args)]
pub struct Args {
    /// Built-in robot name or robot file (TOML).
    #[arg(long, default_value = "paper-rmcr")]
    pub robot: String,
    /// Equilibrium model.
    #[arg(long, value_parser = model_parser(), default_value = "rod")]
    pub model: ModelKind,
    /// Uniform field magnitude, mT.
    #[arg(long, default_value_t = 4.0, allow_negative_numbers = true)]
    pub field_mt: f64,
    /// Field direction, degrees CCW from +x.
    #[arg(long, default_value_t = 90.0, value_parser = super::args::angle_deg, allow_negative_numbers = true)]
    pub field_deg: f64,
    /// Body-frame magnetisation angle of a reprogrammable module, NAME=DEG (repeatable;
    /// modules not named keep the robot file's moment_angle_deg).
    #[arg(long = "psi", value_name = "NAME=DEG", allow_negative_numbers = true)]
    pub psi: Vec<String>,
    /// Rod models (rod, rod3d): gravity on, along this direction in degrees (default −90: −y).
    #[arg(long, value_name = "DEG", num_args = 0..=1, default_missing_value = "-90", allow_negative_numbers = true,
          value_parser = super::args::angle_deg)]
    pub gravity: Option<f64>,
    /// Rod models: switch the magnet–magnet interaction off.
    #[arg(long)]
    pub no_interaction: bool,
    /// Rod model: module–module interaction from point dipoles or the exact ring fields (rod3d:
    /// dipoles only).
    #[arg(long, value_name = "dipole|exact")]
    pub interaction: Option<String>,
    /// Rod models: switch contact between bodies off.
    #[arg(long)]
    pub no_contact: bool,
    /// Rod models: elements per millimetre of flexible segment.
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    pub elements_per_mm: Option<f64>,
    /// Also the derivatives of the tip, the modules' poses and the contact forces with
    /// respect to every control and parameter, with the Hessian's conditioning
    /// (docs/json.md, "sensitivities"; docs/inverse.md).
    #[arg(long)]
    pub sensitivities: bool,
    /// Rod model: the field comes from this coil system (built-in set name or sources file
    /// with one helmholtz-system) instead of a uniform field: --field-mt/--field-deg set its
    /// centre field (currents I = G⁻¹B), and --sensitivities then gives d/d(current) of each
    /// pair instead of the uniform field's.
    #[arg(long, value_name = "NAME|FILE")]
    pub sources: Option<String>,
    /// With --sources: where the coil system's centre is, X,Y,Z in mm (default: the middle
    /// of the straight robot).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true, requires = "sources")]
    pub sources_offset_mm: Option<String>,
    /// Print the equilibrium as JSON (docs/json.md, "solve"; with --model rod3d the 3D report,
    /// docs/json.md "solve --model rod3d").
    #[arg(long)]
    pub json: bool,
    /// Draw the equilibrium to this SVG file (with --model rod3d: three projections and an
    /// oblique view, to scale).
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    #[command(flatten)]
    pub figure: super::args::FigureArgs,
}

/// Loads the robot named by `--robot`.
pub fn load_robot(robot: &str) -> Result<Robot, CliError> {
    file::load(robot).map_err(|e| match e {
        rmcr::Error::UnknownName { .. } => CliError::Flag(format!("--robot {robot}"), e.to_string()),
        e => CliError::Lib(e),
    })
}

/// The controls of `robot` with every `--psi NAME=DEG` applied.
pub fn controls_with_psi(robot: &Robot, psi: &[String]) -> Result<Controls, CliError> {
    let mut c = Controls::new(robot);
    for raw in psi {
        let flag = format!("--psi {raw}");
        let (name, deg) = raw
            .rsplit_once('=')
            .ok_or_else(|| CliError::Flag(flag.clone(), "expected NAME=DEG, e.g. --psi MRM-1=-90".into()))?;
        let deg: f64 = deg
            .trim()
            .parse()
            .map_err(|_| CliError::Flag(flag.clone(), format!("'{deg}' is not a number of degrees")))?;
        if !deg.is_finite() {
            return Err(CliError::Flag(flag, "the angle must be finite".into()));
        }
        c = c.psi_deg(name.trim(), deg).map_err(|e| CliError::Flag(flag.clone(), e.to_string()))?;
    }
    Ok(c)
}

/// Checks the field flags; the in-plane field in T.
pub fn field_from_flags(field_mt: f64, field_deg: f64) -> Result<rmcr::nalgebra::Vector3<f64>, CliError> {
    if !(field_mt.is_finite() && (0.0..=rmcr::magnetics::MAX_FIELD_T * 1e3).contains(&field_mt)) {
        return Err(CliError::Flag(
            format!("--field-mt {}", rmcr::error::Readable(field_mt)),
            format!(
                "the field magnitude must be between 0 and {} mT (reverse it with --field-deg)",
                rmcr::magnetics::MAX_FIELD_T * 1e3
            ),
        ));
    }
    if !field_deg.is_finite() {
        return Err(CliError::Flag(format!("--field-deg {field_deg}"), "the direction must be finite".into()));
    }
    let a = field_deg.to_radians();
    Ok(rmcr::nalgebra::Vector3::new(a.cos(), a.sin(), 0.0) * (field_mt * MT))
}

pub fn run(args: Args) -> CliResult {
    let robot = load_robot(&args.robot)?;
    let controls = controls_with_psi(&robot, &args.psi)?.field(field_from_flags(args.field_mt, args.field_deg)?);
    let rod_only = args.gravity.is_some()
        || args.no_interaction
        || args.interaction.is_some()
        || args.no_contact
        || args.elements_per_mm.is_some();
    if args.model == ModelKind::Pcc && rod_only {
        return Err(CliError::Flag(
            format!("--model {}", args.model.name()),
            "--gravity, --no-interaction, --interaction, --no-contact and --elements-per-mm apply to --model rod and \
             rod3d only"
                .into(),
        ));
    }
    let options = ModelOptions::default().with_rod(rod_options(&args)?).with_rod3d(rod3d_options(&args)?);
    let mut model = Model::new(args.model, &robot, &options)?;
    let mut controls = controls;
    let mut coils = None;
    if let Some(name) = &args.sources {
        let Model::Rod(rod_model) = model else {
            return Err(CliError::Flag(
                format!("--sources {name}"),
                format!("a coil system's field is taken by --model rod only, not {}", args.model.name()),
            ));
        };
        let mut set = rmcr::magnetics::SourceSet::load(name).map_err(|e| match e {
            rmcr::Error::UnknownName { .. } => CliError::Flag(format!("--sources {name}"), e.to_string()),
            e => CliError::Lib(e),
        })?;
        let offset = match &args.sources_offset_mm {
            Some(t) => super::schedule::triple("--sources-offset-mm", t)?,
            None => rmcr::scenario::schedule::robot_centre_mm(&robot),
        };
        let d = rmcr::nalgebra::Vector3::new(offset[0], offset[1], offset[2]) * 1e-3;
        for s in set.sources.iter_mut() {
            s.translate(&d);
        }
        let currents =
            set.set_coil_field(&controls.b).map_err(|e| CliError::Flag(format!("--sources {name}"), e.to_string()))?;
        coils = Some((name.clone(), currents, offset));
        model = Model::Rod(rod_model.with_background_coils(set)?);
        controls.b = rmcr::nalgebra::Vector3::zeros();
    }
    let controls = controls;
    // rod3d's JSON is its 3D report (docs/json.md, "solve --model rod3d"), the same ramp
    // with its 3D events; every other output takes the planar view
    let json3 = args.json && args.model == ModelKind::Rod3d;
    let (state, events, events3) = if json3 {
        let (state, events3) = model.ramp3_from_straight(&controls)?;
        (state, Vec::new(), events3)
    } else {
        let (state, events) = rmcr::models::ramp_from_straight(&model, &controls)?;
        (state, events, Vec::new())
    };
    let mut eq = rmcr::models::PathModel::report(&model, &state, &controls)?;
    eq.events = events;
    let sensitivities = match args.sensitivities {
        true => Some(rmcr::sensitivity::Sensitivities::all(&model, &state, &controls)?),
        false => None,
    };
    let path_tip =
        if args.json || coils.is_some() { None } else { along_a_path(&robot, args.model, &options, &controls, &eq)? };
    if let Some(path) = &args.svg {
        let title = format!("{} — {} ({} model)", robot.name, psi_summary(&robot, &controls), eq.model);
        let doc = match args.model {
            // in 3D: three projections and an oblique view
            ModelKind::Rod3d => {
                let eq3 = model.report3(&state, &controls)?;
                crate::figures::rod3d::svg(&crate::figures::rod3d::Scene3::of_equilibrium(&robot, &eq3, &[], title))
            }
            _ => svg(&Scene { robot: &robot, eq: &eq, field_mt: args.field_mt, field_deg: args.field_deg, title }),
        };
        super::write_svg_announced(path, &doc, &args.figure.size())?;
    }
    if json3 {
        let mut eq3 = model.report3(&state, &controls)?;
        eq3.events = events3;
        return print_json(&eq3);
    }
    let coils_json = coils.as_ref().map(
        |(name, currents, offset)| serde_json::json!({ "name": name, "currents_a": currents, "offset_mm": offset }),
    );
    if args.json {
        if sensitivities.is_none() && coils_json.is_none() {
            return print_json(&eq);
        }
        let mut v = serde_json::to_value(&eq).map_err(|e| CliError::Other(format!("JSON output: {e}")))?;
        if let serde_json::Value::Object(o) = &mut v {
            if let Some(c) = coils_json {
                o.insert("sources".into(), c);
            }
            if let Some(s) = &sensitivities {
                o.insert("sensitivities".into(), super::sensitivities::to_json(s, &eq));
            }
        }
        return print_json(&v);
    }
    outln!(
        "{} ({} model): {}, {}, {} iterations, residual {:.1e}",
        robot.name,
        eq.model,
        if eq.converged { "converged" } else { "NOT converged" },
        if eq.stable { "stable" } else { "UNSTABLE" },
        eq.iterations,
        eq.residual
    );
    if let Some((name, i, _)) = &coils {
        outln!(
            "field from {name}: currents x {:.4} A, y {:.4} A, z {:.4} A (centre field {} mT at {}°)",
            i[0],
            i[1],
            i[2],
            args.field_mt,
            args.field_deg
        );
    }
    outln!("tip: ({:.3}, {:.3}) mm, angle {:.3}°", eq.tip.position_mm[0], eq.tip.position_mm[1], eq.tip.angle_deg);
    if args.model == ModelKind::Rod3d {
        let tip = model.report3(&state, &controls)?.tip;
        let [p, t] = [tip.position_mm, tip.tangent];
        outln!(
            "tip in 3D: ({:.3}, {:.3}, {:.3}) mm, tangent ({:.4}, {:.4}, {:.4}) (the lines below are projections on \
             x–y; --json gives the 3D report)",
            p[0],
            p[1],
            p[2],
            t[0],
            t[1],
            t[2]
        );
    }
    if let Some(tip) = path_tip {
        outln!(
            "note: this solve ramps the field up from the straight robot with the psi already set; turning the psi \
             from the file's values at the full field, as a scenario does, ends on another branch: tip ({:.3}, {:.3}) \
             mm, angle {:.3}° (follow such a path with `rmcr simulate`; docs/conventions.md, paths and branches)",
            tip.position_mm[0],
            tip.position_mm[1],
            tip.angle_deg
        );
    }
    for m in &eq.modules {
        outln!(
            "  {:<10} centre ({:8.3}, {:8.3}) mm  axis {:8.3}°  moment {:8.3}°",
            m.name,
            m.center_mm[0],
            m.center_mm[1],
            m.axis_angle_deg,
            m.moment_angle_deg
        );
    }
    for s in &eq.segments {
        outln!("  {:<10} curvature {:+.5} 1/mm", s.name, s.curvature_per_mm);
    }
    if args.model != ModelKind::Pcc {
        if let Some(l) = eq.min_eigenvalue {
            outln!("smallest Hessian eigenvalue {l:.4e} N·mm/rad²");
        }
        for c in &eq.contacts {
            outln!("  contact {} – {}: gap {:.2e} mm, normal force {:.3} mN", c.a, c.b, c.gap_mm, c.normal_force_mn);
        }
        if let Some(e) = &eq.energy_mj {
            outln!(
                "energy (mJ): elastic {:.4e}, field {:.4e}, interaction {:.4e}, gravity {:.4e}, loads {:.4e}, contact {:.4e}",
                e.elastic,
                e.field,
                e.interaction,
                e.gravity,
                e.loads,
                e.contact
            );
        }
        for ev in &eq.events {
            outln!(
                "  event {:?} at {:.4} of the load ramp: tip {:.2}° → {:.2}°",
                ev.kind,
                ev.at,
                ev.tip_before.angle_deg,
                ev.tip_after.angle_deg
            );
        }
    }
    if let Some(s) = &sensitivities {
        super::sensitivities::print(s);
    }
    Ok(())
}

/// The tip reached by a path instead of the one ramp: the field ramped up with the file's
/// psi, then each psi turned to its target (what a scenario's reprogram steps do). `None`
/// when no psi changes or the path ends within 0.1 mm and 0.5° of `eq`'s tip.
fn along_a_path(
    robot: &Robot,
    kind: ModelKind,
    options: &ModelOptions,
    controls: &Controls,
    eq: &rmcr::models::Equilibrium,
) -> Result<Option<rmcr::models::TipPose>, CliError> {
    let start = Controls::new(robot).field(controls.b);
    if start.psi == controls.psi {
        return Ok(None);
    }
    let mut follower = rmcr::models::Follower::new(Model::new(kind, robot, options)?)?;
    follower.ramp_to(&start)?;
    let tip = follower.set(controls)?.equilibrium.tip;
    let [dx, dy] = [tip.position_mm[0] - eq.tip.position_mm[0], tip.position_mm[1] - eq.tip.position_mm[1]];
    let turn = (tip.angle_deg - eq.tip.angle_deg).rem_euclid(360.0);
    let same = dx.hypot(dy) < 0.1 && turn.min(360.0 - turn) < 0.5;
    Ok((!same).then_some(tip))
}

/// Rod options from the flags.
pub fn rod_options(args: &Args) -> Result<RodOptions, CliError> {
    let mut o = RodOptions::default().with_interaction(!args.no_interaction).with_contact(!args.no_contact);
    if let Some(name) = &args.interaction {
        let m = rod::InteractionModel::from_name(name)
            .map_err(|e| CliError::Flag(format!("--interaction {name}"), e.to_string()))?;
        o = o.with_interaction_model(m);
    }
    if let Some(n) = args.elements_per_mm {
        o = o.with_elements_per_mm(n).map_err(|e| CliError::Flag(format!("--elements-per-mm {n}"), e.to_string()))?;
    }
    if let Some(deg) = args.gravity {
        if !deg.is_finite() {
            return Err(CliError::Flag(format!("--gravity {deg}"), "the direction must be finite".into()));
        }
        let a = deg.to_radians();
        o = o
            .with_gravity(Some([a.cos(), a.sin()]))
            .map_err(|e| CliError::Flag(format!("--gravity {deg}"), e.to_string()))?;
    }
    Ok(o)
}

/// rod3d options from the flags (the rod flags; gravity in the x–y plane).
pub fn rod3d_options(args: &Args) -> Result<Rod3dOptions, CliError> {
    let mut o = Rod3dOptions::default().with_interaction(!args.no_interaction).with_contact(!args.no_contact);
    if let Some(n) = args.elements_per_mm {
        o = o.with_elements_per_mm(n).map_err(|e| CliError::Flag(format!("--elements-per-mm {n}"), e.to_string()))?;
    }
    if let Some(deg) = args.gravity {
        let a = deg.to_radians();
        o = o
            .with_gravity(Some([a.cos(), a.sin(), 0.0]))
            .map_err(|e| CliError::Flag(format!("--gravity {deg}"), e.to_string()))?;
    }
    Ok(o)
}

/// "MRM-2 ψ=0°, MRM-1 ψ=-90°".
pub fn psi_summary(robot: &Robot, controls: &Controls) -> String {
    robot
        .modules()
        .zip(&controls.psi)
        .map(|(m, psi)| format!("{} ψ={:.0}°", m.name, psi.to_degrees()))
        .collect::<Vec<_>>()
        .join(", ")
}
