//! `rmcr workspace`: the RMCR-vs-MCR comparison of the paper (Figs. 10–11) from the two
//! sequences, and a full sweep of the reachable tip poses over a grid of controls.

use super::simulate::{model_kind, run_scenario};
use super::solve::model_parser;
use super::{CliError, CliResult, print_json, write_file};
use crate::figures::charts::{Series, SweepMaps, TipAngleChart, TipPositionChart};
use crate::figures::plot::write_svg_png;
use crate::figures::sequence::Overlay;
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
    /// The fixed-magnet robot's sequence.
    #[arg(long, default_value = "paper-mcr-sequence")]
    pub mcr: String,
    /// Equilibrium model (default: each scenario's `model`).
    #[arg(long, value_parser = model_parser())]
    pub model: Option<ModelKind>,
    /// Grid spacing of the sweep (field direction and every reprogrammable psi), degrees.
    #[arg(long, default_value_t = 15.0)]
    pub grid_deg: f64,
    /// Lower end of the psi range swept for every reprogrammable module, degrees.
    #[arg(long, default_value_t = -180.0, allow_negative_numbers = true)]
    pub psi_min_deg: f64,
    /// Upper end (exclusive) of the psi range, degrees.
    #[arg(long, default_value_t = 180.0, allow_negative_numbers = true)]
    pub psi_max_deg: f64,
    /// Cell size of the reachable-area estimate, mm.
    #[arg(long, default_value_t = 1.0)]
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
) -> Result<Vec<PathBuf>, CliError> {
    let mut files = write_svg_png(
        &Overlay {
            panels: vec![
                (format!("(a) RMCR — {}", rmcr.0.name), &rmcr.0.robot, rmcr.1),
                (format!("(b) MCR — {}", mcr.0.name), &mcr.0.robot, mcr.1),
            ],
        },
        out,
        "workspace-overlay",
    )?;
    let series = || {
        vec![
            Series { label: format!("RMCR ({})", rmcr.0.robot.name), sim: rmcr.1 },
            Series { label: format!("MCR ({})", mcr.0.robot.name), sim: mcr.1 },
        ]
    };
    files.extend(write_svg_png(
        &TipAngleChart { series: series(), mirror_about_deg: Some(rmcr.0.robot.base.angle.to_degrees()) },
        out,
        "tip-angle",
    )?);
    let r = &rmcr.0.robot;
    let base = ([r.base.position.x * 1e3, r.base.position.y * 1e3], r.base.angle.to_degrees());
    files.extend(write_svg_png(&TipPositionChart { series: series(), base }, out, "tip-position")?);
    Ok(files)
}

/// Runs the sweep of both robots with a progress bar on stderr.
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
    let tick = || bar.inc(1);
    let a = sweep::run(&rmcr.robot, kinds.0, grid, parallel, &tick)?;
    let b = sweep::run(&mcr.robot, kinds.1, grid, parallel, &tick)?;
    bar.finish_and_clear();
    Ok((a, b))
}

/// Writes the sweep maps and the samples.
pub fn write_sweep_outputs(out: &Path, rmcr: &Sweep, mcr: &Sweep) -> Result<Vec<PathBuf>, CliError> {
    let mut files = write_svg_png(
        &SweepMaps { sweeps: vec![("RMCR".to_string(), rmcr), ("MCR".to_string(), mcr)] },
        out,
        "workspace-sweep",
    )?;
    let json = out.join("workspace-sweep.json");
    let text = serde_json::to_string(&serde_json::json!({ "rmcr": rmcr, "mcr": mcr }))
        .map_err(|e| CliError::Other(format!("JSON output: {e}")))?;
    write_file(&json, &text)?;
    files.push(json);
    Ok(files)
}

/// The grid from the flags.
pub fn grid_from(field_mt: f64, args: &Args) -> Result<SweepGrid, CliError> {
    SweepGrid::new(field_mt, args.grid_deg, [args.psi_min_deg, args.psi_max_deg], args.cell_mm)
        .map_err(|e| CliError::Flag("--grid-deg/--psi-min-deg/--psi-max-deg/--cell-mm".into(), e.to_string()))
}

pub fn run(args: Args) -> CliResult {
    let (rs, rsim) = run_scenario(&args.rmcr, args.model)?;
    let (ms, msim) = run_scenario(&args.mcr, args.model)?;
    let comparison = Comparison::new(&rsim, &msim, rs.robot.base.angle.to_degrees());
    let mut files = Vec::new();
    if let Some(out) = &args.out {
        files.extend(write_comparison_figures(out, (&rs, &rsim), (&ms, &msim))?);
    }
    let pair = if args.no_sweep {
        None
    } else {
        let grid = grid_from(rs.field_magnitude * 1e3, &args)?;
        let kinds = (model_kind(args.model, &rs), model_kind(args.model, &ms));
        let (a, b) = sweeps(&rs, &ms, kinds, &grid, !args.serial)?;
        if let Some(out) = &args.out {
            files.extend(write_sweep_outputs(out, &a, &b)?);
        }
        Some(SweepPair { grid, rmcr: a.stats, mcr: b.stats })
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
    println!("sequence comparison ({} model):", c.model);
    println!("  RMCR tip angle {:.1}° … {:.1}° (range {:.1}°)", r.min_deg, r.max_deg, r.range_deg);
    println!("  MCR  tip angle {:.1}° … {:.1}° (range {:.1}°)", m.min_deg, m.max_deg, m.range_deg);
    println!("  range increase {:+.0} % (paper: −166°…343° vs 0°…173°, +193 %)", c.increase_percent);
    let (rb, mb) = (&c.rmcr_with_base_rotation, &c.mcr_with_base_rotation);
    println!(
        "  with the base turned 180°: RMCR {:.1}° … {:.1}°, MCR {:.1}° … {:.1}°, increase {:+.0} %",
        rb.min_deg, rb.max_deg, mb.min_deg, mb.max_deg, c.increase_with_base_rotation_percent
    );
    println!(
        "  tip box RMCR {:.1} × {:.1} mm, MCR {:.1} × {:.1} mm",
        c.rmcr_tip_spread_mm[0], c.rmcr_tip_spread_mm[1], c.mcr_tip_spread_mm[0], c.mcr_tip_spread_mm[1]
    );
    if let Some(p) = &pair {
        println!(
            "sweep: field direction 0–360° × psi {}…{}° every {}°",
            p.grid.psi_range_deg[0], p.grid.psi_range_deg[1], p.grid.step_deg
        );
        for (name, s) in [("RMCR", &p.rmcr), ("MCR", &p.mcr)] {
            println!(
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
