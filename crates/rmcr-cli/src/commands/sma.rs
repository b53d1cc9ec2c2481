//! `rmcr sma`: the SMA spring on the paper's test rig (§IV-A, Figs. 6–7).

use super::{CliError, CliResult, args as bounds, print_json};
use crate::figures::chart::{self, Chart, Style};
use rmcr::error::Readable;
use rmcr::mechanism::params_file::mrm_params_from_path;
use rmcr::mechanism::sma::SmaParams;
use rmcr::mechanism::sma::rig::{self, RigProtocol, RigResponse, SweepRow};
use std::path::PathBuf;

/// Flags of `rmcr sma`.
#[derive(clap::Args)]
pub struct Args {
    /// What to run.
    #[command(subcommand)]
    pub what: What,
}

/// `sma` subcommands.
#[derive(clap::Subcommand)]
pub enum What {
    /// Heat the preloaded SMAS at one current, then let it cool (Fig. 6c / one cell of Fig. 7).
    Response(ResponseArgs),
    /// Heating and cooling times over currents × preloads (Fig. 7).
    Sweep(SweepArgs),
}

/// Flags of `rmcr sma response`.
#[derive(clap::Args)]
pub struct ResponseArgs {
    /// Heating current, mA (0–2000).
    #[arg(long, default_value_t = 150.0, value_parser = bounds::current_ma, allow_negative_numbers = true)]
    pub current_ma: f64,
    /// Preload set by the stage before heating, mN (0 < F ≤ 10000).
    #[arg(long, default_value_t = 49.0, value_parser = bounds::force_mn, allow_negative_numbers = true)]
    pub preload_mn: f64,
    /// Current-on time per cycle, s (less than --cycle-s).
    #[arg(long, default_value_t = 8.0, value_parser = bounds::duration_s, allow_negative_numbers = true)]
    pub on_s: f64,
    /// Cycle length (on + off), s (at most 600).
    #[arg(long, default_value_t = 20.0, value_parser = cycle_s, allow_negative_numbers = true)]
    pub cycle_s: f64,
    /// Heating–cooling cycles (Fig. 6c uses 10), 1 to 100.
    #[arg(long, default_value_t = 1, value_parser = cycles, allow_negative_numbers = true)]
    pub cycles: usize,
    /// MRM parameter file (TOML, its [sma] table is used); default: the built-in SMAS.
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Print the response (per-cycle results and a 50 ms time series) as JSON.
    #[arg(long)]
    pub json: bool,
    /// Plot temperature, force and martensite fraction against time to this SVG file.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    #[command(flatten)]
    pub figure: super::args::FigureArgs,
}

/// Flags of `rmcr sma sweep`.
#[derive(clap::Args)]
pub struct SweepArgs {
    /// Currents, mA (comma- or space-separated, each 0–2000, at most 100).
    #[arg(long, value_delimiter = ',', num_args = 1.., default_values_t = vec![110.0, 120.0, 130.0, 140.0, 150.0],
          value_parser = bounds::current_ma, allow_negative_numbers = true)]
    pub currents_ma: Vec<f64>,
    /// Preloads, mN (comma- or space-separated, each 0 < F ≤ 10000, at most 100).
    #[arg(long, value_delimiter = ',', num_args = 1.., default_values_t = vec![35.0, 42.0, 49.0, 56.0],
          value_parser = bounds::force_mn, allow_negative_numbers = true)]
    pub preloads_mn: Vec<f64>,
    /// MRM parameter file (TOML, its [sma] table is used); default: the built-in SMAS.
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Print the rows as JSON.
    #[arg(long)]
    pub json: bool,
    /// Plot heating and cooling times against current, one line per preload, to this SVG file.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    #[command(flatten)]
    pub figure: super::args::FigureArgs,
}

/// Runs `rmcr sma`.
pub fn run(args: Args) -> CliResult {
    match args.what {
        What::Response(a) => response(a),
        What::Sweep(a) => sweep(a),
    }
}

/// Cycle lengths of the rig, s.
fn cycle_s(s: &str) -> Result<f64, String> {
    let x: f64 = s.trim().parse().map_err(|_| format!("'{s}' is not a number"))?;
    rmcr::input::bounds::Bound::above(0.0, 600.0, "s").check("cycle", x)
}

