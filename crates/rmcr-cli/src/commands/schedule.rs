//! `rmcr schedule`: the actuation schedule of a scenario — coil and SMA currents over time at
//! a sample rate, checked against the limits — as CSV, and as a scenario of coil and heat
//! steps for `rmcr simulate` (the library's `scenario::schedule`; docs/inverse.md).

use super::{CliError, CliResult, print_json, write_announced};
use rmcr::magnetics::SourceSet;
use rmcr::scenario::schedule::{self, Schedule, ScheduleOptions};
use serde_json::json;
use std::path::{Path, PathBuf};

/// Flags of `rmcr schedule`.
#[derive(clap::Args)]
pub struct Args {
    /// The scenario (built-in name or file) of field, heat and reprogram steps, with a
    /// uniform field. A reprogram step becomes the heat step that the heat-step model says
    /// delivers its psi (heating at --reprogram-current-ma, or cooling), then its hold current.
    pub scenario: String,
    /// Heating current of the heat steps that deliver reprogram steps, mA (0 < I ≤ 2000).
    #[arg(long, default_value_t = 130.0)]
    pub reprogram_current_ma: f64,
    /// Model whose heat steps time the reprogram steps (default: the scenario's `model`).
    #[arg(long, value_parser = super::solve::model_parser())]
    pub model: Option<rmcr::models::ModelKind>,
    /// The coil system that makes the field: built-in set name or sources file.
    #[arg(long, default_value = "paper-hcs")]
    pub sources: String,
    /// Rows per second, Hz (0 < rate ≤ 10 000; at most 10⁶ rows).
    #[arg(long, default_value_t = 20.0, value_parser = rate)]
    pub rate_hz: f64,
    /// Slew rate of the field direction, deg/s.
    #[arg(long, default_value_t = 45.0, value_parser = rate)]
    pub rotation_deg_per_s: f64,
    /// Slew rate of the field magnitude, mT/s.
    #[arg(long, default_value_t = 4.0, value_parser = rate)]
    pub field_mt_per_s: f64,
    /// The SMA's heating-current range, LO,HI in mA (a heat step outside it is refused).
    #[arg(long, value_name = "LO,HI", default_value = "0,2000")]
    pub sma_range_ma: String,
    /// Centre of the coil system in the scenario written by --scenario-out, X,Y,Z in mm
    /// (default: the middle of the straight robot).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub sources_offset_mm: Option<String>,
    /// The schedule, CSV (header in docs/inverse.md).
    #[arg(long, value_name = "FILE.csv")]
    pub out: PathBuf,
    /// Also write the schedule as a scenario of coils and heat steps (TOML) for `rmcr simulate`.
    #[arg(long, value_name = "FILE.toml")]
    pub scenario_out: Option<PathBuf>,
    /// Print a summary as JSON (docs/json.md, "schedule").
    #[arg(long)]
    pub json: bool,
}

fn rate(s: &str) -> Result<f64, String> {
    let v: f64 = s.trim().parse().map_err(|_| format!("'{s}' is not a number"))?;
    match v.is_finite() && v > 0.0 && v <= 1e4 {
        true => Ok(v),
        false => Err(format!("{s} is out of range: expected 0 < value ≤ 10000")),
    }
}

pub fn triple(flag: &str, text: &str) -> Result<[f64; 3], CliError> {
    let bad = || CliError::Flag(format!("{flag} {text}"), "expected three finite numbers X,Y,Z in mm".into());
    let v: Vec<f64> = text.split(',').map(|p| p.trim().parse::<f64>()).collect::<Result<_, _>>().map_err(|_| bad())?;
    match v.as_slice() {
        [x, y, z] if v.iter().all(|c| c.is_finite() && c.abs() <= 1e5) => Ok([*x, *y, *z]),
        _ => Err(bad()),
    }
}

pub fn run(args: Args) -> CliResult {
    let scenario = super::simulate::load(&args.scenario)?;
    let sources = SourceSet::load(&args.sources)?;
    let options = ScheduleOptions {
        rate_hz: args.rate_hz,
        rotation_deg_per_s: args.rotation_deg_per_s,
        field_mt_per_s: args.field_mt_per_s,
        sma_range_ma: super::ik::pair("--sma-range-ma", &args.sma_range_ma)?,
        reprogram_current_ma: args.reprogram_current_ma,
        model: args.model,
    };
    let offset = match &args.sources_offset_mm {
        Some(t) => triple("--sources-offset-mm", t)?,
        None => schedule::robot_centre_mm(&scenario.robot),
    };
    let s = schedule::schedule(&scenario, &sources, &options)?;
    write_announced(&args.out, &s.to_csv())?;
    if let Some(path) = &args.scenario_out {
        // a sources file is named by its absolute path, so the scenario reads it from anywhere
        let reference = match Path::new(&args.sources).is_file() {
            true => std::fs::canonicalize(&args.sources)
                .map_err(|e| CliError::Other(format!("{}: {e}", args.sources)))?
                .display()
                .to_string(),
            false => args.sources.clone(),
        };
        write_announced(path, &s.to_scenario_toml(&scenario, &reference, offset)?)?;
    }
    let peaks = peaks(&s);
    if args.json {
        return print_json(&json!({
            "scenario": scenario.name,
            "sources": args.sources,
            "rate_hz": args.rate_hz,
            "duration_s": s.rows.last().map(|r| r.t_s),
            "rows": s.rows.len(),
            "steps": s.steps,
            "max_abs_current_a": peaks.0,
            "max_current_a": s.max_current_a,
            "modules": s.modules,
            "max_sma_current_ma": peaks.1,
            "reprograms": s.reprograms,
            "out": args.out.display().to_string(),
            "scenario_out": args.scenario_out.as_ref().map(|p| p.display().to_string()),
        }));
    }
    outln!(
        "{}: {} rows at {} Hz over {:.2} s on {}",
        scenario.name,
        s.rows.len(),
        args.rate_hz,
        s.rows.last().map_or(0.0, |r| r.t_s),
        args.sources
    );
    for p in &s.steps {
        outln!("  {:<16} {:>8.3} … {:>8.3} s", p.name, p.start_s, p.end_s);
    }
    for (k, name) in ["x", "y", "z"].iter().enumerate() {
        outln!("  {name} pair: largest |I| {:.3} A (limit {} A)", peaks.0[k], s.max_current_a[k]);
    }
    for r in &s.reprograms {
        outln!(
            "  {}: {} {:.2}° → {:.2}° (asked {:.2}°): {} mA for {:.3} s, then {:.1} mA held",
            r.step,
            r.module,
            r.from_deg,
            r.reached_deg,
            r.target_deg,
            r.current_ma,
            r.duration_s,
            r.hold_ma
        );
    }
    for (m, ma) in s.modules.iter().zip(&peaks.1) {
        outln!("  {m}: largest SMA current {ma:.1} mA");
    }
    Ok(())
}

/// The largest |current| of every pair (A) and of every SMA (mA).
fn peaks(s: &Schedule) -> ([f64; 3], Vec<f64>) {
    let mut coils = [0.0f64; 3];
    let mut sma = vec![0.0f64; s.modules.len()];
    for r in &s.rows {
        for (c, i) in coils.iter_mut().zip(&r.coil_currents_a) {
            *c = c.max(i.abs());
        }
        for (m, c) in sma.iter_mut().zip(&r.sma_current_ma) {
            *m = m.max(*c);
        }
    }
    (coils, sma)
}
