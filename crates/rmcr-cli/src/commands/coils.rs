//! `rmcr coils currents`: the coil currents that make a given field at the workspace
//! centre, refused with the limit named when a coil cannot carry them.

use super::field::direction;
use super::{CliError, CliResult, args as bounds, print_json};
use rmcr::magnetics::helmholtz::PAIR_NAMES;
use rmcr::magnetics::{FieldSource, SourceSet};
use rmcr::units::MT;

/// Flags of `rmcr coils`.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    command: CoilsCommand,
}

#[derive(clap::Subcommand)]
enum CoilsCommand {
    /// Currents of the three-axis coil system for a field at the workspace centre.
    Currents(CurrentsArgs),
}

#[derive(clap::Args)]
struct CurrentsArgs {
    /// Field magnitude at the centre, mT.
    #[arg(long, value_parser = bounds::field_mt, allow_negative_numbers = true)]
    field_mt: f64,
    /// Field direction in the x–y plane, degrees CCW from +x.
    #[arg(long, value_parser = bounds::angle_deg, allow_negative_numbers = true)]
    field_deg: f64,
    /// Elevation out of the x–y plane, degrees toward +z.
    #[arg(long, default_value_t = 0.0, value_parser = bounds::angle_deg, allow_negative_numbers = true)]
    elevation_deg: f64,
    /// Built-in source set or sources file with one helmholtz-system.
    #[arg(long, default_value = "paper-hcs")]
    sources: String,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> CliResult {
    let CoilsCommand::Currents(a) = args.command;
    let mut set = SourceSet::load(&a.sources).map_err(|e| match e {
        rmcr::Error::UnknownName { .. } => CliError::Flag(format!("--sources {}", a.sources), e.to_string()),
        e => CliError::Lib(e),
    })?;
    let target = direction(a.field_deg, a.elevation_deg) * a.field_mt * MT;
    let currents = set.set_coil_field(&target)?;
    let sys = set.coil_system()?;
    let centre = sys.frame.origin;
    let b = set.field(&centre);
    let pairs: Vec<_> = (0..3)
        .map(|k| {
            serde_json::json!({
                "name": PAIR_NAMES[k],
                "current_a": currents[k],
                "max_current_a": if sys.max_current[k].is_finite() { serde_json::json!(sys.max_current[k]) } else { serde_json::Value::Null },
                "turns": sys.pairs[k].turns,
                "radius_mm": sys.pairs[k].radius * 1e3,
            })
        })
        .collect();
    if a.json {
        return print_json(&serde_json::json!({
            "sources": set.name,
            "field_mt": a.field_mt,
            "field_deg": a.field_deg,
            "elevation_deg": a.elevation_deg,
            "currents_a": currents,
            "pairs": pairs,
            "centre_mm": [centre.x * 1e3, centre.y * 1e3, centre.z * 1e3],
            "centre_b_mt": [b.x / MT, b.y / MT, b.z / MT],
        }));
    }
    outln!("{}: {} mT at {}° (elevation {}°) at the centre needs", set.name, a.field_mt, a.field_deg, a.elevation_deg);
    for k in 0..3 {
        let lim =
            if sys.max_current[k].is_finite() { format!("limit {} A", sys.max_current[k]) } else { "no limit".into() };
        outln!("  {:<7} {:+.4} A  ({lim})", PAIR_NAMES[k], currents[k]);
    }
    outln!("centre field: ({:.4}, {:.4}, {:.4}) mT", b.x / MT, b.y / MT, b.z / MT);
    Ok(())
}
