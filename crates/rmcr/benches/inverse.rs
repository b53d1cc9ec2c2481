//! Inverse kinematics for a tip angle on paper-rmcr from straight (4 mT, psi as in the file):
//! the field direction that puts the tip at 120°, with the default 4 starts (every start
//! ramped from straight, iterated, each distinct solution's path followed again) and with
//! one start; pcc and rod. Calibration of three parameters (two moduli, a moment) on the
//! 50 rows of examples/data/calibration-paper-rmcr.csv with the rod model, from the robot
//! file's values. One tracking step (rod, matched controller, field direction free) from
//! 4 mT along +y with MRM-1 at −60°: the Jacobian at the state, the damped step toward a
//! tip target 0.5° (one 1° increment of the field direction) and 3° away, the plant
//! followed there; and with the controller's moduli ×0.8 (its own model followed too).

use criterion::{Criterion, criterion_group, criterion_main};
use rmcr::calibration::{CalibrationData, CalibrationOptions, calibrate};
use rmcr::inverse::track::{TrackOptions, Tracker};
use rmcr::inverse::{IkOptions, IkStart, Target, solve};
use rmcr::models::{Controls, Model, ModelKind, ModelOptions, Resolution};
use rmcr::robot::Robot;
use rmcr::sensitivity::Input;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let robot = Robot::builtin("paper-rmcr").expect("built-in robot");
    let guess = Controls::new(&robot).field_mt_deg(4.0, 90.0);
    let target = Target::new(120.0, None).expect("target");
    for kind in [ModelKind::Pcc, ModelKind::Rod] {
        let model = Model::new(kind, &robot, &ModelOptions::default()).expect("model");
        let start = IkStart::straight(model, Resolution::default(), &guess).expect("start");
        for starts in [4, 1] {
            let options = IkOptions { starts, ..IkOptions::default() };
            c.bench_function(&format!("ik {} tip angle 120 field-deg {starts} starts", kind.name()), |b| {
                b.iter(|| {
                    let r = solve(black_box(&start), &[Input::FieldDirection], &target, &options).expect("ik");
                    assert!(!r.solutions.is_empty());
                    r
                })
            });
        }
    }
    let bent = Controls::new(&robot).field_mt_deg(4.0, 90.0).psi_deg("MRM-1", -60.0).expect("psi");
    let model = Model::new(ModelKind::Rod, &robot, &ModelOptions::default()).expect("model");
    let start = IkStart::straight(model, Resolution::default(), &bent).expect("start");
    let tracker = Tracker::new(&start, None, &[Input::FieldDirection], &TrackOptions::default()).expect("tracker");
    let soft = rmcr::inverse::track::with_youngs_scaled(&robot, 0.8).expect("scaled");
    let soft_model = Model::new(ModelKind::Rod, &soft, &ModelOptions::default()).expect("model");
    let soft_start = IkStart::straight(soft_model, Resolution::default(), &bent).expect("start");
    let mismatched =
        Tracker::new(&start, Some(&soft_start), &[Input::FieldDirection], &TrackOptions::default()).expect("tracker");
    let tip = tracker.plant().equilibrium().tip.angle_deg;
    let target = Target::new(tip - 0.5, None).expect("target");
    c.bench_function("track step rod field-deg 0.5 deg controller moduli x0.8", |b| {
        b.iter_batched(
            || mismatched.clone(),
            |mut t| t.step(black_box(&target)).expect("step"),
            criterion::BatchSize::SmallInput,
        )
    });
    for d in [0.5, 3.0] {
        let target = Target::new(tip - d, None).expect("target");
        c.bench_function(&format!("track step rod field-deg {d} deg"), |b| {
            b.iter_batched(
                || tracker.clone(),
                |mut t| t.step(black_box(&target)).expect("step"),
                criterion::BatchSize::SmallInput,
            )
        });
    }
    let data = CalibrationData::from_csv(
        include_str!("../../../examples/data/calibration-paper-rmcr.csv"),
        "calibration-paper-rmcr.csv",
        &robot,
    )
    .expect("example data");
    let fit: Vec<Input> = ["youngs_modulus:ecoflex-00-30", "youngs_modulus:dragon-skin-30", "moment:MRM-1"]
        .iter()
        .map(|n| Input::parse(&robot, n).expect("parameter"))
        .collect();
    let mut group = c.benchmark_group("calibrate");
    group.sample_size(10);
    group.bench_function("calibrate rod 3 parameters 50 rows", |b| {
        b.iter(|| {
            calibrate(
                ModelKind::Rod,
                &ModelOptions::default(),
                &robot,
                black_box(&data),
                &fit,
                &CalibrationOptions::default(),
            )
            .expect("calibration")
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
