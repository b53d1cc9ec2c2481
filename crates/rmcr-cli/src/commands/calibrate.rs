//! `rmcr calibrate`: fit moduli, moments and the base angle to measurements taken along one
//! path (the library's `calibration::calibrate`; docs/inverse.md).

use super::solve::{load_robot, model_parser};
use super::{CliError, CliResult, print_json, write_announced};
use crate::figures::chart::{Chart, Style, row};
use rmcr::calibration::{self, CalibrationData, CalibrationOptions, CalibrationResult};
use rmcr::models::{ModelKind, ModelOptions};
use rmcr::robot::Robot;
use rmcr::sensitivity::Input;
use serde_json::{Value, json};
use std::path::PathBuf;

/// Flags of `rmcr calibrate`.
#[derive(clap::Args)]
pub struct Args {
    /// Built-in robot name or robot file (TOML): the starting values of the parameters.
    #[arg(long, default_value = "paper-rmcr")]
    pub robot: String,
    /// Equilibrium model.
    #[arg(long, value_parser = model_parser(), default_value = "rod")]
    pub model: ModelKind,
    /// The data: CSV of controls and measurements in path order (header in docs/inverse.md).
    #[arg(long, value_name = "FILE.csv")]
    pub data: PathBuf,
    /// Parameters to fit, comma separated: youngs_modulus:MATERIAL, moment:MODULE, base-deg.
    #[arg(long, value_name = "LIST")]
    pub fit: String,
    /// Print the result as JSON (docs/json.md, "calibrate").
    #[arg(long)]
    pub json: bool,
    /// Draw the residuals of every row to this SVG file.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
}

fn parameters(robot: &Robot, text: &str) -> Result<Vec<Input>, CliError> {
    let valid = ["youngs_modulus:MATERIAL", "moment:MODULE", "base-deg"];
    super::args::input_list(robot, "--fit", text, "parameter", &["youngs_modulus", "moment", "base-deg"], &valid)
}

pub fn run(args: Args) -> CliResult {
    let robot = load_robot(&args.robot)?;
    let inputs = parameters(&robot, &args.fit)?;
    let text = std::fs::read_to_string(&args.data)
        .map_err(|e| CliError::Lib(rmcr::Error::Io { path: args.data.clone(), source: e }))?;
    let data = CalibrationData::from_csv(&text, &args.data.display().to_string(), &robot)?;
    let r = calibration::calibrate(
        args.model,
        &ModelOptions::default(),
        &robot,
        &data,
        &inputs,
        &CalibrationOptions::default(),
    )?;
    if let Some(path) = &args.svg {
        write_announced(path, &residual_svg(&robot, args.model, &r))?;
    }
    if args.json {
        return print_json(&to_json(&robot, args.model, &r));
    }
    print(&robot, args.model, &r);
    Ok(())
}

fn opt(v: Option<f64>) -> Value {
    v.filter(|v| v.is_finite()).map_or(Value::Null, |v| json!(v))
}

/// The JSON of `rmcr calibrate --json` (docs/json.md, "calibrate").
pub fn to_json(robot: &Robot, kind: ModelKind, r: &CalibrationResult) -> Value {
    let parameters: Vec<Value> = r
        .parameters
        .iter()
        .map(|e| {
            json!({
                "name": e.input.name(),
                "unit": e.unit,
                "initial": e.initial,
                "value": opt(e.value),
                "std_error": opt(e.std_error),
                "ci95_low": opt(e.ci95.map(|c| c[0])),
                "ci95_high": opt(e.ci95.map(|c| c[1])),
                "identifiable": e.value.is_some(),
            })
        })
        .collect();
    let correlation: Vec<Vec<Value>> = r.correlation.iter().map(|row| row.iter().map(|c| opt(*c)).collect()).collect();
    let columns: Vec<Value> = r.measured.iter().map(|m| json!({ "column": m.column, "unit": m.unit().0 })).collect();
    let rows: Vec<Value> = r
        .rows
        .iter()
        .map(|(line, cells)| {
            let cells: Vec<Value> = cells
                .iter()
                .map(|c| match c {
                    Some(c) => json!({ "measured": c.measured, "predicted": c.predicted, "residual": c.residual }),
                    None => Value::Null,
                })
                .collect();
            json!({ "line": line, "cells": cells })
        })
        .collect();
    let unidentifiable: Vec<Value> =
        r.unidentifiable.iter().map(|u| json!({ "parameters": u.parameters, "direction": u.direction })).collect();
    json!({
        "robot": robot.name,
        "model": kind.name(),
        "parameters": parameters,
        "correlation": correlation,
        "unidentifiable": unidentifiable,
        "columns": columns,
        "rows": rows,
        "observations": r.observations,
        "rank": r.rank,
        "sigma": r.sigma,
        "rms": r.rms,
        "iterations": r.iterations,
        "evaluations": r.evaluations,
        "converged": r.converged,
    })
}

