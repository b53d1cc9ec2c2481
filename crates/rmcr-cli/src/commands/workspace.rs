//! `rmcr workspace`: the RMCR-vs-MCR comparison of the paper (Figs. 10–11) from the two
//! sequences, and a full sweep of the reachable tip poses over a grid of controls.

use super::simulate::{load, model_kind};
use super::solve::model_parser;
use super::{CliError, CliResult, args, print_json, write_file};
use crate::figures::charts::{Series, SweepMaps, TipAngleChart, TipPositionChart};
use crate::figures::plot::write_svg_png;
use crate::figures::sequence::Overlay;
use crate::figures::size::FigureSize;
use rmcr::error::Readable;
use rmcr::input::bounds::MAX_SWEEP_POINTS;
use rmcr::models::ModelKind;
use rmcr::scenario::compare::Comparison;
use rmcr::scenario::sweep::{self, Sweep, SweepGrid, SweepStats};
use rmcr::scenario::{Scenario, Simulation};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Flags of `rmcr workspace`.
#[derive(clap::Args)]
pub struct Args {
    /// The reprogrammable robot's sequence (built-in name or file).
    #[arg(long, default_value = "paper-sequence")]
    pub rmcr: String,
    /// The fixed-magnet robot's sequence (default: for the paper's robot `paper-mcr-sequence`,
    /// for any other the `--rmcr` robot with its magnets fixed at their file psi, driven by
    /// the scenario's field steps only).
    #[arg(long)]
    pub mcr: Option<String>,
    /// Field magnitude of the sweep, mT (default: the `--rmcr` scenario's initial field).
    #[arg(long, value_parser = args::field_mt, allow_negative_numbers = true)]
    pub field_mt: Option<f64>,
    /// Equilibrium model (default: each scenario's `model`).
    #[arg(long, value_parser = model_parser())]
    pub model: Option<ModelKind>,
    /// Grid spacing of the sweep (field direction and every reprogrammable psi), degrees.
    #[arg(long, default_value_t = 15.0, value_parser = args::grid_deg, allow_negative_numbers = true)]
    pub grid_deg: f64,
    /// Lower end of the psi range swept for every reprogrammable module, degrees.
    #[arg(long, default_value_t = -180.0, value_parser = args::angle_deg, allow_negative_numbers = true)]
    pub psi_min_deg: f64,
    /// Upper end (exclusive) of the psi range, degrees.
    #[arg(long, default_value_t = 180.0, value_parser = args::angle_deg, allow_negative_numbers = true)]
    pub psi_max_deg: f64,
    /// Cell size of the reachable-area estimate, mm.
    #[arg(long, default_value_t = 1.0, value_parser = args::cell_mm, allow_negative_numbers = true)]
    pub cell_mm: f64,
    /// Skip the full sweep (only compare the two sequences).
    #[arg(long)]
    pub no_sweep: bool,
    /// Run the sweep on one thread (the result is bit-identical to the parallel one).
    #[arg(long)]
    pub serial: bool,
    /// Print the comparison and sweep numbers as JSON.
    #[arg(long)]
    pub json: bool,
    /// Write the figures and workspace.json here.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// In the tip charts, also draw the workspaces with the base turned 180° about its axis.
    #[arg(long)]
    pub mirror: bool,
    #[command(flatten)]
    pub figure: super::args::FigureArgs,
}

/// `scenario` with every magnet fixed at its psi and without the steps that reprogram or
/// heat a module: the same robot as an MCR, for the comparison.
pub fn with_magnets_fixed(scenario: &Scenario) -> Result<Scenario, CliError> {
    let mut s = scenario.clone();
    for p in &mut s.robot.parts {
        if let rmcr::robot::Part::Module(m) = p {
            m.reprogrammable = false;
        }
    }
    s.steps.retain(|st| {
        !matches!(st.action, rmcr::scenario::Action::Reprogram { .. } | rmcr::scenario::Action::Heat { .. })
    });
    if s.steps.is_empty() {
        return Err(CliError::Flag(
            "--mcr".into(),
            format!(
                "scenario '{}' has no field steps, so its robot with fixed magnets would not move; give --mcr SCENARIO",
                scenario.name
            ),
        ));
    }
    s.name = format!("{} (magnets fixed)", scenario.name);
    Ok(s)
}