/// A number of cycles, 1 to 100.
fn cycles(s: &str) -> Result<usize, String> {
    match s.trim().parse::<usize>() {
        Ok(n) if (1..=100).contains(&n) => Ok(n),
        _ => Err(format!("'{s}' is not valid: expected a whole number of cycles, 1 to 100")),
    }
}

/// Most currents (and most preloads) of one sweep.
const MAX_SWEEP_VALUES: usize = 100;

/// Shear stress at which a NiTi wire breaks, Pa (about 1 GPa; tensile strengths of
/// 1.1–1.9 GPa over √3).
const NITI_SHEAR_STRENGTH_PA: f64 = 1e9;

/// Refuses a preload (mN) that would break the SMAS wire: τ = 8 Kw F Dm / (π d³) (paper
/// eqs. 3–4) at most [`NITI_SHEAR_STRENGTH_PA`].
fn check_preload(flag: &str, preload_mn: f64, p: &SmaParams) -> Result<(), CliError> {
    let kw = rmcr::mechanism::spring::wahl_factor(p.mean_diameter / p.wire_diameter);
    let per_newton = 8.0 * kw * p.mean_diameter / (std::f64::consts::PI * p.wire_diameter.powi(3));
    let tau = per_newton * preload_mn * 1e-3;
    if tau > NITI_SHEAR_STRENGTH_PA {
        return Err(CliError::Flag(
            format!("{flag} {}", Readable(preload_mn)),
            format!(
                "the SMAS wire ({} mm on a {} mm coil) would carry {} MPa of shear stress, beyond NiTi's strength of about {} MPa: at most {} mN",
                Readable(p.wire_diameter * 1e3),
                Readable(p.mean_diameter * 1e3),
                Readable((tau * 1e-6).round()),
                Readable(NITI_SHEAR_STRENGTH_PA * 1e-6),
                Readable((NITI_SHEAR_STRENGTH_PA / per_newton * 1e3).floor())
            ),
        ));
    }
    Ok(())
}

fn response(a: ResponseArgs) -> CliResult {
    if a.on_s >= a.cycle_s {
        return Err(CliError::Flag(
            format!("--on-s {}", Readable(a.on_s)),
            format!("the current-on time must be shorter than the cycle, --cycle-s {}", Readable(a.cycle_s)),
        ));
    }
    let proto = RigProtocol {
        on_s: a.on_s,
        cycle_s: a.cycle_s,
        cycles: a.cycles,
        ..RigProtocol::new(a.current_ma * 1e-3, a.preload_mn * 1e-3)
    };
    let params = sma_params(&a.params)?;
    check_preload("--preload-mn", a.preload_mn, &params)?;
    let r = rig::run(&params, &proto)?;
    if let Some(path) = &a.svg {
        super::write_svg_announced(path, &response_svg(&r), &a.figure.size())?;
    }
    if a.json {
        return print_json(&r);
    }
    outln!(
        "SMAS at {:.0} mA, preload {:.1} mN ({} cycle(s) of {:.1} s on / {:.1} s):",
        a.current_ma,
        a.preload_mn,
        a.cycles,
        a.on_s,
        a.cycle_s
    );
    outln!("cycle  max force (mN)  heating (s)  cooling (s)  peak T (°C)  end force (mN)");
    for (i, c) in r.cycles.iter().enumerate() {
        outln!(
            "{:>5}  {:>14.2}  {:>11}  {:>11}  {:>11.1}  {:>14.2}",
            i + 1,
            c.max_force_mn,
            opt(c.heating_time_s),
            opt(c.cooling_time_s),
            c.peak_temperature_c,
            c.end_force_mn
        );
    }
    Ok(())
}

fn sma_params(file: &Option<PathBuf>) -> Result<SmaParams, CliError> {
    Ok(match file {
        Some(f) => mrm_params_from_path(f)?.sma,
        None => SmaParams::paper_smas(),
    })
}

fn opt(v: Option<f64>) -> String {
    v.map(|v| format!("{v:.2}")).unwrap_or_else(|| "—".into())
}

