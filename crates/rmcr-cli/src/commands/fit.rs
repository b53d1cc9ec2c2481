//! `rmcr fit`: least-squares stiffness fits (paper §IV-B, Fig. 8).

use super::{CliError, CliResult, print_json};
use crate::figures::chart::{Chart, Style};
use rmcr::mechanism::fit::{self, FitModel, FitReport, XyData};
use std::path::PathBuf;

/// Model family on the command line.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum ModelArg {
    /// y = a/x (the paper's stiffness-vs-length model).
    Inverse,
    /// y = a + b x.
    Linear,
    /// y = a x^b.
    Power,
}

impl From<ModelArg> for FitModel {
    fn from(m: ModelArg) -> Self {
        match m {
            ModelArg::Inverse => FitModel::Inverse,
            ModelArg::Linear => FitModel::Linear,
            ModelArg::Power => FitModel::Power,
        }
    }
}

/// Flags of `rmcr fit`.
#[derive(clap::Args)]
pub struct Args {
    /// CSV file with a header line (lines starting with '#' are comments).
    pub data: PathBuf,
    /// Model to fit.
    #[arg(long, value_enum, default_value_t = ModelArg::Inverse)]
    pub model: ModelArg,
    /// Name of the x column (default: the first column).
    #[arg(long)]
    pub x: Option<String>,
    /// Name of the y column (default: the second column).
    #[arg(long)]
    pub y: Option<String>,
    /// Print the fit as JSON.
    #[arg(long)]
    pub json: bool,
    /// Plot the data and the fitted curve to this SVG file.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    #[command(flatten)]
    pub figure: super::args::FigureArgs,
}

/// Runs `rmcr fit`.
pub fn run(args: Args) -> CliResult {
    let text = rmcr::input::read_text(&args.data)?;
    let model = FitModel::from(args.model);
    let file = args.data.display().to_string();
    let positive = matches!(model, FitModel::Inverse | FitModel::Power);
    let data = fit::read_xy_csv(&text, &file, args.x.as_deref(), args.y.as_deref(), positive)?;
    let report = fit::fit(model, &data.x, &data.y).map_err(|e| CliError::Other(format!("{file}: {e}")))?;
    if let Some(path) = &args.svg {
        super::write_svg_announced(
            path,
            &fit_chart(&data, &report, "Stiffness fit").svg(720.0, 460.0),
            &args.figure.size(),
        )?;
    }
    if args.json {
        return print_json(&report);
    }
    outln!("{}  ({} points, {} vs {})", report.formula, report.n, data.y_name, data.x_name);
    for p in &report.parameters {
        outln!(
            "  {} = {:.6}  (95% CI {:.6} … {:.6}, se {:.3e})",
            p.name,
            p.value,
            p.ci95_low,
            p.ci95_high,
            p.std_error
        );
    }
    outln!("  R² = {:.5}   RMSE = {:.5}   SSE = {:.5e}", report.r_squared, report.rmse, report.sse);
    Ok(())
}

/// The data as markers and the fitted curve as a line.
pub fn fit_chart(data: &XyData, report: &FitReport, title: &str) -> Chart {
    let params: Vec<f64> = report.parameters.iter().map(|p| p.value).collect();
    let (lo, hi) = data.x.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| (l.min(*x), h.max(*x)));
    let curve =
        (0..=200).map(|i| lo + (hi - lo) * i as f64 / 200.0).map(|x| [x, report.model.eval(&params, x)]).collect();
    let pts = data.x.iter().zip(&data.y).map(|(x, y)| [*x, *y]).collect();
    let mut c = Chart::new(title, &data.x_name, &data.y_name);
    let label = report.parameters.iter().map(|p| format!("{} = {:.3}", p.name, p.value)).collect::<Vec<_>>().join(", ");
    c.add("data", pts, "#1f77b4", Style::Markers);
    c.add(&format!("{}: {label}, R² = {:.4}", report.formula, report.r_squared), curve, "#d62728", Style::Line);
    c
}
