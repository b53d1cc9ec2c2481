//! How the rod model's cost grows with the robot: chains of 10, 100 and 360
//! segment–module pairs of the paper's parts (Segment-3 and MRM-2 of `paper-rmcr`: 12 mm of
//! Dragon Skin 30, a 15 mm module with the paper's ring magnet), every tenth module's
//! magnet turned to psi = −90°, the rest at 0, ramped from straight at 4 mT along the
//! base tangent (+y).
//!
//! - `rod chain/N pairs, interaction + contact`: the default model (N = 10, 100; with
//!   1 000 magnets the N² dipole pairs alone make one evaluation cost seconds);
//! - `rod chain/N pairs, no interaction`: contact on, interaction off (N = 10, 100; the
//!   contact pairs, every module against every flexible element, are N² too: 12 million
//!   at N = 1 000);
//! - `rod chain/N pairs, chain only`: interaction and contact off, N = 10, 100, 360 (721
//!   parts, 9.7 m: a robot may be at most 10 m long), 0.5 elements/mm: the bending chain,
//!   the field and the structured factorisation alone, which grow linearly in N;
//! - `rod chain/N pairs, dense Hessian`: the dense n × n factorisation for comparison
//!   (N = 10, 100).
//!
//! Figures and growth: docs/rod-model.md, "Cost with the robot's size".
//!
//! cargo bench -p rmcr --bench rod_scaling -- --warm-up-time 1 --measurement-time 3

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use rmcr::magnetics::UniformField;
use rmcr::models::rod::{self, RodOptions};
use rmcr::robot::{Part, Robot};
use std::hint::black_box;

/// `pairs` copies of (Segment-3, MRM-2) of paper-rmcr, then its Segment-1 at the tip.
pub fn chain_robot(pairs: usize) -> Robot {
    let paper = Robot::builtin("paper-rmcr").expect("built-in robot");
    let (Part::Segment(seg), Part::Module(module), Part::Segment(tip)) =
        (paper.parts[0].clone(), paper.parts[1].clone(), paper.parts[4].clone())
    else {
        panic!("paper-rmcr starts with a segment and a module and ends with a segment");
    };
    let mut robot = paper.clone();
    robot.name = format!("chain-{pairs}");
    robot.parts.clear();
    for k in 0..pairs {
        let mut s = seg.clone();
        s.name = format!("S{k}");
        let mut m = module.clone();
        m.name = format!("M{k}");
        m.psi = if k % 10 == 9 { -std::f64::consts::FRAC_PI_2 } else { 0.0 };
        robot.parts.push(Part::Segment(s));
        robot.parts.push(Part::Module(m));
    }
    robot.parts.push(Part::Segment(tip));
    robot
}

fn bench(c: &mut Criterion) {
    let field = UniformField::from_mt_deg(4.0, 90.0);
    let mut group = c.benchmark_group("rod chain");
    group.sample_size(10);
    let coarse = RodOptions::default().with_elements_per_mm(0.5).expect("a valid element density");
    let cases: [(&str, RodOptions, &[usize]); 4] = [
        ("interaction + contact", RodOptions::default(), &[10, 100]),
        ("no interaction", RodOptions::default().with_interaction(false), &[10, 100]),
        ("chain only", coarse.with_interaction(false).with_contact(false), &[10, 100, 360]),
        ("dense Hessian", RodOptions::default().with_dense_hessian(true), &[10, 100]),
    ];
    for (name, options, sizes) in cases {
        for &pairs in sizes {
            let robot = chain_robot(pairs);
            group.bench_with_input(BenchmarkId::new(name, format!("{pairs} pairs")), &robot, |b, robot| {
                b.iter(|| rod::solve_from_straight(black_box(robot), &field, &options).expect("ramp"))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