/// The comparison's two scenarios: `--rmcr`, and `--mcr` or its default.
pub fn the_pair(a: &Args) -> Result<(Scenario, Scenario), CliError> {
    let rs = load(&a.rmcr)?;
    let ms = match &a.mcr {
        Some(m) => load(m)?,
        None if rs.robot.name == "paper-rmcr" => load("paper-mcr-sequence")?,
        None => with_magnets_fixed(&rs)?,
    };
    Ok((rs, ms))
}

/// Numbers of a sweep pair.
#[derive(Debug, Clone, Serialize)]
pub struct SweepPair {
    /// The grid (shared).
    pub grid: SweepGrid,
    /// RMCR numbers.
    pub rmcr: SweepStats,
    /// MCR numbers.
    pub mcr: SweepStats,
}

/// Writes the comparison figures (Fig. 10 overlay, Fig. 11 charts) of the two sequences.
pub fn write_comparison_figures(
    out: &Path,
    rmcr: (&Scenario, &Simulation),
    mcr: (&Scenario, &Simulation),
    mirror: bool,
    size: &FigureSize,
) -> Result<Vec<PathBuf>, CliError> {
    let mut files = write_svg_png(
        &Overlay {
            panels: vec![
                (
                    format!("(a) RMCR — {} ({} model)", rmcr.0.name, rmcr.1.summary.model),
                    &rmcr.0.robot,
                    rmcr.1,
                    rmcr.0.drive.as_ref().map(|d| &d.sources),
                ),
                (
                    format!("(b) MCR — {} ({} model)", mcr.0.name, mcr.1.summary.model),
                    &mcr.0.robot,
                    mcr.1,
                    mcr.0.drive.as_ref().map(|d| &d.sources),
                ),
            ],
        },
        out,
        "workspace-overlay",
        size,
    )?;
    let series = || {
        vec![
            Series { label: format!("RMCR ({})", rmcr.0.robot.name), sim: rmcr.1 },
            Series { label: format!("MCR ({})", mcr.0.robot.name), sim: mcr.1 },
        ]
    };
    files.extend(write_svg_png(
        &TipAngleChart { series: series(), mirror_about_deg: mirror.then(|| rmcr.0.robot.base.angle.to_degrees()) },
        out,
        "tip-angle",
        size,
    )?);
    let r = &rmcr.0.robot;
    let base = ([r.base.position.x * 1e3, r.base.position.y * 1e3], r.base.angle.to_degrees());
    files.extend(write_svg_png(&TipPositionChart { series: series(), base, mirror }, out, "tip-position", size)?);
    Ok(files)
}

/// Seconds between two progress lines when stderr is not a terminal.
pub const PROGRESS_EVERY_S: f64 = 3.0;

