//! Prints the table in docs/field-sources.md: point-dipole versus exact field and pair
//! force of the paper's ring magnets (OD 3 mm, ID 1 mm, h 3.3 mm, Br 1.3 T) at 6–20 mm.
//!
//! `cargo run -p rmcr --example ring_vs_dipole`

use nalgebra::Vector3;
use rmcr::magnetics::CylinderMagnet;
use rmcr::magnetics::interaction::{Arrangement, dipole_vs_exact};

fn main() -> rmcr::Result<()> {
    let ring = CylinderMagnet::new(3e-3, 1e-3, 3.3e-3, Vector3::new(0.0, 0.0, 1.3), Vector3::zeros(), Vector3::z())?;
    for (arr, title) in
        [(Arrangement::Coaxial, "coaxial (attracting)"), (Arrangement::SideBySide, "side by side (repelling)")]
    {
        println!("\n{title}\n");
        println!("| distance (mm) | exact B (mT) | dipole B error | exact force (mN) | dipole force error |");
        println!("|---|---|---|---|---|");
        for d_mm in [6.0, 7.0, 8.0, 10.0, 12.0, 15.0, 20.0] {
            let c = dipole_vs_exact(&ring, d_mm * 1e-3, arr)?;
            println!(
                "| {d_mm} | {:.3} | {:+.2} % | {:+.3} | {:+.2} % |",
                c.field_exact * 1e3,
                c.field_error() * 100.0,
                c.force_exact * 1e3,
                c.force_error() * 100.0
            );
        }
    }
    Ok(())
}