fn sweep(a: SweepArgs) -> CliResult {
    let currents: Vec<f64> = a.currents_ma.iter().map(|i| i * 1e-3).collect();
    let preloads: Vec<f64> = a.preloads_mn.iter().map(|f| f * 1e-3).collect();
    for (flag, n) in [("--currents-ma", currents.len()), ("--preloads-mn", preloads.len())] {
        if n == 0 || n > MAX_SWEEP_VALUES {
            return Err(CliError::Flag(flag.into(), format!("give 1 to {MAX_SWEEP_VALUES} values, not {n}")));
        }
    }
    let params = sma_params(&a.params)?;
    for p in &a.preloads_mn {
        check_preload("--preloads-mn", *p, &params)?;
    }
    let rows = rig::sweep(&params, &currents, &preloads)?;
    if let Some(path) = &a.svg {
        super::write_svg_announced(path, &sweep_svg(&rows), &a.figure.size())?;
    }
    if a.json {
        return print_json(&rows);
    }
    outln!("current (mA)  preload (mN)  heating (s)  cooling (s)  total (s)  peak T (°C)  max force (mN)");
    for r in &rows {
        let total = r.heating_time_s.zip(r.cooling_time_s).map(|(h, c)| h + c);
        outln!(
            "{:>12.0}  {:>12.1}  {:>11}  {:>11}  {:>9}  {:>11.1}  {:>14.2}",
            r.current_ma,
            r.preload_mn,
            opt(r.heating_time_s),
            opt(r.cooling_time_s),
            opt(total),
            r.peak_temperature_c,
            r.max_force_mn
        );
    }
    Ok(())
}

const COLOURS: [&str; 6] = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b"];

/// Temperature, force and martensite fraction against time, side by side.
pub fn response_svg(r: &RigResponse) -> String {
    let title = format!("{:.0} mA, preload {:.0} mN", r.current_ma, r.preload_mn);
    let series = |f: fn(&rig::RigSample) -> f64| r.samples.iter().map(|s| [s.time_s, f(s)]).collect::<Vec<_>>();
    let mut t = Chart::new(&format!("Temperature, {title}"), "time (s)", "wire temperature (°C)");
    t.add("", series(|s| s.temperature_c), COLOURS[3], Style::Line);
    let mut f = Chart::new(&format!("Force, {title}"), "time (s)", "force at the load cell (mN)");
    f.add("", series(|s| s.force_mn), COLOURS[0], Style::Line);
    let mut x = Chart::new("Martensite fraction", "time (s)", "ξ");
    x.add("", series(|s| s.martensite_fraction), COLOURS[2], Style::Line);
    x.y_range = Some([-0.05, 1.05]);
    chart::row(&[t, f, x], 520.0, 400.0)
}

/// Heating and cooling time against current, one line per preload (Fig. 7a, 7b).
pub fn sweep_svg(rows: &[SweepRow]) -> String {
    let mut preloads: Vec<f64> = rows.iter().map(|r| r.preload_mn).collect();
    preloads.sort_by(f64::total_cmp);
    preloads.dedup();
    let mut h = Chart::new("Heating time (cf. Fig. 7a)", "current (mA)", "heating time (s)");
    let mut c = Chart::new("Cooling time (cf. Fig. 7b)", "current (mA)", "cooling time (s)");
    for (k, p) in preloads.iter().enumerate() {
        let of = |g: fn(&SweepRow) -> Option<f64>| {
            rows.iter()
                .filter(|r| r.preload_mn == *p)
                .filter_map(|r| g(r).map(|v| [r.current_ma, v]))
                .collect::<Vec<_>>()
        };
        let colour = COLOURS[k % COLOURS.len()];
        h.add(&format!("preload {p:.0} mN"), of(|r| r.heating_time_s), colour, Style::Line);
        c.add(&format!("preload {p:.0} mN"), of(|r| r.cooling_time_s), colour, Style::Line);
    }
    for ch in [&mut h, &mut c] {
        let lines: Vec<_> = ch.series.clone();
        for s in lines {
            ch.add("", s.points, &s.color, Style::Markers);
        }
    }
    chart::row(&[h, c], 560.0, 420.0)
}
