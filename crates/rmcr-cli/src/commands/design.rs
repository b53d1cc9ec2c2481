//! `rmcr design spring`: the feasible region of the SWS and the optimum (paper §II-C, Fig. 3).

use super::{CliError, CliResult, print_json};
use crate::figures::chart::{Chart, Style};
use rmcr::mechanism::design::{self, Constraint, DesignConfig, DesignPoint, DesignRegion};
use rmcr::units::MM;
use std::path::PathBuf;

/// Flags of `rmcr design`.
#[derive(clap::Args)]
pub struct Args {
    /// What to design.
    #[command(subcommand)]
    pub what: What,
}

/// Design targets.
#[derive(clap::Subcommand)]
pub enum What {
    /// Scan steel-wire preload springs, shade the feasible region, pick the softest one.
    Spring(SpringArgs),
}

/// Flags of `rmcr design spring`.
#[derive(clap::Args)]
pub struct SpringArgs {
    /// Design configuration (TOML); default: the paper's 6 mm MRM.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Also evaluate one spring: wire diameter, outer diameter (mm) and turns, e.g. 0.05,0.8,20.
    #[arg(long, value_name = "D_MM,D0_MM,N")]
    pub check: Option<String>,
    /// Print the optimum (or the closest infeasible spring) and the checked spring as JSON.
    #[arg(long)]
    pub json: bool,
    /// With --json, also print every scanned spring with its margins.
    #[arg(long)]
    pub all_points: bool,
    /// Draw the design region (optimum's wire diameter) to this SVG file.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    #[command(flatten)]
    pub figure: super::args::FigureArgs,
}

#[derive(serde::Serialize)]
struct Output<'a> {
    feasible_count: usize,
    optimum: &'a Option<DesignPoint>,
    closest_infeasible: &'a Option<DesignPoint>,
    checked: Option<DesignPoint>,
    #[serde(skip_serializing_if = "Option::is_none")]
    region: Option<&'a DesignRegion>,
}

/// Runs `rmcr design`.
pub fn run(args: Args) -> CliResult {
    let What::Spring(a) = args.what;
    let cfg = match &a.config {
        Some(p) => design::config_from_path(p)?,
        None => DesignConfig::paper_6mm(),
    };
    let region = design::scan(&cfg)?;
    let checked = a.check.as_deref().map(|s| check(&cfg, s)).transpose()?;
    if let Some(path) = &a.svg {
        super::write_svg_announced(path, &region_chart(&cfg, &region).svg(760.0, 500.0), &a.figure.size())?;
    }
    if a.json {
        return print_json(&Output {
            feasible_count: region.feasible_count,
            optimum: &region.optimum,
            closest_infeasible: &region.closest,
            checked,
            region: a.all_points.then_some(&region),
        });
    }
    let total: usize = region.slices.iter().map(|s| s.points.len()).sum();
    outln!(
        "SWS design: {}, room {:.2} mm, lever arm {:.2} mm, rotation {:.0}°, preload {:.1} mN{}",
        cfg.material.name,
        cfg.available_length / MM,
        cfg.lever_arm / MM,
        cfg.rotation.to_degrees(),
        cfg.preload * 1e3,
        cfg.sma_force.map(|f| format!(", SMAS force {:.1} mN", f * 1e3)).unwrap_or_default()
    );
    outln!("{} of {total} springs feasible", region.feasible_count);
    match (&region.optimum, &region.closest) {
        (Some(o), _) => {
            outln!("optimum (softest feasible):");
            print_point(o);
        }
        (None, Some(c)) => {
            outln!("no feasible spring; the closest one:");
            print_point(c);
        }
        _ => {}
    }
    if let Some(c) = &checked {
        outln!("checked spring:");
        print_point(c);
    }
    Ok(())
}

fn check(cfg: &DesignConfig, s: &str) -> Result<DesignPoint, CliError> {
    let flag = format!("--check {s}");
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| CliError::Flag(flag.clone(), "expected three numbers D_MM,D0_MM,N".into()))?;
    if v.len() != 3 {
        return Err(CliError::Flag(flag, "expected three numbers D_MM,D0_MM,N".into()));
    }
    use rmcr::input::bounds::{Bound, MECHANISM_LENGTH_MM, WIRE_DIAMETER_MM};
    let checks = [
        ("wire diameter", v[0], WIRE_DIAMETER_MM),
        ("outer diameter", v[1], MECHANISM_LENGTH_MM),
        ("turns", v[2], Bound::above(0.0, 1e4, "")),
    ];
    for (what, x, bound) in checks {
        bound.check(what, x).map_err(|e| CliError::Flag(flag.clone(), format!("{what}: {e}")))?;
    }
    design::evaluate(cfg, v[0] * MM, v[1] * MM, v[2]).map_err(|e| CliError::Flag(flag, e.to_string()))
}

