//! Planning "tip at 300° with MRM-1 and MRM-2 attached" on paper-rmcr from straight (rod,
//! 4 mT along the robot, increments of 5° and 0.5 mT as `rmcr plan` follows by default,
//! default lattice): with psi free (the built-in robot gives no range: ±360°), with the
//! paper's range 0 … −225° for both modules, and with the reach derived by heating
//! (MRM-1 0 … −117°, MRM-2 0 … −47°; the derivation's heat steps not timed).

use criterion::{Criterion, criterion_group, criterion_main};
use rmcr::inverse::Target;
use rmcr::models::{Model, ModelKind, ModelOptions, Resolution};
use rmcr::planning::reach::{Heating, derive, with_reach};
use rmcr::planning::{PlanOptions, PlanStart, PlanTarget, plan};
use rmcr::robot::Robot;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let free = Robot::builtin("paper-rmcr").expect("built-in robot");
    let mut paper = free.clone();
    for m in ["MRM-1", "MRM-2"] {
        paper.module_mut(m).expect("module").psi_range = Some([(-225f64).to_radians(), 0.0]);
    }
    let res = Resolution::from_deg_mt(5.0, 0.5).expect("resolution");
    let rod = |r: &Robot| Model::new(ModelKind::Rod, r, &ModelOptions::default()).expect("model");
    let start = PlanStart::straight(&free, 4.0, 90.0, res).expect("start");
    let reaches: Vec<_> = ["MRM-1", "MRM-2"]
        .iter()
        .map(|m| derive(&rod(&free), &start, m, &Heating::default()).expect("reach"))
        .collect();
    let (derived, _) = with_reach(&free, &reaches).expect("derived robot");
    let derived_options = PlanOptions {
        module_rates: reaches
            .iter()
            .map(|r| (r.module.clone(), [r.heat_rate_deg_per_s, r.cool_rate_deg_per_s]))
            .collect(),
        ..PlanOptions::default()
    };
    let mut group = c.benchmark_group("plan");
    group.sample_size(10);
    for (name, robot, options) in [
        ("psi free", &free, PlanOptions::default()),
        ("paper range", &paper, PlanOptions::default()),
        ("derived range", &derived, derived_options),
    ] {
        let target =
            PlanTarget::new(robot, Target::new(300.0, None).expect("target"), vec!["MRM-1".into(), "MRM-2".into()])
                .expect("plan target");
        let start = PlanStart::straight(robot, 4.0, 90.0, res).expect("start");
        group.bench_function(format!("plan rod tip 300 attached, {name}"), |b| {
            b.iter(|| {
                let p = plan(rod(robot), black_box(&start), &target, &options).expect("plan");
                assert!(p.reached());
                p
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
