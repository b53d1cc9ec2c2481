//! `rmcr check FILE`: validate a robot file and summarise it.

use super::{CliResult, print_json};
use rmcr::robot::{Part, file};
use std::path::PathBuf;

/// Flags of `rmcr check`.
#[derive(clap::Args)]
pub struct Args {
    /// Robot file (TOML) or built-in name.
    pub file: PathBuf,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: Args) -> CliResult {
    let robot = file::load(&args.file.to_string_lossy())?;
    let parts: Vec<serde_json::Value> = robot
        .parts
        .iter()
        .map(|p| match p {
            Part::Segment(s) => serde_json::json!({
                "kind": "segment", "name": s.name, "length_mm": s.length * 1e3,
                "material": s.material.name, "youngs_modulus_mpa": s.material.youngs_modulus / 1e6,
                "bending_stiffness_n_mm2": s.bending_stiffness() * 1e6,
            }),
            Part::Module(m) => serde_json::json!({
                "kind": "module", "name": m.name, "length_mm": m.length * 1e3,
                "moment_a_m2": m.magnet.moment, "moment_angle_deg": m.psi.to_degrees(),
                "reprogrammable": m.reprogrammable,
            }),
        })
        .collect();
    if args.json {
        return print_json(&serde_json::json!({
            "name": robot.name, "valid": true, "length_mm": robot.length() * 1e3, "parts": parts,
        }));
    }
    outln!("{}: valid, total length {:.2} mm, {} parts", robot.name, robot.length() * 1e3, robot.parts.len());
    for p in &robot.parts {
        match p {
            Part::Segment(s) => outln!(
                "  segment {:<12} {:6.2} mm  {:<16} EI = {:.4} N·mm²",
                s.name,
                s.length * 1e3,
                s.material.name,
                s.bending_stiffness() * 1e6
            ),
            Part::Module(m) => outln!(
                "  module  {:<12} {:6.2} mm  |m| = {:.5} A·m²  ψ = {:.1}°{}",
                m.name,
                m.length * 1e3,
                m.magnet.moment,
                m.psi.to_degrees(),
                if m.reprogrammable { "  (reprogrammable)" } else { "" }
            ),
        }
    }
    for l in &robot.loads {
        outln!(
            "  load at {:?}: force ({:.3}, {:.3}) mN, moment {:.3} N·mm",
            l.at,
            l.force.x * 1e3,
            l.force.y * 1e3,
            l.moment * 1e3
        );
    }
    Ok(())
}
