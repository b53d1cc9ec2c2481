//! The branch diagram of paper-rmcr under rod along MRM-1's psi over 720° (−360° to 360°,
//! 4 mT along +y, from the straight robot at psi 0): the start's branch and its turned
//! copies; and with the branches of a 720-increment sweep's states (what `rmcr branches`
//! computes besides the sweep itself). Fold curves: the two folds of MRM-1's psi over
//! [−250°, 0°] (the Step-1 snap's and its return) followed in the field direction over a
//! full turn (−90° to 270°) in 2° steps (`rmcr branches --folds … --control2 field-deg`).
//!
//! cargo bench -p rmcr --bench branches -- --warm-up-time 1 --measurement-time 3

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
    let direction = Control::parse("field-deg", &robot).expect("control");
    c.bench_function("fold curves rod paper-rmcr psi MRM-1 [-250, 0] in field-deg full turn step 2", |b| {
        b.iter(|| {
            branches::fold_curves(
                black_box(&model),
                &start,
                &controls,
                (&control, -250.0, 0.0),
                (&direction, -90.0, 270.0),
                2.0,
                &options,
            )
            .expect("fold curves")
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
