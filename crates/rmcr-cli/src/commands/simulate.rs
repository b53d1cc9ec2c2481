//! `rmcr simulate`: follow a scenario (docs/scenarios.md) quasi-statically, print frames,
//! events and a summary, and draw the sequence.

use super::solve::model_parser;
use super::{CliError, CliResult, print_json};
use crate::figures::charts::{Series, TipAngleChart, TipPositionChart};
use crate::figures::plot::write_svg_png;
use crate::figures::rod3d::Scene3;
use crate::figures::sequence::{Filmstrip, Overlay, write_gif};
use crate::figures::size::FigureSize;
use rmcr::models::{FrameDetail, ModelKind, TipPose};
use rmcr::scenario::output::{JsonOptions, SimulationJson, WriteError, write_json};
use rmcr::scenario::{Scenario, Simulation, SimulationEnd, file, simulate};
use std::path::{Path, PathBuf};

/// Flags of `rmcr simulate`.
#[derive(clap::Args)]
pub struct Args {
    /// Built-in scenario name (paper-sequence, paper-sequence-as-written, paper-mcr-sequence,
    /// paper-sequence-heated, mrm1-heat-cool, paper-hcs-sequence) or scenario file (TOML).
    pub scenario: String,
    /// Equilibrium model (default: the scenario's `model`).
    #[arg(long, value_parser = model_parser())]
    pub model: Option<ModelKind>,
    /// Print `{"frames": [...], "events": [...], "steps": [...], "heat": [...], "summary": {...}}`
    /// (docs/json.md, "simulate").
    #[arg(long)]
    pub json: bool,
    /// With --json (and in simulation.json): each frame also carries `centerline_mm`, its
    /// centreline from base to tip as [x, y] points in mm.
    #[arg(long)]
    pub centerlines: bool,
    /// Write frames.csv, events.csv and centerlines.csv here (docs/json.md, "CSV files").
    #[arg(long, value_name = "DIR")]
    pub csv: Option<PathBuf>,
    /// Write the figures (filmstrip, GIF, overlay, tip charts; under rod3d also views3d.svg
    /// and views3d.gif: three projections and an oblique view with the obstacles) and
    /// simulation.json here.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// In the tip charts, also draw the workspace with the base turned 180° about its axis
    /// (the paper's Fig. 11 includes it).
    #[arg(long)]
    pub mirror: bool,
    #[command(flatten)]
    pub figure: super::args::FigureArgs,
}

/// Writes `frames.csv` (one row per frame: controls, tip, contact), `events.csv` and
/// `centerlines.csv` (one row per centreline point of every frame) into `dir`.
pub fn write_csv(dir: &Path, sim: &Simulation) -> Result<Vec<PathBuf>, CliError> {
    let q = |s: &str| if s.contains([',', '"']) { format!("\"{}\"", s.replace('"', "\"\"")) } else { s.to_string() };
    let mut frames = String::from("frame,step,t_s,field_mt,field_deg");
    if let Some(f) = sim.frames.first() {
        for m in &f.modules {
            frames.push_str(&format!(",psi_{}_deg", q(&m.name)));
        }
    }
    frames.push_str(",tip_x_mm,tip_y_mm,tip_angle_deg,in_contact,converged,stable\n");
    for f in &sim.frames {
        frames.push_str(&format!("{},{},{:?},{:?},{:?}", f.index, q(&f.step), f.t_s, f.field_mt, f.field_deg));
        for m in &f.modules {
            frames.push_str(&format!(",{:?}", m.psi_deg));
        }
        frames.push_str(&format!(
            ",{:?},{:?},{:?},{},{},{}\n",
            f.tip.position_mm[0], f.tip.position_mm[1], f.tip.angle_deg, f.in_contact, f.converged, f.stable
        ));
    }
    let mut events = String::from("kind,step,control,value,unit,frame,tip_angle_before_deg,tip_angle_after_deg\n");
    for e in &sim.events {
        let kind = serde_json::to_value(e.kind).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default();
        events.push_str(&format!(
            "{kind},{},{},{:?},{},{},{:?},{:?}\n",
            q(&e.step),
            q(&e.control),
            e.value,
            e.unit,
            e.frame,
            e.tip_before.angle_deg,
            e.tip_after.angle_deg
        ));
    }
    let mut lines = String::from("frame,point,x_mm,y_mm\n");
    for f in &sim.frames {
        for (i, p) in f.centerline_mm.iter().enumerate() {
            lines.push_str(&format!("{},{i},{:?},{:?}\n", f.index, p[0], p[1]));
        }
    }
    let mut files = Vec::new();
    for (name, text) in [("frames.csv", frames), ("events.csv", events), ("centerlines.csv", lines)] {
        let path = dir.join(name);
        super::write_file(&path, &text)?;
        files.push(path);
    }
    Ok(files)
}

/// The model of a `--model` flag, or the scenario's own.
pub fn model_kind(flag: Option<ModelKind>, scenario: &Scenario) -> ModelKind {
    flag.unwrap_or(scenario.model)
}