/// Runs the sweep of both robots with a progress bar on stderr (a terminal), or a line
/// every [`PROGRESS_EVERY_S`] with the fraction done and the time left (anything else).
pub fn sweeps(
    rmcr: &Scenario,
    mcr: &Scenario,
    kinds: (ModelKind, ModelKind),
    grid: &SweepGrid,
    parallel: bool,
) -> Result<(Sweep, Sweep), CliError> {
    let total = (grid.points(&rmcr.robot).len() + grid.points(&mcr.robot).len()) as u64;
    let bar = indicatif::ProgressBar::new(total);
    bar.set_style(
        indicatif::ProgressStyle::with_template("sweep {bar:40} {pos}/{len} grid points ({eta})")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    // Not a terminal (a log, CI, a pipe): the bar draws nothing, so a line every few seconds.
    let lines = !std::io::IsTerminal::is_terminal(&std::io::stderr());
    let done = std::sync::atomic::AtomicU64::new(0);
    let start = std::time::Instant::now();
    let last = std::sync::Mutex::new(start);
    let tick = || {
        bar.inc(1);
        let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        if lines
            && let Ok(mut at) = last.try_lock()
            && at.elapsed().as_secs_f64() >= PROGRESS_EVERY_S
            && n < total
        {
            *at = std::time::Instant::now();
            let t = start.elapsed().as_secs_f64();
            let left = t * (total - n) as f64 / n as f64;
            eprintln!(
                "sweep: {n}/{total} grid points ({:.0} %), {t:.0} s so far, about {left:.0} s left",
                100.0 * n as f64 / total as f64
            );
        }
    };
    let a = sweep::run(&rmcr.robot, kinds.0, grid, parallel, &tick)?;
    let b = sweep::run(&mcr.robot, kinds.1, grid, parallel, &tick)?;
    bar.finish_and_clear();
    if lines {
        eprintln!("sweep: {total}/{total} grid points in {:.1} s", start.elapsed().as_secs_f64());
    }
    Ok((a, b))
}

/// Writes the sweep maps and the samples.
pub fn write_sweep_outputs(out: &Path, rmcr: &Sweep, mcr: &Sweep, size: &FigureSize) -> Result<Vec<PathBuf>, CliError> {
    let mut files = write_svg_png(
        &SweepMaps { sweeps: vec![("RMCR".to_string(), rmcr), ("MCR".to_string(), mcr)] },
        out,
        "workspace-sweep",
        size,
    )?;
    let json = out.join("workspace-sweep.json");
    let text = serde_json::to_string(&serde_json::json!({ "rmcr": named_psi(rmcr)?, "mcr": named_psi(mcr)? }))
        .map_err(|e| CliError::Other(format!("JSON output: {e}")))?;
    write_file(&json, &text)?;
    files.push(json);
    Ok(files)
}

/// A sweep as JSON with each sample's psi named by its module: `"psi_deg": {"MRM-2": 0, "MRM-1": -90}`.
pub fn named_psi(sweep: &Sweep) -> Result<serde_json::Value, CliError> {
    let mut v = serde_json::to_value(sweep).map_err(|e| CliError::Other(format!("JSON output: {e}")))?;
    if let Some(samples) = v.get_mut("samples").and_then(|s| s.as_array_mut()) {
        for (s, p) in samples.iter_mut().zip(&sweep.samples) {
            let named: serde_json::Map<String, serde_json::Value> =
                sweep.modules.iter().cloned().zip(p.psi_deg.iter().map(|d| serde_json::json!(d))).collect();
            s["psi_deg"] = serde_json::Value::Object(named);
        }
    }
    Ok(v)
}

/// Grid points of one robot with `k` reprogrammable modules (as [`SweepGrid::points`] lays
/// them out): ⌈360/step⌉ field directions × ⌈range/step⌉ values of every psi.
pub fn sweep_points(step_deg: f64, range_deg: f64, k: usize) -> f64 {
    let axis = |span: f64| (span / step_deg - 1e-9).ceil().max(1.0);
    axis(360.0) * axis(range_deg).powi(k as i32)
}

/// The grid from the flags, refused (naming the one flag at fault and the value that
/// fits) when the sweep of a robot with `k` reprogrammable modules would exceed
/// [`MAX_SWEEP_POINTS`].
pub fn grid_from(field_mt: f64, a: &Args, k: usize) -> Result<SweepGrid, CliError> {
    let [lo, hi] = [a.psi_min_deg, a.psi_max_deg];
    if !(lo < hi) {
        return Err(CliError::Flag(
            format!("--psi-max-deg {}", Readable(hi)),
            format!("expected more than --psi-min-deg {}", Readable(lo)),
        ));
    }
    let points = sweep_points(a.grid_deg, hi - lo, k);
    if points > MAX_SWEEP_POINTS {
        let too_many = format!(
            "the sweep would solve {} grid points per robot ({k} reprogrammable module(s)), more than the limit of {}",
            Readable(points),
            Readable(MAX_SWEEP_POINTS)
        );
        if sweep_points(a.grid_deg, 360.0, k) <= MAX_SWEEP_POINTS {
            // The range is at fault: the widest that fits at this grid step.
            let per_axis = (MAX_SWEEP_POINTS / sweep_points(a.grid_deg, 0.0, 0)).powf(1.0 / k.max(1) as f64).floor();
            let widest = per_axis * a.grid_deg;
            let (flag, value, fits) = if a.psi_max_deg != 180.0 || a.psi_min_deg == -180.0 {
                ("--psi-max-deg", hi, format!("at most {}", Readable(lo + widest)))
            } else {
                ("--psi-min-deg", lo, format!("at least {}", Readable(hi - widest)))
            };
            return Err(CliError::Flag(
                format!("{flag} {}", Readable(value)),
                format!("{too_many}; use {flag} {fits}"),
            ));
        }
        // The step is at fault: the smallest that fits (bisection; the count falls with the step).
        let (mut small, mut big) = (a.grid_deg, 90.0);
        for _ in 0..60 {
            let mid = 0.5 * (small + big);
            if sweep_points(mid, hi - lo, k) > MAX_SWEEP_POINTS { small = mid } else { big = mid }
        }
        return Err(CliError::Flag(
            format!("--grid-deg {}", Readable(a.grid_deg)),
            format!("{too_many}; use --grid-deg {} or more", Readable::up(big, 2)),
        ));
    }
    SweepGrid::new(field_mt, a.grid_deg, [lo, hi], a.cell_mm)
        .map_err(|e| CliError::Flag("--grid-deg".into(), e.to_string()))
}

pub fn run(args: Args) -> CliResult {
    if let Some(out) = &args.out {
        args::out_dir("--out", out)?;
    }
    // The sweep's size is checked before the sequences run.
    let (rs, ms) = the_pair(&args)?;
    let grid = match args.no_sweep {
        true => None,
        false => {
            let reprogrammable = |s: &Scenario| s.robot.modules().filter(|m| m.reprogrammable).count();
            let field_mt = args.field_mt.unwrap_or(rs.field_magnitude * 1e3);
            Some(grid_from(field_mt, &args, reprogrammable(&rs).max(reprogrammable(&ms)))?)
        }
    };
    let rsim = rmcr::scenario::simulate::run(&rs, model_kind(args.model, &rs))?;
    let msim = rmcr::scenario::simulate::run(&ms, model_kind(args.model, &ms))?;
    let comparison = Comparison::new(&rsim, &msim, rs.robot.base.angle.to_degrees());
    let mut files = Vec::new();
    if let Some(out) = &args.out {
        files.extend(write_comparison_figures(out, (&rs, &rsim), (&ms, &msim), args.mirror, &args.figure.size())?);
    }
    let pair = if let Some(grid) = grid {
        let kinds = (model_kind(args.model, &rs), model_kind(args.model, &ms));
        let (a, b) = sweeps(&rs, &ms, kinds, &grid, !args.serial)?;
        if let Some(out) = &args.out {
            files.extend(write_sweep_outputs(out, &a, &b, &args.figure.size())?);
        }
        Some(SweepPair { grid, rmcr: a.stats, mcr: b.stats })
    } else {
        None
    };
    let report = serde_json::json!({ "comparison": comparison, "sweep": pair });
    if let Some(out) = &args.out {
        let json = out.join("workspace.json");
        let text = serde_json::to_string_pretty(&report).map_err(|e| CliError::Other(format!("JSON output: {e}")))?;
        write_file(&json, &text)?;
        files.push(json);
    }
    for f in &files {
        eprintln!("wrote {}", f.display());
    }
    if args.json {
        return print_json(&report);
    }
    let c = &comparison;
    let (r, m) = (&c.rmcr, &c.mcr);
    outln!("sequence comparison ({} model):", c.model);
    outln!("  RMCR tip angle {:.1}° … {:.1}° (range {:.1}°)", r.min_deg, r.max_deg, r.range_deg);
    outln!("  MCR  tip angle {:.1}° … {:.1}° (range {:.1}°)", m.min_deg, m.max_deg, m.range_deg);
    if rs.robot.name == "paper-rmcr" && ms.robot.name == "paper-mcr" {
        outln!("  range increase {:+.0} % (paper: −166°…343° vs 0°…173°, +193 %)", c.increase_percent);
    } else {
        outln!("  range increase {:+.0} % ({} over {})", c.increase_percent, rs.robot.name, ms.name);
    }
    let (rb, mb) = (&c.rmcr_with_base_rotation, &c.mcr_with_base_rotation);
    outln!(
        "  with the base turned 180°: RMCR {:.1}° … {:.1}°, MCR {:.1}° … {:.1}°, increase {:+.0} %",
        rb.min_deg,
        rb.max_deg,
        mb.min_deg,
        mb.max_deg,
        c.increase_with_base_rotation_percent
    );
    outln!(
        "  tip box RMCR {:.1} × {:.1} mm, MCR {:.1} × {:.1} mm",
        c.rmcr_tip_spread_mm[0],
        c.rmcr_tip_spread_mm[1],
        c.mcr_tip_spread_mm[0],
        c.mcr_tip_spread_mm[1]
    );
    if let Some(p) = &pair {
        outln!(
            "sweep: field direction 0–360° × psi {}…{}° every {}°",
            p.grid.psi_range_deg[0],
            p.grid.psi_range_deg[1],
            p.grid.step_deg
        );
        for (name, s) in [("RMCR", &p.rmcr), ("MCR", &p.mcr)] {
            outln!(
                "  {name:<4} {}/{} points, reachable area {:.0} mm² ({} mm cells), tip angle {:.0}°…{:.0}°, {:.0}% of directions",
                s.reached,
                s.points,
                s.reachable_area_mm2,
                p.grid.cell_mm,
                s.tip_angle_min_deg,
                s.tip_angle_max_deg,
                100.0 * s.direction_coverage
            );
        }
    }
    Ok(())
}