fn print(robot: &Robot, kind: ModelKind, r: &CalibrationResult) {
    outln!(
        "{} ({} model): {} measured values in {} rows, rank {} of {}, {} steps{}",
        robot.name,
        kind.name(),
        r.observations,
        r.rows.len(),
        r.rank,
        r.parameters.len(),
        r.iterations,
        if r.converged { "" } else { " (iteration limit, NOT converged)" }
    );
    outln!("residual σ {:.4} (deg or mm; 1° weighs as 1 mm), rms {:.4}", r.sigma, r.rms);
    for e in &r.parameters {
        match (e.value, e.ci95) {
            (Some(v), Some([lo, hi])) => outln!(
                "  {:<32} {:>12.5} {:<5} 95 % [{:.5}, {:.5}]  (file {:.5})",
                e.input.name(),
                v,
                e.unit,
                lo,
                hi,
                e.initial
            ),
            _ => outln!("  {:<32} {:>12} {:<5} unidentifiable (file {:.5})", e.input.name(), "—", e.unit, e.initial),
        }
    }
    for u in &r.unidentifiable {
        let dir: Vec<String> = u.direction.iter().map(|d| format!("{d:+.3}")).collect();
        outln!(
            "the data cannot separate {}: changing them together along ({}) (relative changes; base angle in degrees) leaves the fit unchanged",
            u.parameters.join(", "),
            dir.join(", ")
        );
    }
    if r.parameters.len() > 1 {
        outln!("correlation:");
        for (e, row) in r.parameters.iter().zip(&r.correlation) {
            let cells: Vec<String> =
                row.iter().map(|c| c.map_or("     —".to_string(), |c| format!("{c:+6.3}"))).collect();
            outln!("  {:<32} {}", e.input.name(), cells.join(" "));
        }
    }
    let names: Vec<&str> = r.measured.iter().map(|m| m.column.as_str()).collect();
    outln!("residuals (model − measured) per row: line, {}", names.join(", "));
    for (line, cells) in &r.rows {
        let cells: Vec<String> =
            cells.iter().map(|c| c.map_or("—".to_string(), |c| format!("{:+.4}", c.residual))).collect();
        outln!("  {line:>5} {}", cells.join(" "));
    }
}

const COLORS: [&str; 6] = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"];

/// Residuals against the row number, angles and positions in two panels.
fn residual_svg(robot: &Robot, kind: ModelKind, r: &CalibrationResult) -> String {
    let title = |what: &str| format!("{} calibration ({} model): {what} residuals", robot.name, kind.name());
    let mut charts = Vec::new();
    for (unit, what) in [("deg", "angle"), ("mm", "position")] {
        let mut chart = Chart::new(&title(what), "row", &format!("model − measured ({unit})"));
        for (c, m) in r.measured.iter().enumerate().filter(|(_, m)| m.unit().0 == unit) {
            let points: Vec<[f64; 2]> = r
                .rows
                .iter()
                .enumerate()
                .filter_map(|(k, (_, cells))| cells[c].map(|cell| [(k + 1) as f64, cell.residual]))
                .collect();
            chart.add(&m.column, points, COLORS[c % COLORS.len()], Style::Markers);
        }
        if !chart.series.is_empty() {
            let n = r.rows.len() as f64;
            chart.add("", vec![[1.0, 0.0], [n, 0.0]], "#888888", Style::Dashed);
            charts.push(chart);
        }
    }
    row(&charts, 560.0, 380.0)
}
