//! Mechanism timings: one SMAS rig response (20 s at 5 ms), one MRM reprogramming (20 s at
//! 5 ms) and the default SWS design scan.

use criterion::{Criterion, criterion_group, criterion_main};
use rmcr::mechanism::design::{DesignConfig, scan};
use rmcr::mechanism::mrm::{CurrentProfile, MrmParams, simulate_fixed_module};
use rmcr::mechanism::sma::SmaParams;
use rmcr::mechanism::sma::rig::{self, RigProtocol};
use std::hint::black_box;

fn benches(c: &mut Criterion) {
    let p = SmaParams::paper_smas();
    c.bench_function("sma_rig_response_20s", |b| {
        b.iter(|| rig::run(black_box(&p), &RigProtocol::new(0.13, 0.049)).unwrap())
    });
    let profile = CurrentProfile::parse_spec("130:8,0:12").unwrap();
    c.bench_function("mrm_simulate_20s", |b| {
        b.iter(|| {
            simulate_fixed_module(MrmParams::paper_mrm(), black_box(&profile), 4e-3, 90.0, 90.0, 0.0, 5e-3).unwrap()
        })
    });
    let cfg = DesignConfig::paper_6mm();
    c.bench_function("design_scan_default", |b| b.iter(|| scan(black_box(&cfg)).unwrap()));
}

criterion_group!(mechanism, benches);
criterion_main!(mechanism);
