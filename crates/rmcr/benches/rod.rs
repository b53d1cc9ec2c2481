//! Rod model timings: one warm-started equilibrium of paper-rmcr (1° of reprogramming
//! away from the previous one) and the full load ramp from the straight robot, both at the
//! default discretisation with interaction and contact on.

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use rmcr::magnetics::UniformField;
use rmcr::models::rod::{self, RodModel, RodOptions};
use rmcr::models::{Controls, PathModel};
use rmcr::robot::Robot;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let robot = Robot::builtin("paper-rmcr").expect("built-in robot");
    let model = RodModel::new(&robot, RodOptions::default()).expect("model");
    let b = Vector3::new(0.0, 4e-3, 0.0);
    let at = |psi1_deg: f64| Controls::from_parts(b, vec![0.0, psi1_deg.to_radians()]);
    let (state, _) = model.follow(&model.straight(), &|s| at(-90.0 * s)).expect("path");
    let next = at(-91.0);
    c.bench_function("rod paper-rmcr warm-start equilibrium (1° step)", |bch| {
        bch.iter(|| model.solve(black_box(&state), black_box(&next)).expect("solve"))
    });
    let field = UniformField::from_mt_deg(4.0, 90.0);
    let reprogrammed = robot.clone().with_psi_deg("MRM-1", -90.0).expect("psi");
    c.bench_function("rod paper-rmcr load ramp from straight", |bch| {
        bch.iter(|| rod::solve_from_straight(black_box(&reprogrammed), &field, &RodOptions::default()).expect("ramp"))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
