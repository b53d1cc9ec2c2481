//! Sensitivities of one equilibrium of paper-rmcr (MRM-1 at −90°, 4 mT at 90°) to every
//! control and parameter (9 inputs), beyond the solve: rod (free modules, and attached
//! after the paper's Step-1) and pcc; and to the field direction alone.

use criterion::{Criterion, criterion_group, criterion_main};
use rmcr::models::{Controls, Model, ModelKind, ModelOptions, PathModel};
use rmcr::robot::Robot;
use rmcr::sensitivity::{Input, Sensitivities};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let robot = Robot::builtin("paper-rmcr").expect("built-in robot");
    let at = Controls::new(&robot).field_mt_deg(4.0, 90.0);
    for kind in [ModelKind::Rod, ModelKind::Pcc] {
        let model = Model::new(kind, &robot, &ModelOptions::default()).expect("model");
        let controls = at.clone().psi_deg("MRM-1", -90.0).expect("psi");
        let (state, _) = rmcr::models::ramp_from_straight(&model, &controls).expect("solve");
        c.bench_function(&format!("sensitivity {} paper-rmcr every input", kind.name()), |b| {
            b.iter(|| Sensitivities::all(black_box(&model), black_box(&state), &controls).expect("sensitivities"))
        });
        c.bench_function(&format!("sensitivity {} paper-rmcr field direction only", kind.name()), |b| {
            b.iter(|| {
                Sensitivities::of(black_box(&model), black_box(&state), &controls, &[Input::FieldDirection])
                    .expect("sensitivities")
            })
        });
    }
    // where the rod's time goes: the linearisation and conditioning alone, then one input
    // of each kind
    let model = Model::new(ModelKind::Rod, &robot, &ModelOptions::default()).expect("model");
    let controls = at.clone().psi_deg("MRM-1", -90.0).expect("psi");
    let (state, _) = rmcr::models::ramp_from_straight(&model, &controls).expect("solve");
    let each = [
        ("no input", vec![]),
        ("psi", vec![Input::parse(&robot, "psi:MRM-1").expect("input")]),
        ("moment", vec![Input::parse(&robot, "moment:MRM-1").expect("input")]),
        ("modulus", vec![Input::parse(&robot, "youngs_modulus:ecoflex-00-30").expect("input")]),
    ];
    for (name, inputs) in each {
        c.bench_function(&format!("sensitivity rod paper-rmcr {name}"), |b| {
            b.iter(|| {
                Sensitivities::of(black_box(&model), black_box(&state), &controls, &inputs).expect("sensitivities")
            })
        });
    }
    let (state, _) = rmcr::models::ramp_from_straight(&model, &at).expect("solve");
    let end = at.clone().psi_deg("MRM-1", -225.0).expect("psi");
    let (state, _) = model.follow(&state, &|s| at.clone().psi_deg("MRM-1", -225.0 * s).expect("psi")).expect("step 1");
    c.bench_function("sensitivity rod paper-rmcr attached every input", |b| {
        b.iter(|| Sensitivities::all(black_box(&model), black_box(&state), &end).expect("sensitivities"))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
