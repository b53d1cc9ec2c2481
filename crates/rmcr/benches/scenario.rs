//! Scenarios end to end.
//!
//! - `paper-sequence/MODEL`, `paper-mcr-sequence/MODEL`: [`simulate::run`] at the files' 1°
//!   resolution (901 frames), every frame with its centreline, once per model in
//!   [`ModelKind::ALL`] (a new model is benchmarked without touching this file). Targets
//!   (issue 4): pcc < 5 ms, rod < 100 ms.
//! - `frames/MODEL/RES`: the paper sequence at 1° and 0.25° (901 and 3,601 frames),
//!   `solve-only` (the frames streamed to a sink that drops them: following and the lean
//!   frame reports, nothing kept) beside `json` (the same run written as `rmcr simulate
//!   --json` prints it, into a byte buffer) and `json-compact` (without indentation). The
//!   ratio json / solve-only is the price of the output (targets: pcc whole process ≤ 1.5×
//!   solve-only, rod json ≤ 1.3× solve-only).
//!
//! cargo bench -p rmcr --bench scenario -- --warm-up-time 1 --measurement-time 3

use criterion::{Criterion, criterion_group, criterion_main};
use rmcr::models::{FrameDetail, ModelKind};
use rmcr::scenario::output::{JsonOptions, write_json};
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

fn frames_and_output(c: &mut Criterion) {
    for kind in [ModelKind::Pcc, ModelKind::Rod] {
        for res_deg in [1.0, 0.25] {
            let mut scenario = Scenario::builtin("paper-sequence").expect("built-in");
            scenario.resolution = f64::to_radians(res_deg);
            let model = simulate::model(&scenario, kind).expect("model");
            let name = |what: &str| format!("frames/{}/{res_deg}deg/{what}", kind.name());
            c.bench_function(&name("solve-only"), |b| {
                b.iter(|| {
                    let mut n = 0usize;
                    simulate::stream(&model, black_box(&scenario), FrameDetail::LEAN, &mut |f| {
                        n += black_box(f).index;
                        Ok(())
                    })
                    .expect("simulates");
                    n
                })
            });
            let mut bytes = Vec::new();
            for (what, pretty) in [("json", true), ("json-compact", false)] {
                c.bench_function(&name(what), |b| {
                    b.iter(|| {
                        bytes.clear();
                        let options = JsonOptions { centerlines: false, pretty };
                        write_json(&model, black_box(&scenario), options, &mut bytes).expect("simulates");
                        bytes.len()
                    })
                });
            }
        }
    }
}

criterion_group!(benches, paper_sequence, frames_and_output);
criterion_main!(benches);
