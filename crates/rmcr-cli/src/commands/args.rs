//! Argument parsing shared by the subcommands: numbers checked against their documented
//! bounds (docs/cli.md) while clap reads them, so `--grid-deg -15` or `--field-deg 1e308`
//! fail at once with the flag, the value and the bound; work estimates that refuse a run
//! beyond its limit before anything is allocated; output folders.

use super::CliError;
use crate::figures::size::{CSS_DPI, FigureSize, Length};
use rmcr::error::Readable;
use rmcr::input::bounds::{self, Bound};
use std::path::Path;

/// Parses a number and checks it against `bound`.
fn bounded(s: &str, bound: &Bound, what: &str) -> Result<f64, String> {
    let x: f64 = s.trim().parse().map_err(|_| format!("'{s}' is not a number"))?;
    bound.check(what, x)
}

/// Defines a clap value parser `name` for numbers inside `bound`.
macro_rules! parsers {
    ($($(#[$doc:meta])* $name:ident: $bound:expr, $what:literal;)*) => {$(
        $(#[$doc])*
        pub fn $name(s: &str) -> Result<f64, String> {
            bounded(s, &$bound, $what)
        }
    )*};
}

parsers! {
    /// An angle, degrees ([`bounds::ANGLE_DEG`]).
    angle_deg: bounds::ANGLE_DEG, "angle";
    /// A field magnitude, mT ([`bounds::FIELD_MT`]).
    field_mt: bounds::FIELD_MT, "field";
    /// A heating current, mA.
    current_ma: bounds::HEAT_CURRENT_MA, "current";
    /// A spring or stage force, mN.
    force_mn: bounds::SPRING_FORCE_MN, "force";
    /// A duration, s.
    duration_s: bounds::DURATION_S, "time";
    /// A time step, s.
    time_step_s: TIME_STEP_S, "dt";
    /// A grid step, degrees.
    grid_deg: GRID_DEG, "grid step";
    /// A cell size, mm.
    cell_mm: bounds::CELL_MM, "cell";
    /// A coordinate or an offset, mm.
    position_mm: bounds::POSITION_MM, "coordinate";
    /// The half width of a field map, mm.
    half_width_mm: HALF_WIDTH_MM, "half width";
}

/// Time steps of the mechanism's integrators, s.
pub const TIME_STEP_S: Bound = Bound::above(0.0, 0.05, "s");
/// Grid steps of a sweep, degrees.
pub const GRID_DEG: Bound = Bound::closed(0.01, 90.0, "°");
/// Half width of a field map, mm.
pub const HALF_WIDTH_MM: Bound = Bound::above(0.0, 1e5, "mm");

/// The size of the figures a command writes (flattened into every such command).
#[derive(clap::Args, Debug, Clone, Default)]
pub struct FigureArgs {
    /// Figure width: CSS pixels (96 per inch) or with a unit, e.g. 89mm, 3.5in, 252pt; the
    /// figure keeps its layout and aspect ratio and is scaled to it (default: its natural size)
    #[arg(long, value_name = "LENGTH", value_parser = figure_length)]
    pub width: Option<Length>,
    /// Figure height, likewise; with --width too, the figure is fitted inside both and centred
    #[arg(long, value_name = "LENGTH", value_parser = figure_length)]
    pub height: Option<Length>,
    /// Pixels per inch of PNG and GIF figures (96: one pixel per CSS pixel; SVG stays vector)
    #[arg(long, default_value_t = CSS_DPI, value_parser = dpi)]
    pub dpi: f64,
}

impl FigureArgs {
    /// The size asked for.
    pub fn size(&self) -> FigureSize {
        FigureSize { width: self.width, height: self.height, dpi: self.dpi }
    }
}

fn figure_length(s: &str) -> Result<Length, String> {
    Length::parse(s)
}

/// Pixels per inch of a PNG or GIF.
pub const DPI: Bound = Bound::closed(10.0, 2400.0, "");

fn dpi(s: &str) -> Result<f64, String> {
    bounded(s, &DPI, "dpi")
}

/// Refuses `--out PATH` when PATH is an existing file (before any work is done).
pub fn out_dir(flag: &str, path: &Path) -> Result<(), CliError> {
    if path.exists() && !path.is_dir() {
        return Err(CliError::Flag(
            format!("{flag} {}", path.display()),
            "is an existing file, not a folder; give a folder (it is created if missing) or remove the file".into(),
        ));
    }
    Ok(())
}

/// Refuses a run of `steps` time steps beyond `max`, naming `flag` and the smallest step
/// that fits a run of `duration_s`.
pub fn time_steps(flag: &str, dt_s: f64, duration_s: f64, max: f64) -> Result<(), CliError> {
    let steps = duration_s / dt_s;
    if steps > max {
        return Err(CliError::Flag(
            format!("{flag} {}", Readable(dt_s)),
            format!(
                "{} s in steps of {} s is {} time steps, more than the limit of {}; the smallest {flag} that fits is {} s",
                Readable(duration_s),
                Readable(dt_s),
                Readable(steps.ceil()),
                Readable(max),
                Readable::up(duration_s / max, 2)
            ),
        ));
    }
    Ok(())
}

/// A comma-separated list of inputs of the sensitivities (`--fit`, `--free`): each a name
/// whose kind (before any `:`) is one of `kinds`, parsed against `robot`; an error names
/// the flag with its text and, for an unknown kind, `what` it is and the `valid` forms.
pub fn input_list(
    robot: &rmcr::robot::Robot,
    flag: &str,
    text: &str,
    what: &'static str,
    kinds: &[&str],
    valid: &[&str],
) -> Result<Vec<rmcr::sensitivity::Input>, CliError> {
    text.split(',')
        .filter(|s| !s.trim().is_empty())
        .map(|name| {
            let name = name.trim();
            let kind = name.split(':').next().unwrap_or(name);
            let input = match kinds.contains(&kind) {
                true => rmcr::sensitivity::Input::parse(robot, name),
                false => Err(rmcr::Error::UnknownName {
                    what,
                    name: name.to_string(),
                    valid: valid.iter().map(|v| v.to_string()).collect(),
                }),
            };
            input.map_err(|e| CliError::Flag(format!("{flag} {text}"), e.to_string()))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parsers_name_the_bound_and_read_negative_values() {
        assert_eq!(angle_deg("-15"), Ok(-15.0));
        assert_eq!(angle_deg("1e308").unwrap_err(), "1e308 is out of range: expected |angle| ≤ 3600°");
        assert!(grid_deg("-15").unwrap_err().contains("0.01 ≤ grid step ≤ 90°"));
        assert!(field_mt("nan").unwrap_err().contains("not a finite number"));
        assert_eq!(force_mn("x").unwrap_err(), "'x' is not a number");
        assert!(dpi("5").unwrap_err().contains("10 ≤ dpi ≤ 2400"));
        assert_eq!(dpi("300"), Ok(300.0));
    }
}
