//! The rod3d model (issue 17 targets): a warm-started 3D equilibrium of `paper-rmcr` with
//! interaction and contact (< 300 µs), `paper-sequence` end to end under rod3d (< 500 ms),
//! a 100-frame reach into the vessel phantom (< 1 s): the scenario file
//! `examples/scenarios/vessel-reach.toml` and the library driver (`rod3d::vessel`, whose
//! reports analyse every frame afresh: eigenvalues included).
//!
//! cargo bench -p rmcr --bench rod3d -- --warm-up-time 1 --measurement-time 3

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use rmcr::models::rod3d::vessel::{reach_into_vessel, vessel_model};
use rmcr::models::rod3d::{Controls3, Rod3dModel, Rod3dOptions};
use rmcr::robot::Robot;
use rmcr::scenario::{Scenario, simulate};
use std::hint::black_box;

fn rod3d(c: &mut Criterion) {
    let robot = Robot::builtin("paper-rmcr").expect("built-in");
    let model = Rod3dModel::new(&robot, Rod3dOptions::default()).expect("model");
    // 4 mT tilted 30° out of the plane; MRM-1 turned to −90°, then 1° more.
    let b = Vector3::new(0.0, 30f64.to_radians().cos(), 30f64.to_radians().sin()) * 4e-3;
    let at = |deg: f64| Controls3 { b, psi: vec![0.0, deg.to_radians()] };
    let (start, _) = model.follow3(&model.straight(), &|s| Controls3 { b: b * s, psi: vec![0.0, 0.0] }).expect("ramp");
    let (start, _) = model.follow3(&start, &|s| at(-90.0 * s)).expect("turn");
    c.bench_function("rod3d/warm-started equilibrium, 1° of psi", |bch| {
        bch.iter(|| model.follow3(black_box(&start), &|s| at(-90.0 - s)).expect("solves"))
    });
    let scenario = Scenario::builtin("paper-sequence").expect("built-in");
    let seq_model = Rod3dModel::new(&scenario.robot, Rod3dOptions::default()).expect("model");
    c.bench_function("rod3d/paper-sequence", |bch| {
        bch.iter(|| simulate::simulate(black_box(&seq_model), &scenario).expect("simulates"))
    });
    // the same reach as the scenario file a user runs: 100 increments of 0.9° after the ramp
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/scenarios/vessel-reach.toml");
    let reach = rmcr::scenario::file::from_path(std::path::Path::new(path)).expect("example");
    let reach_model = simulate::model(&reach, rmcr::models::ModelKind::Rod3d).expect("model");
    c.bench_function("rod3d/vessel-reach scenario, 101 frames", |bch| {
        bch.iter(|| simulate::simulate(black_box(&reach_model), &reach).expect("simulates"))
    });
    let vessel = vessel_model().expect("model");
    c.bench_function("rod3d/vessel reach, 100 frames", |bch| {
        bch.iter(|| reach_into_vessel(black_box(&vessel), 100).expect("reaches"))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = rod3d
}
criterion_main!(benches);