/// The old name of `paper-sequence` (MRM-2 turned toward MRM-1 in Step-2), kept as an alias.
pub const DEPRECATED_MRM2_CW: &str = "paper-sequence-mrm2-cw";

/// Loads a scenario named on the command line.
pub fn load(name_or_path: &str) -> Result<Scenario, CliError> {
    let name_or_path = if name_or_path == DEPRECATED_MRM2_CW && !Path::new(name_or_path).exists() {
        eprintln!(
            "note: '{DEPRECATED_MRM2_CW}' is deprecated: it is now 'paper-sequence' (MRM-2 turned toward MRM-1 \
             in Step-2); the paper's printed Step-2 is 'paper-sequence-as-written'"
        );
        "paper-sequence"
    } else {
        name_or_path
    };
    file::load(name_or_path).map_err(|e| match e {
        rmcr::Error::UnknownName { .. } => CliError::Flag(format!("SCENARIO {name_or_path}"), e.to_string()),
        e => CliError::Lib(e),
    })
}

/// Loads and runs a scenario.
pub fn run_scenario(name_or_path: &str, model: Option<ModelKind>) -> Result<(Scenario, Simulation), CliError> {
    let scenario = load(name_or_path)?;
    let kind = model_kind(model, &scenario);
    let sim = simulate::run(&scenario, kind)?;
    Ok((scenario, sim))
}

/// Writes the figures of one simulation to `out` under `prefix`; returns the files.
pub fn write_figures(
    out: &Path,
    prefix: &str,
    scenario: &Scenario,
    sim: &Simulation,
    mirror: bool,
    size: &FigureSize,
) -> Result<Vec<PathBuf>, CliError> {
    let title = format!("{} on {} ({} model)", scenario.name, scenario.robot.name, sim.summary.model);
    let sources = scenario.drive.as_ref().map(|d| &d.sources);
    let mut files = write_svg_png(
        &Filmstrip { robot: &scenario.robot, sim, title, sources },
        out,
        &format!("{prefix}filmstrip"),
        size,
    )?;
    let gif = out.join(format!("{prefix}sequence.gif"));
    write_gif(&scenario.robot, sim, sources, &gif, 120, size)?;
    files.push(gif);
    files.extend(write_svg_png(
        &Overlay {
            panels: vec![(format!("{} ({} model)", scenario.name, sim.summary.model), &scenario.robot, sim, sources)],
        },
        out,
        &format!("{prefix}overlay"),
        size,
    )?);
    // a run in 3D: three projections and an oblique view, with the obstacles
    let title3 = format!("{} on {} ({} model) in 3D", scenario.name, scenario.robot.name, sim.summary.model);
    if let Some(scene) = Scene3::of_simulation(&scenario.robot, sim, &scenario.obstacles, title3, 12) {
        let path = out.join(format!("{prefix}views3d.svg"));
        super::write_file(&path, &crate::figures::rod3d::svg(&scene))?;
        files.push(path);
        let gif = out.join(format!("{prefix}views3d.gif"));
        crate::figures::rod3d::write_gif3(&scenario.robot, sim, &scenario.obstacles, &scenario.name, &gif, 120)?;
        files.push(gif);
    }
    let series = || vec![Series { label: scenario.robot.name.clone(), sim }];
    files.extend(write_svg_png(
        &TipAngleChart { series: series(), mirror_about_deg: mirror.then(|| scenario.robot.base.angle.to_degrees()) },
        out,
        &format!("{prefix}tip-angle"),
        size,
    )?);
    let base = (
        [scenario.robot.base.position.x * 1e3, scenario.robot.base.position.y * 1e3],
        scenario.robot.base.angle.to_degrees(),
    );
    files.extend(write_svg_png(
        &TipPositionChart { series: series(), base, mirror },
        out,
        &format!("{prefix}tip-position"),
        size,
    )?);
    Ok(files)
}

pub fn run(args: Args) -> CliResult {
    if let Some(out) = &args.out {
        super::args::out_dir("--out", out)?;
    }
    if let Some(dir) = &args.csv {
        super::args::out_dir("--csv", dir)?;
    }
    if args.out.is_none() && args.csv.is_none() {
        // nothing draws the shapes: stream the frames (JSON) or keep what the text needs
        let scenario = load(&args.scenario)?;
        let model = simulate::model(&scenario, model_kind(args.model, &scenario))?;
        if args.json {
            return stream_json(&model, &scenario, args.centerlines);
        }
        let mut step_ends = Vec::new();
        let end = simulate::stream(&model, &scenario, FrameDetail::LEAN, &mut |f| {
            step_ends.push((f.tip, f.pairs.first().map(|p| p.gap_mm)));
            Ok(())
        })?;
        return print_text(&end, &step_ends);
    }
    let (scenario, sim) = run_scenario(&args.scenario, args.model)?;
    let json = || SimulationJson { sim: &sim, centerlines: args.centerlines };
    if let Some(out) = &args.out {
        let mut files = write_figures(out, "", &scenario, &sim, args.mirror, &args.figure.size())?;
        let path = out.join("simulation.json");
        let text = serde_json::to_string_pretty(&json()).map_err(|e| CliError::Other(format!("JSON output: {e}")))?;
        super::write_file(&path, &text)?;
        files.push(path);
        for f in &files {
            eprintln!("wrote {}", f.display());
        }
    }
    if let Some(dir) = &args.csv {
        for f in write_csv(dir, &sim)? {
            eprintln!("wrote {}", f.display());
        }
    }
    if args.json {
        return print_json(&json());
    }
    let step_ends: Vec<_> = sim.frames.iter().map(|f| (f.tip, f.pairs.first().map(|p| p.gap_mm))).collect();
    let end = SimulationEnd { events: sim.events, steps: sim.steps, heat: sim.heat, summary: sim.summary };
    print_text(&end, &step_ends)
}

