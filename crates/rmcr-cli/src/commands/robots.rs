//! `rmcr robots`: the built-in robots.

use super::{CliResult, print_json};
use rmcr::robot::Robot;

/// Flags of `rmcr robots`.
#[derive(clap::Args)]
pub struct Args {
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> CliResult {
    let mut rows = Vec::new();
    for name in Robot::BUILTINS {
        let r = Robot::builtin(name)?;
        let modules: Vec<String> = r.modules().map(|m| m.name.clone()).collect();
        rows.push(serde_json::json!({
            "name": name,
            "length_mm": r.length() * 1e3,
            "parts": r.parts.len(),
            "modules": modules,
            "reprogrammable": r.modules().any(|m| m.reprogrammable),
        }));
    }
    if args.json {
        return print_json(&rows);
    }
    for (name, row) in Robot::BUILTINS.iter().zip(&rows) {
        outln!(
            "{name:<12} {:>5.1} mm, {} parts, modules {} ({})",
            row["length_mm"].as_f64().unwrap_or(0.0),
            row["parts"],
            row["modules"]
                .as_array()
                .map(|a| a.iter().filter_map(|v| v.as_str()).collect::<Vec<_>>().join(", "))
                .unwrap_or_default(),
            if row["reprogrammable"].as_bool().unwrap_or(false) { "reprogrammable" } else { "fixed magnets" }
        );
    }
    Ok(())
}
