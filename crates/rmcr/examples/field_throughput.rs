//! Field + gradient evaluations per CPU-second, for machines where wall-clock benchmarks
//! are disturbed by other load. Run under `time` and divide the count by the user time:
//!
//! `cargo build --release -p rmcr --example field_throughput &&
//!  time target/release/examples/field_throughput loop 20000000`
//! (`loop`, `cylinder`, `ring` or `tilted`; a third argument `field-only` times B alone).

use nalgebra::Vector3;
use rmcr::magnetics::{CurrentLoop, CylinderMagnet, FieldSource};
use std::hint::black_box;

fn main() -> rmcr::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let which = args.get(1).map(String::as_str).unwrap_or("loop");
    let n: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(10_000_000);
    let j = Vector3::new(0.0, 0.0, 1.3);
    let (source, scale): (Box<dyn FieldSource>, f64) = match which {
        "cylinder" => (Box::new(CylinderMagnet::new(3e-3, 0.0, 3.3e-3, j, Vector3::zeros(), Vector3::z())?), 0.01),
        "ring" => (Box::new(CylinderMagnet::new(3e-3, 1e-3, 3.3e-3, j, Vector3::zeros(), Vector3::z())?), 0.01),
        "tilted" => {
            let j = Vector3::new(0.8, 0.0, 1.0);
            (Box::new(CylinderMagnet::new(3e-3, 0.0, 3.3e-3, j, Vector3::zeros(), Vector3::z())?), 0.01)
        }
        _ => (Box::new(CurrentLoop::new(0.04, 100, 1.0, Vector3::zeros(), Vector3::new(0.0, 0.3, 1.0))?), 0.06),
    };
    let mut s = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let pts: Vec<Vector3<f64>> = (0..1024).map(|_| Vector3::new(next(), next(), next()) * scale).collect();
    let mut acc = 0.0;
    if args.get(3).map(String::as_str) == Some("field-only") {
        for i in 0..n {
            acc += source.field(black_box(&pts[i & 1023])).x;
        }
    } else {
        for i in 0..n {
            let smp = source.sample(black_box(&pts[i & 1023]));
            acc += smp.b.x + smp.gradient[(2, 1)];
        }
    }
    println!("{which}: {n} field+gradient evaluations (checksum {acc:.6e})");
    Ok(())
}
