//! PCC model speed: one warm-started equilibrium of `paper-rmcr`, and a 360-point sweep of
//! the field direction with warm starts (issue target: < 1 µs per equilibrium).

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector2;
use rmcr::magnetics::UniformField;
use rmcr::models::Controls;
use rmcr::models::pcc::{self, PccModel, PccOptions};
use rmcr::robot::Robot;
use std::hint::black_box;

fn setup() -> (PccModel, Vec<f64>, f64) {
    let robot = Robot::builtin("paper-rmcr").unwrap().with_psi_deg("MRM-1", -90.0).unwrap();
    let model = PccModel::new(&robot, PccOptions::default()).unwrap();
    let psi = Controls::new(&robot).psi;
    let eq = pcc::solve_from_straight(&robot, &UniformField::from_mt_deg(4.0, 90.0), &PccOptions::default()).unwrap();
    let m0 = eq.segments[0].curvature_per_mm * 1e3 * robot.segments().next().unwrap().bending_stiffness();
    (model, psi, m0)
}

fn bench(c: &mut Criterion) {
    let (model, psi, m0) = setup();
    // warm start: the equilibrium at 90° used as the guess at 91°
    let b = pcc::planar(&UniformField::from_mt_deg(4.0, 91.0));
    c.bench_function("pcc/paper-rmcr warm-started equilibrium", |bench| {
        bench.iter(|| model.newton(black_box(&b), black_box(&psi), black_box(m0)).unwrap())
    });
    c.bench_function("pcc/paper-rmcr 360-point field sweep", |bench| {
        bench.iter(|| {
            let mut guess = m0;
            let mut tip = 0.0;
            for deg in 0..360 {
                let a = (90.0 + deg as f64).to_radians();
                let b = Vector2::new(a.cos(), a.sin()) * 4e-3;
                let r = model.solve_near(&b, &psi, guess).unwrap();
                guess = r.base_moment;
                tip += r.base_moment;
            }
            black_box(tip)
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
