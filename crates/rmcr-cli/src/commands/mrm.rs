//! `rmcr mrm simulate`: one MRM, clamped in a uniform field, driven by a heating profile
//! (paper §II-B, Fig. 2).

use super::{CliError, CliResult, args as bounds, print_json};
use crate::figures::chart::{self, Chart, Style};
use rmcr::mechanism::mrm::{CurrentProfile, MrmParams, MrmRun, simulate_fixed_module};
use rmcr::mechanism::params_file::mrm_params_from_path;
use std::path::{Path, PathBuf};

/// Flags of `rmcr mrm`.
#[derive(clap::Args)]
pub struct Args {
    /// What to run.
    #[command(subcommand)]
    pub what: What,
}

/// `mrm` subcommands.
#[derive(clap::Subcommand)]
pub enum What {
    /// Integrate a heating profile to the magnet angle over time (stick–slip, hold, return).
    Simulate(SimulateArgs),
}

/// Flags of `rmcr mrm simulate`.
#[derive(clap::Args)]
pub struct SimulateArgs {
    /// CSV file (columns current_ma,duration_s) or a spec MA:S,MA:S,… (130:8,0:12 = 130 mA for
    /// 8 s, then off for 12 s).
    #[arg(long, default_value = "130:8,0:12")]
    pub current_profile: String,
    /// Uniform field magnitude, mT.
    #[arg(long, default_value_t = 4.0, value_parser = bounds::field_mt, allow_negative_numbers = true)]
    pub field_mt: f64,
    /// Field direction, degrees CCW from +x (the module's axis points along +y).
    #[arg(long, default_value_t = 90.0, value_parser = bounds::angle_deg, allow_negative_numbers = true)]
    pub field_deg: f64,
    /// MRM parameter file (TOML); default: the built-in MRM (docs/mechanism.md).
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Time step, s (0 < dt ≤ 0.05; a run takes at most 10⁶ steps).
    #[arg(long, default_value_t = 0.005, value_parser = bounds::time_step_s, allow_negative_numbers = true)]
    pub dt_s: f64,
    /// Print the summary and a 50 ms time series as JSON.
    #[arg(long)]
    pub json: bool,
    /// Plot angle, forces and temperature against time to this SVG file.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    #[command(flatten)]
    pub figure: super::args::FigureArgs,
}

/// Runs `rmcr mrm`.
pub fn run(args: Args) -> CliResult {
    let What::Simulate(a) = args.what;
    let profile = if Path::new(&a.current_profile).exists() {
        let text = rmcr::input::read_text(Path::new(&a.current_profile))?;
        CurrentProfile::from_csv(&text, &a.current_profile)?
    } else {
        CurrentProfile::parse_spec(&a.current_profile).map_err(|e| {
            CliError::Flag(
                format!("--current-profile {}", a.current_profile),
                format!("not a file, and as a spec: {e}"),
            )
        })?
    };
    bounds::time_steps("--dt-s", a.dt_s, profile.duration(), rmcr::input::bounds::MAX_MRM_TIME_STEPS)?;
    let params = match &a.params {
        Some(f) => mrm_params_from_path(f)?,
        None => MrmParams::paper_mrm(),
    };
    let sense = params.sense;
    let run = simulate_fixed_module(params, &profile, a.field_mt * 1e-3, a.field_deg, 90.0, 0.0, a.dt_s)?;
    if let Some(path) = &a.svg {
        super::write_svg_announced(path, &run_svg(&run), &a.figure.size())?;
    }
    if a.json {
        return print_json(&run);
    }
    let s = &run.summary;
    let opt = |v: Option<f64>| v.map(|v| format!("{v:.2} s")).unwrap_or_else(|| "—".into());
    outln!("MRM in {:.2} mT at {:.0}°, profile {}:", a.field_mt, a.field_deg, a.current_profile);
    outln!(
        "  largest housing angle {:.1}° (psi {:+.1}°), reached to 90 % in {}",
        s.max_angle_deg,
        sense * s.max_angle_deg,
        opt(s.time_to_90pct_s)
    );
    outln!(
        "  back within 10 % of rest {} after the heating ends; final angle {:.1}°",
        opt(s.return_time_s),
        s.final_angle_deg
    );
    outln!(
        "  {} slides (stick–slip) in {} steps; largest torque-balance residual {:.2e} N·m",
        s.slips,
        s.steps,
        s.max_balance_residual_nm
    );
    Ok(())
}

/// Angle, spring forces and SMAS temperature against time.
pub fn run_svg(run: &MrmRun) -> String {
    let pts = |f: fn(&rmcr::mechanism::mrm::MrmSample) -> f64| {
        run.samples.iter().map(|s| [s.time_s, f(s)]).collect::<Vec<_>>()
    };
    let mut a = Chart::new(&format!("Housing angle, {:.1} mT", run.field_mt), "time (s)", "angle from rest (°)");
    a.add("", pts(|s| s.angle_deg), "#1f77b4", Style::Line);
    let mut f = Chart::new("Spring forces", "time (s)", "force (mN)");
    f.add("SMAS", pts(|s| s.sma_force_mn), "#d62728", Style::Line);
    f.add("SWS", pts(|s| s.sws_force_mn), "#2ca02c", Style::Line);
    let mut t = Chart::new("SMAS temperature", "time (s)", "°C");
    t.add("", pts(|s| s.temperature_c), "#ff7f0e", Style::Line);
    chart::row(&[a, f, t], 500.0, 380.0)
}