fn print_point(p: &DesignPoint) {
    outln!(
        "  d = {:.3} mm, D0 = {:.3} mm, N = {}, C = {:.2}: K = {:.3} mN/mm, free length {:.2} mm",
        p.wire_diameter_mm,
        p.outer_diameter_mm,
        p.turns,
        p.index,
        p.stiffness_mn_per_mm,
        p.free_length_mm
    );
    outln!(
        "  preload extension {:.2} mm, extension at full rotation {:.2} mm (allowable {:.2} mm), force there {:.1} mN",
        p.preload_extension_mm,
        p.max_extension_mm,
        p.allowable_extension_mm,
        p.max_force_mn
    );
    let status = |ok: bool| if ok { "ok  " } else { "FAIL" };
    outln!(
        "  {} {}: margin {:+.3} mm",
        status(p.margin_a_mm >= 0.0),
        Constraint::FitsInModule.describe(),
        p.margin_a_mm
    );
    outln!(
        "  {} {}: margin {:+.3} mm",
        status(p.margin_b_mm >= 0.0),
        Constraint::WithinAllowableExtension.describe(),
        p.margin_b_mm
    );
    if let Some(m) = p.margin_c_mn {
        outln!("  {} {}: margin {:+.2} mN", status(m >= 0.0), Constraint::SmaCanDrive.describe(), m);
    }
}

/// The design region of the optimum's wire diameter (else the first): cells coloured by the
/// constraint that fails, feasible cells green, the optimum circled.
pub fn region_chart(cfg: &DesignConfig, region: &DesignRegion) -> Chart {
    let d_sel = region
        .optimum
        .as_ref()
        .or(region.closest.as_ref())
        .map(|p| p.wire_diameter_mm)
        .unwrap_or(cfg.wire_diameters[0] / MM);
    let slice = region.slices.iter().find(|s| (s.wire_diameter_mm - d_sel).abs() < 1e-12);
    let mut c = Chart::new(
        &format!("SWS design region, {} d = {:.3} mm (Fig. 3)", cfg.material.name, d_sel),
        "close-wound body length (N + 1)·d (mm)",
        "outer diameter D0 (mm)",
    );
    let dn = d_sel; // body length step per turn
    let dd0 = if cfg.outer_diameter.steps > 1 {
        (cfg.outer_diameter.max - cfg.outer_diameter.min) / MM / (cfg.outer_diameter.steps - 1) as f64
    } else {
        0.05
    };
    let colours = [
        ("feasible", "#2ca02c"),
        ("fails (a): too long when preloaded", "#d62728"),
        ("fails (b): over-stressed at full rotation", "#1f77b4"),
        ("fails (c): too stiff for the SMAS", "#ff7f0e"),
        ("fails several", "#7f7f7f"),
    ];
    if let Some(s) = slice {
        for p in &s.points {
            let k = match p.violated.as_slice() {
                [] => 0,
                [Constraint::FitsInModule] => 1,
                [Constraint::WithinAllowableExtension] => 2,
                [Constraint::SmaCanDrive] => 3,
                _ => 4,
            };
            let x = (p.turns + 1.0) * p.wire_diameter_mm;
            let y = p.outer_diameter_mm;
            let (hx, hy) = (dn / 2.0, dd0 / 2.0);
            let cell = vec![[x - hx, y - hy], [x + hx, y - hy], [x + hx, y + hy], [x - hx, y + hy]];
            c.areas.push((cell, colours[k].1.to_string(), if k == 0 { 0.75 } else { 0.25 }));
        }
    }
    let d0s = slice.iter().flat_map(|s| s.points.iter().map(|p| p.outer_diameter_mm));
    let (lo, hi) = d0s.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), d| (l.min(d - dd0), h.max(d + dd0)));
    let (lo, hi) = if lo < hi { (lo, hi) } else { (cfg.outer_diameter.min / MM, cfg.outer_diameter.max / MM) };
    c.y_range = Some([lo, hi + 0.4 * (hi - lo)]);
    for (label, colour) in colours {
        c.add(label, vec![], colour, Style::Line);
    }
    if let Some(o) = &region.optimum {
        c.notes.push((
            [(o.turns + 1.0) * o.wire_diameter_mm, o.outer_diameter_mm],
            format!(
                "softest feasible spring, in the rightmost part of the region as the paper picks: N = {}, K = {:.2} mN/mm",
                o.turns, o.stiffness_mn_per_mm
            ),
        ));
    }
    c
}
