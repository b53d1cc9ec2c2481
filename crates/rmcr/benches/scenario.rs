//! `paper-sequence` end to end at 1° resolution (901 frames), once per model in
//! [`ModelKind::ALL`]: a new model is benchmarked without touching this file.
//! Targets (issue 4): pcc < 5 ms, rod < 100 ms.
//!
//! cargo bench --bench scenario -- --warm-up-time 1 --measurement-time 3

use criterion::{Criterion, criterion_group, criterion_main};
use rmcr::models::ModelKind;
use rmcr::scenario::{Scenario, simulate};
use std::hint::black_box;

fn paper_sequence(c: &mut Criterion) {
    let scenario = Scenario::builtin("paper-sequence").expect("built-in");
    let mcr = Scenario::builtin("paper-mcr-sequence").expect("built-in");
    for &kind in ModelKind::ALL {
        c.bench_function(&format!("paper-sequence/{}", kind.name()), |b| {
            b.iter(|| simulate::run(black_box(&scenario), kind).expect("simulates"))
        });
        c.bench_function(&format!("paper-mcr-sequence/{}", kind.name()), |b| {
            b.iter(|| simulate::run(black_box(&mcr), kind).expect("simulates"))
        });
    }
}

criterion_group!(benches, paper_sequence);
criterion_main!(benches);
