//! Field + gradient (and field-only) evaluations per second for the closed-form sources.
//!
//! `cargo bench -p rmcr --bench field -- --warm-up-time 1 --measurement-time 3`
//! Each iteration evaluates `FieldSource::sample` (B and ∇B) at 1024 points, so the
//! throughput criterion reports is in evaluations per second.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::Vector3;
use rmcr::magnetics::{CurrentLoop, CylinderMagnet, FieldSource, Frame, HelmholtzSystem};
use std::hint::black_box;

fn points(scale: f64) -> Vec<Vector3<f64>> {
    // A deterministic scatter over a cube of half-width `scale`.
    let mut s = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    (0..1024).map(|_| Vector3::new(next(), next(), next()) * scale).collect()
}

fn run(
    g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    name: &str,
    s: &dyn FieldSource,
    pts: &[Vector3<f64>],
) {
    g.bench_function(name, |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for p in pts {
                let s = s.sample(black_box(p));
                acc += s.b.x + s.gradient[(2, 1)];
            }
            acc
        })
    });
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("field+gradient");
    g.throughput(Throughput::Elements(1024));

    let lp = CurrentLoop::new(0.04, 100, 1.0, Vector3::zeros(), Vector3::new(0.0, 0.3, 1.0)).unwrap();
    run(&mut g, "loop", &lp, &points(0.06));

    let j = Vector3::new(0.0, 0.0, 1.3);
    let axial = CylinderMagnet::new(3e-3, 0.0, 3.3e-3, j, Vector3::zeros(), Vector3::z()).unwrap();
    let ring = CylinderMagnet::new(3e-3, 1e-3, 3.3e-3, j, Vector3::zeros(), Vector3::z()).unwrap();
    let tilted =
        CylinderMagnet::new(3e-3, 0.0, 3.3e-3, Vector3::new(0.8, 0.0, 1.0), Vector3::zeros(), Vector3::z()).unwrap();
    let pts = points(0.01);
    run(&mut g, "cylinder axial", &axial, &pts);
    run(&mut g, "ring axial", &ring, &pts);
    run(&mut g, "cylinder tilted J", &tilted, &pts);

    let mut sys = HelmholtzSystem::new(Frame::default(), [0.1, 0.11, 0.12], [200; 3], [10.0; 3]).unwrap();
    sys.set_field(&Vector3::new(3e-3, 2e-3, 1e-3)).unwrap();
    run(&mut g, "helmholtz system (6 coils)", &sys, &points(0.04));
    g.finish();

    // B alone (what `rmcr.field(..., gradient=False)` computes per point).
    let mut g = c.benchmark_group("field");
    g.throughput(Throughput::Elements(1024));
    for (name, s) in [("cylinder axial", &axial), ("ring axial", &ring), ("cylinder tilted J", &tilted)] {
        g.bench_function(name, |b| b.iter(|| pts.iter().map(|p| s.field(black_box(p)).x).sum::<f64>()));
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