/// Follows the scenario and writes its JSON to stdout frame by frame (docs/json.md); a
/// reader that stops early (`| head`) stops the run, and is not an error. When the run
/// fails, what is still in the output buffer (the first 64 KiB) is dropped, so a failure
/// early in the run prints no partial JSON.
fn stream_json(model: &rmcr::models::Model, scenario: &Scenario, centerlines: bool) -> CliResult {
    use std::io::Write;
    let mut out = std::io::BufWriter::with_capacity(1 << 16, std::io::stdout().lock());
    let written = match write_json(model, scenario, JsonOptions { centerlines, pretty: true }, &mut out) {
        Ok(_) => writeln!(out).and_then(|()| out.flush()).map_err(WriteError::Output),
        Err(e) => {
            drop(out.into_parts());
            Err(e)
        }
    };
    match written {
        Ok(_) => Ok(()),
        Err(WriteError::Output(e)) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(WriteError::Output(e)) => Err(CliError::Other(format!("stdout: {e}"))),
        Err(WriteError::Simulation(e)) => Err(CliError::Lib(e)),
    }
}

/// The text summary: the run, its steps (with the tip and the first module gap of each
/// step's last frame, from `frames`), events and heat records.
fn print_text(end: &SimulationEnd, frames: &[(TipPose, Option<f64>)]) -> CliResult {
    let sim = end;
    let s = &sim.summary;
    outln!(
        "{} on {} ({} model): {} frames, {} events{}",
        s.scenario,
        s.robot,
        s.model,
        s.frames,
        s.events,
        if s.all_converged_stable { "" } else { " — some frames did NOT converge or are unstable" }
    );
    outln!(
        "tip angle {:.1}° … {:.1}° (range {:.1}°), initial {:.1}°, final {:.1}°",
        s.tip_angle_min_deg,
        s.tip_angle_max_deg,
        s.tip_angle_range_deg,
        s.initial_tip_angle_deg,
        s.final_tip_angle_deg
    );
    outln!(
        "tip positions x {:.1} … {:.1} mm, y {:.1} … {:.1} mm",
        s.tip_bbox.min_mm[0],
        s.tip_bbox.max_mm[0],
        s.tip_bbox.min_mm[1],
        s.tip_bbox.max_mm[1]
    );
    for st in &sim.steps {
        let (tip, gap) = &frames[st.last_frame];
        outln!(
            "  {:<8} {} {:.1} → {:.1} {}: tip ({:.1}, {:.1}) mm, {:.1}°{}",
            st.name,
            st.control,
            st.from,
            st.to,
            st.unit,
            tip.position_mm[0],
            tip.position_mm[1],
            tip.angle_deg,
            gap.map(|g| format!(", module gap {g:.2} mm")).unwrap_or_default()
        );
    }
    for e in &sim.events {
        outln!("  event {:?} in {} at {} = {:.2} {}", e.kind, e.step, e.control, e.value, e.unit);
        if let Some(f) = &e.fold {
            outln!("    from the fold at {} = {:.6} {}, tip {:.2}°", e.control, f.value, e.unit, f.tip_angle_deg);
        }
    }
    let secs = |t: Option<f64>| t.map_or("—".to_string(), |t| format!("{t:.2} s"));
    for h in &sim.heat {
        outln!(
            "  heat {} {}: {:.0} mA {:.1} s + {:.1} s off from t = {:.2} s; psi {:.1} → peak {:.1} → {:.1}°, rise {}, return {}, peak {:.0} °C",
            h.step,
            h.module,
            h.current_ma,
            h.heat_s,
            h.cool_s,
            h.start_t_s,
            h.psi_start_deg,
            h.psi_peak_deg,
            h.psi_end_deg,
            secs(h.rise_time_s),
            secs(h.return_time_s),
            h.peak_temperature_c
        );
    }
    if !sim.heat.is_empty() {
        outln!(
            "simulated time {:.2} s; reprogramming time (heat + cool) {}",
            s.duration_s,
            secs(s.reprogramming_time_s)
        );
    }
    Ok(())
}
