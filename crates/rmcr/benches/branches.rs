//! The branch diagram of paper-rmcr under rod along MRM-1's psi over 720° (−360° to 360°,
//! 4 mT along +y, from the straight robot at psi 0): the start's branch and its turned
//! copies; and with the branches of a 720-increment sweep's states (what `rmcr branches`
//! computes besides the sweep itself).

use criterion::{Criterion, criterion_group, criterion_main};
use rmcr::branches::{self, BranchOptions, Control};
use rmcr::models::{Controls, Model, ModelKind, ModelOptions};
use rmcr::robot::Robot;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let robot = Robot::builtin("paper-rmcr").expect("built-in robot");
    let controls = Controls::new(&robot).field_mt_deg(4.0, 90.0);
    let model = Model::new(ModelKind::Rod, &robot, &ModelOptions::default()).expect("model");
    let (start, _) = rmcr::models::ramp_from_straight(&model, &controls).expect("solve");
    let control = Control::parse("psi MRM-1", &robot).expect("control");
    let options = BranchOptions::default();
    c.bench_function("branches rod paper-rmcr psi MRM-1 720 deg", |b| {
        b.iter(|| {
            branches::diagram(black_box(&model), &start, &controls, &control, -360.0, 360.0, &options).expect("diagram")
        })
    });
    let sweep = branches::sweep(&model, &start, &controls, &control, -360.0, 360.0, 720).expect("sweep");
    c.bench_function("branches rod paper-rmcr psi MRM-1 720 deg with the sweep's branches", |b| {
        b.iter(|| {
            branches::diagram_with(
                black_box(&model),
                &start,
                &controls,
                &control,
                -360.0,
                360.0,
                &options,
                sweep.states(),
            )
            .expect("diagram")
        })
    });
    c.bench_function("branches rod paper-rmcr psi MRM-1 sweep 720 increments each way", |b| {
        b.iter(|| branches::sweep(black_box(&model), &start, &controls, &control, -360.0, 360.0, 720).expect("sweep"))
    });
}

criterion_group! {
    name = benches;
    // a diagram takes a tenth of a second: ten samples
    config = Criterion::default().sample_size(10);
    targets = bench
}
criterion_main!(benches);
